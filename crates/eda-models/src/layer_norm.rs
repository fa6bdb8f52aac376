//! Layer normalisation over the feature axis, with its input vector-Jacobian product.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor};

/// `y = gamma * (x - mean) / sqrt(var + eps) + beta`, statistics over the last axis.
#[derive(Module, Debug)]
pub struct LayerNorm {
    pub(crate) gamma: Param<Tensor<1>>,
    pub(crate) beta: Param<Tensor<1>>,
    #[module(skip)]
    pub(crate) epsilon: f64,
}

/// What the VJP needs from the forward pass.
#[derive(Debug, Clone)]
pub struct LayerNormCache {
    normalised: Tensor<2>,
    inv_std: Tensor<2>,
}

impl LayerNorm {
    /// `gamma = 1`, `beta = 0`, as PyTorch initialises it.
    pub fn new(width: usize, epsilon: f64, device: &Device) -> Self {
        Self {
            gamma: Param::from_tensor(Tensor::ones([width], device)),
            beta: Param::from_tensor(Tensor::zeros([width], device)),
            epsilon,
        }
    }

    /// The forward pass alone.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.forward_cached(x).0
    }

    /// The forward pass and the cache for [`input_vjp`](Self::input_vjp).
    pub fn forward_cached(&self, x: Tensor<2>) -> (Tensor<2>, LayerNormCache) {
        let (var, mean) = x.clone().var_mean_bias(1);
        let inv_std = (var + self.epsilon).sqrt().recip();
        let normalised = (x - mean) * inv_std.clone();
        let y = normalised.clone() * self.gamma.val().unsqueeze::<2>() + self.beta.val().unsqueeze::<2>();
        (y, LayerNormCache { normalised, inv_std })
    }

    /// `dx = inv_std * (gh - mean(gh) - xhat * mean(gh * xhat))` with `gh = g * gamma`.
    pub fn input_vjp(&self, cache: &LayerNormCache, g: Tensor<2>) -> Tensor<2> {
        let gh = g * self.gamma.val().unsqueeze::<2>();
        let mean_gh = gh.clone().mean_dim(1);
        let mean_ghx = (gh.clone() * cache.normalised.clone()).mean_dim(1);
        (gh - mean_gh - cache.normalised.clone() * mean_ghx) * cache.inv_std.clone()
    }
}
