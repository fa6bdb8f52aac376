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
