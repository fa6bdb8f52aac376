//! An [`Mlp`]'s weights on the host, with a forward pass that keeps its activations and the
//! parameter gradients of a loss whose output gradient is given: backpropagation without an
//! autodiff graph, for training loops of MLPs (the IQL critic; issue 26).
//!
//! For a plain MLP the numbers are burn's autodiff's on the Flex backend bit for bit: every
//! product is the `gemm` call burn-flex makes for the same matmul (shapes, strides, threads),
//! the bias is added after the product, and a bias gradient sums its rows first to last as
//! burn-flex's `sum_dim` does (tested against an IQL step in eda-critic). A LayerNorm's
//! statistics are summed in another order than burn's, so a normed MLP matches autodiff to
//! float rounding, not bit for bit (tested below). What is saved is the graph: no tensor per
//! op, no allocation per op, and no copy of each product's output.

use burn::module::ParamId;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};

use crate::layer_norm::LayerNorm;
use crate::row_passes;
use crate::{Dense, Mlp};

/// burn-flex's threshold (multiply-adds) above which a product runs on the current rayon pool.
const PARALLEL_THRESHOLD: usize = 192 * 192 * 192;

/// One layer `y = x W + b`, `W` row-major `[d_in, d_out]`.
pub(crate) struct HostLayer {
    pub(crate) weight: Vec<f32>,
    pub(crate) bias: Vec<f32>,
    pub(crate) d_in: usize,
    pub(crate) d_out: usize,
    pub(crate) ids: (ParamId, ParamId),
}

/// A LayerNorm after a hidden layer: `y = gamma (z - mean) / sqrt(var + eps) + beta` per row.
struct HostNorm {
    gamma: Vec<f32>,
    beta: Vec<f32>,
    epsilon: f32,
    ids: (ParamId, ParamId),
}

/// What a [`HostNorm`]'s backward pass needs: `xhat` `[rows, width]` and `1 / std` per row.
struct NormActivations {
    normalised: Vec<f32>,
    inv_std: Vec<f32>,
}

/// The weights of a ReLU [`Mlp`] (`Dense -> [LayerNorm] -> ReLU -> ... -> Dense`), copied to
/// the host.
pub struct HostMlp {
    layers: Vec<HostLayer>,
    /// One per hidden layer, or none.
    norms: Vec<HostNorm>,
}

/// What [`HostMlp::forward`] keeps for [`HostMlp::gradients`]: each layer's input, row-major,
/// and each LayerNorm's statistics.
pub struct MlpActivations {
    rows: usize,
    inputs: Vec<Vec<f32>>,
    norms: Vec<NormActivations>,
    output: Vec<f32>,
}

impl MlpActivations {
    /// The network's output, `[rows, d_out]` row-major.
    pub fn output(&self) -> &[f32] {
        &self.output
    }

    /// Keeps only the rows for which `keep(row)` holds, in their order, so that a backward pass
    /// skips rows whose output gradient is zero. For such a row every layer's gradient is zero,
    /// so what it adds to every parameter's gradient is exactly zero: the gradients of the kept
    /// rows are the whole pass's, up to how the products group their sums.
    pub fn retain_rows(&mut self, keep: impl Fn(usize) -> bool) {
        let kept: Vec<usize> = (0..self.rows).filter(|&r| keep(r)).collect();
        let rows = self.rows;
        let compact = |buffer: &mut Vec<f32>| {
            let width = buffer.len() / rows.max(1);
            for (to, &from) in kept.iter().enumerate() {
                if to != from {
                    buffer.copy_within(from * width..(from + 1) * width, to * width);
                }
            }
            buffer.truncate(kept.len() * width);
        };
        self.inputs.iter_mut().for_each(|x| compact(x));
        for norm in &mut self.norms {
            compact(&mut norm.normalised);
            compact(&mut norm.inv_std);
        }
        compact(&mut self.output);
        self.rows = kept.len();
    }
}

/// `lhs x rhs` for `[m, k] x [k, n]`, each operand given by its row and column strides, with
/// the arguments and threads burn-flex uses for a 2-D matmul, into a fresh row-major `[m, n]`
/// buffer. The buffer is not zeroed first: without `read_dst` gemm writes every entry and reads
/// none (zeros when `k` is 0), and zero fills were 9 % of a profile of the host BDM passes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn product(m: usize, n: usize, k: usize, lhs: &[f32], lhs_rs: isize, lhs_cs: isize, rhs: &[f32], rhs_rs: isize, rhs_cs: isize) -> Vec<f32> {
    let mut dst = Vec::with_capacity(m * n);
    // SAFETY: `dst` has room for the m x n entries, and gemm writes all of them (above) before
    // `set_len` makes them readable.
    unsafe {
        gemm_raw(m, n, k, dst.as_mut_ptr(), false, lhs, lhs_rs, lhs_cs, rhs, rhs_rs, rhs_cs);
        dst.set_len(m * n);
    }
    dst
}

