//! A short DDPM chain, Diffusion-QL's policy (Wang et al., ICLR 2023): `T` discrete steps of a
//! VP schedule, sampled by ancestral steps from `a_T ~ N(0, I)`, each step predicting `a_0`
//! from the noise prediction, clipping it to the action box and drawing from the forward
//! posterior `q(a_{i-1} | a_i, a_0)`. Every step is an ordinary tensor expression, so a loss on
//! the chain's output differentiates through all `T` noise predictions.
//!
//! Diffusion-QL's "vp" betas, `1 - exp(-b0 / T - (b1 - b0)(2i - 1) / (2 T^2))` with b0 = 0.1,
//! b1 = 10, multiply to `alpha_bar_i = exp(-b0 i / T - (b1 - b0) i^2 / (2 T^2))`: exactly
//! [`VpSchedule`] `{0.1, 10}` at `t_i = i / T` (`alpha_bar_i = alpha(t_i)^2`). So the chain is
//! that schedule on a grid, and the net is told the time `t_i`.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use rand::Rng;

use crate::action_box::clip_to_box;
use crate::host_eps_net::{HostEpsForward, HostEpsNet};
use crate::noise_predictor::NoisePredictor;
use crate::noising::{standard_normal, standard_normal_values, NoisedBatch};
use crate::schedule::VpSchedule;

/// A `T`-step DDPM chain on a VP schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpmChain {
    /// The continuous schedule the steps sit on.
    pub schedule: VpSchedule,
    /// `T`.
    pub steps: usize,
}

impl DdpmChain {
    /// Diffusion-QL's chain: its "vp" betas for `steps` steps (5 in its locomotion runs).
    pub fn diffusion_ql(steps: usize) -> Self {
        Self { schedule: Self::diffusion_ql_schedule(), steps }
    }

    /// The VP schedule Diffusion-QL's betas sit on (beta(1) = 10).
    pub fn diffusion_ql_schedule() -> VpSchedule {
        VpSchedule { beta_min: 0.1, beta_max: 10.0 }
    }

    /// `t_i = i / T`, the time step `i` (1..=T) is at.
    pub fn time(&self, i: usize) -> f64 {
        i as f64 / self.steps as f64
    }

    /// `alpha_bar_i`, the signal variance after `i` steps (1 at `i = 0`).
    pub fn alpha_bar(&self, i: usize) -> f64 {
        if i == 0 { 1.0 } else { self.schedule.alpha(self.time(i)).powi(2) }
    }

    /// The denoising batch of the BC term: one step `i ~ U{1..T}` and one `eps` per row, and
    /// `a_i = sqrt(alpha_bar_i) a_0 + sqrt(1 - alpha_bar_i) eps`.
    pub fn noise(&self, actions: Tensor<2>, states: Option<Tensor<2>>, rng: &mut impl Rng) -> NoisedBatch {
        let [batch, action_dim] = actions.dims();
        let times: Vec<f64> = (0..batch).map(|_| self.time(rng.random_range(1..=self.steps))).collect();
        let eps = standard_normal(batch, action_dim, rng, &actions.device());
        NoisedBatch::with_times(actions, states, &times, eps, &self.schedule)
    }

    /// One ancestral step from `a_i` (i >= 1) to `a_{i-1}`: `a_0` predicted and clipped to the
    /// box, the posterior mean `c0 a_0 + ci a_i`, plus `sqrt(posterior variance) z` (none at
    /// the last step).
    #[allow(clippy::too_many_arguments)]
    fn step(&self, net: &impl NoisePredictor, x: Tensor<2>, states: Option<Tensor<2>>, i: usize, low: &[f32], high: &[f32], rng: &mut impl Rng, device: &Device) -> Tensor<2> {
        let (bar, bar_prev) = (self.alpha_bar(i), self.alpha_bar(i - 1));
        let beta = 1.0 - bar / bar_prev;
        let eps = net.predict_noise(x.clone(), states, self.time(i));
        let x0 = clip_to_box((x.clone() - eps * (1.0 - bar).sqrt()) / bar.sqrt(), low, high);
        let c0 = bar_prev.sqrt() * beta / (1.0 - bar);
        let ci = (1.0 - beta).sqrt() * (1.0 - bar_prev) / (1.0 - bar);
        let mean = x0 * c0 + x.clone() * ci;
        if i == 1 {
            return mean;
        }
        let variance = beta * (1.0 - bar_prev) / (1.0 - bar);
        let [rows, cols] = x.dims();
        mean + standard_normal(rows, cols, rng, device) * variance.sqrt()
    }

