//! IDQL's resampling against the implied policy in closed form: behavior candidates uniform on
//! [-1, 1], Q(a) = a and V = 0.2, tau = 0.7. The implied policy puts mass
//! 0.7 * 0.4 / (0.7 * 0.4 + 0.3 * 0.6) = 0.6087 above a = 0.2 (the behavior's is 0.4, and the
//! weights with tau and 1 - tau swapped would give 0.2222).

use eda_critic::{draw_weighted, expectile_weights};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn expectile_weights_are_tau_above_the_value_and_one_minus_tau_below() {
    let q = [1.0, -1.0, 0.5, 0.5, 2.0, 0.0];
    let v = [0.5, 0.0];
    let w = expectile_weights(&q, &v, 3, 0.7);
    let expected = [0.7, 0.3, 0.3, 0.7, 0.7, 0.3];
    for (w, e) in w.iter().zip(expected) {
        assert!((w - e).abs() < 1e-6, "{w} vs {e}");
    }
}

#[test]
fn resampling_behavior_candidates_samples_the_implied_policy() {
    let (states, n, tau, v) = (20_000, 64, 0.7, 0.2f32);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let candidates: Vec<f32> = (0..states * n).map(|_| rng.random_range(-1.0f32..1.0)).collect();
    let q = candidates.clone();
    let weights = expectile_weights(&q, &vec![v; states], n, tau);
    let drawn = draw_weighted(&candidates, &weights, n, 1, &mut rng);
    assert_eq!(drawn.len(), states);
    let above = drawn.iter().filter(|&&a| a > v).count() as f64 / states as f64;
    let exact = 0.7 * 0.4 / (0.7 * 0.4 + 0.3 * 0.6);
    // Binomial std at 20k draws is 0.0035; the self-normalised weights' bias at N = 64 is
    // below 0.01 here.
    assert!((above - exact).abs() < 0.015, "share above V: {above:.4}, implied policy {exact:.4}");
    // Each drawn action is one of its state's candidates.
    for (s, a) in drawn.iter().enumerate() {
        assert!(candidates[s * n..(s + 1) * n].contains(a));
    }
}
