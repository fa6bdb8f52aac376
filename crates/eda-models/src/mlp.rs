//! A plain ReLU MLP, the body of the Gaussian and mixture policies (and of critics elsewhere).

use burn::module::Module;
use burn::tensor::{activation::relu, Device, Tensor};
use rand::Rng;

use crate::dense::Dense;

/// `Dense -> ReLU -> ... -> Dense`, no activation after the last layer.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Dense>,
}

impl Mlp {
    /// Layers of the given widths, `sizes = [input, hidden.., output]`.
    pub fn new(sizes: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        Self { layers: sizes.windows(2).map(|w| Dense::new(w[0], w[1], rng, device)).collect() }
    }

    /// The layers, input first.
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    /// The forward pass.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }
}
