//! Speed of the data path: Parquet write and read of a locomotion-sized set and minibatch
//! assembly (epoch sampler + row gather) at the two usual batch sizes.

use std::path::Path;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{gather_rows, DataError, EpochSampler, TransitionColumns, Transitions, TransitionsMeta};

/// One measured line: what, seconds, and an optional rate with its unit.
#[derive(Debug, Clone)]
pub struct DataBenchRow {
    /// What was measured.
    pub name: String,
    /// Wall time in seconds.
    pub seconds: f64,
    /// A rate and its unit, if any.
    pub rate: Option<(f64, &'static str)>,
}

/// A random set of `n` transitions with `|S| = s`, `|A| = a`, episodes of 1000 steps.
pub fn random_transitions(n: usize, s: usize, a: usize, seed: u64) -> Result<Transitions, DataError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut floats = |k: usize| (0..k).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<_>>();
    let meta = TransitionsMeta { environment: "benchmark".into(), source: "random".into(), seed, observation_dim: s, action_dim: a };
    let columns = TransitionColumns {
        observations: floats(n * s),
        actions: floats(n * a),
        next_observations: floats(n * s),
        rewards: floats(n),
        terminals: vec![false; n],
        timeouts: (0..n).map(|i| i % 1000 == 999).collect(),
        episode_ids: (0..n as u64).map(|i| i / 1000).collect(),
    };
    Transitions::new(meta, columns, "benchmark")
}

/// Parquet write/read of `n` x (`s`, `a`) transitions in `folder`, and minibatches per second
/// (observations and actions gathered) at batch 256 and 2048.
pub fn data_table(n: usize, s: usize, a: usize, folder: &Path) -> Result<Vec<DataBenchRow>, DataError> {
    let set = random_transitions(n, s, a, 0)?;
    let path = folder.join("eda-bench-transitions.parquet");
    let start = Instant::now();
    set.write_parquet(&path)?;
    let write = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let back = Transitions::read_parquet(&path)?;
    let read = start.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0) as f64;
    let _ = std::fs::remove_file(&path);
    let mut rows = vec![
        DataBenchRow { name: format!("Parquet write, {n} x (|S| {s}, |A| {a})"), seconds: write, rate: Some((bytes / 1e6 / write, "MB/s")) },
        DataBenchRow { name: format!("Parquet read + validate, {n} x (|S| {s}, |A| {a})"), seconds: read, rate: Some((n as f64 / read, "rows/s")) },
    ];
    for batch in [256, 2048] {
        let mut sampler = EpochSampler::new(back.len(), batch, 1);
        let batches = (2_000_000 / batch).max(10);
        let start = Instant::now();
        let mut checksum = 0.0f32;
        for _ in 0..batches {
            let rows = sampler.next_batch();
            let obs = gather_rows(back.observations(), s, rows);
            let act = gather_rows(back.actions(), a, rows);
            checksum += obs[0] + act[0];
        }
        let seconds = start.elapsed().as_secs_f64();
        std::hint::black_box(checksum);
        rows.push(DataBenchRow { name: format!("minibatches of {batch} (obs + actions)"), seconds, rate: Some((batches as f64 / seconds, "batches/s")) });
    }
    Ok(rows)
}
