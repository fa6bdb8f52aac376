//! Offline-RL preprocessing as in the IQL/EDA code (LOCOMOTION.md): observation mean/std fitted
//! once and stored with a dataset's artifacts, the locomotion reward scale
//! `1000 / (max episode return - min episode return)`, and seeded, nested data-fraction subsets.

use std::path::Path;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{DataError, TransitionColumns, Transitions};

/// Per-dimension observation statistics; `std` is floored so constant dimensions stay finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationNormalizer {
    /// Mean of each observation dimension.
    pub mean: Vec<f32>,
    /// Standard deviation of each dimension (at least [`ObservationNormalizer::MIN_STD`]).
    pub std: Vec<f32>,
}

impl ObservationNormalizer {
    /// The floor on `std` (the IQL code adds 1e-3).
    pub const MIN_STD: f32 = 1e-3;

    /// Fits the statistics of `set`'s observations (in f64).
    pub fn fit(set: &Transitions) -> Self {
        let d = set.meta().observation_dim;
        let n = set.len() as f64;
        let (mut sum, mut sq) = (vec![0.0f64; d], vec![0.0f64; d]);
        for row in set.observations().chunks_exact(d) {
            for j in 0..d {
                sum[j] += row[j] as f64;
                sq[j] += (row[j] as f64).powi(2);
            }
        }
        let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
        let std = (0..d).map(|j| ((sq[j] / n - mean[j] * mean[j]).max(0.0).sqrt() as f32).max(Self::MIN_STD)).collect();
        Self { mean: mean.into_iter().map(|m| m as f32).collect(), std }
    }

    /// Normalises row-major observations in place; their width must match.
    pub fn apply(&self, observations: &mut [f32]) -> Result<(), DataError> {
        let d = self.mean.len();
        if d == 0 || observations.len() % d != 0 {
            return Err(DataError::Invalid { what: format!("observations: {} values are not rows of {d} (the normalizer's width)", observations.len()) });
        }
        for row in observations.chunks_exact_mut(d) {
            for j in 0..d {
                row[j] = (row[j] - self.mean[j]) / self.std[j];
            }
        }
        Ok(())
    }

    /// Stores the statistics as JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<(), DataError> {
        let io = |why: String| DataError::Io { path: path.to_path_buf(), why };
        let text = serde_json::to_string_pretty(self).map_err(|e| io(e.to_string()))?;
        let temporary = path.with_extension("json.tmp");
        std::fs::write(&temporary, text).and_then(|_| std::fs::rename(&temporary, path)).map_err(|e| io(e.to_string()))
    }

    /// Reads statistics written by [`ObservationNormalizer::save`], checking them.
    pub fn load(path: &Path) -> Result<Self, DataError> {
        let io = |why: String| DataError::Io { path: path.to_path_buf(), why };
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        let stats: Self = serde_json::from_str(&text).map_err(|e| io(format!("malformed: {e}")))?;
        if stats.mean.len() != stats.std.len() || stats.mean.is_empty() {
            return Err(io(format!("{} means and {} stds", stats.mean.len(), stats.std.len())));
        }
        if stats.mean.iter().chain(&stats.std).any(|v| !v.is_finite()) || stats.std.iter().any(|&s| s <= 0.0) {
            return Err(io("non-finite mean or non-positive std".into()));
        }
        Ok(stats)
    }
}

/// The returns of the set's episodes (consecutive rows with the same episode id).
pub fn episode_returns(set: &Transitions) -> Vec<f64> {
    let mut returns = Vec::new();
    let mut current: Option<u64> = None;
    for (&id, &r) in set.episode_ids().iter().zip(set.rewards()) {
        if current != Some(id) {
            returns.push(0.0);
            current = Some(id);
        }
        *returns.last_mut().expect("pushed above") += r as f64;
    }
    returns
}

/// The locomotion reward scale `1000 / (max episode return - min episode return)`.
pub fn locomotion_reward_scale(set: &Transitions) -> Result<f64, DataError> {
    let returns = episode_returns(set);
    let (lo, hi) = returns.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| (a.min(r), b.max(r)));
    if !(hi > lo) {
        return Err(DataError::Invalid { what: format!("reward scaling needs episodes with different returns; all {} episodes return {lo}", returns.len()) });
    }
    Ok(1000.0 / (hi - lo))
}

/// A seeded subset of `fraction` of `len` rows: exactly `round(len * fraction)` (at least one),
/// sorted. The same seed gives nested subsets: the 1 % rows are among the 10 % rows.
pub fn fraction_subset(len: usize, fraction: f64, seed: u64) -> Result<Vec<usize>, DataError> {
    if !(fraction > 0.0 && fraction <= 1.0) || len == 0 {
        return Err(DataError::Invalid { what: format!("data fraction must be in (0, 1] of a non-empty set, got {fraction} of {len}") });
    }
    let mut order: Vec<usize> = (0..len).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let keep = ((len as f64 * fraction).round() as usize).max(1);
    let mut subset = order[..keep].to_vec();
    subset.sort_unstable();
    Ok(subset)
}

impl Transitions {
    /// The rows `indices` (in that order) as a new set with the same metadata.
    pub fn subset(&self, indices: &[usize]) -> Result<Transitions, DataError> {
        let (s, a) = (self.meta().observation_dim, self.meta().action_dim);
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.len()) {
            return Err(DataError::Invalid { what: format!("row {bad} is out of range for {} transitions", self.len()) });
        }
        let pick = |values: &[f32], w: usize| indices.iter().flat_map(|&i| values[i * w..(i + 1) * w].iter().copied()).collect::<Vec<f32>>();
        let (terminals, timeouts) = (self.terminals(), self.timeouts());
        let columns = TransitionColumns {
            observations: pick(self.observations(), s),
            actions: pick(self.actions(), a),
            next_observations: pick(self.next_observations(), s),
            rewards: pick(self.rewards(), 1),
            terminals: indices.iter().map(|&i| terminals[i]).collect(),
            timeouts: indices.iter().map(|&i| timeouts[i]).collect(),
            episode_ids: indices.iter().map(|&i| self.episode_ids()[i]).collect(),
        };
        Transitions::new(self.meta().clone(), columns, "subset")
    }
}
