//! Dropout masks drawn from the caller's RNG.
//!
//! The explicit action-gradient must see the same mask as the forward pass, so masks are
//! tensors made once per step (and deterministic for a seed), not a layer's hidden randomness.

use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

/// One inverted-dropout mask per block, each `[batch, width]` with entries `0` or `1/(1-p)`.
/// Returns `None` masks when `p == 0`.
pub fn dropout_masks(
    p: f64,
    batch: usize,
    width: usize,
    blocks: usize,
    rng: &mut impl Rng,
    device: &Device,
) -> Vec<Option<Tensor<2>>> {
    if p <= 0.0 {
        return vec![None; blocks];
    }
    let keep = (1.0 / (1.0 - p)) as f32;
    // Compare 24-bit uniforms against the threshold: exact enough and cheap.
    let threshold = (p * (1u32 << 24) as f64) as u32;
    (0..blocks)
        .map(|_| {
            let values: Vec<f32> =
                (0..batch * width).map(|_| if (rng.next_u32() >> 8) < threshold { 0.0 } else { keep }).collect();
            Some(Tensor::from_data(TensorData::new(values, [batch, width]), device))
        })
        .collect()
}
