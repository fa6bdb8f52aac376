//! The IQL training loop: per minibatch, one value step (M5) against the target Q, one Q step
//! (M6) against the updated value, then one EMA step of the target, as in the reference code.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use eda_data::Transitions;
use eda_models::{Adam, HostMlp, TrainingCheckpoint, TrainingLoop};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::iql_loss::{conservative_penalty, conservative_penalty_gradient, expectile_loss, expectile_loss_gradient, td_loss, td_loss_gradient};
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
    /// CQL's conservative penalty added to the Q step; none by default, and then left out of
    /// the serialised config so that earlier cache keys stay valid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub conservative: Option<ConservativePenalty>,
}

/// CQL(H)'s penalty ([`conservative_penalty`]) in the Q step: `L_Q + weight x` the mean over
/// both networks of the penalty, with `actions` uniform actions per state in the box
/// `[-1, 1]^|A|`. It makes Q prefer the data's actions to others at the same state, which is
/// what a critic that extrapolates along one direction (docs/robust-alignment.md, "The
/// critic's lean") lacks. It costs `1 + actions` times the Q networks' rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConservativePenalty {
    /// Against the TD loss (M6), whose scale is set by `reward_scale`.
    pub weight: f64,
    /// Uniform actions per state in the log-sum-exp (N).
    pub actions: usize,
    /// The gap beyond which a state is no longer pushed (the hinge of [`conservative_penalty`]),
    /// in the units of Q; none by default (CQL's unbounded penalty), and then left out of the
    /// serialised config.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
}