/// `dst = lhs x rhs` into a slice of the product's size, or `dst += lhs x rhs` when `accumulate`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn product_into(m: usize, n: usize, k: usize, dst: &mut [f32], accumulate: bool, lhs: &[f32], lhs_rs: isize, lhs_cs: isize, rhs: &[f32], rhs_rs: isize, rhs_cs: isize) {
    assert_eq!(dst.len(), m * n, "product: output size");
    // SAFETY: `dst` is an initialised row-major [m, n] buffer.
    unsafe { gemm_raw(m, n, k, dst.as_mut_ptr(), accumulate, lhs, lhs_rs, lhs_cs, rhs, rhs_rs, rhs_cs) }
}

/// # Safety
/// `dst` points to `m * n` writable f32s of a buffer of their own (initialised when `accumulate`).
#[allow(clippy::too_many_arguments)]
unsafe fn gemm_raw(m: usize, n: usize, k: usize, dst: *mut f32, accumulate: bool, lhs: &[f32], lhs_rs: isize, lhs_cs: isize, rhs: &[f32], rhs_rs: isize, rhs_cs: isize) {
    let last = |rows: usize, cols: usize, rs: isize, cs: isize| if rows * cols == 0 { 0 } else { (rows - 1) * rs as usize + (cols - 1) * cs as usize };
    assert!(last(m, k, lhs_rs, lhs_cs) < lhs.len().max(1) && last(k, n, rhs_rs, rhs_cs) < rhs.len().max(1), "product: operand strides reach past their slices");
    let parallelism = if m.saturating_mul(n).saturating_mul(k) >= PARALLEL_THRESHOLD { gemm::Parallelism::Rayon(0) } else { gemm::Parallelism::None };
    // SAFETY: the strides describe `lhs` as [m, k] and `rhs` as [k, n] inside their slices (the
    // assertion above); `dst` is the caller's promise.
    unsafe {
        gemm::gemm(m, n, k, dst, 1, n as isize, accumulate, lhs.as_ptr(), lhs_cs, lhs_rs, rhs.as_ptr(), rhs_cs, rhs_rs, if accumulate { 1.0f32 } else { 0.0f32 }, 1.0f32, false, false, false, parallelism);
    }
}

pub(crate) fn host_values<const D: usize>(tensor: Tensor<D>) -> Vec<f32> {
    tensor.into_data().try_into_vec::<f32>().expect("MLP parameters are f32")
}

impl HostLayer {
    pub(crate) fn of(layer: &Dense) -> Self {
        let (weight, bias) = layer.params();
        Self { weight: host_values(weight.val()), bias: host_values(bias.val()), d_in: layer.d_in(), d_out: layer.d_out(), ids: (weight.id, bias.id) }
    }
}

impl HostNorm {
    fn of(norm: &LayerNorm) -> Self {
        Self { gamma: host_values(norm.gamma.val()), beta: host_values(norm.beta.val()), epsilon: norm.epsilon as f32, ids: (norm.gamma.id, norm.beta.id) }
    }

    /// Adds `bias` to each row of `z`, normalises it and applies the ReLU that follows, in place,
    /// and keeps what [`backward`](Self::backward) needs.
    fn forward_with_bias_and_relu(&self, bias: &[f32], z: &mut [f32]) -> NormActivations {
        let mut normalised = Vec::with_capacity(z.len());
        let mut inv_std = Vec::with_capacity(z.len() / self.gamma.len());
        row_passes::bias_norm_relu(z, bias, &self.gamma, &self.beta, self.epsilon, &mut normalised, &mut inv_std);
        NormActivations { normalised, inv_std }
    }

    /// The gradient at the norm's input from `g` at its output:
    /// `inv_std (gh - mean(gh) - xhat mean(gh xhat))` with `gh = g gamma`; with `grads`, also
    /// those of `gamma` (`sum_rows g xhat`) and `beta` (`sum_rows g`).
    fn backward(&self, cache: &NormActivations, mut g: Vec<f32>, grads: Option<&mut GradientsParams>) -> Vec<f32> {
        let width = self.gamma.len();
        match grads {
            None => row_passes::norm_backward(&mut g, &cache.normalised, &cache.inv_std, &self.gamma, None),
            Some(grads) => {
                let (mut grad_gamma, mut grad_beta) = (vec![0.0f32; width], vec![0.0f32; width]);
                row_passes::norm_backward(&mut g, &cache.normalised, &cache.inv_std, &self.gamma, Some((&mut grad_gamma, &mut grad_beta)));
                let device = &Device::flex();
                grads.register(self.ids.0, Tensor::<1>::from_data(TensorData::new(grad_gamma, [width]), device));
                grads.register(self.ids.1, Tensor::<1>::from_data(TensorData::new(grad_beta, [width]), device));
            }
        }
        g
    }
}

