//! Diagnostic (issue 25): the part of the critic's Q that is one direction in action space,
//! shared by every state. Within each state of the alignment set, the candidates' Q offsets from
//! their state's mean are fitted by `w . (a - mean a)` with one `w` for all states (pooled
//! least squares). Best-of-N by `Q - w . a` then keeps the critic's per-state ranking and drops
//! the lean that `critic_ranking.csv`'s `shift_t` measures, which on hopper-medium alone is
//! enough to halve the BDM's score. Everything here is offline: it reads only the alignment set.

use eda_align::AlignmentSet;

/// The critic's shared linear lean over a set's candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedLean {
    /// `w`, one weight per action coordinate (Q per unit of action).
    pub slope: Vec<f64>,
    /// Share of the within-state variance of Q that `w . (a - mean a)` explains.
    pub explained: f64,
}

impl SharedLean {
    /// `Q - w . a` for each of `q`'s candidates, `actions` row-major with `slope.len()` columns.
    pub fn remove(&self, q: &[f32], actions: &[f32]) -> Vec<f32> {
        q.iter().zip(actions.chunks_exact(self.slope.len())).map(|(q, x)| q - self.lean(x) as f32).collect()
    }

    fn lean(&self, x: &[f32]) -> f64 {
        self.slope.iter().zip(x).map(|(w, x)| w * f64::from(*x)).sum()
    }
}

/// Fits [`SharedLean`] on `set` by the normal equations of the pooled within-state regression;
/// an error when the candidates' offsets span fewer than |A| directions.
pub fn shared_lean(set: &AlignmentSet) -> Result<SharedLean, String> {
    let (k, a) = (set.k, set.action_dim);
    let mut gram = vec![0.0f64; a * a];
    let mut moment = vec![0.0f64; a];
    let mut offsets = Vec::with_capacity(set.values.len());
    for (q, x) in set.values.chunks_exact(k).zip(set.actions.chunks_exact(k * a)) {
        let q_mean = q.iter().map(|&v| f64::from(v)).sum::<f64>() / k as f64;
        let x_mean: Vec<f64> = (0..a).map(|d| (0..k).map(|i| f64::from(x[i * a + d])).sum::<f64>() / k as f64).collect();
        for i in 0..k {
            let e = f64::from(q[i]) - q_mean;
            let dx: Vec<f64> = (0..a).map(|d| f64::from(x[i * a + d]) - x_mean[d]).collect();
            for r in 0..a {
                moment[r] += dx[r] * e;
                for c in 0..a {
                    gram[r * a + c] += dx[r] * dx[c];
                }
            }
            offsets.push((e, dx));
        }
    }
    let slope = solve(gram, moment).ok_or("the candidates' action offsets are degenerate: the lean is not identified")?;
    let total: f64 = offsets.iter().map(|(e, _)| e * e).sum();
    let residual: f64 = offsets.iter().map(|(e, dx)| (e - slope.iter().zip(dx).map(|(w, d)| w * d).sum::<f64>()).powi(2)).sum();
    let explained = if total > 0.0 { 1.0 - residual / total } else { 0.0 };
    Ok(SharedLean { slope, explained })
}

