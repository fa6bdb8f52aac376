//! A task's large reference draw and everything TOY.md measures against it: the behavior and
//! target histograms, nearest-neighbour energies, mean energies and the noise floor.
//!
//! The alignment target is the behavior reweighted by `exp(alpha * e / beta)` (TOY.md,
//! "Alignment target"); its histogram and mean energy are self-normalised importance-sampling
//! (SNIS) estimates over the reference draw.

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::grid_histogram::GridHistogram;
use crate::nearest_energy::NearestEnergy;
use crate::toy_task::{ToySamples, ToyTask};
use crate::DataError;

/// The size of the reference draw in TOY.md.
pub const REFERENCE_SIZE: usize = 1_000_000;
/// The number of model samples a TV is measured on in TOY.md.
pub const EVALUATION_SIZE: usize = 100_000;

/// The reweighting `exp(alpha * e / beta)` that defines an aligned target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reweighting {
    /// Scale of the energy in the labels.
    pub alpha: f64,
    /// KL strength; the target's temperature is `beta / alpha`.
    pub beta: f64,
}

impl Reweighting {
    /// Checks that both numbers are finite and `beta > 0`.
    pub fn new(alpha: f64, beta: f64) -> Result<Self, DataError> {
        if !alpha.is_finite() || !beta.is_finite() || beta <= 0.0 {
            return Err(DataError::Invalid { what: format!("reweighting needs finite alpha and beta > 0, got alpha {alpha}, beta {beta}") });
        }
        Ok(Self { alpha, beta })
    }

    /// Self-normalised weights for `energies` (shifted by the maximum so nothing overflows).
    pub fn weights(&self, energies: &[f32]) -> Vec<f64> {
        let scale = self.alpha / self.beta;
        let max = energies.iter().map(|&e| scale * e as f64).fold(f64::NEG_INFINITY, f64::max);
        let raw: Vec<f64> = energies.iter().map(|&e| (scale * e as f64 - max).exp()).collect();
        let total: f64 = raw.iter().sum();
        raw.into_iter().map(|w| w / total).collect()
    }

    /// `n` independent samples of the target `mu exp(alpha e / beta)` with their energies, by
    /// rejection from `task`'s generator: a draw is kept with probability `exp(s e - max(s, 0))`,
    /// `s = alpha / beta`, which is at most 1 because TOY.md's energies lie in [0, 1].
    pub fn sample(&self, task: ToyTask, n: usize, rng: &mut impl Rng) -> ToySamples {
        let scale = self.alpha / self.beta;
        let mut kept = ToySamples::with_capacity(n);
        while kept.len() < n {
            // Whole generator draws, not single points: rings and moons space their points evenly.
            let draw = task.sample(2 * (n - kept.len()).max(1024), rng);
            for (i, &e) in draw.energies.iter().enumerate() {
                if kept.len() < n && rng.random::<f64>() < (scale * e as f64 - scale.max(0.0)).exp() {
                    kept.points.extend_from_slice(&draw.points[2 * i..2 * i + 2]);
                    kept.energies.push(e);
                }
            }
        }
        kept
    }
}

/// A task's reference draw, indexed for nearest-neighbour energies.
pub struct ToyReference {
    task: ToyTask,
    samples: ToySamples,
    lookup: NearestEnergy,
}

impl ToyReference {
    /// Draws `size` reference samples of `task` from `seed` and indexes them.
    pub fn new(task: ToyTask, size: usize, seed: u64) -> Result<Self, DataError> {
        if size == 0 {
            return Err(DataError::Invalid { what: "the reference draw needs at least one sample".into() });
        }
        let samples = task.sample(size, &mut ChaCha8Rng::seed_from_u64(seed));
        let lookup = NearestEnergy::new(&samples);
        Ok(Self { task, samples, lookup })
    }

    /// The task.
    pub fn task(&self) -> ToyTask {
        self.task
    }

    /// The reference draw itself.
    pub fn samples(&self) -> &ToySamples {
        &self.samples
    }

    /// Nearest-neighbour energies of arbitrary points.
    pub fn energies(&self, points: &[f32]) -> Vec<f32> {
        self.lookup.energies(points)
    }

    /// Mean nearest-neighbour energy of arbitrary points (a model's samples).
    pub fn mean_energy_of(&self, points: &[f32]) -> f64 {
        self.lookup.mean_energy(points)
    }

    /// The histogram of the behavior (`None`) or of an aligned target.
    pub fn histogram(&self, target: Option<Reweighting>) -> GridHistogram {
        let weights = target.map(|r| r.weights(&self.samples.energies));
        GridHistogram::from_weighted_points(&self.samples.points, weights.as_deref())
    }

    /// The mean energy of the behavior (`None`) or of an aligned target (SNIS).
    pub fn mean_energy(&self, target: Option<Reweighting>) -> f64 {
        match target {
            None => self.samples.mean_energy(),
            Some(r) => r.weights(&self.samples.energies).iter().zip(&self.samples.energies).map(|(w, &e)| w * e as f64).sum(),
        }
    }

    /// `n` points of the behavior (a fresh generator draw) or of a target (resampled from the
    /// reference with its weights, with replacement).
    pub fn draw(&self, target: Option<Reweighting>, n: usize, rng: &mut impl Rng) -> Vec<f32> {
        let Some(r) = target else {
            return self.task.sample(n, rng).points;
        };
        let mut cumulative = r.weights(&self.samples.energies);
        for i in 1..cumulative.len() {
            cumulative[i] += cumulative[i - 1];
        }
        let total = *cumulative.last().unwrap();
        let mut points = Vec::with_capacity(2 * n);
        for _ in 0..n {
            let u = rng.random::<f64>() * total;
            let i = cumulative.partition_point(|&c| c <= u).min(cumulative.len() - 1);
            points.extend_from_slice(&self.samples.points[2 * i..2 * i + 2]);
        }
        points
    }

    /// TOY.md's noise floor: the TV between two independent `n`-sample draws of the target.
    pub fn noise_floor(&self, target: Option<Reweighting>, n: usize, rng: &mut impl Rng) -> f64 {
        let first = GridHistogram::from_points(&self.draw(target, n, rng));
        let second = GridHistogram::from_points(&self.draw(target, n, rng));
        first.total_variation(&second)
    }
}
