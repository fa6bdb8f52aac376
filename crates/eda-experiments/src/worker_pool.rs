//! The worker pool both runners compute a stage's distinct artifacts on: plain scoped threads
//! pulling items from a shared counter, one artifact per core, each artifact computed inside a
//! rayon pool of its own that holds the cores divided among the artifacts computed at once.
//! burn's parallel GEMMs then run on the job's own threads instead of queueing on rayon's global
//! pool behind the other worker's: the toy quickstart took 146 s against 182 s with the shared
//! global pool, and a locomotion run's second level 133 s against 162 s (docs/performance.md).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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

/// The distinct items under `key`, first occurrence kept.
pub(crate) fn distinct_by<T>(items: &[T], key: impl Fn(&T) -> String) -> Vec<&T> {
    let mut seen = std::collections::BTreeSet::new();
    items.iter().filter(|item| seen.insert(key(item))).collect()
}

