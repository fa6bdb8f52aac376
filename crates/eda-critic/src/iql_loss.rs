//! The two IQL losses, each a direct transcription of its METHOD.md equation, and CQL's
//! conservative penalty that can be added to the second.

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

/// CQL(H)'s penalty on one Q network (Kumar et al. 2020, eq. 4; not in METHOD.md):
/// `E_s [log (1/N) sum_j exp Q(s, a_j) - Q(s, a)]`, with `q_uniform` `[B, N]` the network's Q at
/// N actions drawn uniformly from the action box and `q_data` `[B]` its Q at the dataset's
/// actions. Minimising it lowers Q where the data has no actions and raises it where it has.
///
/// With a `margin` m each state's term becomes the hinge `max(0, log-mean-exp - Q(s, a) + m)`:
/// a state stops being pushed once Q at the data's action is m above the uniform actions'
/// log-mean-exp. Without it nothing bounds how far Q falls off the data.
pub fn conservative_penalty(q_uniform: Tensor<2>, q_data: Tensor<1>, margin: Option<f64>) -> Tensor<1> {
    let n = q_uniform.dims()[1];
    let peak = q_uniform.clone().max_dim(1).detach();
    let log_mean_exp = ((q_uniform - peak.clone()).exp().sum_dim(1).log() + peak).squeeze_dim(1) - (n as f64).ln();
    let excess = log_mean_exp - q_data;
    match margin {
        None => excess.mean(),
        Some(m) => {
            let excess = excess + m;
            let active = excess.clone().greater_elem(0.0).float();
            (excess * active).mean()
        }
    }
}

/// The gradient of [`conservative_penalty`]: with respect to `q_uniform[b, j]` (row-major
/// `[B, N]`) the softmax of the row over `B`, and with respect to `q_data[b]` `-1 / B` (the
/// second vector); both zero on the rows whose hinge is inactive when there is a margin.
pub fn conservative_penalty_gradient(q_uniform: &[f32], q_data: &[f32], n: usize, margin: Option<f64>) -> (Vec<f32>, Vec<f32>) {
    let per_row = 1.0 / (q_uniform.len() / n) as f32;
    let mut grad = Vec::with_capacity(q_uniform.len());
    let mut grad_data = Vec::with_capacity(q_data.len());
    for (row, &d) in q_uniform.chunks_exact(n).zip(q_data) {
        let peak = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let exps: Vec<f32> = row.iter().map(|q| (q - peak).exp()).collect();
        let total: f32 = exps.iter().sum();
        let active = match margin {
            None => true,
            // Rounded in the order of the tensor version's, so both decide a row on its kink alike.
            Some(m) => (total.ln() + peak) - (n as f64).ln() as f32 - d + m as f32 > 0.0,
        };
        let scale = if active { per_row } else { 0.0 };
        grad.extend(exps.iter().map(|e| e / total * scale));
        grad_data.push(-scale);
    }
    (grad, grad_data)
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

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};

    /// The penalty's gradient against central finite differences of the penalty itself, and
    /// its value against the formula written out in f64 (one row with a large Q, where a
    /// log-sum-exp without its shift would overflow); without a margin, and with one that
    /// leaves the third row's hinge inactive (its log-mean-exp is 0.94 below its data's Q).
    #[test]
    fn the_conservative_penalty_and_its_gradient_match_finite_differences() {
        let (b, n) = (3, 4);
        let q_uniform: Vec<f32> = vec![0.3, -1.2, 2.0, 0.7, 90.0, 88.5, 91.0, 60.0, -0.4, -0.4, 0.1, -2.0];
        let device = Device::flex();
        for (q_data, margin) in [(vec![0.5f32, 89.0, -1.0], None), (vec![0.5f32, 89.0, 0.5], Some(0.5))] {
            let penalty = |qu: &[f32], qd: &[f32]| {
                let qu = Tensor::<2>::from_data(TensorData::new(qu.to_vec(), [b, n]), &device);
                let qd = Tensor::<1>::from_data(TensorData::new(qd.to_vec(), [b]), &device);
                conservative_penalty(qu, qd, margin).into_scalar::<f64>()
            };
            let exact: f64 = q_uniform.chunks(n).zip(&q_data).map(|(row, &d)| {
                let peak = row.iter().map(|&q| q as f64).fold(f64::MIN, f64::max);
                let excess = peak + (row.iter().map(|&q| (q as f64 - peak).exp()).sum::<f64>() / n as f64).ln() - d as f64;
                margin.map_or(excess, |m| (excess + m).max(0.0))
            }).sum::<f64>() / b as f64;
            assert!((penalty(&q_uniform, &q_data) - exact).abs() < 1e-4, "{} against {exact} (margin {margin:?})", penalty(&q_uniform, &q_data));
            let (grad, grad_data) = conservative_penalty_gradient(&q_uniform, &q_data, n, margin);
            let h = 1e-2f32;
            for i in 0..q_uniform.len() {
                let (mut up, mut down) = (q_uniform.clone(), q_uniform.clone());
                up[i] += h;
                down[i] -= h;
                let numeric = (penalty(&up, &q_data) - penalty(&down, &q_data)) / (2.0 * h as f64);
                assert!((numeric - grad[i] as f64).abs() < 2e-3, "d/dq_uniform[{i}]: {numeric} against {} (margin {margin:?})", grad[i]);
            }
            for i in 0..b {
                let (mut up, mut down) = (q_data.clone(), q_data.clone());
                up[i] += h;
                down[i] -= h;
                let numeric = (penalty(&q_uniform, &up) - penalty(&q_uniform, &down)) / (2.0 * h as f64);
                assert!((numeric - grad_data[i] as f64).abs() < 2e-3, "d/dq_data[{i}]: {numeric} against {} (margin {margin:?})", grad_data[i]);
            }
            // The hinge is off on the third row only.
            assert_eq!(grad_data.iter().filter(|&&g| g == 0.0).count(), if margin.is_some() { 1 } else { 0 });
        }
    }
}
