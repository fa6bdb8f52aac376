//! Clipping actions to a per-dimension box `[low, high]`.

use burn::tensor::Tensor;

/// Clips each column `j` of `x` to `[low[j], high[j]]`.
pub fn clip_to_box(x: Tensor<2>, low: &[f32], high: &[f32]) -> Tensor<2> {
    let device = x.device();
    let shape = x.dims();
    let bound = |b: &[f32]| Tensor::<1>::from_floats(b, &device).reshape([1, b.len()]).expand(shape);
    x.max_pair(bound(low)).min_pair(bound(high))
}
