//! The six generators against their definitions in TOY.md, statistically.

use eda_data::{eight_gaussians_center, ToySamples, ToyTask};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const N: usize = 200_000;

fn draw(task: ToyTask, seed: u64) -> ToySamples {
    let samples = task.sample(N, &mut ChaCha8Rng::seed_from_u64(seed));
    assert_eq!(samples.len(), N);
    assert_eq!(samples.points.len(), 2 * N);
    samples
}

fn fraction(samples: &ToySamples, pred: impl Fn(f32) -> bool) -> f64 {
    samples.energies.iter().filter(|&&e| pred(e)).count() as f64 / samples.len() as f64
}

/// Mean point of the samples whose energy satisfies `pred`.
fn mean_point(samples: &ToySamples, pred: impl Fn(f32) -> bool) -> [f64; 2] {
    let (mut sum, mut count) = ([0.0; 2], 0.0);
    for i in 0..samples.len() {
        if pred(samples.energies[i]) {
            let p = samples.point(i);
            sum[0] += p[0] as f64;
            sum[1] += p[1] as f64;
            count += 1.0;
        }
    }
    [sum[0] / count, sum[1] / count]
}

#[test]
fn eight_gaussians_components_sit_at_the_scaled_centers_with_equal_frequency() {
    let samples = draw(ToyTask::EightGaussians, 1);
    for index in 0..8 {
        let energy = index as f32 / 7.0;
        let is_component = |e: f32| (e - energy).abs() < 1e-6;
        let frequency = fraction(&samples, is_component);
        let mean = mean_point(&samples, is_component);
        let c = eight_gaussians_center(index);
        let expected = [4.0 * c[0] / 1.414, 4.0 * c[1] / 1.414];
        println!("component {index}: frequency {frequency:.4}, mean ({:.3}, {:.3}) vs ({:.3}, {:.3})", mean[0], mean[1], expected[0], expected[1]);
        assert!((frequency - 0.125).abs() < 0.01);
        assert!((mean[0] - expected[0]).abs() < 0.05 && (mean[1] - expected[1]).abs() < 0.05);
    }
    assert_eq!(eight_gaussians_center(1).map(|v| (v * 1e9).round() / 1e9), [-(0.5f64.sqrt() * 1e9).round() / 1e9, (0.5f64.sqrt() * 1e9).round() / 1e9]);
}

#[test]
fn rings_have_a_quarter_of_the_points_on_each_energy_level_at_its_radius() {
    let samples = draw(ToyTask::Rings, 2);
    for (energy, radius) in [(0.667f32, 3.0f64), (0.333, 2.25), (1.0, 1.5), (0.0, 0.75)] {
        let level = |e: f32| (e - energy).abs() < 1e-6;
        assert!((fraction(&samples, level) - 0.25).abs() < 1e-9);
        let (mut sum, mut count) = (0.0, 0.0);
        for i in 0..samples.len() {
            if level(samples.energies[i]) {
                let p = samples.point(i);
                sum += ((p[0] as f64).powi(2) + (p[1] as f64).powi(2)).sqrt();
                count += 1.0;
            }
        }
        let mean_radius = sum / count;
        println!("rings energy {energy}: mean radius {mean_radius:.4} (circle {radius})");
        // Noise of 0.08 per coordinate pushes the mean radius out by about 0.08^2 / (2 r).
        assert!((mean_radius - radius).abs() < 0.01);
    }
}

#[test]
fn moons_split_in_half_with_the_lower_moon_at_energy_one() {
    let samples = draw(ToyTask::Moons, 3);
    assert_eq!(fraction(&samples, |e| e == 1.0), 0.5);
    assert_eq!(fraction(&samples, |e| e == 0.0), 0.5);
    // Mean of (cos, sin) over theta in [0, pi] is (0, 2/pi); then 2p + (-1, -0.2).
    let two_over_pi = 2.0 / std::f64::consts::PI;
    let upper = mean_point(&samples, |e| e == 0.0);
    let lower = mean_point(&samples, |e| e == 1.0);
    println!("moons: upper mean {upper:?}, lower mean {lower:?}");
    assert!((upper[0] + 1.0).abs() < 0.01 && (upper[1] - (2.0 * two_over_pi - 0.2)).abs() < 0.01);
    assert!((lower[0] - 1.0).abs() < 0.01 && (lower[1] - (2.0 * (0.5 - two_over_pi) - 0.2)).abs() < 0.01);
}

