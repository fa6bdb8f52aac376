//! What a user's crate adds to the toolkit through its public API alone (docs/extending.md):
//! a 1D bandit to align on, an alignment loss of its own, a behavior-cloning baseline of its
//! own, and a dataset recipe of its own. `tests/extending.rs` checks each against a known
//! answer; `src/main.rs` prints the bandit's shares.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor};
use eda_align::{align, align_with, AlignConfig, AlignmentSet};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use eda_envs::{EnvError, LocomotionEnv, LocomotionTask};
use eda_models::checkpoint::Checkpointable;
use eda_models::{pretrain, with_seeded_ids, BehaviorData, BehaviorModel, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, LearningRateDecay, ModelError, NetConfig, PretrainConfig, StepSpacing, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

// ---- The 1D bandit: behavior half near -1, half near +1; reward 1 near +1. ----

/// One behavior action: -1 or +1 with equal odds, plus U(-0.1, 0.1).
pub fn behavior_action(rng: &mut impl Rng) -> f32 {
    let centre = if rng.random::<bool>() { 1.0 } else { -1.0 };
    centre + rng.random_range(-0.1..0.1)
}

/// The share of actions above 0 that (M1) gives the aligned policy at alpha = beta = 1:
/// `e / (1 + e)`.
pub fn target_share() -> f64 {
    std::f64::consts::E / (1.0 + std::f64::consts::E)
}

/// A BDM pretrained on 20,000 behavior actions (on an autodiff `device`).
pub fn pretrained_bandit_bdm(device: &Device) -> Bdm {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..20_000).map(|_| behavior_action(&mut rng)).collect();
    let net = NetConfig { action_dim: 1, state_dim: 0, action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let behavior = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 0, device).expect("a valid net");
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 1, state_dim: 0 };
    let pretraining = PretrainConfig { steps: 1500, batch_size: 256, learning_rate: 3e-3, decay: LearningRateDecay::Linear };
    pretrain(behavior, data, &pretraining, 0, device, None, |_, _| {}).expect("pretraining")
}

/// K = 16 behavior candidates in each of 4000 groups, labelled by the reward.
pub fn bandit_alignment_set() -> AlignmentSet {
    let (k, mut rng) = (16, ChaCha8Rng::seed_from_u64(1));
    let actions: Vec<f32> = (0..4000 * k).map(|_| behavior_action(&mut rng)).collect();
    let values = actions.iter().map(|&a| if a > 0.0 { 1.0 } else { 0.0 }).collect();
    AlignmentSet { k, action_dim: 1, state_dim: 0, states: vec![], actions, values }
}

/// The bandit's alignment settings: alpha = beta = 1, 600 Adam steps of 64 groups.
pub fn bandit_align_config() -> AlignConfig {
    AlignConfig { alpha: 1.0, beta: 1.0, learning_rate: 1e-3, decay: LearningRateDecay::Linear, batch_states: 64, steps: 600, ..AlignConfig::default() }
}

/// The share of 4000 samples of `model` above 0 (order-3 DPM-Solver, 20 steps).
pub fn share_positive(model: &Bdm, device: &Device) -> f64 {
    let config = DpmSolverConfig { order: 3, steps: 20, spacing: StepSpacing::LogSnr, ..DpmSolverConfig::default() };
    let solver = DpmSolver::new(config, VpSchedule::default()).expect("a valid sampler");
    let actions = solver.sample(model, None, 1, 4000, &mut ChaCha8Rng::seed_from_u64(9), device).expect("sampling");
    let values = actions.into_data().iter::<f32>().collect::<Vec<_>>();
    values.iter().filter(|&&a| a > 0.0).count() as f64 / values.len() as f64
}

/// The bandit BDM aligned by EDA's value loss (M7).
pub fn value_aligned(behavior: Bdm, device: &Device) -> Bdm {
    align(behavior, &bandit_alignment_set(), &bandit_align_config(), 0, device, None, |_, _| {}).expect("alignment")
}

// ---- An alignment loss of the user's own. ----

/// Logit regression: `mean_b 1/K sum_k ((l_k - mean_k l) - alpha (q_k - mean_k q))^2`.
/// Its minimum over the logits, `l_k = alpha q_k + c`, is (M7)'s; it penalises the logits'
/// errors quadratically where (M7) does through a softmax.
pub fn logit_regression_loss(logits: Tensor<2>, values: Tensor<2>, alpha: f64) -> Tensor<1> {
    let centred = |x: Tensor<2>| x.clone() - x.mean_dim(1);
    (centred(logits) - centred(values) * alpha).square().mean_dim(1).mean()
}

