//! TOY.md's metrics: TV on the fixed grid, its noise floor against binomial sampling noise,
//! the SNIS target against rejection sampling, nearest-neighbour energies.

use eda_data::{grid_bin, GridHistogram, Reweighting, ToyReference, ToyTask, EVALUATION_SIZE, HISTOGRAM_BINS, REFERENCE_SIZE};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn tv_is_zero_for_identical_and_one_for_disjoint_histograms() {
    let a = GridHistogram::from_points(&[0.1, 0.1, -1.0, 2.0, 3.0, -3.0]);
    assert_eq!(a.total_variation(&a.clone()), 0.0);
    let b = GridHistogram::from_points(&[4.0, 4.0, 100.0, 0.0]);
    assert!((a.total_variation(&b) - 1.0).abs() < 1e-12);
}

#[test]
fn the_grid_is_thirty_bins_a_side_with_one_outside_bin() {
    assert_eq!(HISTOGRAM_BINS, 901);
    assert_eq!(grid_bin([-4.5, -4.5]), 0);
    assert_eq!(grid_bin([-4.5, -4.2]), 1);
    assert_eq!(grid_bin([-4.2, -4.5]), 30);
    assert_eq!(grid_bin([4.49, 4.49]), 899);
    assert_eq!(grid_bin([4.5, 0.0]), 900);
    assert_eq!(grid_bin([0.0, -4.51]), 900);
    assert_eq!(grid_bin([f32::NAN, 0.0]), 900);
}

#[test]
fn noise_floor_matches_binomial_sampling_noise_at_100k_and_1m() {
    let reference = ToyReference::new(ToyTask::EightGaussians, REFERENCE_SIZE, 0).unwrap();
    let histogram = reference.histogram(None);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut floors = Vec::new();
    for n in [EVALUATION_SIZE, 10 * EVALUATION_SIZE] {
        // One floor at 1M spreads by ~5% around its mean; average four.
        let floor = (0..4).map(|_| reference.noise_floor(None, n, &mut rng)).sum::<f64>() / 4.0;
        let expected = histogram.expected_sampling_tv(n);
        println!("noise floor at n = {n} (mean of 4): measured {floor:.5}, binomial expectation {expected:.5}");
        assert!((floor / expected - 1.0).abs() < 0.08);
        floors.push(floor);
    }
    // Binomial noise shrinks as 1 / sqrt(n).
    let ratio = floors[0] / floors[1];
    println!("floor(100k) / floor(1M) = {ratio:.3} (sqrt(10) = {:.3})", 10f64.sqrt());
    assert!((ratio - 10f64.sqrt()).abs() < 0.4);
}

#[test]
fn snis_target_mean_energy_agrees_with_rejection_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for task in [ToyTask::Swissroll, ToyTask::EightGaussians, ToyTask::TwoSpirals] {
        let reference = ToyReference::new(task, REFERENCE_SIZE, 3).unwrap();
        for beta in [0.1, 0.3, 1.0] {
            let r = Reweighting::new(1.0, beta).unwrap();
            let snis = reference.mean_energy(Some(r));
            // Rejection from a fresh behavior draw: accept with exp(alpha (e - e_max) / beta).
            let draw = task.sample(REFERENCE_SIZE, &mut rng);
            let e_max = draw.energies.iter().cloned().fold(f32::MIN, f32::max) as f64;
            let accepted: Vec<f64> = draw
                .energies
                .iter()
                .map(|&e| e as f64)
                .filter(|&e| rng.random::<f64>() < (r.alpha * (e - e_max) / beta).exp())
                .collect();
            let n = accepted.len() as f64;
            let mean = accepted.iter().sum::<f64>() / n;
            let sd = (accepted.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
            // Both estimates carry noise of about sd / sqrt(n); the SNIS one has 1M weighted draws.
            let tolerance = 4.0 * sd / n.sqrt() * 2f64.sqrt();
            println!("{task} beta {beta}: SNIS {snis:.4}, rejection {mean:.4} ({n} accepted), tolerance {tolerance:.4}");
            assert!((snis - mean).abs() < tolerance);
            assert!(snis > reference.mean_energy(None));
        }
    }
}

