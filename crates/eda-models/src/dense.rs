//! A fully connected layer `y = x W + b` with its input vector-Jacobian product.
//!
//! The weights are drawn from the crate's own seeded RNG (PyTorch's default
//! `U(-1/sqrt(fan_in), 1/sqrt(fan_in))`), so a model is a pure function of its seed and does not
//! depend on the backend's global RNG or on how many threads ran before it.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

/// `y = x W + b`, `W` of shape `[d_in, d_out]`.
#[derive(Module, Debug)]
pub struct Dense {
    weight: Param<Tensor<2>>,
    bias: Param<Tensor<1>>,
}

impl Dense {
    /// A layer with PyTorch's default initialisation, drawn from `rng`.
    pub fn new(d_in: usize, d_out: usize, rng: &mut impl Rng, device: &Device) -> Self {
        let bound = 1.0 / (d_in as f32).sqrt();
        let mut uniform = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-bound..bound)).collect() };
        let weight = uniform(d_in * d_out);
        let bias = uniform(d_out);
        Self {
            weight: Param::from_tensor(Tensor::from_data(TensorData::new(weight, [d_in, d_out]), device)),
            bias: Param::from_tensor(Tensor::from_data(TensorData::new(bias, [d_out]), device)),
        }
    }

    /// The layer with `W` and `b` multiplied by `c` (for tests of scale invariance).
    #[cfg(test)]
    pub(crate) fn scaled(self, c: f32) -> Self {
        Self { weight: Param::from_tensor(self.weight.val() * c), bias: Param::from_tensor(self.bias.val() * c) }
    }

    /// `x W + b`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        x.matmul(self.weight.val()) + self.bias.val().unsqueeze::<2>()
    }

    /// The input VJP `g W^T`: the gradient with respect to `x` of `<g, forward(x)>`.
    pub fn input_vjp(&self, g: Tensor<2>) -> Tensor<2> {
        g.matmul(self.weight.val().transpose())
    }

    /// The input VJP restricted to input columns `cols`: `g W[cols, :]^T`. Cheaper than slicing
    /// the full VJP when only some inputs need a gradient (the action branch of a BDM).
    pub fn input_vjp_columns(&self, g: Tensor<2>, cols: core::ops::Range<usize>) -> Tensor<2> {
        let d_out = self.d_out();
        g.matmul(self.weight.val().slice([cols, 0..d_out]).transpose())
    }

    /// The weight and bias parameters (their values and ids).
    pub fn params(&self) -> (&Param<Tensor<2>>, &Param<Tensor<1>>) {
        (&self.weight, &self.bias)
    }

    /// The weight matrix `[d_in, d_out]`.
    pub fn weight(&self) -> Tensor<2> {
        self.weight.val()
    }

    /// Number of inputs.
    pub fn d_in(&self) -> usize {
        self.weight.shape()[0]
    }

    /// Number of outputs.
    pub fn d_out(&self) -> usize {
        self.weight.shape()[1]
    }
}