    /// `rows` actions for `states` (`[rows, |S|]`, or None for a state-free net), run down the
    /// whole chain from `a_T ~ N(0, I)` and clipped to the box; differentiable through `net`.
    pub fn sample(&self, net: &impl NoisePredictor, states: Option<Tensor<2>>, rows: usize, low: &[f32], high: &[f32], rng: &mut impl Rng, device: &Device) -> Tensor<2> {
        let mut x = standard_normal(rows, net.action_dim(), rng, device);
        for i in (1..=self.steps).rev() {
            x = self.step(net, x, states.clone(), i, low, high, rng, device);
        }
        clip_to_box(x, low, high)
    }
}

/// A chain run on the host ([`DdpmChain::host_sample`]) with what its backward pass needs:
/// per step (`T` first) its net's forward pass and which entries of its `a_0` estimate the box
/// left unchanged, and the same for the final clip.
pub struct HostChainTape {
    steps: Vec<(HostEpsForward, Vec<bool>)>,
    inside: Vec<bool>,
}

/// The coefficients of step `i`: `sqrt(1 - alpha_bar_i)` and `sqrt(alpha_bar_i)` of the `a_0`
/// estimate, the posterior mean's `c0` and `ci`, and the posterior std (0 at the last step), in
/// f32 as the tensor path's scalars are.
struct StepCoefficients {
    noise: f32,
    signal: f32,
    c0: f32,
    ci: f32,
    std: f32,
}

impl DdpmChain {
    fn coefficients(&self, i: usize) -> StepCoefficients {
        let (bar, bar_prev) = (self.alpha_bar(i), self.alpha_bar(i - 1));
        let beta = 1.0 - bar / bar_prev;
        let std = if i == 1 { 0.0 } else { (beta * (1.0 - bar_prev) / (1.0 - bar)).sqrt() };
        StepCoefficients {
            noise: (1.0 - bar).sqrt() as f32,
            signal: bar.sqrt() as f32,
            c0: (bar_prev.sqrt() * beta / (1.0 - bar)) as f32,
            ci: ((1.0 - beta).sqrt() * (1.0 - bar_prev) / (1.0 - bar)) as f32,
            std: std as f32,
        }
    }

