//! Gaussian behavior cloning: an MLP mean (tanh-squashed into the action box when there is
//! one) and a learned state-independent log-std, fitted by maximum likelihood.

use burn::module::{Module, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::action_box::{clip_to_box, is_action_box, squash_to_box, BoxSquash};
use crate::host_mlp::{host_values, HostMlp};
use crate::mlp::Mlp;
use crate::noising::standard_normal;
use crate::policy_input::{input_width, policy_input};
use crate::ModelError;
use crate::param_ids::with_seeded_ids;

const LOG_2PI: f64 = 1.837_877_066_409_345_5;

/// The range the log-std is clamped to.
const LOG_STD_RANGE: (f32, f32) = (-5.0, 2.0);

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
        self.log_std.val().clamp(LOG_STD_RANGE.0, LOG_STD_RANGE.1)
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

    /// [`nll`](Self::nll) and its gradients formed on the host: the mean MLP's through
    /// [`HostMlp`], the log-std's in closed form; registered on the Flex device for
    /// [`crate::Adam::apply`]. `states` `[rows, |S|]` (none when state-free), `actions`
    /// `[rows, |A|]`, row-major. The same numbers as autodiff's up to float rounding (tested).
    pub fn nll_and_gradients(&self, states: Option<&[f32]>, actions: &[f32], rows: usize) -> (f64, GradientsParams) {
        let action_dim = self.config.action_dim;
        let mean_net = HostMlp::of(&self.mean);
        let input = states.map_or_else(|| vec![0.0f32; rows], <[f32]>::to_vec);
        let forward = mean_net.forward(input, rows);
        let raw = forward.output();
        let (low_std, high_std) = LOG_STD_RANGE;
        let free_log_std = host_values(self.log_std.val());
        let log_std: Vec<f32> = free_log_std.iter().map(|l| l.clamp(low_std, high_std)).collect();
        let inv_std: Vec<f32> = log_std.iter().map(|l| (-l).exp()).collect();
        let squash = self.config.action_box.as_ref().map(|(low, high)| BoxSquash::new(low, high));
        // nll = mean_b sum_j [z^2 / 2 + log_std_j + log(2 pi) / 2], z = (a - mean) / std.
        let per_row = 1.0 / rows as f32;
        let mut loss = 0.0f64;
        let mut raw_bar = vec![0.0f32; raw.len()];
        let mut log_std_bar = vec![0.0f32; action_dim];
        for (i, (&raw, &action)) in raw.iter().zip(actions).enumerate() {
            let j = i % action_dim;
            let (mean, slope) = squash.as_ref().map_or((raw, 1.0), |squash| squash.at(j, raw));
            let z = (action - mean) * inv_std[j];
            loss += (0.5 * z * z + log_std[j]) as f64 + 0.5 * LOG_2PI;
            raw_bar[i] = -z * inv_std[j] * slope * per_row;
            log_std_bar[j] += (1.0 - z * z) * per_row;
        }
        // The clamp passes no gradient where it binds.
        for (g, l) in log_std_bar.iter_mut().zip(&free_log_std) {
            if !(low_std..=high_std).contains(l) {
                *g = 0.0;
            }
        }
        let mut grads = GradientsParams::new();
        mean_net.gradients(&forward, raw_bar, &mut grads);
        grads.register(self.log_std.id, Tensor::<1>::from_data(TensorData::new(log_std_bar, [action_dim]), &Device::flex()));
        (loss / rows as f64, grads)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gradient_agreement::worst_relative_error;

    /// The host NLL and gradients are autodiff's: with the action box (tanh squash) and without,
    /// with states and state-free, at a log-std away from zero and one the clamp binds on.
    #[test]
    fn the_host_likelihood_gradients_are_autodiffs() {
        let device = Device::flex().autodiff();
        let boxed = Some((vec![-1.0, -0.5, 0.0], vec![1.0, 2.0, 0.5]));
        for (state_dim, action_box, seed) in [(4, boxed.clone(), 1), (4, None, 2), (0, boxed, 3)] {
            let config = GaussianPolicyConfig { state_dim, action_dim: 3, hidden: vec![16, 24], action_box };
            let mut policy = GaussianPolicy::new(config, seed, &device).unwrap();
            policy.log_std = Param::from_tensor(Tensor::from_floats([0.3, -0.7, 2.5], &device));
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let rows = 37;
            let states = (state_dim > 0).then(|| standard_normal(rows, state_dim, &mut rng, &device));
            let actions = standard_normal(rows, 3, &mut rng, &device).clamp(-0.9, 0.9);
            let loss = policy.nll(states.clone(), actions.clone()).unwrap();
            let reference = loss.clone().into_scalar::<f64>();
            let autodiff = GradientsParams::from_grads(loss.backward(), &policy);
            let (value, host) = policy.nll_and_gradients(states.map(host_values).as_deref(), &host_values(actions), rows);
            assert!((value - reference).abs() <= 1e-5 * reference.abs(), "loss {value} against autodiff's {reference}");
            let worst = worst_relative_error(&policy, &autodiff, &host);
            assert!(worst < 1e-5, "largest relative gradient error {worst:.2e} (|S| = {state_dim})");
            let log_std_grad = host.get::<1>(policy.log_std.id).unwrap().into_data().iter::<f32>().collect::<Vec<_>>();
            assert_eq!(log_std_grad[2], 0.0, "no gradient where the clamp binds");
            assert_ne!(log_std_grad[0], 0.0);
        }
    }
}
