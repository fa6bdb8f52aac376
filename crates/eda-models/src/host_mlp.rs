//! An [`Mlp`]'s weights on the host, with a forward pass that keeps its activations and the
//! parameter gradients of a loss whose output gradient is given: backpropagation without an
//! autodiff graph, for training loops of plain MLPs (the IQL critic; issue 26).
//!
//! The numbers are burn's autodiff's on the Flex backend bit for bit: every product is the
//! `gemm` call burn-flex makes for the same matmul (shapes, strides, threads), the bias is added
//! after the product, and a bias gradient sums its rows first to last as burn-flex's `sum_dim`
//! does (tested against an IQL step in eda-critic). What is saved is the graph: no tensor per
//! op, no allocation per op, and no copy of each product's output.

use burn::module::ParamId;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};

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

/// The weights of a ReLU [`Mlp`] (`Dense -> ReLU -> ... -> Dense`), copied to the host.
pub struct HostMlp {
    layers: Vec<HostLayer>,
}

/// What [`HostMlp::forward`] keeps for [`HostMlp::gradients`]: each layer's input, row-major.
pub struct MlpActivations {
    rows: usize,
    inputs: Vec<Vec<f32>>,
    output: Vec<f32>,
}

impl MlpActivations {
    /// The network's output, `[rows, d_out]` row-major.
    pub fn output(&self) -> &[f32] {
        &self.output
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

impl HostMlp {
    /// A copy of `mlp`'s current weights. The host pass has no LayerNorm, so a normed MLP
    /// (`Mlp::with_layer_norm`) must take burn's path instead.
    pub fn of(mlp: &Mlp) -> Self {
        assert!(!mlp.has_layer_norm(), "HostMlp has no LayerNorm: use burn's forward pass for a normed Mlp");
        Self { layers: mlp.layers().iter().map(HostLayer::of).collect() }
    }

    /// The forward pass on `rows` inputs (`x` row-major `[rows, d_in]`), keeping what the
    /// gradients need.
    pub fn forward(&self, x: Vec<f32>, rows: usize) -> MlpActivations {
        let last = self.layers.len() - 1;
        let mut inputs = Vec::with_capacity(self.layers.len());
        let mut h = x;
        for (i, layer) in self.layers.iter().enumerate() {
            assert_eq!(h.len(), rows * layer.d_in, "HostMlp::forward: input width");
            let mut y = product(rows, layer.d_out, layer.d_in, &h, layer.d_in as isize, 1, &layer.weight, layer.d_out as isize, 1);
            for row in y.chunks_exact_mut(layer.d_out) {
                for (y, b) in row.iter_mut().zip(&layer.bias) {
                    *y += b;
                }
            }
            if i < last {
                y.iter_mut().for_each(|y| *y = y.max(0.0));
            }
            inputs.push(std::mem::replace(&mut h, y));
        }
        MlpActivations { rows, inputs, output: h }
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
            let mut grad_bias = vec![0.0f32; d_out];
            for row in g.chunks_exact(d_out) {
                for (acc, v) in grad_bias.iter_mut().zip(row) {
                    *acc += v;
                }
            }
            grads.register(layer.ids.0, Tensor::<2>::from_data(TensorData::new(grad_weight, [d_in, d_out]), device));
            grads.register(layer.ids.1, Tensor::<1>::from_data(TensorData::new(grad_bias, [d_out]), device));
            if i > 0 {
                // dx = g W^T, then through the ReLU that produced x (zero where x is not positive).
                let mut grad_x = product(rows, d_in, d_out, &g, d_out as isize, 1, &layer.weight, 1, d_out as isize);
                for (gx, &x) in grad_x.iter_mut().zip(x) {
                    // A select, not a branch, so that it vectorises.
                    *gx = if x <= 0.0 { 0.0 } else { *gx };
                }
                g = grad_x;
            }
        }
    }

    /// The gradient of a loss at the network's input given its gradient at the output, for a
    /// frozen network (no parameter gradients): `g W^T` down the layers, through each ReLU.
    pub fn input_gradient(&self, activations: &MlpActivations, grad_output: Vec<f32>) -> Vec<f32> {
        let rows = activations.rows;
        let mut g = grad_output;
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let (d_in, d_out) = (layer.d_in, layer.d_out);
            let mut grad_x = product(rows, d_in, d_out, &g, d_out as isize, 1, &layer.weight, 1, d_out as isize);
            if i > 0 {
                for (gx, &x) in grad_x.iter_mut().zip(&activations.inputs[i]) {
                    *gx = if x <= 0.0 { 0.0 } else { *gx };
                }
            }
            g = grad_x;
        }
        g
    }
}