/// Solves `m x = b` (`m` n x n, row-major) by Gaussian elimination with partial pivoting; None
/// when `m` is singular to working precision.
fn solve(mut m: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let scale = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| m[i * n + col].abs().total_cmp(&m[j * n + col].abs()))?;
        if m[pivot * n + col].abs() <= scale * 1e-12 {
            return None;
        }
        for c in 0..n {
            m.swap(col * n + c, pivot * n + c);
        }
        b.swap(col, pivot);
        for row in col + 1..n {
            let f = m[row * n + col] / m[col * n + col];
            for c in col..n {
                m[row * n + c] -= f * m[col * n + c];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let tail: f64 = (row + 1..n).map(|c| m[row * n + c] * x[c]).sum();
        x[row] = (b[row] - tail) / m[row * n + row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;
    use eda_models::standard_normal;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// A set of `m` states x `k` candidates with Gaussian actions and Q from `q(state, action)`.
    fn set(m: usize, k: usize, a: usize, q: impl Fn(usize, &[f32]) -> f32) -> AlignmentSet {
        let normal = standard_normal(m * k, a, &mut ChaCha8Rng::seed_from_u64(7), &Device::flex());
        let actions: Vec<f32> = normal.into_data().iter::<f32>().collect();
        let values = actions.chunks_exact(a).enumerate().map(|(i, x)| q(i / k, x)).collect();
        AlignmentSet { k, action_dim: a, state_dim: 0, states: Vec::new(), actions, values }
    }

    /// Q = a per-state level + w . a + a per-state term that w cannot explain: the fit finds
    /// w, whatever the levels, and the share it explains is the linear part's share.
    #[test]
    fn the_fit_recovers_a_shared_slope_and_its_share() {
        let w = [1.5, -0.5, 0.0];
        let lean = shared_lean(&set(400, 16, 3, |s, x| 100.0 * s as f32 + w.iter().zip(x).map(|(w, x)| *w as f32 * x).sum::<f32>())).unwrap();
        for (got, want) in lean.slope.iter().zip(w) {
            assert!((got - want).abs() < 1e-4, "{:?} against {w:?}", lean.slope);
        }
        assert!(lean.explained > 0.999_999, "{}", lean.explained);
        // Adding a per-state quadratic bump (the same variance as the lean along a_2): the slope
        // stays, and the share falls to about the lean's variance over the total.
        let lean = shared_lean(&set(400, 16, 3, |s, x| {
            let sign = if s % 2 == 0 { 1.0 } else { -1.0 };
            w.iter().zip(x).map(|(w, x)| *w as f32 * x).sum::<f32>() + sign * (x[2] * x[2] - 1.0) * 2.5f32.sqrt() / 2.0f32.sqrt()
        }))
        .unwrap();
        for (got, want) in lean.slope.iter().zip(w) {
            assert!((got - want).abs() < 0.05, "{:?} against {w:?}", lean.slope);
        }
        // Var(w . a) = 2.5 and Var(bump) = 2.5 x Var(a^2 - 1) / 2 = 2.5: half explained.
        assert!((lean.explained - 0.5).abs() < 0.05, "{}", lean.explained);
    }

    /// A Q unrelated to the actions' direction (a per-state bump, even in every coordinate)
    /// has no lean, and removing the lean leaves its ranking within each state unchanged.
    #[test]
    fn an_even_critic_has_no_lean_and_keeps_its_ranking() {
        let (k, a) = (16, 2);
        let set = set(2000, k, a, |s, x| s as f32 - x.iter().map(|x| x * x).sum::<f32>());
        let lean = shared_lean(&set).unwrap();
        // The estimate's standard error is sqrt(E[a^6] / (2000 x 15)) = 0.022 per coordinate.
        assert!(lean.slope.iter().all(|w| w.abs() < 0.1), "{:?}", lean.slope);
        assert!(lean.explained < 0.01, "{}", lean.explained);
        let exact = SharedLean { slope: vec![0.7, -0.2], explained: 0.0 };
        let shifted: Vec<f32> = set.values.iter().zip(set.actions.chunks_exact(a)).map(|(q, x)| q + 0.7 * x[0] - 0.2 * x[1]).collect();
        let restored = exact.remove(&shifted, &set.actions);
        for (r, q) in restored.iter().zip(&set.values) {
            assert!((r - q).abs() < 1e-3, "{r} against {q}");
        }
    }

    #[test]
    fn degenerate_offsets_are_refused() {
        // Every candidate of a state is the same action: no direction is identified.
        let set = AlignmentSet { k: 4, action_dim: 2, state_dim: 0, states: Vec::new(), actions: vec![0.3; 4 * 2 * 5], values: (0..20).map(|i| i as f32).collect() };
        assert!(shared_lean(&set).unwrap_err().contains("degenerate"));
    }
}
