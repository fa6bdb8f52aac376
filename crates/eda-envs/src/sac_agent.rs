//! Soft actor-critic (Haarnoja et al. 2018, with the learned temperature of the follow-up):
//! a tanh-Gaussian actor squashed into the action box, twin Q with EMA targets, and the
//! temperature alpha tuned toward the target entropy -|A|. The data collector of the D4RL
//! recipes.

use burn::module::{Module, Param};
use burn::tensor::activation::softplus;
use burn::tensor::{Device, Tensor, TensorData};
use eda_models::checkpoint::Checkpointable;
use eda_models::{is_action_box, soft_update, with_seeded_ids, Adam, Mlp, ModelError, TwinQ};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::replay_buffer::ReplayBatch;

const LOG_2PI: f64 = 1.837_877_066_409_345_5;
const LN_2: f64 = std::f64::consts::LN_2;

/// Shapes and action box of a [`SacAgent`] (and of its [`SacPolicy`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SacNetConfig {
    /// |S|.
    pub state_dim: usize,
    /// |A|.
    pub action_dim: usize,
    /// Hidden widths of the actor and of both Q networks.
    pub hidden: Vec<usize>,
    /// Lower bounds of the action box.
    pub action_low: Vec<f32>,
    /// Upper bounds of the action box.
    pub action_high: Vec<f32>,
}

impl SacNetConfig {
    fn validate(&self) -> Result<(), ModelError> {
        let bad = |field: &str, why: &str| Err(ModelError::Config { field: field.into(), why: why.into() });
        if self.state_dim == 0 || self.action_dim == 0 {
            return bad("state_dim/action_dim", "must both be at least 1");
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return bad("hidden", "needs at least one layer, each at least 1 wide");
        }
        if !is_action_box(&self.action_low, &self.action_high, self.action_dim) {
            return bad("action_low/action_high", "need |A| bounds with low < high");
        }
        Ok(())
    }
}

/// The actor alone: what a policy snapshot holds.
#[derive(Module, Debug)]
pub struct SacPolicy {
    net: Mlp,
    #[module(skip)]
    config: SacNetConfig,
}

/// One reparameterised draw.
pub struct PolicySample {
    /// Actions in the box, `[B, |A|]`.
    pub actions: Tensor<2>,
    /// `log pi(action | s)`, `[B]`.
    pub log_prob: Tensor<1>,
}

impl SacPolicy {
    fn new(config: SacNetConfig, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let sizes = [&[config.state_dim], config.hidden.as_slice(), &[2 * config.action_dim]].concat();
        Self { net: Mlp::new(&sizes, rng, device), config }
    }

    /// The configuration.
    pub fn config(&self) -> &SacNetConfig {
        &self.config
    }

    fn box_rows(&self, device: &Device) -> (Tensor<2>, Tensor<2>) {
        let n = self.config.action_dim;
        let row = |v: Vec<f32>| Tensor::<2>::from_data(TensorData::new(v, [1, n]), device);
        let (low, high) = (&self.config.action_low, &self.config.action_high);
        (row(low.iter().zip(high).map(|(l, h)| 0.5 * (l + h)).collect()), row(low.iter().zip(high).map(|(l, h)| 0.5 * (h - l)).collect()))
    }

    /// Mean and log-std (clamped to [-20, 2]) of the pre-squash Gaussian, each `[B, |A|]`.
    pub fn gaussian(&self, states: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = self.net.forward(states);
        let a = self.config.action_dim;
        let [b, _] = out.dims();
        (out.clone().slice([0..b, 0..a]), out.slice([0..b, a..2 * a]).clamp(-20.0, 2.0))
    }

    /// The deterministic action `center + half tanh(mean)` (evaluation, snapshots' datasets use
    /// [`SacPolicy::sample_actions`]).
    pub fn mean_action(&self, states: Tensor<2>) -> Tensor<2> {
        let device = states.device();
        let (center, half) = self.box_rows(&device);
        let (mean, _) = self.gaussian(states);
        mean.tanh() * half + center
    }

    /// `a = center + half tanh(u)`, `u = mean + std eps`, and its log-density:
    /// `log N(u) - sum log(half (1 - tanh(u)^2))`, with `log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u))`.
    pub fn sample(&self, states: Tensor<2>, eps: Tensor<2>) -> PolicySample {
        let device = states.device();
        let (center, half) = self.box_rows(&device);
        let (mean, log_std) = self.gaussian(states);
        let u = mean + log_std.clone().exp() * eps.clone();
        let gaussian = (eps.square() * -0.5 - log_std - 0.5 * LOG_2PI).sum_dim(1);
        let log_det = ((u.clone().neg() + LN_2 - softplus(u.clone() * -2.0, 1.0)) * 2.0 + half.clone().log()).sum_dim(1);
        PolicySample { actions: u.tanh() * half + center, log_prob: (gaussian - log_det).squeeze_dim(1) }
    }

