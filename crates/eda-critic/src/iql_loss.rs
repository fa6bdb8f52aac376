//! The two IQL losses, each a direct transcription of its METHOD.md equation.

use burn::tensor::Tensor;

/// (M5) `L_V = E |tau - 1(u < 0)| u^2` with `u = min(Q1_target, Q2_target)(s, a) - V(s)`:
/// asymmetric least squares, whose minimiser over V is the tau-expectile of the target.
pub fn expectile_loss(u: Tensor<1>, tau: f64) -> Tensor<1> {
    let below = u.clone().lower_elem(0.0).float();
    let weight = (below - tau).abs();
    (weight * u.square()).mean()
}

/// (M6) `L_Q = mean over both Q of E (Q(s, a) - y)^2` with `y = r + gamma (1 - d) V(s')` given
/// (and detached) by the caller.
pub fn td_loss(q1: Tensor<1>, q2: Tensor<1>, y: Tensor<1>) -> Tensor<1> {
    ((q1 - y.clone()).square().mean() + (q2 - y).square().mean()) * 0.5
}

/// The gradient of (M5) with respect to `u`, as burn's autodiff forms it from
/// [`expectile_loss`]: `2 u |tau - 1(u < 0)| / B`, rounded in the same order (the mean's
/// `1 / B` times the weight, times `u`, doubled by the square's two branches).
pub fn expectile_loss_gradient(u: &[f32], tau: f64) -> Vec<f32> {
    let per_row = (1.0 / u.len() as f64) as f32;
    let tau = tau as f32;
    u.iter()
        .map(|&u| {
            let below = if u < 0.0 { 1.0f32 } else { 0.0 };
            let weight = (below - tau).abs();
            let g = (per_row * weight) * u;
            g + g
        })
        .collect()
}

/// The gradient of (M6) with respect to one network's `q`, as burn's autodiff forms it from
/// [`td_loss`]: `(q - y) / B`, rounded in the same order (the mean's `1 / B` times the outer
/// `0.5`, times `q - y`, doubled by the square's two branches).
pub fn td_loss_gradient(q: &[f32], y: &[f32]) -> Vec<f32> {
    let per_row = (1.0 / q.len() as f64) as f32 * 0.5;
    q.iter()
        .zip(y)
        .map(|(&q, &y)| {
            let g = per_row * (q - y);
            g + g
        })
        .collect()
}
