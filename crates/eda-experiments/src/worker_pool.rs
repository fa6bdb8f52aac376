//! The worker pool both runners compute a stage's distinct artifacts on: plain scoped threads
//! pulling items from a shared counter, one artifact per core, each artifact computed inside a
//! rayon pool of its own that holds the cores divided among the artifacts computed at once.
//! burn's parallel GEMMs then run on the job's own threads instead of queueing on rayon's global
//! pool behind the other worker's: the toy quickstart took 146 s against 182 s with the shared
//! global pool, and a locomotion run's second level 133 s against 162 s (docs/performance.md).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};

use crate::ExperimentError;

/// Runs `job` on every item with up to `workers` threads; the first error wins.
fn pull<T: Sync, R: Send>(items: &[T], workers: usize, job: impl Fn(&T) -> Result<R, ExperimentError> + Sync) -> Result<Vec<R>, ExperimentError> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<R, ExperimentError>>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= items.len() {
                    break;
                }
                let result = job(&items[i]);
                let failed = result.is_err();
                results.lock().unwrap()[i] = Some(result);
                if failed {
                    next.store(items.len(), Ordering::SeqCst);
                }
            });
        }
    });
    let mut out = Vec::with_capacity(items.len());
    for result in results.into_inner().unwrap() {
        match result {
            Some(r) => out.push(r?),
            None => return Err(ExperimentError::Stage { stage: "worker".into(), why: "stopped after an earlier error".into() }),
        }
    }
    Ok(out)
}

/// Runs `job` on every item with up to `workers` threads, each job in a rayon pool of its own
/// with the cores divided among the jobs that run at once (one thread each when every core has
/// a job; all of them for a lone job); the first error wins. Results do not depend on the
/// number of threads (docs/performance.md).
pub(crate) fn parallel<T: Sync, R: Send>(items: &[T], workers: usize, job: impl Fn(&T) -> Result<R, ExperimentError> + Sync) -> Result<Vec<R>, ExperimentError> {
    // The global pool's size: the cores, or RAYON_NUM_THREADS (a Slurm task's cpus) when set.
    let cores = rayon::current_num_threads();
    let at_once = workers.clamp(1, items.len().max(1));
    let threads = (cores / at_once).max(1);
    pull(items, workers, |item| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| ExperimentError::Stage { stage: "worker".into(), why: format!("cannot start a rayon pool of {threads} threads: {e}") })?;
        pool.install(|| job(item))
    })
}

/// What [`dataflow`]'s workers share.
struct Progress {
    done: Vec<bool>,
    taken: Vec<bool>,
    running: usize,
    error: Option<ExperimentError>,
}

/// Runs `job` on every item with up to `workers` threads, as [`parallel`] does for one batch,
/// but without waiting for whole batches: an item starts as soon as every item in its
/// `waits_for` list is done, the first such item in `items`' order first. So a worker that
/// finishes early takes the next stage of a run whose inputs are ready instead of idling until
/// the slowest artifact of a level is done. The first error wins.
pub(crate) fn dataflow<T: Sync>(items: &[T], waits_for: &[Vec<usize>], workers: usize, job: impl Fn(&T) -> Result<(), ExperimentError> + Sync) -> Result<(), ExperimentError> {
    let cores = rayon::current_num_threads();
    let at_once = workers.clamp(1, items.len().max(1));
    let threads = (cores / at_once).max(1);
    let progress = Mutex::new(Progress { done: vec![false; items.len()], taken: vec![false; items.len()], running: 0, error: None });
    let changed = Condvar::new();
    std::thread::scope(|scope| {
        for _ in 0..at_once {
            scope.spawn(|| {
                let mut p = progress.lock().unwrap();
                loop {
                    if p.error.is_some() || p.taken.iter().all(|&t| t) {
                        return;
                    }
                    let ready = (0..items.len()).find(|&i| !p.taken[i] && waits_for[i].iter().all(|&j| p.done[j]));
                    let Some(i) = ready else {
                        if p.running == 0 {
                            p.error = Some(ExperimentError::Stage { stage: "worker".into(), why: "no artifact is ready and none is running: the stage graph waits on itself".into() });
                            changed.notify_all();
                            return;
                        }
                        p = changed.wait(p).unwrap();
                        continue;
                    };
                    p.taken[i] = true;
                    p.running += 1;
                    drop(p);
                    let result = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .map_err(|e| ExperimentError::Stage { stage: "worker".into(), why: format!("cannot start a rayon pool of {threads} threads: {e}") })
                        .and_then(|pool| pool.install(|| job(&items[i])));
                    p = progress.lock().unwrap();
                    p.running -= 1;
                    match result {
                        Ok(()) => p.done[i] = true,
                        Err(e) => {
                            p.error.get_or_insert(e);
                        }
                    }
                    changed.notify_all();
                }
            });
        }
    });
    match progress.into_inner().unwrap().error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The distinct items under `key`, first occurrence kept.
pub(crate) fn distinct_by<T>(items: &[T], key: impl Fn(&T) -> String) -> Vec<&T> {
    let mut seen = std::collections::BTreeSet::new();
    items.iter().filter(|item| seen.insert(key(item))).collect()
}


#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;
    use std::time::Duration;

    /// With two workers, item 0 cannot finish before item 3, which waits for 2, which waits for
    /// 1: the second worker must run the chain while the first holds item 0. A scheduler with a
    /// barrier per batch (or one that ran an item before its inputs) fails here.
    #[test]
    fn a_free_worker_runs_the_next_ready_item_and_never_one_before_its_inputs() {
        let (finished, wait) = mpsc::channel::<()>();
        let wait = Mutex::new(wait);
        let order = Mutex::new(Vec::new());
        let waits_for = vec![vec![], vec![], vec![1], vec![2]];
        dataflow(&[0, 1, 2, 3], &waits_for, 2, |&i| {
            if i == 0 {
                wait.lock().unwrap().recv_timeout(Duration::from_secs(60)).map_err(|_| ExperimentError::Stage { stage: "test".into(), why: "item 3 never ran beside item 0".into() })?;
            }
            order.lock().unwrap().push(i);
            if i == 3 {
                finished.send(()).unwrap();
            }
            Ok(())
        })
        .unwrap();
        assert_eq!(order.into_inner().unwrap(), [1, 2, 3, 0]);
    }

    /// An item that waits on itself is an error, not a hang; so is a failing item, whose error wins.
    #[test]
    fn a_graph_that_waits_on_itself_or_a_failing_item_is_an_error() {
        let stuck = dataflow(&[0, 1], &[vec![], vec![1]], 2, |_| Ok(()));
        assert!(matches!(stuck, Err(ExperimentError::Stage { why, .. }) if why.contains("waits on itself")));
        let failing = dataflow(&[0, 1, 2], &[vec![], vec![0], vec![1]], 1, |&i| if i == 1 { Err(ExperimentError::Stage { stage: "test".into(), why: "item 1".into() }) } else { Ok(()) });
        assert!(matches!(failing, Err(ExperimentError::Stage { why, .. }) if why == "item 1"));
    }
}