/// The bandit BDM aligned by [`logit_regression_loss`] through `eda_align::align_with`.
pub fn regression_aligned(behavior: Bdm, device: &Device) -> Bdm {
    let config = bandit_align_config();
    let alpha = config.alpha;
    align_with(behavior, &bandit_alignment_set(), &config, &|logits, values| logit_regression_loss(logits, values, alpha), 0, device, None, |_, _| {}).expect("alignment")
}

/// The shares of samples near +1 of the bandit's behavior BDM and of its two alignments.
#[derive(Debug, Clone, Copy)]
pub struct BanditShares {
    /// The pretrained behavior BDM's.
    pub behavior: f64,
    /// Aligned by EDA's value loss (M7).
    pub value: f64,
    /// Aligned by [`logit_regression_loss`].
    pub regression: f64,
}

/// Pretrains the bandit's BDM, aligns it both ways, and measures the three shares.
pub fn bandit_shares() -> BanditShares {
    let device = Device::flex().autodiff();
    let behavior = pretrained_bandit_bdm(&device);
    let share = |model: &Bdm| share_positive(&model.valid(), &Device::flex());
    BanditShares { behavior: share(&behavior), value: share(&value_aligned(behavior.clone(), &device)), regression: share(&regression_aligned(behavior, &device)) }
}

// ---- A behavior-cloning baseline of the user's own. ----

/// The sizes of a [`MeanPolicy`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeanPolicyConfig {
    /// |A|.
    pub action_dim: usize,
}

/// The simplest behavior model: one action for every state, fitted by least squares (its
/// optimum is the data's mean action).
#[derive(Module, Debug)]
pub struct MeanPolicy {
    mean: Param<Tensor<1>>,
    #[module(skip)]
    config: MeanPolicyConfig,
}

impl MeanPolicy {
    /// A policy acting with the zero action.
    pub fn new(config: MeanPolicyConfig, seed: u64, device: &Device) -> Self {
        let mean = Param::from_tensor(Tensor::zeros([config.action_dim], device));
        with_seeded_ids(Self { mean, config }, "mean_policy", seed)
    }

    /// The action it takes.
    pub fn action(&self) -> Vec<f32> {
        self.mean.val().into_data().iter::<f32>().collect()
    }
}

impl BehaviorModel for MeanPolicy {
    fn training_loss(&self, actions: Tensor<2>, _states: Option<Tensor<2>>, _rng: &mut ChaCha8Rng) -> Tensor<1> {
        (actions - self.mean.val().unsqueeze::<2>()).square().sum_dim(1).mean()
    }
    fn dims(&self) -> (usize, usize) {
        (self.config.action_dim, 0)
    }
}

// The kind tag is checked when loading; the config rebuilds the shapes before the weights load.
impl Checkpointable for MeanPolicy {
    const KIND: &'static str = "mean_policy";
    type Config = MeanPolicyConfig;
    fn checkpoint_config(&self) -> &MeanPolicyConfig { &self.config }
    fn from_checkpoint_config(config: MeanPolicyConfig, device: &Device) -> Result<Self, ModelError> { Ok(Self::new(config, 0, device)) }
}

// ---- A dataset recipe of the user's own. ----

/// A deterministic state-feedback controller: `a_j = 0.8 tanh(o_j)` on the first |A| entries
/// of the observation.
pub fn feedback_action(observation: &[f32], action_dim: usize) -> Vec<f32> {
    observation[..action_dim].iter().map(|&o| 0.8 * o.tanh()).collect()
}

/// One episode of [`feedback_action`] per seed, as a transition set (the recipe's seeds are
/// the episodes' reset seeds).
pub fn feedback_dataset(task: LocomotionTask, seeds: &[u64]) -> Result<Transitions, EnvError> {
    let mut env = LocomotionEnv::new(task)?;
    let (s, a) = (task.observation_dim(), task.action_dim());
    let mut c = TransitionColumns::default();
    for (episode, &seed) in seeds.iter().enumerate() {
        let mut observation: Vec<f32> = env.reset(seed).iter().map(|&x| x as f32).collect();
        loop {
            let action = feedback_action(&observation, a);
            let step = env.step(&action)?;
            let next: Vec<f32> = step.observation.iter().map(|&x| x as f32).collect();
            c.observations.extend(&observation);
            c.actions.extend(&action);
            c.next_observations.extend(&next);
            c.rewards.push(step.reward as f32);
            c.terminals.push(step.terminated);
            c.timeouts.push(step.truncated && !step.terminated);
            c.episode_ids.push(episode as u64);
            if step.terminated || step.truncated {
                break;
            }
            observation = next;
        }
    }
    let meta = TransitionsMeta { environment: task.name().into(), source: "recipe:feedback".into(), seed: seeds.first().copied().unwrap_or(0), observation_dim: s, action_dim: a };
    Transitions::new(meta, c, "feedback recipe").map_err(|e| EnvError::Invalid { what: e.to_string() })
}