    /// [`noise`](Self::noise) on host buffers (`actions` `[rows, |A|]`), with the same draws in
    /// the same order: `(a_i, t_i per row, eps)`.
    pub fn host_noise(&self, actions: &[f32], rows: usize, rng: &mut impl Rng) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let action_dim = actions.len() / rows;
        let times: Vec<f64> = (0..rows).map(|_| self.time(rng.random_range(1..=self.steps))).collect();
        let eps = standard_normal_values(actions.len(), rng);
        let mut noised = vec![0.0f32; actions.len()];
        for (b, &t) in times.iter().enumerate() {
            let (alpha, sigma) = (self.schedule.alpha(t) as f32, self.schedule.sigma(t) as f32);
            for j in b * action_dim..(b + 1) * action_dim {
                noised[j] = actions[j] * alpha + eps[j] * sigma;
            }
        }
        (noised, times.iter().map(|&t| t as f32).collect(), eps)
    }

    /// [`sample`](Self::sample) on the host, with the same draws from `rng` in the same order,
    /// keeping the tape for [`host_backward`](Self::host_backward). Run it inside the rayon pool.
    pub fn host_sample(&self, net: &HostEpsNet, states: Option<&[f32]>, rows: usize, low: &[f32], high: &[f32], rng: &mut impl Rng) -> (Vec<f32>, HostChainTape) {
        let action_dim = low.len();
        let mut x = standard_normal_values(rows * action_dim, rng);
        let mut steps = Vec::with_capacity(self.steps);
        for i in (1..=self.steps).rev() {
            let StepCoefficients { noise, signal, c0, ci, std } = self.coefficients(i);
            let forward = net.forward(rows, x.clone(), states.map(<[f32]>::to_vec), &vec![self.time(i) as f32; rows], None);
            let mut inside = vec![false; x.len()];
            let mut next = vec![0.0f32; x.len()];
            for (k, (x, eps)) in x.iter().zip(forward.output()).enumerate() {
                let (low, high) = (low[k % action_dim], high[k % action_dim]);
                let raw = (x - eps * noise) / signal;
                inside[k] = raw >= low && raw <= high;
                next[k] = raw.max(low).min(high) * c0 + x * ci;
            }
            if i > 1 {
                let z = standard_normal_values(next.len(), rng);
                next.iter_mut().zip(z).for_each(|(x, z)| *x += z * std);
            }
            steps.push((forward, inside));
            x = next;
        }
        let inside = x.iter().enumerate().map(|(k, v)| *v >= low[k % action_dim] && *v <= high[k % action_dim]).collect();
        let actions = x.iter().enumerate().map(|(k, v)| v.max(low[k % action_dim]).min(high[k % action_dim])).collect();
        (actions, HostChainTape { steps, inside })
    }

    /// The backward pass of a loss through a [`host_sample`](Self::host_sample) run, from its
    /// gradient at the chain's output (`actions_bar`, `[rows, |A|]`): the net's parameter
    /// gradients summed over the steps, added into `grads`. A clip passes no gradient where it
    /// changed the value. Run it inside the rayon pool.
    pub fn host_backward(&self, net: &HostEpsNet, tape: &HostChainTape, actions_bar: &[f32], grads: &mut GradientsParams) {
        let mut g: Vec<f32> = actions_bar.iter().zip(&tape.inside).map(|(g, inside)| if *inside { *g } else { 0.0 }).collect();
        // The steps from the last (i = 1) back to the first (i = T): `g` is the gradient at
        // the step's output, `a_{i-1} = c0 clip((a_i - noise eps) / signal) + ci a_i (+ std z)`.
        for (i, (forward, inside)) in (1..=self.steps).zip(tape.steps.iter().rev()) {
            let StepCoefficients { noise, signal, c0, ci, .. } = self.coefficients(i);
            let raw_bar: Vec<f32> = g.iter().zip(inside).map(|(g, inside)| if *inside { c0 * g } else { 0.0 }).collect();
            let eps_bar: Vec<f32> = raw_bar.iter().map(|r| -r * noise / signal).collect();
            let through_net = net.backward(forward, &eps_bar, grads);
            g = g.iter().zip(&raw_bar).zip(through_net).map(|((g, r), n)| ci * g + r / signal + n).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Diffusion-QL's betas, as its code writes them, multiply to the schedule's alpha_bar.
    #[test]
    fn the_vp_grid_is_diffusion_qls_betas() {
        let chain = DdpmChain::diffusion_ql(5);
        let (b0, b1, t) = (0.1, 10.0, 5.0);
        let mut product = 1.0;
        for i in 1..=5 {
            let beta = 1.0 - (-b0 / t - 0.5 * (b1 - b0) * (2.0 * i as f64 - 1.0) / (t * t)).exp();
            product *= 1.0 - beta;
            assert!((product - chain.alpha_bar(i)).abs() < 1e-12, "step {i}: {product} vs {}", chain.alpha_bar(i));
        }
    }

    /// The exact noise prediction of 1-D data `N(m, s^2)`: `E[eps | a_t]`.
    struct GaussianOracle {
        schedule: VpSchedule,
        m: f64,
        s: f64,
    }

    impl NoisePredictor for GaussianOracle {
        fn action_dim(&self) -> usize {
            1
        }
        fn state_dim(&self) -> usize {
            0
        }
        fn predict_noise(&self, noised: Tensor<2>, _: Option<Tensor<2>>, t: f64) -> Tensor<2> {
            let (a, sigma) = (self.schedule.alpha(t), self.schedule.sigma(t));
            let variance = a * a * self.s * self.s + sigma * sigma;
            (noised - a * self.m) * (sigma / variance)
        }
    }

    /// The chain's output on the exact noise prediction of `N(m, s^2)` data is Gaussian: each
    /// step is affine in `a_i` (`a_0`'s estimate is `E[a_0 | a_i]`) plus independent noise. Its
    /// mean and std by that recursion, in f64, from `a_T ~ N(0, 1)`.
    fn chain_moments(chain: &DdpmChain, m: f64, s: f64) -> (f64, f64) {
        let (mut mean, mut var) = (0.0, 1.0);
        for i in (1..=chain.steps).rev() {
            let (bar, prev) = (chain.alpha_bar(i), chain.alpha_bar(i - 1));
            let beta = 1.0 - bar / prev;
            // E[a_0 | a_i] = m + s^2 sqrt(bar) (a_i - sqrt(bar) m) / (bar s^2 + 1 - bar).
            let gain = s * s * bar.sqrt() / (bar * s * s + 1.0 - bar);
            let (slope, offset) = (gain, m - gain * bar.sqrt() * m);
            // DDPM's posterior mean of a_{i-1} given a_i and a_0.
            let (c0, ci) = (prev.sqrt() * beta / (1.0 - bar), (1.0 - beta).sqrt() * (1.0 - prev) / (1.0 - bar));
            let noise = if i > 1 { beta * (1.0 - prev) / (1.0 - bar) } else { 0.0 };
            (mean, var) = ((c0 * slope + ci) * mean + c0 * offset, (c0 * slope + ci).powi(2) * var + noise);
        }
        (mean, var.sqrt())
    }

    fn sampled_moments(steps: usize, m: f64, s: f64, seed: u64) -> (f64, f64) {
        let chain = DdpmChain::diffusion_ql(steps);
        let oracle = GaussianOracle { schedule: chain.schedule, m, s };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let n = 20_000;
        let x: Vec<f32> = chain.sample(&oracle, None, n, &[-1.0], &[1.0], &mut rng, &Device::default()).into_data().try_into_vec::<f32>().unwrap();
        let mean = x.iter().map(|&v| v as f64).sum::<f64>() / n as f64;
        (mean, (x.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n as f64).sqrt())
    }

    /// On the exact noise prediction of Gaussian data the chain samples the closed-form
    /// Gaussian of its steps: at Diffusion-QL's 5 steps (narrower than the data: each step's
    /// posterior is taken at a point estimate of a_0) and at 200. A wrong coefficient, posterior
    /// variance or time grid moves the mean or the std by far more than the 4 standard errors
    /// allowed (n = 20000). Many steps approach the data themselves.
    #[test]
    fn the_chain_samples_its_closed_form_on_gaussian_data() {
        let (m, s) = (0.3, 0.2);
        for (steps, seed) in [(5, 3), (200, 4)] {
            let (mean, std) = sampled_moments(steps, m, s, seed);
            let (want_mean, want_std) = chain_moments(&DdpmChain::diffusion_ql(steps), m, s);
            let n = 20_000f64;
            assert!((mean - want_mean).abs() < 4.0 * want_std / n.sqrt(), "{steps} steps: mean {mean}, closed form {want_mean}");
            assert!((std - want_std).abs() < 4.0 * want_std / (2.0 * n).sqrt(), "{steps} steps: std {std}, closed form {want_std}");
        }
        assert!((chain_moments(&DdpmChain::diffusion_ql(5), m, s).1 - 0.0715).abs() < 1e-3);
        let (mean, std) = chain_moments(&DdpmChain::diffusion_ql(5000), m, s);
        assert!((mean - m).abs() < 1e-3 && (std - s).abs() < 1e-3, "5000 steps: {mean}, {std}");
    }

    /// A loss through the whole chain, `sum(w . clip(a_0)^2) + sum(v . a_0)` for fixed random
    /// `w`, `v`, on a trained-looking net (random weights): the host's run draws the same noise
    /// and gives the same actions, and its backward pass the parameter gradients autodiff takes
    /// through all five steps, their clips included. A step left out of the backward pass, a
    /// wrong coefficient or a clip that passes gradient where it cut would fail it.
    #[test]
    fn the_host_chain_backpropagates_as_autodiff() {
        use crate::gradient_agreement::worst_relative_error;
        use crate::host_mlp::host_values;
        use crate::{EpsNet, EpsNetConfig, HostEpsNet, NetConfig};
        let net = NetConfig { action_dim: 3, state_dim: 4, action_width: 8, state_width: 6, fourier_features: 1, hidden: 16, blocks: 2, expansion: 2, dropout: 0.0, ..Default::default() };
        let device = Device::flex().autodiff();
        let model = EpsNet::new(EpsNetConfig { net: net.clone(), schedule: DdpmChain::diffusion_ql_schedule() }, 11, &device).unwrap();
        let chain = DdpmChain::diffusion_ql(5);
        let (rows, low, high) = (37, [-1.2f32, -1.6, -1.4], [1.2f32, 1.6, 1.5]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let states = standard_normal(rows, net.state_dim, &mut rng, &device);
        let w = standard_normal(rows, net.action_dim, &mut rng, &device);
        let v = standard_normal(rows, net.action_dim, &mut rng, &device);

        let mut draws = rng.clone();
        let actions = chain.sample(&model, Some(states.clone()), rows, &low, &high, &mut rng, &device);
        let loss = (actions.clone().square() * w.clone()).sum() + (actions.clone() * v.clone()).sum();
        let autodiff = burn::optim::GradientsParams::from_grads(loss.backward(), &model);

        let host = HostEpsNet::of(&model);
        let states = host_values(states);
        let mut written = burn::optim::GradientsParams::new();
        let (host_actions, reference) = crate::in_pool(|| {
            let (a, tape) = chain.host_sample(&host, Some(&states), rows, &low, &high, &mut draws);
            let (w, v) = (host_values(w), host_values(v));
            let a_bar: Vec<f32> = a.iter().zip(w.iter().zip(&v)).map(|(a, (w, v))| 2.0 * w * a + v).collect();
            chain.host_backward(&host, &tape, &a_bar, &mut written);
            (a, host_values(actions))
        });
        let clipped = reference.iter().enumerate().filter(|(k, a)| **a == low[k % 3] || **a == high[k % 3]).count();
        assert!(clipped > 0 && clipped < reference.len() / 2, "the test's box clips some actions ({clipped})");
        assert!(host_actions.iter().zip(&reference).all(|(a, b)| (a - b).abs() <= 1e-5), "the host's chain samples other actions");
        let worst = worst_relative_error(&model, &autodiff, &written);
        assert!(worst < 1e-4, "largest relative gradient error {worst:.2e}");
    }
}
