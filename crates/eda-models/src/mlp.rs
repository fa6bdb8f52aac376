//! A plain ReLU MLP, the body of the Gaussian and mixture policies and of the critics, with an
//! optional LayerNorm before each hidden ReLU (for critics: it bounds how far Q can grow away
//! from the data, Ball et al. 2023).

use burn::module::Module;
use burn::tensor::{activation::relu, Device, Tensor};
use rand::Rng;

use crate::dense::Dense;
use crate::layer_norm::LayerNorm;

/// LayerNorm's epsilon in a normed MLP (PyTorch's default).
const LAYER_NORM_EPS: f64 = 1e-5;

/// `Dense -> [LayerNorm] -> ReLU -> ... -> Dense`, no activation after the last layer.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Dense>,
    /// One per hidden layer, or none (the plain MLP; its checkpoints hold no LayerNorm).
    norms: Vec<LayerNorm>,
}

impl Mlp {
    /// Layers of the given widths, `sizes = [input, hidden.., output]`.
    pub fn new(sizes: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        Self { layers: sizes.windows(2).map(|w| Dense::new(w[0], w[1], rng, device)).collect(), norms: vec![] }
    }

    /// The same layers from the same draws, with a LayerNorm (`gamma = 1`, `beta = 0`) after
    /// every hidden layer.
    pub fn with_layer_norm(sizes: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        let plain = Self::new(sizes, rng, device);
        let hidden = &sizes[1..sizes.len().saturating_sub(1)];
        Self { norms: hidden.iter().map(|&w| LayerNorm::new(w, LAYER_NORM_EPS, device)).collect(), ..plain }
    }

    /// The layers, input first.
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    /// The LayerNorms, one per hidden layer, or none.
    pub(crate) fn norms(&self) -> &[LayerNorm] {
        &self.norms
    }

    /// The forward pass.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                if let Some(norm) = self.norms.get(i) {
                    x = norm.forward(x);
                }
                x = relu(x);
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::TensorData;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn input(device: &Device) -> Tensor<2> {
        let x: Vec<f32> = (0..5 * 3).map(|i| ((i * 7 % 11) as f32 - 5.0) / 4.0).collect();
        Tensor::from_data(TensorData::new(x, [5, 3]), device)
    }

    /// `mlp` with its first layer's weights and bias multiplied by `c`.
    fn first_layer_scaled(mut mlp: Mlp, c: f32) -> Mlp {
        mlp.layers[0] = mlp.layers[0].clone().scaled(c);
        mlp
    }

    /// LayerNorm makes the network blind to the scale of its first layer's output (c > 0); the
    /// plain MLP is not. Both are drawn from the same seed, so the Dense weights are equal.
    #[test]
    fn layer_norm_makes_the_output_invariant_to_the_first_layers_scale() {
        let device = Device::default();
        let sizes = [3, 16, 16, 1];
        let normed = Mlp::with_layer_norm(&sizes, &mut ChaCha8Rng::seed_from_u64(3), &device);
        let plain = Mlp::new(&sizes, &mut ChaCha8Rng::seed_from_u64(3), &device);
        assert!(!normed.norms().is_empty() && plain.norms().is_empty());
        let eye = |n: usize| Tensor::<2>::from_data(TensorData::new((0..n * n).map(|i| if i % (n + 1) == 0 { 1.0f32 } else { 0.0 }).collect::<Vec<_>>(), [n, n]), &device);
        let weights = |m: &Mlp| [m.layers[0].forward(eye(3)), m.layers[1].forward(eye(16))].map(|t| t.into_data().to_vec::<f32>().unwrap());
        assert_eq!(weights(&normed), weights(&plain), "the same draws give the same layers");
        let out = |m: &Mlp| m.forward(input(&device)).into_data().to_vec::<f32>().unwrap();
        let largest_change = |a: Vec<f32>, b: Vec<f32>| a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        let normed_change = largest_change(out(&normed), out(&first_layer_scaled(normed, 3.0)));
        let plain_change = largest_change(out(&plain), out(&first_layer_scaled(plain, 3.0)));
        assert!(normed_change < 1e-4, "LayerNorm output moved by {normed_change} under a rescaled first layer");
        assert!(plain_change > 1e-2, "the plain MLP's output should move, moved by {plain_change}");
    }
}
