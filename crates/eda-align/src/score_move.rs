//! How far an aligned policy's score field lies from the behavior model's, per diffusion-time
//! bin, next to how far the tilt (M1) asks it to move.
//!
//! On the alignment set's candidates noised at time `t`, the move is `eps_pi - eps_mu` (M3).
//! The tilt's own move follows from (M1) with temperature `beta / alpha`: the tilted marginal
//! is `mu_t h`, `h(a_t) = E[exp(alpha Q / beta) | a_t]`, so `eps` must change by
//! `-sigma_t grad log h = -(alpha_t / sigma_t) (E_tilt[a | a_t] - E_mu[a | a_t])`. Both
//! posteriors are taken over an empirical behavior distribution: a state's K candidates, or
//! for a state-free (toy) set the pooled candidates. With K candidates this is exactly the
//! target (M7) fits; at small `t` it is near zero (the posterior collapses onto the candidate
//! that was noised), where the true tilt is `sigma_t grad (alpha Q / beta)`, small as well.

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::gather_rows;
use eda_models::{standard_normal, Bdm, NoisedBatch, T_MIN};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::alignment_set::AlignmentSet;
use crate::AlignError;

/// The pooled reference distribution of a state-free set is capped at this many candidates.
const MAX_POOL: usize = 2048;

/// One time bin of [`score_move`]: root mean squares over noised candidates of `|eps|`-sized
/// vectors (the norm over action dimensions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoreMoveBin {
    /// The bin's lower time.
    pub t_low: f64,
    /// The bin's upper time.
    pub t_high: f64,
    /// `|eps_pi - eps_mu|`: how far the policy moved the field.
    pub moved: f64,
    /// `|sigma_t grad log h|`: how far the tilt asks it to move.
    pub target: f64,
    /// `|eps_pi - eps_mu - target|`: what is left; equal to `target` for the unmoved model,
    /// below it when the move goes toward the tilt.
    pub error: f64,
    /// `E <move, target> / (moved target)`: 1 when the move points along the tilt, 0 when it
    /// is unrelated to it (NaN when either is zero).
    pub cosine: f64,
}

/// The score move of `policy` from `behavior` on `states` rows of `set` (evenly spaced), in
/// `bins` equal bins of `(T_MIN, 1]`, for the tilt `exp(alpha Q / beta)`.
#[allow(clippy::too_many_arguments)]
pub fn score_move(
    policy: &Bdm,
    behavior: &Bdm,
    set: &AlignmentSet,
    alpha: f64,
    beta: f64,
    bins: usize,
    states: usize,
    seed: u64,
    device: &Device,
) -> Result<Vec<ScoreMoveBin>, AlignError> {
    set.validate()?;
    if bins == 0 || states == 0 || !(beta > 0.0) || !alpha.is_finite() {
        return Err(AlignError::Invalid { what: format!("score_move needs bins > 0, states > 0, beta > 0 (got {bins}, {states}, {beta})") });
    }
    let (k, a) = (set.k, set.action_dim);
    let rows = set.spread_states(states);
    let schedule = behavior.config().schedule;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions = gather_rows(&set.actions, k * a, &rows);
    let values = gather_rows(&set.values, k, &rows);
    let state_rows = (set.state_dim > 0).then(|| {
        let s = set.state_dim;
        rows.iter().flat_map(|&r| std::iter::repeat_n(&set.states[r * s..(r + 1) * s], k).flatten().copied()).collect::<Vec<f32>>()
    });
    // A state-free set is one distribution: every noised candidate's posterior is over the pool.
    let pool: Option<(Vec<f32>, Vec<f32>)> = (set.state_dim == 0).then(|| {
        let m = set.actions.len() / a;
        let take: Vec<usize> = (0..m.min(MAX_POOL)).map(|i| i * m / m.min(MAX_POOL)).collect();
        (gather_rows(&set.actions, a, &take), gather_rows(&set.values, 1, &take))
    });
    let b = rows.len();
    let mut out = Vec::with_capacity(bins);
    for bin in 0..bins {
        let width = (1.0 - T_MIN) / bins as f64;
        let (t_low, t_high) = (T_MIN + bin as f64 * width, T_MIN + (bin + 1) as f64 * width);
        let times: Vec<f64> = (0..b).flat_map(|_| std::iter::repeat_n(rng.random_range(t_low..t_high), k)).collect();
        let eps = standard_normal(b * k, a, &mut rng, device);
        let clean = Tensor::<2>::from_data(TensorData::new(actions.clone(), [b * k, a]), device);
        let states = state_rows.as_ref().map(|s| Tensor::<2>::from_data(TensorData::new(s.clone(), [b * k, set.state_dim]), device));
        let batch = NoisedBatch::with_times(clean, states, &times, eps, &schedule);
        let noise = |model: &Bdm| model.noise(batch.noised.clone(), batch.states.clone(), batch.t.clone(), batch.sigma.clone(), &[]);
        let moved: Vec<f32> = (noise(policy) - noise(behavior)).into_data().try_into_vec::<f32>().map_err(|e| AlignError::Invalid { what: format!("{e:?}") })?;
        let noised: Vec<f32> = batch.noised.into_data().try_into_vec::<f32>().map_err(|e| AlignError::Invalid { what: format!("{e:?}") })?;
        let (mut moved_sq, mut target_sq, mut error_sq, mut dot) = (0.0, 0.0, 0.0, 0.0);
        for row in 0..b * k {
            let t = times[row];
            let (alpha_t, sigma_t) = (schedule.alpha(t), schedule.sigma(t));
            let (reference, q) = match &pool {
                Some((pa, pq)) => (&pa[..], &pq[..]),
                None => {
                    let state = row / k;
                    (&actions[state * k * a..(state + 1) * k * a], &values[state * k..(state + 1) * k])
                }
            };
            let x = &noised[row * a..(row + 1) * a];
            let target = tilt_noise_change(x, reference, q, a, alpha_t, sigma_t, alpha / beta);
            let m = &moved[row * a..(row + 1) * a];
            for d in 0..a {
                let md = m[d] as f64;
                moved_sq += md * md;
                target_sq += target[d] * target[d];
                error_sq += (md - target[d]).powi(2);
                dot += md * target[d];
            }
        }
        let rows_f = (b * k) as f64;
        let cosine = dot / (moved_sq * target_sq).sqrt();
        out.push(ScoreMoveBin { t_low, t_high, moved: (moved_sq / rows_f).sqrt(), target: (target_sq / rows_f).sqrt(), error: (error_sq / rows_f).sqrt(), cosine });
    }
    Ok(out)
}

