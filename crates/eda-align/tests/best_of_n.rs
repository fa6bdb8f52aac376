//! Best-of-N against order statistics: with a standard-normal policy and the first coordinate
//! as the score, the kept action's coordinate is the maximum of N standard normals.

use burn::tensor::{Device, Tensor};
use eda_align::{sample_best_of_n, select_best};
use eda_models::{DpmSolver, DpmSolverConfig, NoisePredictor, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The exact noise prediction of N(0, I) data: every diffused marginal is N(0, I), so
/// `eps = sigma_t * a_t`.
struct StandardNormal;

impl NoisePredictor for StandardNormal {
    fn action_dim(&self) -> usize {
        2
    }
    fn state_dim(&self) -> usize {
        0
    }
    fn predict_noise(&self, noised: Tensor<2>, _: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        noised * VpSchedule::default().sigma(t)
    }
}

#[test]
fn select_best_keeps_the_first_highest_score_per_state() {
    let actions = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 4.0, 5.0, 5.0];
    let scores = [0.1, 0.9, 0.9, 5.0, -1.0, 2.0];
    assert_eq!(select_best(&actions, &scores, 3, 2), vec![1.0, 1.0, 3.0, 3.0]);
}

#[test]
fn best_of_n_picks_the_maximum_of_n_draws() {
    let device = Device::flex();
    let config = DpmSolverConfig { order: 3, steps: 30, spacing: eda_models::StepSpacing::LogSnr, ..DpmSolverConfig::default() };
    let solver = DpmSolver::new(config, VpSchedule::default()).unwrap();
    let score = |_: Option<&[f32]>, actions: &[f32]| actions.chunks(2).map(|a| a[0]).collect::<Vec<f32>>();
    let states = 20_000;
    let draw = |n: usize| {
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        let kept = sample_best_of_n(&StandardNormal, &solver, None, states, n, score, &mut rng, &device).unwrap();
        assert_eq!(kept.len(), 2 * states);
        kept.chunks(2).map(|a| a[0] as f64).collect::<Vec<f64>>()
    };
    // The solver's own draws are N(0, s^2) with s slightly below 1 (discretisation); the best of
    // eight is then s * E[max of 8 standard normals] = s * 1.4236.
    let plain = draw(1);
    let mean = plain.iter().sum::<f64>() / states as f64;
    let s = (plain.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / states as f64).sqrt();
    let best = draw(8).iter().sum::<f64>() / states as f64;
    println!("N = 1: mean {mean:.4}, std {s:.4}; N = 8: mean {best:.4}, expected {:.4}", s * 1.4236);
    assert!(mean.abs() < 0.03);
    assert!((best - s * 1.4236).abs() < 0.03);
    assert!(sample_best_of_n(&StandardNormal, &solver, None, 4, 0, score, &mut ChaCha8Rng::seed_from_u64(0), &device).is_err());
}