    /// One stochastic action per state (`eps` drawn by the caller), `[B, |A|]`.
    pub fn sample_actions(&self, states: Tensor<2>, eps: Tensor<2>) -> Tensor<2> {
        self.sample(states, eps).actions
    }
}

/// Actor, twin Q, target twin Q and `log alpha`, trained by one Adam (its state is per
/// parameter, and each loss reaches only its own network's parameters).
#[derive(Module, Debug)]
pub struct SacAgent {
    policy: SacPolicy,
    q: TwinQ,
    q_target: TwinQ,
    log_alpha: Param<Tensor<1>>,
}

/// The three losses and the temperature after one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SacLosses {
    /// (SAC-Q).
    pub q: f64,
    /// (SAC-pi).
    pub policy: f64,
    /// (SAC-alpha).
    pub alpha_loss: f64,
    /// alpha after the step.
    pub alpha: f64,
}

/// The constants of one update.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UpdateSettings {
    pub(crate) discount: f64,
    pub(crate) target_rate: f64,
    pub(crate) target_entropy: f64,
}

impl SacAgent {
    /// Fresh networks from `seed`, `alpha = initial_temperature`; targets equal the online Q.
    pub fn new(config: SacNetConfig, initial_temperature: f64, seed: u64, device: &Device) -> Result<Self, ModelError> {
        config.validate()?;
        if !(initial_temperature.is_finite() && initial_temperature > 0.0) {
            return Err(ModelError::Config { field: "initial_temperature".into(), why: "must be a positive number".into() });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let policy = SacPolicy::new(config.clone(), &mut rng, device);
        let q_rng = rng.clone();
        let q = TwinQ::new(config.state_dim, config.action_dim, &config.hidden, &mut rng, device);
        let q_target = TwinQ::new(config.state_dim, config.action_dim, &config.hidden, &mut q_rng.clone(), device).no_grad();
        let log_alpha = Param::from_tensor(Tensor::from_data(TensorData::new(vec![initial_temperature.ln() as f32], [1]), device));
        Ok(with_seeded_ids(Self { policy, q, q_target, log_alpha }, "sac_agent", seed))
    }

    /// The actor.
    pub fn policy(&self) -> &SacPolicy {
        &self.policy
    }

    /// The temperature alpha.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.val().exp().into_scalar::<f64>()
    }

    /// One SAC update on `batch`; `eps_next`, `eps` are the reparameterisation noises `[B, |A|]`.
    pub(crate) fn update(self, adam: &mut Adam, batch: ReplayBatch, eps_next: Tensor<2>, eps: Tensor<2>, settings: UpdateSettings) -> Result<(Self, SacLosses), ModelError> {
        let alpha = self.log_alpha.val().exp().detach();

        // (SAC-Q) both Q toward y = r + gamma (1 - d) (min Q_target(s', a') - alpha log pi(a' | s')), a' ~ pi(s').
        let next = self.policy.sample(batch.next_states.clone(), eps_next);
        let soft_value = self.q_target.min(batch.next_states, next.actions.detach()) - next.log_prob.detach() * alpha.clone();
        let y = (batch.rewards + (batch.dones.neg() + 1.0) * soft_value * settings.discount).detach();
        let (q1, q2) = self.q.both(batch.states.clone(), batch.actions);
        let q_loss = ((q1 - y.clone()).square().mean() + (q2 - y).square().mean()) * 0.5;
        let (agent, q) = adam.step(self, q_loss)?;

        // (SAC-pi) E alpha log pi(a~ | s) - min Q(s, a~), a~ ~ pi(s) reparameterised; Q frozen.
        let drawn = agent.policy.sample(batch.states.clone(), eps);
        let frozen_q = agent.q.clone().no_grad();
        let policy_loss = (drawn.log_prob.clone() * alpha - frozen_q.min(batch.states, drawn.actions)).mean();
        let (agent, policy) = adam.step(agent, policy_loss)?;

        // (SAC-alpha) -E log alpha (log pi(a~ | s) + H_target): alpha rises when entropy falls below -|A|.
        let gap = (drawn.log_prob.detach() + settings.target_entropy).mean();
        let alpha_loss = (agent.log_alpha.val() * gap).neg().sum();
        let (agent, alpha_loss) = adam.step(agent, alpha_loss)?;

        let q_target = soft_update(agent.q_target, &agent.q, settings.target_rate);
        let agent = Self { q_target, ..agent };
        let alpha = agent.alpha();
        Ok((agent, SacLosses { q, policy, alpha_loss, alpha }))
    }
}