impl Default for IqlConfig {
    fn default() -> Self {
        Self { expectile: 0.7, discount: 0.99, target_rate: 0.005, learning_rate: 3e-4, batch_size: 256, steps: 1_500_000, reward_scale: 1.0, conservative: None }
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
        if let Some(c) = &self.conservative {
            if !(c.weight.is_finite() && c.weight > 0.0) {
                return fail("conservative.weight", "must be a positive number (leave `conservative` out for none)");
            }
            if c.actions == 0 {
                return fail("conservative.actions", "must be at least 1");
            }
            if c.margin.is_some_and(|m| !(m.is_finite() && m >= 0.0)) {
                return fail("conservative.margin", "must be a non-negative number (leave it out for CQL's unbounded penalty)");
            }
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
    // Only the conservative penalty draws random numbers (its uniform actions); the RNG is
    // checkpointed with the weights, so a resumed run draws what an uninterrupted one would.
    let step = |iql: Iql, adam: &mut Adam, rng: &mut ChaCha8Rng, _: usize, rows: &[usize]| {
        let mut batch = table.batch(rows, device);
        if let Some(c) = &config.conservative {
            batch.uniform_inputs = Some(table.uniform_inputs(rows, c.actions, rng, device));
        }
        update(iql, adam, batch, config)
    };
    run.run(iql, ChaCha8Rng::seed_from_u64(seed), step, on_step)
}

/// One IQL step on one minibatch. On the Flex CPU backend the gradients are formed by hand
/// ([`host_update`]: without an autodiff graph, the same numbers bit for bit, or to float
/// rounding with LayerNorm or the conservative penalty); elsewhere by burn's autodiff
/// ([`graph_update`]).
pub(crate) fn update(iql: Iql, adam: &mut Adam, batch: TransitionBatch, config: &IqlConfig) -> Result<(Iql, IqlLosses), CriticError> {
    if batch.states.device() == Device::flex().autodiff() {
        host_update(iql, adam, batch, config)
    } else {
        graph_update(iql, adam, batch, config)
    }
}

/// The conservative penalty and the batch's uniform inputs it is computed on, when the config
/// asks for it.
fn penalty_inputs(config: &IqlConfig, uniform_inputs: Option<Tensor<2>>) -> Result<Option<(&ConservativePenalty, Tensor<2>)>, CriticError> {
    match (&config.conservative, uniform_inputs) {
        (None, _) => Ok(None),
        (Some(c), Some(uniform)) => Ok(Some((c, uniform))),
        (Some(_), None) => Err(CriticError::Invalid { what: "the conservative penalty needs the batch's uniform actions".into() }),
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
    let loss = match penalty_inputs(config, batch.uniform_inputs)? {
        None => {
            let (q1, q2) = iql.online_q().both(batch.states, batch.actions);
            td_loss(q1, q2, y)
        }
        // The same, plus CQL's penalty, from one pass per network over the data's rows and
        // then the uniform actions' (B x N rows, each state's N together).
        Some((c, uniform)) => {
            let rows = y.dims()[0];
            let input = Tensor::cat(vec![Tensor::cat(vec![batch.states, batch.actions], 1), uniform], 0);
            let [q1, q2] = iql.online_q().networks().map(|q| q.forward(input.clone()).squeeze_dim::<1>(1));
            let data = |q: &Tensor<1>| q.clone().slice(0..rows);
            let at_uniform = |q: &Tensor<1>| q.clone().slice(rows..rows * (1 + c.actions)).reshape([rows, c.actions]);
            let penalty = (conservative_penalty(at_uniform(&q1), data(&q1), c.margin) + conservative_penalty(at_uniform(&q2), data(&q2), c.margin)) * (0.5 * c.weight);
            td_loss(data(&q1), data(&q2), y) + penalty
        }
    };
    let (iql, q) = adam.step(iql, loss)?;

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
    let penalty = penalty_inputs(config, batch.uniform_inputs)?;
    let (input, uniform_rows) = match &penalty {
        None => (state_actions, 0),
        Some((c, uniform)) => ([state_actions, host(uniform.clone())].concat(), rows * c.actions),
    };
    let [q1, q2] = [0, 1].map(|i| online[i].forward(input.clone(), rows + uniform_rows));
    let mut loss = td_loss(on_inner(&q1.output()[..rows]), on_inner(&q2.output()[..rows]), on_inner(&y)).into_scalar::<f64>();
    let mut grads = GradientsParams::new();
    for (net, mut q) in online.iter().zip([q1, q2]) {
        let (at_data, at_uniform) = q.output().split_at(rows);
        let mut grad = td_loss_gradient(at_data, &y);
        if let Some((c, _)) = &penalty {
            let n = c.actions;
            let shape = |v: &[f32]| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, n]), &inner);
            loss += 0.5 * c.weight * conservative_penalty(shape(at_uniform), on_inner(at_data), c.margin).into_scalar::<f64>();
            let (grad_uniform, grad_data) = conservative_penalty_gradient(at_uniform, at_data, n, c.margin);
            let scale = (0.5 * c.weight) as f32;
            grad.iter_mut().zip(&grad_data).for_each(|(g, d)| *g += scale * d);
            // A state past its hinge has no gradient at its uniform actions, so the backward pass
            // skips those rows: a fifth of the states in the first 5k steps on
            // hopper-medium-replay, over a third from 20k on. The products then group their sums
            // differently, so the step changes at float rounding.
            let pushed: Vec<bool> = grad_data.iter().map(|d| *d != 0.0).collect();
            grad.extend(grad_uniform.chunks_exact(n).zip(&pushed).filter(|(_, p)| **p).flat_map(|(g, _)| g.iter().map(|g| scale * g)));
            q.retain_rows(|r| r < rows || pushed[(r - rows) / n]);
        }
        net.gradients(&q, grad, &mut grads);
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
    use rand::Rng;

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
            uniform_inputs: None,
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

    fn values(iql: &Iql) -> Vec<f32> {
        bits(iql).into_iter().map(f32::from_bits).collect()
    }

    fn largest_difference(a: &Iql, b: &Iql) -> f32 {
        values(a).iter().zip(values(b)).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()))
    }

    /// Four host steps and four autodiff steps from `start` on `batch(step)`: asserts the same
    /// losses and weights within 1e-5, and returns the host's weights.
    fn host_step_is_the_autodiff_step_to_rounding(start: &Iql, config: &IqlConfig, batch: impl Fn(u64) -> TransitionBatch) -> Iql {
        let (mut host, mut graph) = (start.clone(), start.clone());
        let (mut host_adam, mut graph_adam) = (Adam::new(3e-3), Adam::new(3e-3));
        for step in 0..4 {
            let (h, host_losses) = host_update(host, &mut host_adam, batch(step), config).unwrap();
            let (g, graph_losses) = graph_update(graph, &mut graph_adam, batch(step), config).unwrap();
            for (a, b) in [(host_losses.value, graph_losses.value), (host_losses.q, graph_losses.q)] {
                assert!((a - b).abs() <= 1e-5 * (1.0 + b.abs()), "losses at step {step}: {host_losses:?} against {graph_losses:?}");
            }
            (host, graph) = (h, g);
        }
        let worst = largest_difference(&host, &graph);
        assert!(worst <= 1e-5, "weights differ by up to {worst:.2e} after four steps");
        assert_ne!(bits(&host), bits(start), "the steps moved the weights");
        host
    }

    /// With LayerNorm in the Q networks the host step sums LayerNorm's statistics in another
    /// order than burn, so it matches the autodiff step to float rounding: the same losses and
    /// weights within 1e-5 after four steps.
    #[test]
    fn the_host_step_with_layer_norm_is_the_autodiff_step_to_rounding() {
        let device = Device::flex().autodiff();
        let net = IqlNetConfig { state_dim: 5, action_dim: 2, hidden: vec![24, 40], layer_norm: true };
        let start = Iql::new(net.clone(), 3, &device).unwrap();
        host_step_is_the_autodiff_step_to_rounding(&start, &IqlConfig::default(), |step| batch(37, &net, step, &device));
    }

    /// With the conservative penalty, the hand-written Q step (one pass over the data's and the
    /// uniform actions' rows, the penalty's gradient written out) matches burn autodiff's step
    /// through [`conservative_penalty`] to float rounding, with and without LayerNorm; and the
    /// penalty changes the step.
    #[test]
    fn the_host_step_with_the_conservative_penalty_is_the_autodiff_step_to_rounding() {
        let device = Device::flex().autodiff();
        // A zero margin leaves about half the rows' hinges off at these random networks.
        for (layer_norm, margin) in [(false, None), (true, None), (false, Some(0.0)), (true, Some(0.0))] {
            let net = IqlNetConfig { state_dim: 5, action_dim: 2, hidden: vec![24, 40], layer_norm };
            let start = Iql::new(net.clone(), 3, &device).unwrap();
            let config = IqlConfig { conservative: Some(ConservativePenalty { weight: 2.0, actions: 3, margin }), ..IqlConfig::default() };
            let with_uniform = |step: u64| {
                let mut b = batch(37, &net, step, &device);
                let mut rng = ChaCha8Rng::seed_from_u64(100 + step);
                b.uniform_inputs = Some(standard_normal(37 * 3, 7, &mut rng, &device).clamp(-1.0, 1.0));
                b
            };
            let host = host_step_is_the_autodiff_step_to_rounding(&start, &config, with_uniform);
            // The same four steps without the penalty, with one Adam as above.
            let mut adam = Adam::new(3e-3);
            let plain = (0..4).fold(start.clone(), |iql, step| host_update(iql, &mut adam, batch(37, &net, step, &device), &IqlConfig::default()).unwrap().0);
            let moved = largest_difference(&plain, &host);
            assert!(moved > 1e-4, "the penalty changed the weights by only {moved:.2e} (LayerNorm {layer_norm}, margin {margin:?})");
        }
    }

    /// One state, whose dataset actions all lie near a = -0.5 with reward 1: the data say
    /// nothing about a = +0.8. Without the penalty Q there is the network's extrapolation;
    /// with it Q must fall below Q at the data's actions, by more than without it. With a
    /// margin it falls by at least the margin but a tenth as far as without one, and Q at the
    /// data's actions stays at its TD value, since the hinge is off once the gap is made.
    #[test]
    fn the_conservative_penalty_lowers_q_away_from_the_data() {
        use eda_data::{TransitionColumns, TransitionsMeta};
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut c = TransitionColumns::default();
        for i in 0..512 {
            c.observations.push(1.0);
            c.actions.push(-0.5 + rng.random_range(-0.05f32..0.05));
            c.rewards.push(1.0);
            c.next_observations.push(1.0);
            c.terminals.push(true);
            c.timeouts.push(false);
            c.episode_ids.push(i);
        }
        let meta = TransitionsMeta { environment: "bandit".into(), source: "test".into(), seed: 0, observation_dim: 1, action_dim: 1 };
        let data = Transitions::new(meta, c, "bandit").unwrap();
        let device = Device::flex().autodiff();
        let net = IqlNetConfig { state_dim: 1, action_dim: 1, hidden: vec![32, 32], layer_norm: false };
        let gap = |conservative: Option<ConservativePenalty>| {
            let config = IqlConfig { learning_rate: 3e-3, batch_size: 64, steps: 400, conservative, ..IqlConfig::default() };
            let iql = train_iql(Iql::new(net.clone(), 1, &device).unwrap(), &data, &config, 0, &device, None, |_, _| {}).unwrap();
            let q = iql.online_q().min(Tensor::from_data(TensorData::new(vec![1.0f32, 1.0], [2, 1]), &device), Tensor::from_data(TensorData::new(vec![-0.5f32, 0.8], [2, 1]), &device));
            let q: Vec<f32> = q.into_data().iter::<f32>().collect();
            (q[0], q[0] - q[1])
        };
        let (q_data, plain_gap) = gap(None);
        let (q_data_conservative, conservative_gap) = gap(Some(ConservativePenalty { weight: 1.0, actions: 4, margin: None }));
        assert!((q_data - 1.0).abs() < 0.1, "IQL fits the data's Q = 1: {q_data}");
        assert!(conservative_gap > 0.5 && conservative_gap > plain_gap + 0.3, "Q(data) - Q(0.8): {conservative_gap} with the penalty, {plain_gap} without");
        // At the fixed point the TD pull (q - y) / B meets the penalty's push w / (2 B) at the
        // data's actions, so Q there may rise by up to w / 2 = 0.5 and no further.
        assert!((-0.1..0.6).contains(&(q_data_conservative - 1.0)), "Q at the data's actions with the penalty: {q_data_conservative}");
        let (q_data_margin, margin_gap) = gap(Some(ConservativePenalty { weight: 1.0, actions: 4, margin: Some(0.5) }));
        assert!(margin_gap > 0.5 && margin_gap < conservative_gap / 10.0, "Q(data) - Q(0.8): {margin_gap} with the margin 0.5, {conservative_gap} without");
        assert!((q_data_margin - 1.0).abs() < 0.1, "Q at the data's actions with the margin: {q_data_margin}");
    }
}
