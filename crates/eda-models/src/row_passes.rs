//! The element-wise passes of [`HostMlp`](crate::HostMlp) between its products: bias, LayerNorm
//! and ReLU forward, their backward passes, and the bias gradient (issue 26), shared with the
//! host BDM where its passes are the same (the bias gradient). Each pass is a
//! kernel run through [`wide`] (its AVX2 copy where the CPU has it), fused where two loops
//! walked the same row: the bias with the LayerNorm's mean, the ReLU with its output, the
//! LayerNorm's parameter gradients with its VJP.

use crate::wide_kernel::wide;

/// `sum_i f(a_i, b_i)` in eight interleaved partial sums, which the compiler keeps in one
/// vector register (a single running sum is a chain of dependent adds): the partial sums added
/// first to last, then the tail past the last full eight.
#[inline(always)]
fn lane_sum(a: &[f32], b: &[f32], f: impl Fn(f32, f32) -> f32) -> f32 {
    let mut lanes = [0.0f32; 8];
    let ((ca, ta), (cb, tb)) = (a.as_chunks::<8>(), b.as_chunks::<8>());
    let tail: f32 = ta.iter().zip(tb).map(|(x, y)| f(*x, *y)).sum();
    for (x, y) in ca.iter().zip(cb) {
        for i in 0..8 {
            lanes[i] += f(x[i], y[i]);
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// `row += bias`, returning the new row's sum in [`lane_sum`]'s order.
#[inline(always)]
fn add_and_sum(row: &mut [f32], bias: &[f32]) -> f32 {
    let (body, tail) = row.as_chunks_mut::<8>();
    let (body_bias, tail_bias) = bias.as_chunks::<8>();
    let tail: f32 = tail.iter_mut().zip(tail_bias).map(|(y, b)| {
        *y += b;
        *y
    }).sum();
    let mut lanes = [0.0f32; 8];
    for (y, b) in body.iter_mut().zip(body_bias) {
        for i in 0..8 {
            y[i] += b[i];
            lanes[i] += y[i];
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// `y = x + bias` per row of `y` (`[rows, bias.len()]`), then `max(y, 0)` when `relu`.
pub(crate) fn add_bias(y: &mut [f32], bias: &[f32], relu: bool) {
    wide(|| add_bias_kernel(y, bias, relu))
}

#[inline(always)]
fn add_bias_kernel(y: &mut [f32], bias: &[f32], relu: bool) {
    for row in y.chunks_exact_mut(bias.len()) {
        if relu {
            row.iter_mut().zip(bias).for_each(|(y, b)| *y = (*y + b).max(0.0));
        } else {
            row.iter_mut().zip(bias).for_each(|(y, b)| *y += b);
        }
    }
}

/// Per row of `z` (`[rows, gamma.len()]`): adds `bias`, normalises
/// (`xhat = (z - mean) / sqrt(var + epsilon)`) and writes `max(gamma xhat + beta, 0)` in place;
/// appends `xhat` to `normalised` and `1 / std` to `inv_std`.
pub(crate) fn bias_norm_relu(z: &mut [f32], bias: &[f32], gamma: &[f32], beta: &[f32], epsilon: f32, normalised: &mut Vec<f32>, inv_std: &mut Vec<f32>) {
    wide(|| bias_norm_relu_kernel(z, bias, gamma, beta, epsilon, normalised, inv_std))
}

#[inline(always)]
fn bias_norm_relu_kernel(z: &mut [f32], bias: &[f32], gamma: &[f32], beta: &[f32], epsilon: f32, normalised: &mut Vec<f32>, inv_std: &mut Vec<f32>) {
    let width = gamma.len();
    for row in z.chunks_exact_mut(width) {
        let mean = add_and_sum(row, bias) / width as f32;
        let var = lane_sum(row, row, |x, _| (x - mean) * (x - mean)) / width as f32;
        let inv = 1.0 / (var + epsilon).sqrt();
        let start = normalised.len();
        normalised.resize(start + width, 0.0);
        for (((y, h), g), b) in row.iter_mut().zip(&mut normalised[start..]).zip(gamma).zip(beta) {
            *h = (*y - mean) * inv;
            *y = (*h * g + b).max(0.0);
        }
        inv_std.push(inv);
    }
}

/// The LayerNorm's VJP in place, per row of `g` (`[rows, gamma.len()]`):
/// `inv_std (gh - mean(gh) - xhat mean(gh xhat))` with `gh = g gamma`. With `parameter_grads`,
/// first adds each row's `g xhat` and `g` to the gradients of `gamma` and `beta`.
pub(crate) fn norm_backward(g: &mut [f32], normalised: &[f32], inv_std: &[f32], gamma: &[f32], parameter_grads: Option<(&mut [f32], &mut [f32])>) {
    wide(|| norm_backward_kernel(g, normalised, inv_std, gamma, parameter_grads))
}

#[inline(always)]
fn norm_backward_kernel(g: &mut [f32], normalised: &[f32], inv_std: &[f32], gamma: &[f32], mut parameter_grads: Option<(&mut [f32], &mut [f32])>) {
    let width = gamma.len();
    for ((row, xhat), inv) in g.chunks_exact_mut(width).zip(normalised.chunks_exact(width)).zip(inv_std) {
        match &mut parameter_grads {
            Some((grad_gamma, grad_beta)) => {
                for ((((v, x), gm), gg), gb) in row.iter_mut().zip(xhat).zip(gamma).zip(grad_gamma.iter_mut()).zip(grad_beta.iter_mut()) {
                    *gg += *v * x;
                    *gb += *v;
                    *v *= gm;
                }
            }
            None => row.iter_mut().zip(gamma).for_each(|(v, gm)| *v *= gm),
        }
        let mean_gh = lane_sum(row, row, |v, _| v) / width as f32;
        let mean_ghx = lane_sum(row, xhat, |v, x| v * x) / width as f32;
        for (v, x) in row.iter_mut().zip(xhat) {
            *v = inv * (*v - mean_gh - x * mean_ghx);
        }
    }
}

/// Zeroes `grad` where the ReLU's output `x` is not positive.
pub(crate) fn relu_backward(grad: &mut [f32], x: &[f32]) {
    wide(|| relu_backward_kernel(grad, x))
}

#[inline(always)]
fn relu_backward_kernel(grad: &mut [f32], x: &[f32]) {
    for (g, &x) in grad.iter_mut().zip(x) {
        // A select, not a branch, so that it vectorises.
        *g = if x <= 0.0 { 0.0 } else { *g };
    }
}

/// The sum of the rows of `x` (`width` wide), first to last: a bias's gradient.
pub(crate) fn column_sums(x: &[f32], width: usize) -> Vec<f32> {
    wide(|| column_sums_kernel(x, width))
}

#[inline(always)]
fn column_sums_kernel(x: &[f32], width: usize) -> Vec<f32> {
    let mut sums = vec![0.0f32; width];
    for row in x.chunks_exact(width) {
        sums.iter_mut().zip(row).for_each(|(acc, v)| *acc += v);
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Each pass gives its kernel's numbers called directly (the baseline build) bit for bit,
    /// on rows 37 wide (four full lanes of eight and a tail) with negative entries for the
    /// ReLUs; on a CPU with AVX2 the pass runs the AVX2 copy, so this compares the two. (What
    /// the passes compute is tested through `HostMlp` against burn's autodiff.)
    #[test]
    fn each_pass_equals_its_baseline_kernel_bit_for_bit() {
        let (rows, width) = (5, 37);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut random = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random::<f32>() * 4.0 - 2.0).collect() };
        let (z, bias, gamma, beta, g) = (random(rows * width), random(width), random(width), random(width), random(rows * width));

        for relu in [false, true] {
            let (mut a, mut b) = (z.clone(), z.clone());
            add_bias_kernel(&mut a, &bias, relu);
            add_bias(&mut b, &bias, relu);
            assert_eq!(bits(&a), bits(&b), "add_bias (relu {relu})");
        }

        let run_norm = |pass: bool| {
            let (mut y, mut normalised, mut inv_std) = (z.clone(), Vec::new(), Vec::new());
            match pass {
                true => bias_norm_relu(&mut y, &bias, &gamma, &beta, 1e-5, &mut normalised, &mut inv_std),
                false => bias_norm_relu_kernel(&mut y, &bias, &gamma, &beta, 1e-5, &mut normalised, &mut inv_std),
            }
            (y, normalised, inv_std)
        };
        let ((y, normalised, inv_std), pass) = (run_norm(false), run_norm(true));
        assert_eq!((bits(&y), bits(&normalised), bits(&inv_std)), (bits(&pass.0), bits(&pass.1), bits(&pass.2)), "bias_norm_relu");
        assert!(y.iter().any(|v| *v == 0.0) && y.iter().any(|v| *v > 0.0), "the ReLU clipped some entries and kept others");

        for with_grads in [false, true] {
            let run_backward = |pass: bool| {
                let (mut grad, mut grad_gamma, mut grad_beta) = (g.clone(), vec![0.0f32; width], vec![0.0f32; width]);
                let parameter_grads = with_grads.then_some((&mut grad_gamma[..], &mut grad_beta[..]));
                match pass {
                    true => norm_backward(&mut grad, &normalised, &inv_std, &gamma, parameter_grads),
                    false => norm_backward_kernel(&mut grad, &normalised, &inv_std, &gamma, parameter_grads),
                }
                [bits(&grad), bits(&grad_gamma), bits(&grad_beta)]
            };
            assert_eq!(run_backward(false), run_backward(true), "norm_backward (parameter gradients {with_grads})");
        }

        let (mut a, mut b) = (g.clone(), g.clone());
        relu_backward_kernel(&mut a, &y);
        relu_backward(&mut b, &y);
        assert_eq!(bits(&a), bits(&b), "relu_backward");
        assert_eq!(bits(&column_sums_kernel(&g, width)), bits(&column_sums(&g, width)), "column_sums");
    }
}