#[test]
fn checkerboard_energy_is_one_on_half_the_columns() {
    let samples = draw(ToyTask::Checkerboard, 4);
    let f = fraction(&samples, |e| e == 1.0);
    println!("checkerboard: energy-1 fraction {f:.4}");
    assert!((f - 0.5).abs() < 0.01);
    for i in 0..samples.len() {
        let [x, y] = samples.point(i);
        let expected = if (x > 0.0 && x <= 2.0) || x <= -2.0 { 1.0 } else { 0.0 };
        assert_eq!(samples.energies[i], expected);
        assert!((-4.0..4.0).contains(&x) && (-4.0..4.0).contains(&y));
        // The occupied squares: y's unit cell parity matches x's.
        let (cx, cy) = ((x / 2.0).floor() as i32, (y / 2.0).floor() as i32);
        assert_eq!((cx + cy).rem_euclid(2), 0, "point ({x}, {y}) on an empty square");
    }
}

#[test]
fn swissroll_energy_is_the_scaled_squared_radius() {
    let samples = draw(ToyTask::Swissroll, 5);
    for i in 0..samples.len() {
        let [x, y] = samples.point(i);
        assert!((samples.energies[i] - (x * x + y * y) / 9.0).abs() < 1e-5);
    }
    // TOY.md's table says e in [0, 1]; its formula with noise 1.0 leaves a few points above 1.
    let above = fraction(&samples, |e| e > 1.0);
    println!("swissroll: mean energy {:.4}, fraction above 1: {above:.4}", samples.mean_energy());
    assert!(samples.energies.iter().all(|&e| e >= 0.0));
    assert!(above < 0.05);
}

#[test]
fn two_spirals_energy_follows_the_arm_parameter() {
    let samples = draw(ToyTask::TwoSpirals, 6);
    assert!(samples.energies.iter().all(|&e| (0.0..=1.0).contains(&e)));
    // m = sqrt(u) * 3 pi never exceeds 10, so e = 1 - m / 10 and E[e] = 1 - 2 pi / 10.
    let expected = 1.0 - 2.0 * std::f64::consts::PI / 10.0;
    println!("2spirals: mean energy {:.4} (expected {expected:.4})", samples.mean_energy());
    assert!((samples.mean_energy() - expected).abs() < 0.005);
    // The noise-free arm point has norm m; offsets add at most 0.5 * sqrt(2), noise (x3) ~0.3.
    for i in 0..samples.len() {
        let [x, y] = samples.point(i);
        let m = 10.0 * (1.0 - samples.energies[i] as f64);
        let norm = 3.0 * ((x as f64).powi(2) + (y as f64).powi(2)).sqrt();
        assert!((norm - m).abs() < 0.71 + 2.0, "point ({x}, {y}) is off its arm (norm {norm}, m {m})");
    }
    let positive = (0..samples.len()).filter(|&i| samples.point(i)[1] > 0.0).count() as f64 / N as f64;
    assert!((positive - 0.5).abs() < 0.02);
}

#[test]
fn task_names_round_trip_and_unknown_names_are_listed() {
    for task in ToyTask::ALL {
        assert_eq!(task.name().parse::<ToyTask>().unwrap(), task);
    }
    let error = "spiral".parse::<ToyTask>().unwrap_err().to_string();
    assert_eq!(error, "unknown toy task `spiral` (known: swissroll, 8gaussians, moons, rings, checkerboard, 2spirals)");
}

#[test]
fn draws_are_reproducible_from_the_seed() {
    for task in ToyTask::ALL {
        let a = task.sample(1000, &mut ChaCha8Rng::seed_from_u64(9));
        let b = task.sample(1000, &mut ChaCha8Rng::seed_from_u64(9));
        assert_eq!(a, b);
    }
}
