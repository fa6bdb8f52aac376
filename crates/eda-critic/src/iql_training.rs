//! The IQL training loop: per minibatch, one value step (M5) against the target Q, one Q step
//! (M6) against the updated value, then one EMA step of the target, as in the reference code.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use eda_data::Transitions;
use eda_models::{Adam, HostMlp, TrainingCheckpoint, TrainingLoop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::iql_loss::{expectile_loss, expectile_loss_gradient, td_loss, td_loss_gradient};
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

/// One IQL step on one minibatch. On the Flex CPU backend the gradients are formed by hand
/// ([`host_update`]: without an autodiff graph, the same numbers bit for bit, or to float
/// rounding with LayerNorm); elsewhere by burn's autodiff ([`graph_update`]).
pub(crate) fn update(iql: Iql, adam: &mut Adam, batch: TransitionBatch, config: &IqlConfig) -> Result<(Iql, IqlLosses), CriticError> {
    if batch.states.device() == Device::flex().autodiff() {
        host_update(iql, adam, batch, config)
    } else {
        graph_update(iql, adam, batch, config)
    }
}

/// One IQL step through burn's autodiff.
pub(crate) fn graph_update(iql: Iql, adam: &mut Adam, batch: TransitionBatch, config: &IqlConfig) -> Result<(Iql, IqlLosses), CriticError> {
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

/// One IQL step with the networks on the host ([`HostMlp`]): the same two losses, their
/// gradients written out ([`expectile_loss_gradient`], [`td_loss_gradient`]) and handed to the
/// same Adam, then the same EMA step. The loss values come from the loss functions themselves.
pub(crate) fn host_update(iql: Iql, adam: &mut Adam, batch: TransitionBatch, config: &IqlConfig) -> Result<(Iql, IqlLosses), CriticError> {
    let inner = Device::flex();
    let rows = batch.rewards.dims()[0];
    let host = |t: Tensor<2>| t.into_data().try_into_vec::<f32>().expect("f32 batch");
    let host1 = |t: Tensor<1>| t.into_data().try_into_vec::<f32>().expect("f32 batch");
    let on_inner = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [v.len()]), &inner);
    let states = host(batch.states.clone());
    let state_actions = host(Tensor::cat(vec![batch.states, batch.actions], 1));

    // (M5) V toward the tau-expectile of the target Q.
    let [t1, t2] = iql.target_q().networks().map(|q| HostMlp::of(q).forward(state_actions.clone(), rows));
    let value_net = HostMlp::of(iql.value_net());
    let v = value_net.forward(states, rows);
    let u: Vec<f32> = t1.output().iter().zip(t2.output()).zip(v.output()).map(|((a, b), v)| a.min(*b) - v).collect();
    let loss = expectile_loss(on_inner(&u), config.expectile).into_scalar::<f64>();
    let grad_v: Vec<f32> = expectile_loss_gradient(&u, config.expectile).iter().map(|g| -g).collect();
    let mut grads = GradientsParams::new();
    value_net.gradients(&v, grad_v, &mut grads);
    let (iql, value) = adam.apply(iql, grads, loss)?;

    // (M6) both Q toward r + gamma (1 - d) V(s'), with V just updated and held fixed.
    let v_next = HostMlp::of(iql.value_net()).forward(host(batch.next_states), rows);
    let (rewards, dones) = (host1(batch.rewards), host1(batch.dones));
    let discount = config.discount as f32;
    let y: Vec<f32> = rewards.iter().zip(&dones).zip(v_next.output()).map(|((r, d), v)| r + ((-d + 1.0) * v) * discount).collect();
    let online = iql.online_q().networks().map(HostMlp::of);
    let [q1, q2] = [0, 1].map(|i| online[i].forward(state_actions.clone(), rows));
    let loss = td_loss(on_inner(q1.output()), on_inner(q2.output()), on_inner(&y)).into_scalar::<f64>();
    let mut grads = GradientsParams::new();
    for (net, q) in online.iter().zip([&q1, &q2]) {
        net.gradients(q, td_loss_gradient(q.output(), &y), &mut grads);
    }
    let (iql, q) = adam.apply(iql, grads, loss)?;

    Ok((iql.update_target(config.target_rate), IqlLosses { value, q }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::IqlNetConfig;
    use burn::module::{Module, ModuleVisitor, Param};
    use eda_models::standard_normal;

    fn bits(iql: &Iql) -> Vec<u32> {
        struct Collect(Vec<u32>);
        impl ModuleVisitor for Collect {
            fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
                self.0.extend(param.val().into_data().iter::<f32>().map(f32::to_bits));
            }
        }
        let mut collect = Collect(Vec::new());
        iql.visit(&mut collect);
        collect.0
    }

    fn batch(rows: usize, net: &IqlNetConfig, seed: u64, device: &Device) -> TransitionBatch {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dones: Vec<f32> = (0..rows).map(|i| if i % 5 == 0 { 1.0 } else { 0.0 }).collect();
        TransitionBatch {
            states: standard_normal(rows, net.state_dim, &mut rng, device),
            actions: standard_normal(rows, net.action_dim, &mut rng, device).clamp(-1.0, 1.0),
            rewards: standard_normal(rows, 1, &mut rng, device).squeeze_dim(1),
            next_states: standard_normal(rows, net.state_dim, &mut rng, device),
            dones: Tensor::from_data(TensorData::new(dones, [rows]), device),
        }
    }

    /// Steps with the hand-written gradients give burn autodiff's weights (online, target and
    /// V) and losses bit for bit, at the reference width (whose products run on rayon) and at a
    /// small one with a batch whose 1 / B is inexact.
    #[test]
    fn the_host_step_is_the_autodiff_step_bit_for_bit() {
        let device = Device::flex().autodiff();
        for (net, rows) in [(IqlNetConfig::default(), 256), (IqlNetConfig { state_dim: 5, action_dim: 2, hidden: vec![24, 40], layer_norm: false }, 37)] {
            let start = Iql::new(net.clone(), 3, &device).unwrap();
            let config = IqlConfig { expectile: 0.7, discount: 0.99, ..IqlConfig::default() };
            let (mut host, mut graph) = (start.clone(), start.clone());
            let (mut host_adam, mut graph_adam) = (Adam::new(3e-3), Adam::new(3e-3));
            for step in 0..4 {
                let (h, host_losses) = host_update(host, &mut host_adam, batch(rows, &net, step, &device), &config).unwrap();
                let (g, graph_losses) = graph_update(graph, &mut graph_adam, batch(rows, &net, step, &device), &config).unwrap();
                assert_eq!(host_losses, graph_losses, "losses at step {step}, width {:?}", net.hidden);
                assert_eq!(bits(&h), bits(&g), "weights after step {step}, width {:?}", net.hidden);
                (host, graph) = (h, g);
            }
            assert_ne!(bits(&host), bits(&start), "the steps moved the weights");
        }
    }

    /// With LayerNorm in the Q networks the host step sums LayerNorm's statistics in another
    /// order than burn, so it matches the autodiff step to float rounding: the same losses and
    /// weights within 1e-5 after four steps.
    #[test]
    fn the_host_step_with_layer_norm_is_the_autodiff_step_to_rounding() {
        let device = Device::flex().autodiff();
        let net = IqlNetConfig { state_dim: 5, action_dim: 2, hidden: vec![24, 40], layer_norm: true };
        let start = Iql::new(net.clone(), 3, &device).unwrap();
        let config = IqlConfig::default();
        let (mut host, mut graph) = (start.clone(), start.clone());
        let (mut host_adam, mut graph_adam) = (Adam::new(3e-3), Adam::new(3e-3));
        for step in 0..4 {
            let (h, host_losses) = host_update(host, &mut host_adam, batch(37, &net, step, &device), &config).unwrap();
            let (g, graph_losses) = graph_update(graph, &mut graph_adam, batch(37, &net, step, &device), &config).unwrap();
            for (a, b) in [(host_losses.value, graph_losses.value), (host_losses.q, graph_losses.q)] {
                assert!((a - b).abs() <= 1e-5 * (1.0 + b.abs()), "losses at step {step}: {host_losses:?} against {graph_losses:?}");
            }
            (host, graph) = (h, g);
        }
        let values = |iql: &Iql| bits(iql).into_iter().map(f32::from_bits).collect::<Vec<_>>();
        let worst = values(&host).iter().zip(values(&graph)).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst <= 1e-5, "weights differ by up to {worst:.2e} after four steps");
        assert_ne!(bits(&host), bits(&start), "the steps moved the weights");
    }
}