impl HostMlp {
    /// A copy of `mlp`'s current weights.
    pub fn of(mlp: &Mlp) -> Self {
        Self { layers: mlp.layers().iter().map(HostLayer::of).collect(), norms: mlp.norms().iter().map(HostNorm::of).collect() }
    }

    /// The forward pass on `rows` inputs (`x` row-major `[rows, d_in]`), keeping what the
    /// gradients need.
    pub fn forward(&self, x: Vec<f32>, rows: usize) -> MlpActivations {
        let last = self.layers.len() - 1;
        let mut inputs = Vec::with_capacity(self.layers.len());
        let mut norms = Vec::with_capacity(self.norms.len());
        let mut h = x;
        for (i, layer) in self.layers.iter().enumerate() {
            assert_eq!(h.len(), rows * layer.d_in, "HostMlp::forward: input width");
            let mut y = product(rows, layer.d_out, layer.d_in, &h, layer.d_in as isize, 1, &layer.weight, layer.d_out as isize, 1);
            match self.norms.get(i).filter(|_| i < last) {
                Some(norm) => norms.push(norm.forward_with_bias_and_relu(&layer.bias, &mut y)),
                None => row_passes::add_bias(&mut y, &layer.bias, i < last),
            }
            inputs.push(std::mem::replace(&mut h, y));
        }
        MlpActivations { rows, inputs, norms, output: h }
    }