impl Checkpointable for SacPolicy {
    const KIND: &'static str = "sac_policy";
    type Config = SacNetConfig;
    fn checkpoint_config(&self) -> &SacNetConfig {
        &self.config
    }
    fn from_checkpoint_config(config: SacNetConfig, device: &Device) -> Result<Self, ModelError> {
        config.validate()?;
        Ok(Self::new(config, &mut ChaCha8Rng::seed_from_u64(0), device))
    }
}

impl Checkpointable for SacAgent {
    const KIND: &'static str = "sac_agent";
    type Config = SacNetConfig;
    fn checkpoint_config(&self) -> &SacNetConfig {
        &self.policy.config
    }
    fn from_checkpoint_config(config: SacNetConfig, device: &Device) -> Result<Self, ModelError> {
        Self::new(config, 1.0, 0, device)
    }
}

/// Timing of one SAC update, for the benchmark table (`cargo bench -p eda-envs`).
pub mod timing {
    use burn::tensor::{Device, Tensor};
    use eda_models::benchmark::{time_median, BenchRow};
    use eda_models::{standard_normal, Adam};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::{SacAgent, SacNetConfig, UpdateSettings};
    use crate::replay_buffer::ReplayBatch;

    /// Median ms of one update (critic, actor, temperature, target) at `batch` for |S| = 17,
    /// |A| = 6 and 256-256 networks, and of one single-state action draw.
    pub fn sac_rows(batch: usize, device: &Device) -> Vec<BenchRow> {
        let ad = device.clone().autodiff();
        let (s, a) = (17, 6);
        let config = SacNetConfig { state_dim: s, action_dim: a, hidden: vec![256, 256], action_low: vec![-1.0; a], action_high: vec![1.0; a] };
        let mut agent = Some(SacAgent::new(config, 1.0, 0, &ad).expect("valid"));
        let mut adam = Adam::new(3e-4);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let settings = UpdateSettings { discount: 0.99, target_rate: 0.005, target_entropy: -(a as f64) };
        let update = time_median(3, 15, || {
            let batch = ReplayBatch {
                states: standard_normal(batch, s, &mut rng, &ad),
                actions: standard_normal(batch, a, &mut rng, &ad).clamp(-1.0, 1.0),
                rewards: standard_normal(batch, 1, &mut rng, &ad).squeeze_dim(1),
                next_states: standard_normal(batch, s, &mut rng, &ad),
                dones: Tensor::zeros([batch], &ad),
            };
            let (eps_next, eps) = (standard_normal(batch_rows(&batch), a, &mut rng, &ad), standard_normal(batch_rows(&batch), a, &mut rng, &ad));
            agent = Some(agent.take().unwrap().update(&mut adam, batch, eps_next, eps, settings).expect("finite").0);
        });
        let agent = agent.unwrap();
        let act = time_median(10, 200, || {
            let state = standard_normal(1, s, &mut rng, &ad);
            let _ = agent.policy().sample_actions(state, standard_normal(1, a, &mut rng, &ad)).into_data();
        });
        let mlp = |i: usize, o: usize| (i * 256 + 256 * 256 + 256 * o) as f64;
        // Critic: actor and target Q forwards on s', Q forward + backward; actor: actor and Q
        // forwards + backward through both.
        let macs = mlp(s, 2 * a) + 2.0 * mlp(s + a, 1) + 3.0 * 2.0 * mlp(s + a, 1) + 3.0 * (mlp(s, 2 * a) + 2.0 * mlp(s + a, 1));
        vec![
            BenchRow { name: format!("SAC update (critic, actor, alpha, target), batch {batch}"), millis: update, gflop: 2.0 * macs * batch as f64 / 1e9, throughput: None },
            BenchRow { name: "SAC action draw, one state (autodiff device)".into(), millis: act, gflop: 2.0 * mlp(s, 2 * a) / 1e9, throughput: Some((1e3 / act, "actions/s")) },
        ]
    }

    fn batch_rows(batch: &ReplayBatch) -> usize {
        batch.states.dims()[0]
    }
}
