//! IQL's policy extraction, advantage-weighted regression: a deterministic policy fitted to
//! the dataset's actions with weights `min(exp(beta (Q(s, a) - V(s))), w_max)`, the critic
//! frozen (trained first, then this stage reads it).

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{gather_rows, Transitions};
use eda_models::{Adam, LearningRateDecay, TrainingCheckpoint, TrainingLoop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{CriticError, DeterministicPolicy, Iql};

/// AWR's temperature, clip and budget (defaults: the IQL reference values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AwrConfig {
    /// beta in `exp(beta (Q - V))`.
    pub inverse_temperature: f64,
    /// Weights are clipped at this value.
    pub max_weight: f64,
    /// Gradient steps.
    pub steps: usize,
    /// Transitions per minibatch.
    pub batch_size: usize,
    /// Adam's (initial) learning rate.
    pub learning_rate: f64,
    /// The learning-rate schedule.
    pub decay: LearningRateDecay,
}

impl Default for AwrConfig {
    fn default() -> Self {
        Self { inverse_temperature: 3.0, max_weight: 100.0, steps: 1_000_000, batch_size: 256, learning_rate: 3e-4, decay: LearningRateDecay::Linear }
    }
}

impl AwrConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), CriticError> {
        let fail = |field: &str, why: &str| Err(CriticError::Config { field: field.into(), why: why.into() });
        if !(self.inverse_temperature.is_finite() && self.inverse_temperature >= 0.0) {
            return fail("inverse_temperature", "must be a finite number >= 0");
        }
        if !(self.max_weight > 0.0) {
            return fail("max_weight", "must be positive");
        }
        if self.steps == 0 || self.batch_size == 0 {
            return fail(if self.steps == 0 { "steps" } else { "batch_size" }, "must be at least 1");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        Ok(())
    }
}

/// `min(exp(beta (Q(s, a) - V(s))), w_max)` for every transition of `data`, with Q the
/// critic's target minimum, evaluated in chunks on `device` (a plain one is enough).
pub fn advantage_weights(critic: &Iql, data: &Transitions, config: &AwrConfig, device: &Device) -> Result<Vec<f32>, CriticError> {
    config.validate()?;
    let (s, a) = (data.meta().observation_dim, data.meta().action_dim);
    let (states, actions) = (data.observations(), data.actions());
    let mut weights = Vec::with_capacity(data.len());
    for start in (0..data.len()).step_by(4096) {
        let rows = 4096.min(data.len() - start);
        let slice = |v: &[f32], w: usize| Tensor::<2>::from_data(TensorData::new(v[start * w..(start + rows) * w].to_vec(), [rows, w]), device);
        let advantage = critic.target_min(slice(states, s), slice(actions, a)) - critic.value(slice(states, s));
        let w = (advantage * config.inverse_temperature).exp().clamp_max(config.max_weight);
        weights.extend(w.into_data().iter::<f32>());
    }
    Ok(weights)
}

/// (AWR) `L = E_i w_i ||pi(s_i) - a_i||^2` over a minibatch, the per-row weights given.
pub fn awr_loss(policy: &DeterministicPolicy, states: Tensor<2>, actions: Tensor<2>, weights: Tensor<1>) -> Tensor<1> {
    let squared_error = (policy.act(states) - actions).square().sum_dim(1).squeeze_dim(1);
    (squared_error * weights).mean()
}

/// Fits `policy` (on an autodiff `device`) to `data`'s actions with per-transition `weights`
/// (from [`advantage_weights`]); `on_step(step, loss)` after each step; resumable like
/// [`crate::train_iql`].
#[allow(clippy::too_many_arguments)]
pub fn train_awr(
    policy: DeterministicPolicy,
    data: &Transitions,
    weights: &[f32],
    config: &AwrConfig,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<DeterministicPolicy, CriticError> {
    config.validate()?;
    let (s, a) = (data.meta().observation_dim, data.meta().action_dim);
    if (s, a) != (policy.config().state_dim, policy.config().action_dim) || weights.len() != data.len() {
        return Err(CriticError::Invalid {
            what: format!(
                "AWR inputs: dataset |S| = {s}, |A| = {a}, {} rows and {} weights; the policy takes |S| = {}, |A| = {}",
                data.len(),
                weights.len(),
                policy.config().state_dim,
                policy.config().action_dim
            ),
        });
    }
    let run = TrainingLoop { steps: config.steps, rows: data.len(), batch_size: config.batch_size, seed, learning_rate: config.learning_rate, device, checkpoint };
    // The loop draws no random numbers; the RNG only fills the checkpoint format's slot.
    let update = |policy: DeterministicPolicy, adam: &mut Adam, _: &mut ChaCha8Rng, step: usize, rows: &[usize]| {
        adam.set_learning_rate(config.decay.rate(config.learning_rate, step, config.steps));
        let b = rows.len();
        let matrix = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(gather_rows(values, width, rows), [b, width]), device);
        let w = Tensor::<1>::from_data(TensorData::new(gather_rows(weights, 1, rows), [b]), device);
        let loss = awr_loss(&policy, matrix(data.observations(), s), matrix(data.actions(), a), w);
        adam.step(policy, loss).map_err(CriticError::from)
    };
    run.run(policy, ChaCha8Rng::seed_from_u64(seed), update, on_step)
}
