//! A deterministic policy `a = pi(s)`: a ReLU MLP, tanh-squashed into the action box when
//! there is one. The IQL baseline's extracted policy.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use eda_models::checkpoint::Checkpointable;
use eda_models::{is_action_box, squash_to_box, with_seeded_ids, Mlp, ModelError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Shapes and action box of a [`DeterministicPolicy`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeterministicPolicyConfig {
    /// |S|.
    pub state_dim: usize,
    /// |A|.
    pub action_dim: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// The action box `(low, high)`; outputs are squashed into it.
    pub action_box: Option<(Vec<f32>, Vec<f32>)>,
}

impl Default for DeterministicPolicyConfig {
    fn default() -> Self {
        Self { state_dim: 17, action_dim: 6, hidden: vec![256, 256], action_box: None }
    }
}

/// `a = pi(s)`.
#[derive(Module, Debug)]
pub struct DeterministicPolicy {
    net: Mlp,
    #[module(skip)]
    config: DeterministicPolicyConfig,
}

impl DeterministicPolicy {
    /// A fresh policy from `seed`.
    pub fn new(config: DeterministicPolicyConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        let bad = |field: &str, why: &str| Err(ModelError::Config { field: field.into(), why: why.into() });
        if config.state_dim == 0 || config.action_dim == 0 {
            return bad("state_dim/action_dim", "must both be at least 1");
        }
        if let Some((low, high)) = &config.action_box {
            if !is_action_box(low, high, config.action_dim) {
                return bad("action_box", "needs |A| bounds with low < high");
            }
        }
        let sizes = [&[config.state_dim], config.hidden.as_slice(), &[config.action_dim]].concat();
        let net = Mlp::new(&sizes, &mut ChaCha8Rng::seed_from_u64(seed), device);
        Ok(with_seeded_ids(Self { net, config }, "deterministic_policy", seed))
    }

    /// The configuration.
    pub fn config(&self) -> &DeterministicPolicyConfig {
        &self.config
    }

    /// The action for each state, `[B, |A|]`.
    pub fn act(&self, states: Tensor<2>) -> Tensor<2> {
        let raw = self.net.forward(states);
        match &self.config.action_box {
            Some((low, high)) => squash_to_box(raw, low, high),
            None => raw,
        }
    }
}

impl Checkpointable for DeterministicPolicy {
    const KIND: &'static str = "deterministic_policy";
    type Config = DeterministicPolicyConfig;
    fn checkpoint_config(&self) -> &DeterministicPolicyConfig {
        &self.config
    }
    fn from_checkpoint_config(config: DeterministicPolicyConfig, device: &Device) -> Result<Self, ModelError> {
        Self::new(config, 0, device)
    }
}
