//! The variance-preserving noise schedule of METHOD.md (M2), in closed form.
//!
//! `beta(t) = b0 + t (b1 - b0)`, `log alpha_t = -t^2 (b1 - b0) / 4 - t b0 / 2`,
//! `sigma_t = sqrt(1 - alpha_t^2)` and the log signal-to-noise ratio
//! `lambda_t = log alpha_t - log sigma_t`, which the DPM-Solver steps in.

use serde::{Deserialize, Serialize};

/// A VP schedule with a linear `beta(t)` on `t in [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VpSchedule {
    /// `beta(0)`.
    pub beta_min: f64,
    /// `beta(1)`.
    pub beta_max: f64,
}

impl Default for VpSchedule {
    fn default() -> Self {
        Self { beta_min: 0.1, beta_max: 20.0 }
    }
}

impl VpSchedule {
    /// `log alpha_t`.
    pub fn log_alpha(&self, t: f64) -> f64 {
        -t * t * (self.beta_max - self.beta_min) / 4.0 - t * self.beta_min / 2.0
    }

    /// `alpha_t`, the signal scale.
    pub fn alpha(&self, t: f64) -> f64 {
        self.log_alpha(t).exp()
    }

    /// `sigma_t = sqrt(1 - alpha_t^2)`, the noise scale; computed with `expm1` so that small `t`
    /// keeps its precision.
    pub fn sigma(&self, t: f64) -> f64 {
        (-(2.0 * self.log_alpha(t)).exp_m1()).sqrt()
    }

    /// The log-SNR `lambda_t = log alpha_t - log sigma_t`.
    pub fn lambda(&self, t: f64) -> f64 {
        let log_alpha = self.log_alpha(t);
        log_alpha - 0.5 * (-(2.0 * log_alpha).exp_m1()).ln()
    }

    /// The inverse of [`lambda`](Self::lambda): the time whose log-SNR is `lambda`.
    ///
    /// From `m = -2 log alpha = log(1 + exp(-2 lambda))`, solve `(b1 - b0) t^2 + 2 b0 t - 2 m = 0`
    /// for its positive root, written in the form that does not cancel when `m` is small.
    pub fn t_of_lambda(&self, lambda: f64) -> f64 {
        let d = self.beta_max - self.beta_min;
        // -2 log alpha = log(1 + exp(-2 lambda)), evaluated without overflow.
        let x = -2.0 * lambda;
        let minus_two_log_alpha = if x > 0.0 { x + (-x).exp().ln_1p() } else { x.exp().ln_1p() };
        let m = minus_two_log_alpha;
        // d t^2 + 2 b0 t - 2 m = 0, positive root, rationalised.
        2.0 * m / ((self.beta_min * self.beta_min + 2.0 * d * m).sqrt() + self.beta_min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_sigma_are_variance_preserving_and_match_m2() {
        let s = VpSchedule::default();
        for &t in &[1e-3, 0.1, 0.5, 0.9, 1.0] {
            let (a, sg) = (s.alpha(t), s.sigma(t));
            assert!((a * a + sg * sg - 1.0).abs() < 1e-12);
            // (M2) literally: log alpha_t = -t^2 (b1 - b0) / 4 - t b0 / 2.
            assert!((a.ln() - (-t * t * 19.9 / 4.0 - t * 0.05)).abs() < 1e-12);
        }
        // The integral of beta gives -2 log alpha: int_0^1 (0.1 + 19.9 s) ds = 10.05.
        assert!((-2.0 * s.log_alpha(1.0) - 10.05).abs() < 1e-12);
    }

    #[test]
    fn lambda_is_decreasing_and_inverts_exactly() {
        let s = VpSchedule::default();
        let mut previous = f64::INFINITY;
        for i in 0..=1000 {
            let t = 1e-3 + (1.0 - 1e-3) * i as f64 / 1000.0;
            let l = s.lambda(t);
            assert!(l < previous);
            previous = l;
            let back = s.t_of_lambda(l);
            assert!((back - t).abs() < 1e-10 * t.max(1e-3), "t {t} lambda {l} back {back}");
        }
    }
}
