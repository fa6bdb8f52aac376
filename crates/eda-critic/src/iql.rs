//! The IQL critic: online twin Q, its EMA target, and the value network V(s).

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use eda_models::checkpoint::Checkpointable;
use eda_models::{with_seeded_ids, soft_update, Mlp, ModelError, TwinQ};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Critic, HostCritic};

/// Shapes of an [`Iql`] critic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IqlNetConfig {
    /// |S|.
    pub state_dim: usize,
    /// |A|.
    pub action_dim: usize,
    /// Hidden widths of every network (Q1, Q2 and V).
    pub hidden: Vec<usize>,
    /// A LayerNorm after every hidden layer of Q1 and Q2 (not V), which bounds how far Q can
    /// extrapolate away from the data's actions (Ball et al. 2023). Off by default; left out of
    /// the serialised config when off, so that earlier checkpoints and cache keys stay valid.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub layer_norm: bool,
}

impl Default for IqlNetConfig {
    /// The reference sizes: hopper's |S| = 11, |A| = 3 are set per task; 256-256 MLPs.
    fn default() -> Self {
        Self { state_dim: 17, action_dim: 6, hidden: vec![256, 256], layer_norm: false }
    }
}

/// Twin Q, target twin Q and V. Train it with [`crate::train_iql`]; use it through [`Critic`]
/// (the minimum of the two target networks, as METHOD.md prescribes downstream).
#[derive(Module, Debug)]
pub struct Iql {
    q: TwinQ,
    q_target: TwinQ,
    value: Mlp,
    #[module(skip)]
    config: IqlNetConfig,
}

impl Iql {
    /// Fresh networks from `seed`; the target starts equal to the online Q.
    pub fn new(config: IqlNetConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        let bad = |field: &str, why: &str| Err(ModelError::Config { field: field.into(), why: why.into() });
        if config.state_dim == 0 || config.action_dim == 0 {
            return bad("state_dim/action_dim", "must both be at least 1");
        }
        if config.hidden.is_empty() || config.hidden.contains(&0) {
            return bad("hidden", "needs at least one layer, each at least 1 wide");
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let q_rng = rng.clone();
        let twin = if config.layer_norm { TwinQ::with_layer_norm } else { TwinQ::new };
        let q = twin(config.state_dim, config.action_dim, &config.hidden, &mut rng, device);
        // Same draws, new parameter ids: equal weights, but a separate module for the optimiser.
        let q_target = twin(config.state_dim, config.action_dim, &config.hidden, &mut q_rng.clone(), device).no_grad();
        let value = Mlp::new(&[&[config.state_dim], config.hidden.as_slice(), &[1]].concat(), &mut rng, device);
        Ok(with_seeded_ids(Self { q, q_target, value, config }, "iql", seed))
    }

    /// The shapes.
    pub fn config(&self) -> &IqlNetConfig {
        &self.config
    }

    /// The online twin Q (trained by M6).
    pub fn online_q(&self) -> &TwinQ {
        &self.q
    }

    /// The target twin Q (an EMA of the online one).
    pub fn target_q(&self) -> &TwinQ {
        &self.q_target
    }

    /// The value network V.
    pub(crate) fn value_net(&self) -> &Mlp {
        &self.value
    }

    /// `V(s)`, `[B]`.
    pub fn value(&self, states: Tensor<2>) -> Tensor<1> {
        self.value.forward(states).squeeze_dim(1)
    }

    /// `min(Q1_target, Q2_target)(s, a)` with no gradient, `[B]`.
    pub fn target_min(&self, states: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
        self.q_target.min(states, actions).detach()
    }

    /// The target after one EMA step toward the online Q at `rate`.
    pub fn update_target(self, rate: f64) -> Self {
        let q_target = soft_update(self.q_target, &self.q, rate);
        Self { q_target, ..self }
    }
}

impl Critic for Iql {
    fn dims(&self) -> (usize, usize) {
        (self.config.state_dim, self.config.action_dim)
    }

    /// The target networks' `min(Q1, Q2)`, differentiable in the action (Diffusion-QL's policy
    /// loss needs `dQ/da`; the target networks' own weights get no gradient from it, as a
    /// frozen critic's should not, when the module is [`no_grad`](burn::module::Module::no_grad)).
    fn q(&self, states: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
        self.q_target.min(states, actions)
    }

    fn host(&self) -> Option<HostCritic> {
        Some(HostCritic::of(&self.q_target, self.config.state_dim))
    }
}

impl Checkpointable for Iql {
    const KIND: &'static str = "iql";
    type Config = IqlNetConfig;
    fn checkpoint_config(&self) -> &IqlNetConfig {
        &self.config
    }
    fn from_checkpoint_config(config: IqlNetConfig, device: &Device) -> Result<Self, ModelError> {
        Self::new(config, 0, device)
    }
}
