//! The forward diffusion of a batch: `a_t = alpha_t a_0 + sigma_t eps` (M2), with
//! `t ~ U(1e-3, 1)` and `eps ~ N(0, I)` drawn from the caller's RNG.

use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::schedule::VpSchedule;

/// The smallest training time (METHOD.md: `t ~ U(1e-3, 1)`).
pub const T_MIN: f64 = 1e-3;

/// A noised batch, ready for a denoising loss.
#[derive(Debug, Clone)]
pub struct NoisedBatch {
    /// `a_t`, `[B, |A|]`.
    pub noised: Tensor<2>,
    /// The conditioning states `[B, |S|]`, if any.
    pub states: Option<Tensor<2>>,
    /// Diffusion times `[B, 1]`.
    pub t: Tensor<2>,
    /// `sigma_t`, `[B, 1]`.
    pub sigma: Tensor<2>,
    /// The noise that was added, `[B, |A|]`.
    pub eps: Tensor<2>,
}

impl NoisedBatch {
    /// Draws one `t` and one `eps` per row of `actions` and noises them.
    pub fn draw(
        actions: Tensor<2>,
        states: Option<Tensor<2>>,
        schedule: &VpSchedule,
        rng: &mut impl Rng,
    ) -> Self {
        let [batch, action_dim] = actions.dims();
        let times: Vec<f64> = (0..batch).map(|_| rng.random_range(T_MIN..1.0)).collect();
        let eps = standard_normal(batch, action_dim, rng, &actions.device());
        Self::with_times(actions, states, &times, eps, schedule)
    }

    /// Noises `actions` at the given per-row `times` with the given `eps`.
    pub fn with_times(
        actions: Tensor<2>,
        states: Option<Tensor<2>>,
        times: &[f64],
        eps: Tensor<2>,
        schedule: &VpSchedule,
    ) -> Self {
        let device = actions.device();
        let column = |values: Vec<f32>| Tensor::<2>::from_data(TensorData::new(values, [times.len(), 1]), &device);
        let t = column(times.iter().map(|&t| t as f32).collect());
        let alpha = column(times.iter().map(|&t| schedule.alpha(t) as f32).collect());
        let sigma = column(times.iter().map(|&t| schedule.sigma(t) as f32).collect());
        let noised = actions * alpha + eps.clone() * sigma.clone();
        Self { noised, states, t, sigma, eps }
    }
}

/// A `[rows, cols]` tensor of independent standard normals from `rng`.
pub fn standard_normal(rows: usize, cols: usize, rng: &mut impl Rng, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(standard_normal_values(rows * cols, rng), [rows, cols]), device)
}

/// `n` independent standard normals from `rng`: [`standard_normal`]'s values, in its order.
pub fn standard_normal_values(n: usize, rng: &mut impl Rng) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}
