//! Keeping actions inside a per-dimension box `[low, high]`: clipping samples, squashing means.

use burn::tensor::Tensor;

/// Whether `(low, high)` is a box for `action_dim` actions: that many bounds, each `low < high`
/// (false for NaN bounds).
pub fn is_action_box(low: &[f32], high: &[f32], action_dim: usize) -> bool {
    low.len() == action_dim && high.len() == action_dim && low.iter().zip(high).all(|(l, h)| l < h)
}

/// Clips each column `j` of `x` to `[low[j], high[j]]`.
pub fn clip_to_box(x: Tensor<2>, low: &[f32], high: &[f32]) -> Tensor<2> {
    let device = x.device();
    let shape = x.dims();
    let bound = |b: &[f32]| Tensor::<1>::from_floats(b, &device).reshape([1, b.len()]).expand(shape);
    x.max_pair(bound(low)).min_pair(bound(high))
}

/// [`squash_to_box`] on the host, one value at a time, with its derivative: for the policies'
/// hand-written gradient passes.
pub struct BoxSquash {
    center: Vec<f32>,
    half: Vec<f32>,
}

impl BoxSquash {
    /// The squash into `[low, high]` (one bound per action dimension).
    pub fn new(low: &[f32], high: &[f32]) -> Self {
        Self { center: low.iter().zip(high).map(|(l, h)| 0.5 * (l + h)).collect(), half: low.iter().zip(high).map(|(l, h)| 0.5 * (h - l)).collect() }
    }

    /// `(tanh(raw) half_j + center_j, its derivative in raw)` in action dimension `j`.
    pub fn at(&self, j: usize, raw: f32) -> (f32, f32) {
        let t = raw.tanh();
        (t * self.half[j] + self.center[j], self.half[j] * (1.0 - t * t))
    }
}

/// Maps each column `j` of unbounded `raw` into `(low[j], high[j])` with a scaled tanh.
pub fn squash_to_box(raw: Tensor<2>, low: &[f32], high: &[f32]) -> Tensor<2> {
    let device = raw.device();
    let n = low.len();
    let row = |v: &[f32]| Tensor::<1>::from_floats(v, &device).reshape([1, n]);
    let BoxSquash { center, half } = BoxSquash::new(low, high);
    raw.tanh() * row(&half) + row(&center)
}
