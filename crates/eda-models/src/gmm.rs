//! A state-conditioned mixture of diagonal Gaussians over actions: an MLP emits the mixture
//! logits, means and log-scales; fitted by maximum likelihood (the GMM-BC baseline).

use burn::module::Module;
use burn::tensor::{activation::log_softmax, Device, Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::mlp::Mlp;
use crate::policy_input::{input_width, policy_input};
use crate::ModelError;
use crate::param_ids::with_seeded_ids;

const LOG_2PI: f64 = 1.837_877_066_409_345_5;

/// Sizes of a [`Gmm`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GmmConfig {
    /// |S| (0: state-free).
    pub state_dim: usize,
    /// |A|.
    pub action_dim: usize,
    /// Number of mixture components.
    pub components: usize,
    /// Hidden widths of the MLP.
    pub hidden: Vec<usize>,
}

impl Default for GmmConfig {
    fn default() -> Self {
        Self { state_dim: 17, action_dim: 6, components: 5, hidden: vec![256, 256] }
    }
}

/// `pi(a | s) = sum_k w_k(s) N(a; mu_k(s), diag(s_k(s))^2)`.
#[derive(Module, Debug)]
pub struct Gmm {
    net: Mlp,
    #[module(skip)]
    config: GmmConfig,
}

/// The mixture parameters for a batch of states.
#[derive(Debug, Clone)]
pub struct MixtureParams {
    /// `log w_k`, `[B, K]`.
    pub log_weights: Tensor<2>,
    /// `mu_k`, `[B, K, |A|]`.
    pub means: Tensor<3>,
    /// `log s_k`, `[B, K, |A|]`, clamped to `[-7, 2]`.
    pub log_scales: Tensor<3>,
}

impl Gmm {
    /// A fresh mixture.
    pub fn new(config: GmmConfig, seed: u64, device: &Device) -> Result<Self, ModelError> {
        if config.action_dim == 0 || config.components == 0 {
            return Err(ModelError::Config { field: "action_dim/components".into(), why: "must be at least 1".into() });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (k, a) = (config.components, config.action_dim);
        let sizes = [vec![input_width(config.state_dim)], config.hidden.clone(), vec![k + 2 * k * a]].concat();
        Ok(with_seeded_ids(Self { net: Mlp::new(&sizes, &mut rng, device), config }, "gmm", seed))
    }

    /// The configuration.
    pub fn config(&self) -> &GmmConfig {
        &self.config
    }

    /// Mixture parameters for `batch` states.
    pub fn params(&self, states: Option<Tensor<2>>, batch: usize, device: &Device) -> Result<MixtureParams, ModelError> {
        let (k, a) = (self.config.components, self.config.action_dim);
        let out = self.net.forward(policy_input(states, self.config.state_dim, batch, device)?);
        let log_weights = log_softmax(out.clone().slice([0..batch, 0..k]), 1);
        let means = out.clone().slice([0..batch, k..k + k * a]).reshape([batch, k, a]);
        let log_scales = out.slice([0..batch, k + k * a..k + 2 * k * a]).reshape([batch, k, a]).clamp(-7.0, 2.0);
        Ok(MixtureParams { log_weights, means, log_scales })
    }

    /// `log pi(a | s)` per row, `[B]`, by a stable log-sum-exp over components.
    pub fn log_prob(&self, states: Option<Tensor<2>>, actions: Tensor<2>) -> Result<Tensor<1>, ModelError> {
        let [batch, a] = actions.dims();
        let p = self.params(states, batch, &actions.device())?;
        let z = (actions.unsqueeze_dim::<3>(1) - p.means) * p.log_scales.clone().neg().exp();
        let component = (z.square() * 0.5 + p.log_scales).sum_dim(2).squeeze_dim::<2>(2).neg() - 0.5 * LOG_2PI * a as f64;
        let joint = component + p.log_weights;
        let peak = joint.clone().max_dim(1).detach();
        Ok((joint - peak.clone()).exp().sum_dim(1).log().add(peak).squeeze_dim(1))
    }

    /// The negative log-likelihood averaged over the batch.
    pub fn nll(&self, states: Option<Tensor<2>>, actions: Tensor<2>) -> Result<Tensor<1>, ModelError> {
        Ok(self.log_prob(states, actions)?.mean().neg())
    }

    /// One action per state: a component by its weight, then a draw from it.
    pub fn sample(&self, states: Option<Tensor<2>>, batch: usize, rng: &mut impl Rng, device: &Device) -> Result<Tensor<2>, ModelError> {
        let (k, a) = (self.config.components, self.config.action_dim);
        let p = self.params(states, batch, device)?;
        let read = |t: Tensor<2>| t.into_data().convert::<f32>().try_into_vec::<f32>().expect("f32 data");
        let log_w = read(p.log_weights);
        let means = read(p.means.reshape([batch, k * a]));
        let log_s = read(p.log_scales.reshape([batch, k * a]));
        let mut out = Vec::with_capacity(batch * a);
        for b in 0..batch {
            let u: f32 = rng.random();
            let mut acc = 0.0;
            let mut chosen = k - 1;
            for c in 0..k {
                acc += log_w[b * k + c].exp();
                if u < acc {
                    chosen = c;
                    break;
                }
            }
            for d in 0..a {
                let z: f32 = StandardNormal.sample(rng);
                let i = (b * k + chosen) * a + d;
                out.push(means[i] + log_s[i].exp() * z);
            }
        }
        Ok(Tensor::from_data(TensorData::new(out, [batch, a]), device))
    }
}