/// `-(alpha_t / sigma_t) (E_tilt[a | x] - E_mu[a | x])` over the empirical distribution
/// `reference` (rows of `a`), tilted by `exp(scale q)`.
fn tilt_noise_change(x: &[f32], reference: &[f32], q: &[f32], a: usize, alpha_t: f64, sigma_t: f64, scale: f64) -> Vec<f64> {
    let log_w: Vec<f64> = reference
        .chunks_exact(a)
        .map(|r| -r.iter().zip(x).map(|(&rj, &xj)| (xj as f64 - alpha_t * rj as f64).powi(2)).sum::<f64>() / (2.0 * sigma_t * sigma_t))
        .collect();
    let posterior_mean = |tilt: f64| {
        let logits: Vec<f64> = log_w.iter().zip(q).map(|(lw, &qj)| lw + tilt * qj as f64).collect();
        let max = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = logits.iter().map(|l| (l - max).exp()).collect();
        let total: f64 = w.iter().sum();
        let mut mean = vec![0.0; a];
        for (wj, r) in w.iter().zip(reference.chunks_exact(a)) {
            for d in 0..a {
                mean[d] += wj / total * r[d] as f64;
            }
        }
        mean
    };
    let (tilted, plain) = (posterior_mean(scale), posterior_mean(0.0));
    tilted.iter().zip(&plain).map(|(t, p)| -(alpha_t / sigma_t) * (t - p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two reference points at -1 and +1 with q = 0 and 1: at time t, for x = 0, the plain
    /// posterior is even (mean 0), the tilted one puts exp(scale) / (1 + exp(scale)) on +1.
    #[test]
    fn tilt_noise_change_matches_two_point_closed_form() {
        let (alpha_t, sigma_t, scale) = (0.8, 0.6, 2.0);
        let change = tilt_noise_change(&[0.0], &[-1.0, 1.0], &[0.0, 1.0], 1, alpha_t, sigma_t, scale);
        let p = (scale as f64).exp() / (1.0 + (scale as f64).exp());
        let tilted_mean = p - (1.0 - p);
        assert!((change[0] - (-(alpha_t / sigma_t) * tilted_mean)).abs() < 1e-12, "{change:?}");
        // Without a tilt nothing moves.
        assert_eq!(tilt_noise_change(&[0.3], &[-1.0, 1.0], &[0.0, 1.0], 1, alpha_t, sigma_t, 0.0), vec![0.0]);
    }

    /// mu = N(0, 1) tilted by exp(c a) is N(c, 1); under the VP noise its marginal at t is
    /// N(alpha_t c, 1) against mu_t = N(0, 1), so eps changes by -sigma_t alpha_t c everywhere.
    /// The empirical posterior over 8000 draws of mu must find that at any x.
    #[test]
    fn tilt_noise_change_matches_gaussian_shift() {
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let reference: Vec<f32> = (0..8000).map(|_| StandardNormal.sample(&mut rng)).collect();
        let c = 0.5;
        let q: Vec<f32> = reference.clone();
        for (alpha_t, x) in [(0.9f64, -0.7f32), (0.6, 0.2), (0.3, 1.1)] {
            let sigma_t = (1.0 - alpha_t * alpha_t).sqrt();
            let change = tilt_noise_change(&[x], &reference, &q, 1, alpha_t, sigma_t, c);
            let exact = -sigma_t * alpha_t * c;
            assert!((change[0] - exact).abs() < 0.03, "alpha_t {alpha_t}, x {x}: {} against {exact}", change[0]);
        }
    }
}
