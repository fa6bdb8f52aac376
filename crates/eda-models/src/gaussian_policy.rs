//! Gaussian behavior cloning: an MLP mean (tanh-squashed into the action box when there is
//! one) and a learned state-independent log-std, fitted by maximum likelihood.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::action_box::{clip_to_box, is_action_box, squash_to_box};
use crate::mlp::Mlp;
use crate::noising::standard_normal;
use crate::policy_input::{input_width, policy_input};
use crate::ModelError;
use crate::param_ids::with_seeded_ids;

const LOG_2PI: f64 = 1.837_877_066_409_345_5;

/// Sizes and action box of a [`GaussianPolicy`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaussianPolicyConfig {
    /// |S| (0: state-free).
    pub state_dim: usize,
    /// |A|.
    pub action_dim: usize,
    /// Hidden widths of the mean MLP.
    pub hidden: Vec<usize>,
    /// The action box `(low, high)`; the mean is squashed into it and samples clipped to it.
    pub action_box: Option<(Vec<f32>, Vec<f32>)>,
}

impl Default for GaussianPolicyConfig {
    fn default() -> Self {
        Self { state_dim: 17, action_dim: 6, hidden: vec![256, 256], action_box: None }
    }
}

/// `a ~ N(mu(s), diag(exp(log_std))^2)`.
#[derive(Module, Debug)]
pub struct GaussianPolicy {
    mean: Mlp,
    log_std: Param<Tensor<1>>,
    #[module(skip)]
    config: GaussianPolicyConfig,
}

impl GaussianPolicy {
    /// A fresh policy (log-std 0).
    pub fn new(config: GaussianPolicyConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        if config.action_dim == 0 {
            return Err(ModelError::Config { field: "action_dim".into(), why: "must be at least 1".into() });
        }
        if let Some((low, high)) = &config.action_box {
            if !is_action_box(low, high, config.action_dim) {
                return Err(ModelError::Config { field: "action_box".into(), why: "needs |A| bounds with low < high".into() });
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sizes = [vec![input_width(config.state_dim)], config.hidden.clone(), vec![config.action_dim]].concat();
        let mean = Mlp::new(&sizes, &mut rng, device);
        let log_std = Param::from_tensor(Tensor::zeros([config.action_dim], device));
        Ok(with_seeded_ids(Self { mean, log_std, config }, "gaussian_policy", seed))
    }

    /// The configuration.
    pub fn config(&self) -> &GaussianPolicyConfig {
        &self.config
    }

    /// The mean action for each state, `[B, |A|]`.
    pub fn mean(&self, states: Option<Tensor<2>>, batch: usize, device: &Device) -> Result<Tensor<2>, ModelError> {
        let raw = self.mean.forward(policy_input(states, self.config.state_dim, batch, device)?);
        Ok(match &self.config.action_box {
            Some((low, high)) => squash_to_box(raw, low, high),
            None => raw,
        })
    }

    /// The per-dimension log-std, clamped to `[-5, 2]`.
    pub fn log_std(&self) -> Tensor<1> {
        self.log_std.val().clamp(-5.0, 2.0)
    }

    /// `log pi(a | s)` per row, `[B]`.
    pub fn log_prob(&self, states: Option<Tensor<2>>, actions: Tensor<2>) -> Result<Tensor<1>, ModelError> {
        let [batch, _] = actions.dims();
        let mean = self.mean(states, batch, &actions.device())?;
        let log_std = self.log_std().unsqueeze::<2>();
        let z = (actions - mean) * log_std.clone().neg().exp();
        let per_dim = z.square() * 0.5 + log_std + 0.5 * LOG_2PI;
        Ok(per_dim.sum_dim(1).neg().squeeze_dim(1))
    }

    /// The negative log-likelihood averaged over the batch (the BC loss).
    pub fn nll(&self, states: Option<Tensor<2>>, actions: Tensor<2>) -> Result<Tensor<1>, ModelError> {
        Ok(self.log_prob(states, actions)?.mean().neg())
    }

    /// One action per state, clipped to the box when there is one.
    pub fn sample(&self, states: Option<Tensor<2>>, batch: usize, rng: &mut impl Rng, device: &Device) -> Result<Tensor<2>, ModelError> {
        let mean = self.mean(states, batch, device)?;
        let noise = standard_normal(batch, self.config.action_dim, rng, device);
        let a = mean + noise * self.log_std().exp().unsqueeze::<2>();
        Ok(match &self.config.action_box {
            Some((low, high)) => clip_to_box(a, low, high),
            None => a,
        })
    }
}
