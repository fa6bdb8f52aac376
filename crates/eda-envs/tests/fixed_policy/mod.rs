//! The fixed deterministic policy the environment tests act with.

/// `a = 0.8 tanh(W s + b)`, row by row, with a W that makes the hopper fall at different times
/// for different reset noise.
pub fn act_row(s: &[f32], action_dim: usize) -> Vec<f32> {
    (0..action_dim)
        .map(|j| {
            let z: f32 = s.iter().enumerate().map(|(i, x)| x * ((i * 7 + j * 3) % 5) as f32 * 0.3 - x * 0.2).sum::<f32>() + 0.1 * j as f32;
            0.8 * z.tanh()
        })
        .collect()
}
