//! Diffusion-QL's policy (Wang et al., ICLR 2023): a short DDPM chain ([`DdpmChain`], 5 steps)
//! over a noise-prediction net, trained with the denoising (BC) loss plus `eta` times the
//! critic's Q of the chain's own actions, differentiated through the whole chain.
//!
//! Here the critic is this crate's IQL critic, trained first and frozen (any [`Critic`] on the
//! autodiff device serves), so Diffusion-QL shares the stage cache with every other method.
//! Diffusion-QL's release trains its own twin critics by TD with the policy's next actions
//! instead; that is the one difference in kind, and it is why the column is named
//! "Diffusion-QL's policy on the IQL critic" wherever it is compared with the paper.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{gather_rows, Transitions};
use eda_models::{in_pool, squared_error_gradient, Adam, DdpmChain, EpsNet, HostEpsNet, LearningRateDecay, NoisePredictor, TrainingCheckpoint, TrainingLoop};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Critic, CriticError, HostCritic};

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

/// (DQL) [`diffusion_ql_loss`] on host buffers (`states` `[rows, |S|]`, `actions` `[rows, |A|]`)
/// with its gradient for every parameter of `policy`: the same draws from `rng` in the same
/// order and the same loss up to float rounding (tested), without an autodiff graph. The
/// chain's backward pass carries `dL_q/da_0` down all `T` steps (issue 26).
#[allow(clippy::too_many_arguments)]
pub fn diffusion_ql_loss_and_gradients(
    policy: &HostEpsNet,
    chain: &DdpmChain,
    critic: &HostCritic,
    states: &[f32],
    actions: &[f32],
    eta: f64,
    (low, high): (&[f32], &[f32]),
    rng: &mut (impl Rng + Send),
) -> (f64, GradientsParams) {
    let rows = actions.len() / low.len();
    in_pool(|| {
        let mut grads = GradientsParams::new();
        let (noised, times, eps) = chain.host_noise(actions, rows, rng);
        let forward = policy.forward(rows, noised, Some(states.to_vec()), &times, None);
        let (bc, bc_bar) = squared_error_gradient(forward.output(), &eps, rows, false);
        policy.backward(&forward, &bc_bar, &mut grads);
        if eta == 0.0 {
            return (bc, grads);
        }
        let (a0, tape) = chain.host_sample(policy, Some(states), rows, low, high, rng);
        let (q, q_gradient) = critic.q_and_action_gradient(states, &a0, rows);
        let mean = |values: &mut dyn Iterator<Item = f64>| values.sum::<f64>() / rows as f64;
        let (mean_q, mean_abs_q) = (mean(&mut q.iter().map(|&q| q as f64)), mean(&mut q.iter().map(|&q| q.abs() as f64)));
        // L_q = -mean(Q) / sg(mean |Q|): each row's Q has weight -1 / (rows mean |Q|).
        let weight = (-eta / (rows as f64 * mean_abs_q)) as f32;
        let a0_bar: Vec<f32> = q_gradient.iter().map(|g| g * weight).collect();
        chain.host_backward(policy, &tape, &a0_bar, &mut grads);
        (bc - eta * mean_q / mean_abs_q, grads)
    })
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
    // On the Flex CPU backend the step runs on the host where the critic has a host path.
    let host_critic = if *device == Device::flex().autodiff() { critic.host() } else { None };
    let run = TrainingLoop { steps: config.steps, rows: data.len(), batch_size: config.batch_size, seed, learning_rate: config.learning_rate, device, checkpoint };
    let update = |policy: EpsNet, adam: &mut Adam, rng: &mut ChaCha8Rng, step: usize, rows: &[usize]| {
        adam.set_learning_rate(config.decay.rate(config.learning_rate, step, config.steps));
        let b = rows.len();
        let (states, actions) = (gather_rows(data.observations(), s, rows), gather_rows(data.actions(), a, rows));
        if let Some(host_critic) = &host_critic {
            let (loss, grads) = diffusion_ql_loss_and_gradients(&HostEpsNet::of(&policy), &chain, host_critic, &states, &actions, config.eta, action_box, rng);
            return adam.apply(policy, grads, loss).map_err(CriticError::from);
        }
        let matrix = |values: Vec<f32>, width: usize| Tensor::<2>::from_data(TensorData::new(values, [b, width]), device);
        let loss = diffusion_ql_loss(&policy, &chain, critic, matrix(states, s), matrix(actions, a), config.eta, action_box, rng);
        adam.step(policy, loss).map_err(CriticError::from)
    };
    run.run(policy, ChaCha8Rng::seed_from_u64(seed), update, on_step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Module;
    use eda_models::{standard_normal, worst_relative_error, EpsNetConfig, NetConfig};

    use crate::{Iql, IqlNetConfig};

    /// (DQL) on the host against autodiff's [`diffusion_ql_loss`] on a random IQL critic, with a
    /// box that clips some of the chain's actions: the same loss and every parameter's gradient
    /// to float rounding, at eta 1 and (the BC term alone) at eta 0. A Q gradient through the
    /// wrong network of the twin, a missing normaliser or a sign error would fail it.
    #[test]
    fn the_host_loss_and_gradients_are_autodiffs() {
        let device = Device::flex().autodiff();
        let (state_dim, action_dim, rows) = (4, 3, 48);
        let net = NetConfig { action_dim, state_dim, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.0, ..Default::default() };
        let chain = DdpmChain::diffusion_ql(5);
        let policy = EpsNet::new(EpsNetConfig { net, schedule: chain.schedule }, 3, &device).unwrap();
        let critic = Iql::new(IqlNetConfig { state_dim, action_dim, hidden: vec![24, 24], layer_norm: false }, 4, &device).unwrap().no_grad();
        let (low, high) = (vec![-1.0f32; action_dim], vec![1.0f32; action_dim]);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let states = standard_normal(rows, state_dim, &mut rng, &device);
        let actions = standard_normal(rows, action_dim, &mut rng, &device).clamp(-1.0, 1.0);
        let host = |t: &Tensor<2>| t.clone().into_data().iter::<f32>().collect::<Vec<f32>>();
        for eta in [0.0, 1.0] {
            let mut draws = rng.clone();
            let loss = diffusion_ql_loss(&policy, &chain, &critic, states.clone(), actions.clone(), eta, (&low, &high), &mut rng);
            let reference = loss.clone().into_scalar::<f64>();
            let autodiff = GradientsParams::from_grads(loss.backward(), &policy);
            let (written_loss, written) = diffusion_ql_loss_and_gradients(&HostEpsNet::of(&policy), &chain, &critic.host().unwrap(), &host(&states), &host(&actions), eta, (&low, &high), &mut draws);
            assert!((written_loss - reference).abs() <= 1e-5 * (1.0 + reference.abs()), "eta {eta}: loss {written_loss} against {reference}");
            let worst = worst_relative_error(&policy, &autodiff, &written);
            assert!(worst < 1e-4, "eta {eta}: largest relative gradient error {worst:.2e}");
        }
    }
}
