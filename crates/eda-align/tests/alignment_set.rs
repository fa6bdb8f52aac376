//! Alignment sets: candidates from the behavior model labelled by a critic whose Q is known in
//! closed form, and a lossless Parquet round trip that refuses damaged files.

use burn::tensor::{Device, Tensor};
use eda_align::AlignmentSet;
use eda_critic::Critic;
use eda_data::ToyTask;
use eda_models::{DpmSolver, DpmSolverConfig, NoisePredictor, StepSpacing, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The exact noise prediction of N(0, I) actions for every state: `eps = sigma_t * a_t`.
struct StandardNormal;

impl NoisePredictor for StandardNormal {
    fn action_dim(&self) -> usize {
        2
    }
    fn state_dim(&self) -> usize {
        3
    }
    fn predict_noise(&self, noised: Tensor<2>, _: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        noised * VpSchedule::default().sigma(t)
    }
}

/// `Q(s, a) = s_0 a_0 - a_1^2`.
struct KnownQ;

impl Critic for KnownQ {
    fn dims(&self) -> (usize, usize) {
        (3, 2)
    }
    fn q(&self, states: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
        let s0 = states.narrow(1, 0, 1);
        let a0 = actions.clone().narrow(1, 0, 1);
        let a1 = actions.narrow(1, 1, 1);
        (s0 * a0 - a1.square()).squeeze_dim(1)
    }
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eda-align-set-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn candidates_come_from_the_behavior_model_and_carry_the_critic_value() {
    let device = Device::flex();
    // Order 3, log-SNR steps: the reference order-2 time-uniform solver shrinks N(0, I) to variance ~0.82.
    let config = DpmSolverConfig { order: 3, steps: 30, spacing: StepSpacing::LogSnr, ..DpmSolverConfig::default() };
    let solver = DpmSolver::new(config, VpSchedule::default()).unwrap();
    let states: Vec<f32> = (0..300 * 3).map(|i| ((i * 37 % 101) as f32 / 50.0) - 1.0).collect();
    let k = 8;
    let set = AlignmentSet::from_critic(&StandardNormal, &solver, &states, k, 64, &KnownQ, &mut ChaCha8Rng::seed_from_u64(0), &device).unwrap();
    assert_eq!((set.len(), set.k, set.state_dim, set.action_dim), (300, k, 3, 2));
    assert_eq!(set.states, states);
    let mut worst = 0.0f32;
    for (i, (a, v)) in set.actions.chunks(2).zip(&set.values).enumerate() {
        let s0 = states[(i / k) * 3];
        worst = worst.max((v - (s0 * a[0] - a[1] * a[1])).abs());
    }
    assert!(worst < 1e-5, "labels differ from Q(s, a) by {worst}");
    // The candidates are draws of N(0, I): mean 0 and variance 1 per coordinate.
    let n = set.actions.len() as f64 / 2.0;
    for j in 0..2 {
        let x: Vec<f64> = set.actions.iter().skip(j).step_by(2).map(|&v| v as f64).collect();
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        assert!(mean.abs() < 0.05 && (var - 1.0).abs() < 0.06, "coordinate {j}: mean {mean}, variance {var}");
    }
    // A critic of other dims is refused.
    struct Wrong;
    impl Critic for Wrong {
        fn dims(&self) -> (usize, usize) {
            (4, 2)
        }
        fn q(&self, _: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
            actions.sum_dim(1).squeeze_dim(1)
        }
    }
    let e = AlignmentSet::from_critic(&StandardNormal, &solver, &states, k, 64, &Wrong, &mut ChaCha8Rng::seed_from_u64(0), &device).unwrap_err();
    assert!(e.to_string().contains("critic"), "{e}");

    // Round trip through Parquet: bitwise equal.
    let path = scratch("states").join("set.parquet");
    set.write_parquet(&path).unwrap();
    assert_eq!(AlignmentSet::read_parquet(&path).unwrap(), set);
}

#[test]
fn bandit_sets_round_trip_and_damaged_files_are_refused() {
    let set = AlignmentSet::from_toy(ToyTask::Moons, 500, 16, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    let dir = scratch("bandit");
    let path = dir.join("set.parquet");
    set.write_parquet(&path).unwrap();
    let back = AlignmentSet::read_parquet(&path).unwrap();
    assert!(back.actions.iter().zip(&set.actions).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(back, set);
    assert!(std::fs::read_dir(&dir).unwrap().count() == 1, "no temporary file is left behind");

    let bytes = std::fs::read(&path).unwrap();
    let truncated = dir.join("truncated.parquet");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let e = AlignmentSet::read_parquet(&truncated).unwrap_err().to_string();
    assert!(e.contains("truncated.parquet"), "{e}");

    // A transitions file is not an alignment set.
    let other = dir.join("transitions.parquet");
    ToyTask::Moons.sample(10, &mut ChaCha8Rng::seed_from_u64(2)).to_transitions(ToyTask::Moons, 2).unwrap().write_parquet(&other).unwrap();
    let e = AlignmentSet::read_parquet(&other).unwrap_err().to_string();
    assert!(e.contains("transitions.parquet") && e.contains("eda.alignment_set"), "{e}");
}