    /// The gradients of a loss with respect to every weight and bias, given its gradient at the
    /// output (`grad_output` row-major `[rows, d_out]`), registered under the parameters' ids on
    /// the Flex device (the inner device of the Flex autodiff device these numbers match, where
    /// burn's optimisers expect them; a gradient on another device would move the parameter
    /// there). The input's gradient is not formed, as burn skips it for an input that needs none.
    pub fn gradients(&self, activations: &MlpActivations, grad_output: Vec<f32>, grads: &mut GradientsParams) {
        let device = &Device::flex();
        let rows = activations.rows;
        let mut g = grad_output;
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let (d_in, d_out) = (layer.d_in, layer.d_out);
            assert_eq!(g.len(), rows * d_out, "HostMlp::gradients: output gradient width");
            let x = &activations.inputs[i];
            // dW = x^T g, with x^T read through x's strides as burn's transpose view does.
            let grad_weight = product(d_in, d_out, rows, x, 1, d_in as isize, &g, d_out as isize, 1);
            // db = the rows of g summed first to last.
            let grad_bias = row_passes::column_sums(&g, d_out);
            grads.register(layer.ids.0, Tensor::<2>::from_data(TensorData::new(grad_weight, [d_in, d_out]), device));
            grads.register(layer.ids.1, Tensor::<1>::from_data(TensorData::new(grad_bias, [d_out]), device));
            if i > 0 {
                // dx = g W^T, then through the ReLU that produced x (zero where x is not positive)
                // and the LayerNorm before it.
                let mut grad_x = product(rows, d_in, d_out, &g, d_out as isize, 1, &layer.weight, 1, d_out as isize);
                row_passes::relu_backward(&mut grad_x, x);
                g = match self.norms.get(i - 1) {
                    Some(norm) => norm.backward(&activations.norms[i - 1], grad_x, Some(grads)),
                    None => grad_x,
                };
            }
        }
    }

    /// The gradient of a loss at the network's input given its gradient at the output, for a
    /// frozen network (no parameter gradients): `g W^T` down the layers, through each ReLU and
    /// LayerNorm.
    pub fn input_gradient(&self, activations: &MlpActivations, grad_output: Vec<f32>) -> Vec<f32> {
        let rows = activations.rows;
        let mut g = grad_output;
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let (d_in, d_out) = (layer.d_in, layer.d_out);
            let mut grad_x = product(rows, d_in, d_out, &g, d_out as isize, 1, &layer.weight, 1, d_out as isize);
            if i > 0 {
                row_passes::relu_backward(&mut grad_x, &activations.inputs[i]);
                if let Some(norm) = self.norms.get(i - 1) {
                    grad_x = norm.backward(&activations.norms[i - 1], grad_x, None);
                }
            }
            g = grad_x;
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{standard_normal, worst_relative_error};
    use burn::module::{Module, ModuleMapper, Param};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Adds `0.3 n` to every parameter, so that the LayerNorms' gamma and beta are not 1 and 0.
    struct Jitter(ChaCha8Rng);

    impl ModuleMapper for Jitter {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let rng = &mut self.0;
            param.map(|value| {
                let (shape, device) = (value.shape(), value.device());
                let moved: Vec<f32> = value.into_data().iter::<f32>().map(|v| v + 0.3 * (rng.random::<f32>() * 2.0 - 1.0)).collect();
                Tensor::from_data(TensorData::new(moved, shape), &device).require_grad()
            })
        }
    }

    /// The host pass of a normed and a plain MLP against burn's autodiff on `sum(r * f(x))`:
    /// the output, every parameter's gradient (LayerNorm's gamma and beta included) and the
    /// input's gradient, to float rounding.
    #[test]
    fn host_gradients_match_autodiff_with_and_without_layer_norm() {
        let device = Device::flex().autodiff();
        let sizes = [7, 32, 24, 3];
        for normed in [true, false] {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let mlp = if normed { Mlp::with_layer_norm(&sizes, &mut rng, &device) } else { Mlp::new(&sizes, &mut rng, &device) };
            let mlp = mlp.map(&mut Jitter(ChaCha8Rng::seed_from_u64(6)));
            let rows = 19;
            let x = standard_normal(rows, sizes[0], &mut rng, &device).require_grad();
            let r = standard_normal(rows, sizes[3], &mut rng, &device);
            let output = mlp.forward(x.clone());
            let graph = (output.clone() * r.clone()).sum().backward();
            let input_grad = host_values(x.grad(&graph).unwrap());
            let autodiff = GradientsParams::from_grads(graph, &mlp);

            let net = HostMlp::of(&mlp);
            assert_eq!(net.norms.len(), if normed { 2 } else { 0 });
            let forward = net.forward(host_values(x.clone()), rows);
            let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| (a - b).abs() <= 2e-5 * (1.0 + b.abs()));
            assert!(close(forward.output(), &host_values(output)), "outputs (normed: {normed})");
            let mut written = GradientsParams::new();
            net.gradients(&forward, host_values(r.clone()), &mut written);
            let worst = worst_relative_error(&mlp, &autodiff, &written);
            assert!(worst < 2e-5, "largest relative gradient error {worst:.2e} (normed: {normed})");
            let written_input = net.input_gradient(&forward, host_values(r));
            assert!(close(&written_input, &input_grad), "input gradient (normed: {normed}): {written_input:?} against {input_grad:?}");
        }
    }

    /// Dropping the rows whose output gradient is zero ([`MlpActivations::retain_rows`]) leaves
    /// every parameter's gradient as it was, to float rounding (the products group their sums
    /// differently), with and without LayerNorm; and the kept rows are the right ones.
    #[test]
    fn retained_rows_give_the_whole_pass_gradients() {
        let device = Device::flex().autodiff();
        let sizes = [7, 32, 24, 1];
        let rows = 19;
        let dropped = |r: usize| [0, 3, 7, 8, 15].contains(&r);
        for normed in [true, false] {
            let mut rng = ChaCha8Rng::seed_from_u64(8);
            let mlp = if normed { Mlp::with_layer_norm(&sizes, &mut rng, &device) } else { Mlp::new(&sizes, &mut rng, &device) };
            let mlp = mlp.map(&mut Jitter(ChaCha8Rng::seed_from_u64(9)));
            let net = HostMlp::of(&mlp);
            let x = host_values(standard_normal(rows, sizes[0], &mut rng, &device));
            let r: Vec<f32> = (0..rows).map(|i| if dropped(i) { 0.0 } else { rng.random::<f32>() - 0.5 }).collect();
            let whole = net.forward(x.clone(), rows);
            let mut all_rows = GradientsParams::new();
            net.gradients(&whole, r.clone(), &mut all_rows);

            let mut kept = net.forward(x, rows);
            kept.retain_rows(|i| !dropped(i));
            let kept_output: Vec<f32> = (0..rows).filter(|&i| !dropped(i)).map(|i| whole.output()[i]).collect();
            assert_eq!(kept.output(), &kept_output[..], "the kept rows' outputs (normed: {normed})");
            let mut kept_rows = GradientsParams::new();
            net.gradients(&kept, r.iter().enumerate().filter(|(i, _)| !dropped(*i)).map(|(_, v)| *v).collect(), &mut kept_rows);
            let worst = worst_relative_error(&mlp, &all_rows, &kept_rows);
            assert!(worst < 1e-6, "largest relative gradient difference {worst:.2e} (normed: {normed})");
        }
    }
}
