//! The IQL training loop: per minibatch, one value step (M5) against the target Q, one Q step
//! (M6) against the updated value, then one EMA step of the target, as in the reference code.

use burn::tensor::Device;
use eda_data::Transitions;
use eda_models::{Adam, TrainingCheckpoint, TrainingLoop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::iql_loss::{expectile_loss, td_loss};
use crate::transition_batch::{TransitionBatch, TransitionTable};
use crate::{CriticError, Iql};

/// IQL's hyperparameters and budget (defaults: METHOD.md's reference values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IqlConfig {
    /// The expectile tau of (M5); 0.5 fits the behavior policy's value (SARSA), tau -> 1 the
    /// best action in the data.
    pub expectile: f64,
    /// gamma of (M6).
    pub discount: f64,
    /// EMA rate of the target Q per step.
    pub target_rate: f64,
    /// Adam's learning rate (all three networks).
    pub learning_rate: f64,
    /// Transitions per minibatch.
    pub batch_size: usize,
    /// Gradient steps.
    pub steps: usize,
    /// Rewards are multiplied by this before training (see `eda_data::locomotion_reward_scale`).
    pub reward_scale: f64,
}

impl Default for IqlConfig {
    fn default() -> Self {
        Self { expectile: 0.7, discount: 0.99, target_rate: 0.005, learning_rate: 3e-4, batch_size: 256, steps: 1_500_000, reward_scale: 1.0 }
    }
}

impl IqlConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), CriticError> {
        let fail = |field: &str, why: &str| Err(CriticError::Config { field: field.into(), why: why.into() });
        if !(self.expectile > 0.0 && self.expectile < 1.0) {
            return fail("expectile", "must lie in (0, 1)");
        }
        if !(0.0..1.0).contains(&self.discount) {
            return fail("discount", "must lie in [0, 1)");
        }
        if !(self.target_rate > 0.0 && self.target_rate <= 1.0) {
            return fail("target_rate", "must lie in (0, 1]");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        if self.batch_size == 0 || self.steps == 0 {
            return fail(if self.steps == 0 { "steps" } else { "batch_size" }, "must be at least 1");
        }
        if !self.reward_scale.is_finite() {
            return fail("reward_scale", "must be finite");
        }
        Ok(())
    }
}

/// The two losses of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IqlLosses {
    /// (M5).
    pub value: f64,
    /// (M6).
    pub q: f64,
}

/// Trains `iql` (on an autodiff `device`) on `data` for `config.steps` steps and calls
/// `on_step(step, losses)` after each. The minibatch order comes from `seed`. With a
/// `checkpoint`, the state is saved every `checkpoint.every` steps and a run that finds one
/// continues from it with the trajectory of an uninterrupted run; the file is removed at the end.
pub fn train_iql(
    iql: Iql,
    data: &Transitions,
    config: &IqlConfig,
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, IqlLosses),
) -> Result<Iql, CriticError> {
    config.validate()?;
    let meta = data.meta();
    let (state_dim, action_dim) = (iql.config().state_dim, iql.config().action_dim);
    if (meta.observation_dim, meta.action_dim) != (state_dim, action_dim) {
        return Err(CriticError::Invalid {
            what: format!(
                "dataset {}/{} has |S| = {}, |A| = {}; the critic was built for {state_dim}, {action_dim}",
                meta.environment, meta.source, meta.observation_dim, meta.action_dim
            ),
        });
    }
    let table = TransitionTable::from_transitions(data, config.reward_scale as f32);
    let run = TrainingLoop { steps: config.steps, rows: table.len(), batch_size: config.batch_size, seed, learning_rate: config.learning_rate, device, checkpoint };
    // The loop draws no random numbers; the RNG only fills the checkpoint format's slot.
    let step = |iql: Iql, adam: &mut Adam, _: &mut ChaCha8Rng, _: usize, rows: &[usize]| update(iql, adam, table.batch(rows, device), config);
    run.run(iql, ChaCha8Rng::seed_from_u64(seed), step, on_step)
}

/// One IQL step on one minibatch.
pub(crate) fn update(iql: Iql, adam: &mut Adam, batch: TransitionBatch, config: &IqlConfig) -> Result<(Iql, IqlLosses), CriticError> {
    // (M5) V toward the tau-expectile of the target Q.
    let u = iql.target_min(batch.states.clone(), batch.actions.clone()) - iql.value(batch.states.clone());
    let (iql, value) = adam.step(iql, expectile_loss(u, config.expectile))?;

    // (M6) both Q toward r + gamma (1 - d) V(s'), with V just updated and held fixed.
    let v_next = iql.value(batch.next_states).detach();
    let y = batch.rewards + (batch.dones.neg() + 1.0) * v_next * config.discount;
    let (q1, q2) = iql.online_q().both(batch.states, batch.actions);
    let (iql, q) = adam.step(iql, td_loss(q1, q2, y))?;

    Ok((iql.update_target(config.target_rate), IqlLosses { value, q }))
}
