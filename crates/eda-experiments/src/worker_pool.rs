//! The worker pool both runners compute a stage's distinct artifacts on: plain scoped threads
//! pulling items from a shared counter, one artifact per core. The workers share rayon's global
//! pool for burn's large GEMMs; a pool per worker was measured slower (docs/performance.md).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::ExperimentError;

/// Runs `job` on every item with up to `workers` threads; the first error wins.
pub(crate) fn parallel<T: Sync, R: Send>(items: &[T], workers: usize, job: impl Fn(&T) -> Result<R, ExperimentError> + Sync) -> Result<Vec<R>, ExperimentError> {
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

/// The distinct items under `key`, first occurrence kept.
pub(crate) fn distinct_by<T>(items: &[T], key: impl Fn(&T) -> String) -> Vec<&T> {
    let mut seen = std::collections::BTreeSet::new();
    items.iter().filter(|item| seen.insert(key(item))).collect()
}