#[test]
fn target_draws_follow_the_target_histogram() {
    let reference = ToyReference::new(ToyTask::Moons, 200_000, 4).unwrap();
    let r = Reweighting::new(1.0, 0.3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let draw = reference.draw(Some(r), 200_000, &mut rng);
    let energies = reference.energies(&draw);
    let drawn = energies.iter().map(|&e| e as f64).sum::<f64>() / energies.len() as f64;
    // Moons: weights e^(1/0.3) on half the mass, 1 on the other half.
    let w = (1.0f64 / 0.3).exp();
    let exact = w / (w + 1.0);
    println!("moons target mean energy: drawn {drawn:.4}, SNIS {:.4}, exact {exact:.4}", reference.mean_energy(Some(r)));
    assert!((drawn - exact).abs() < 0.005);
    assert!((reference.mean_energy(Some(r)) - exact).abs() < 0.005);
    let tv = GridHistogram::from_points(&draw).total_variation(&reference.histogram(Some(r)));
    assert!(tv < 2.0 * reference.histogram(Some(r)).expected_sampling_tv(200_000));
}

#[test]
fn exact_target_samples_have_the_closed_form_mean_energy_and_the_snis_histogram() {
    // Eight Gaussians: mode k of 8 (equal mass) has energy k / 7, so the target's mean energy is
    // sum_k (k/7) exp(s k/7) / sum_k exp(s k/7) for s = alpha / beta, of either sign.
    let reference = ToyReference::new(ToyTask::EightGaussians, 400_000, 6).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (alpha, beta) in [(1.0, 0.3), (-1.0, 0.3), (1.0, 1.0)] {
        let r = Reweighting::new(alpha, beta).unwrap();
        let s = alpha / beta;
        let (num, den) = (0..8).map(|k| k as f64 / 7.0).fold((0.0, 0.0), |(n, d), e| (n + e * (s * e).exp(), d + (s * e).exp()));
        let exact = num / den;
        let draw = r.sample(ToyTask::EightGaussians, 200_000, &mut rng);
        assert_eq!((draw.len(), draw.points.len()), (200_000, 400_000));
        let drawn = draw.mean_energy();
        let tv = GridHistogram::from_points(&draw.points).total_variation(&reference.histogram(Some(r)));
        let floor = reference.histogram(Some(r)).expected_sampling_tv(200_000);
        println!("8gaussians s = {s:.2}: drawn mean energy {drawn:.4}, exact {exact:.4}; TV to the SNIS target {tv:.4} (sampling {floor:.4})");
        assert!((drawn - exact).abs() < 0.004);
        assert!(tv < 2.0 * floor);
    }
}

#[test]
fn nearest_energy_returns_the_energy_of_the_closest_reference_sample() {
    let reference = ToyReference::new(ToyTask::Rings, 100_000, 6).unwrap();
    let samples = reference.samples();
    let own: Vec<f32> = reference.energies(&samples.points[..2000]);
    assert_eq!(own, samples.energies[..1000]);
    // Points on the noise-free circles away from the others take that circle's energy.
    assert_eq!(reference.energies(&[3.0, 0.0, 0.0, 2.25, -1.5, 0.0, 0.0, -0.75]), vec![0.667, 0.333, 1.0, 0.0]);
}

#[test]
fn impossible_reweightings_and_empty_references_are_errors() {
    assert_eq!(
        Reweighting::new(1.0, 0.0).unwrap_err().to_string(),
        "reweighting needs finite alpha and beta > 0, got alpha 1, beta 0"
    );
    assert!(Reweighting::new(f64::NAN, 1.0).is_err());
    assert!(ToyReference::new(ToyTask::Moons, 0, 0).is_err());
}
