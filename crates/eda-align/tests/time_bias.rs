//! The t > 0 side of (M7)'s theory, in closed form. For K -> infinity the optimum of (M7) at a
//! noise level is `beta (f_pi - f_mu)(x) = log E_mu[exp(alpha e(a)) | x] + c`, while the
//! diffused target `pi ∝ mu exp(alpha e / beta)` has `log(pi_t / mu_t)(x) = log E_mu[exp(alpha e
//! / beta) | x] + c` (METHOD.md: the two agree at t = 0 for any beta, at t > 0 only for beta = 1).
//! Wherever the posterior of a noisy action straddles a change of energy, the first is
//! `(1/beta) log` of a mean and the second `log` of a mean of powers: for beta < 1 the optimum's
//! tilt keeps its slope deep inside the rewarded region, where the target's has flattened.
//!
//! A 1D problem where everything is exact: mu = N(0, 1), e(a) = 1[a > 0], actions noised as
//! x = a + s eps (the variance-exploding view of a_t = alpha_t a + sigma_t eps, x = a_t /
//! alpha_t, s = sigma_t / alpha_t), so the posterior of a given x is N(x / (1 + s^2), s^2 / (1 +
//! s^2)) and q = P(a > 0 | x) = Phi(x / (s sqrt(1 + s^2))). Exact samples of the target, noised to
//! s = 50, are carried to s = 0.001 by the probability-flow ODE with the score `-x / (1 + s^2)`
//! plus the gradient of a tilt, and their histogram is compared with the target's.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// erfc with fractional error below 1.2e-7 (Chebyshev fit, Numerical Recipes' erfcc).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96 + t * (0.096_784_18 + t * (-0.186_288_06 + t * (0.278_868_07 + t * (-1.135_203_98 + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// d/dx of the K -> infinity optimum of (M7), `(1/beta) log E[exp(alpha e) | x]`, at level s.
fn m7_optimum_tilt_gradient(x: f64, s: f64, alpha: f64, beta: f64) -> f64 {
    let r = s * (1.0 + s * s).sqrt();
    let (q, dq) = (normal_cdf(x / r), normal_pdf(x / r) / r);
    let w = alpha.exp();
    (w - 1.0) * dq / (beta * (1.0 - q + q * w))
}

/// Samples of the target mu exp(alpha e / beta): a half-normal on each side, weighted.
fn target_samples(n: usize, alpha: f64, beta: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let w = (alpha / beta).exp();
    (0..n)
        .map(|_| {
            let magnitude = standard_normal(rng).abs();
            if rng.random::<f64>() < 1.0 / (1.0 + w) { -magnitude } else { magnitude }
        })
        .collect()
}

fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.random::<f64>().max(f64::MIN_POSITIVE), rng.random());
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Carries `start` (samples at s_max) down to s_min with Heun steps on a log-spaced grid of s,
/// following dx/ds = -s * score(x, s) with the tilt gradient `tilt`.
fn probability_flow(start: &[f64], s_max: f64, s_min: f64, steps: usize, tilt: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let velocity = |x: f64, s: f64| -s * (-x / (1.0 + s * s) + tilt(x, s));
    let grid: Vec<f64> = (0..=steps).map(|i| (s_max.ln() + (s_min.ln() - s_max.ln()) * i as f64 / steps as f64).exp()).collect();
    start
        .iter()
        .map(|&x0| {
            grid.windows(2).fold(x0, |x, pair| {
                let (s0, s1) = (pair[0], pair[1]);
                let k1 = velocity(x, s0);
                let k2 = velocity(x + (s1 - s0) * k1, s1);
                x + (s1 - s0) * 0.5 * (k1 + k2)
            })
        })
        .collect()
}

/// TV between two samples over 0.1-wide bins of [-4, 4] (outside counts as one bin each side).
fn total_variation(a: &[f64], b: &[f64]) -> f64 {
    let histogram = |xs: &[f64]| {
        let mut h = vec![0.0; 82];
        for &x in xs {
            h[(((x + 4.0) / 0.1).floor() + 1.0).clamp(0.0, 81.0) as usize] += 1.0 / xs.len() as f64;
        }
        h
    };
    histogram(a).iter().zip(histogram(b)).map(|(p, q)| (p - q).abs()).sum::<f64>() / 2.0
}

fn median(xs: &[f64]) -> f64 {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// (M7) at (alpha 1, beta) transports to its target only when beta = 1; at (alpha / beta, 1),
/// which has the same target, it does at every beta. The diffused target's own score (the
/// tilt at (alpha / beta, 1), checked by the ODE reproducing the exact target) is the reference.
#[test]
fn m7_optimum_matches_the_diffused_target_only_at_beta_one() {
    let (n, s_max, s_min, steps) = (6_000, 50.0, 1e-3, 400);
    println!("beta | target median | (M7) at (1, beta): TV, median | (M7) at (1/beta, 1): TV, median");
    for (beta, min_tv) in [(0.1, 0.5), (0.3, 0.1), (1.0, 0.0)] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let target = target_samples(n, 1.0, beta, &mut rng);
        let start: Vec<f64> = target.iter().map(|a| a + s_max * standard_normal(&mut rng)).collect();
        let fresh = target_samples(n, 1.0, beta, &mut rng);
        let as_written = probability_flow(&start, s_max, s_min, steps, |x, s| m7_optimum_tilt_gradient(x, s, 1.0, beta));
        let rescaled = probability_flow(&start, s_max, s_min, steps, |x, s| m7_optimum_tilt_gradient(x, s, 1.0 / beta, 1.0));
        let (tv_written, tv_rescaled, floor) = (total_variation(&as_written, &target), total_variation(&rescaled, &target), total_variation(&fresh, &target));
        println!(
            "{beta:.1} | {:.3} | {tv_written:.3}, {:.3} | {tv_rescaled:.3}, {:.3} | floor {floor:.3}",
            median(&target),
            median(&as_written),
            median(&rescaled)
        );
        // The diffused target's score carries its samples back to it: TV near two draws' TV.
        assert!(tv_rescaled < floor + 0.02, "beta {beta}: the exact tilt gives TV {tv_rescaled} (floor {floor})");
        if beta < 1.0 {
            // (M7)'s optimum over-tilts: it pushes the samples deeper into the rewarded side.
            assert!(tv_written > min_tv, "beta {beta}: (M7)'s optimum gives TV {tv_written}, expected above {min_tv}");
            assert!(median(&as_written) > median(&target) + 0.2, "beta {beta}: no overshoot");
        } else {
            assert_eq!(as_written, rescaled);
        }
    }
}
