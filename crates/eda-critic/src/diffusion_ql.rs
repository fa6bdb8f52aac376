//! Diffusion-QL's policy (Wang et al., ICLR 2023): a short DDPM chain ([`DdpmChain`], 5 steps)
//! over a noise-prediction net, trained with the denoising (BC) loss plus `eta` times the
//! critic's Q of the chain's own actions, differentiated through the whole chain.
//!
//! Here the critic is this crate's IQL critic, trained first and frozen (any [`Critic`] on the
//! autodiff device serves), so Diffusion-QL shares the stage cache with every other method.
//! Diffusion-QL's release trains its own twin critics by TD with the policy's next actions
//! instead; that is the one difference in kind, and it is why the column is named
//! "Diffusion-QL's policy on the IQL critic" wherever it is compared with the paper.

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{gather_rows, Transitions};
use eda_models::{Adam, DdpmChain, EpsNet, LearningRateDecay, NoisePredictor, TrainingCheckpoint, TrainingLoop};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Critic, CriticError};

/// Diffusion-QL's chain, weight and budget (defaults: its locomotion settings; `steps` is its
/// 2000 epochs x 1000).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiffusionQlConfig {
    /// `T`, the chain's steps (5 in every locomotion run of the paper).
    pub chain_steps: usize,
    /// `eta`, the weight of the Q term (1.0 for every locomotion task in the release).
    pub eta: f64,
    /// Gradient steps.
    pub steps: usize,
    /// Transitions per minibatch.
    pub batch_size: usize,
    /// Adam's (initial) learning rate (3e-4 in the release).
    pub learning_rate: f64,
    /// The learning-rate schedule (the release anneals by a cosine; linear here, as every
    /// other stage of this project).
    pub decay: LearningRateDecay,
}

impl Default for DiffusionQlConfig {
    fn default() -> Self {
        Self { chain_steps: 5, eta: 1.0, steps: 2_000_000, batch_size: 256, learning_rate: 3e-4, decay: LearningRateDecay::Linear }
    }
}

impl DiffusionQlConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), CriticError> {
        let fail = |field: &str, why: &str| Err(CriticError::Config { field: field.into(), why: why.into() });
        if self.chain_steps == 0 {
            return fail("chain_steps", "must be at least 1");
        }
        if !(self.eta.is_finite() && self.eta >= 0.0) {
            return fail("eta", "must be a finite number >= 0");
        }
        if self.steps == 0 || self.batch_size == 0 {
            return fail(if self.steps == 0 { "steps" } else { "batch_size" }, "must be at least 1");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        Ok(())
    }

    /// The chain this config trains and acts with.
    pub fn chain(&self) -> DdpmChain {
        DdpmChain::diffusion_ql(self.chain_steps)
    }
}

/// (DQL) Diffusion-QL's policy loss on a minibatch, `L = L_bc + eta L_q`, with
/// `L_bc = mean_{rows, dims} (eps_theta(a_i, s, t_i) - eps)^2` at one step `i ~ U{1..T}` per row,
/// and `L_q = -mean Q(s, a_0) / sg(mean |Q(s, a_0)|)` where `a_0` runs down the whole chain
/// (the normaliser keeps `eta` independent of the reward scale; no gradient through it).
#[allow(clippy::too_many_arguments)]
pub fn diffusion_ql_loss(
    policy: &EpsNet,
    chain: &DdpmChain,
    critic: &impl Critic,
    states: Tensor<2>,
    actions: Tensor<2>,
    eta: f64,
    action_box: (&[f32], &[f32]),
    rng: &mut impl Rng,
) -> Tensor<1> {
    let rows = states.dims()[0];
    let device = states.device();
    let noised = chain.noise(actions, Some(states.clone()), rng);
    let bc = (policy.forward(noised.noised, noised.states, noised.t, &[]) - noised.eps).square().mean();
    if eta == 0.0 {
        return bc;
    }
    let a0 = chain.sample(policy, Some(states.clone()), rows, action_box.0, action_box.1, rng, &device);
    let q = critic.q(states, a0);
    let q_loss = -(q.clone().mean() / q.abs().mean().detach());
    bc + q_loss * eta
}

/// Trains `policy` (on an autodiff `device`) on `data` against a frozen `critic` (on the same
/// device; its parameters are not stepped); `on_step(step, loss)` after each step; resumable
/// like [`crate::train_iql`], with the same trajectory as an uninterrupted run.
#[allow(clippy::too_many_arguments)]
pub fn train_diffusion_ql(
    policy: EpsNet,
    data: &Transitions,
    critic: &impl Critic,
    config: &DiffusionQlConfig,
    action_box: (&[f32], &[f32]),
    seed: u64,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<EpsNet, CriticError> {
    config.validate()?;
    let (s, a) = (data.meta().observation_dim, data.meta().action_dim);
    if (s, a) != (policy.state_dim(), policy.action_dim()) || (s, a) != critic.dims() || action_box.0.len() != a || action_box.1.len() != a {
        return Err(CriticError::Invalid {
            what: format!(
                "Diffusion-QL inputs: dataset |S| = {s}, |A| = {a}; the policy takes ({}, {}), the critic {:?}; the action box has {} and {} bounds",
                policy.state_dim(),
                policy.action_dim(),
                critic.dims(),
                action_box.0.len(),
                action_box.1.len()
            ),
        });
    }
    let chain = config.chain();
    let run = TrainingLoop { steps: config.steps, rows: data.len(), batch_size: config.batch_size, seed, learning_rate: config.learning_rate, device, checkpoint };
    let update = |policy: EpsNet, adam: &mut Adam, rng: &mut ChaCha8Rng, step: usize, rows: &[usize]| {
        adam.set_learning_rate(config.decay.rate(config.learning_rate, step, config.steps));
        let b = rows.len();
        let matrix = |values: &[f32], width: usize| Tensor::<2>::from_data(TensorData::new(gather_rows(values, width, rows), [b, width]), device);
        let loss = diffusion_ql_loss(&policy, &chain, critic, matrix(data.observations(), s), matrix(data.actions(), a), config.eta, action_box, rng);
        adam.step(policy, loss).map_err(CriticError::from)
    };
    run.run(policy, ChaCha8Rng::seed_from_u64(seed), update, on_step)
}
