//! Gaussian Fourier features of the diffusion time, then a small MLP (METHOD.md).
//!
//! `[sin(2 pi t W), cos(2 pi t W)]` with fixed `W ~ N(0, scale^2)`, then `Linear`, SiLU, `Linear`.
//! The frequencies are a parameter that never receives a gradient, so they travel with the
//! checkpoint but are not trained.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::activation::silu;
use crate::dense::Dense;

/// The time branch of the diffusion networks.
#[derive(Module, Debug)]
pub struct TimeEmbedding {
    pub(crate) frequencies: Param<Tensor<2>>,
    pub(crate) first: Dense,
    pub(crate) second: Dense,
}

impl TimeEmbedding {
    /// `features` frequencies of standard deviation `scale`; output width `2 * features`.
    pub fn new(features: usize, scale: f64, rng: &mut impl Rng, device: &Device) -> Self {
        let w: Vec<f32> = (0..features)
            .map(|_| {
                let z: f64 = StandardNormal.sample(rng);
                (z * scale) as f32
            })
            .collect();
        let frequencies =
            Param::from_tensor(Tensor::from_data(TensorData::new(w, [1, features]), device)).set_require_grad(false);
        let width = 2 * features;
        Self { frequencies, first: Dense::new(width, width, rng, device), second: Dense::new(width, width, rng, device) }
    }

    /// Embeds times `t` of shape `[B, 1]` into `[B, 2 * features]`.
    pub fn forward(&self, t: Tensor<2>) -> Tensor<2> {
        let phase = t.matmul(self.frequencies.val()) * (2.0 * core::f64::consts::PI);
        let features = Tensor::cat(vec![phase.clone().sin(), phase.cos()], 1);
        self.second.forward(silu(self.first.forward(features)))
    }
}
