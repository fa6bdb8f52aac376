//! QGPO's energy guidance against a closed form: behavior mu = N(0, I) in 2D (its score is
//! exact, `-a_t` at every t under the VP schedule) and Q(a) = w . a. The target
//! mu exp(beta_q Q) is N(beta_q w, I), so guided samples at scale 1 must have mean beta_q w; a
//! flipped sign gives -beta_q w, scale 0 the behavior's 0, scale 2 twice the shift. Also: the
//! CEP loss in closed form, QGPO on a toy with exact energies, and a killed fit resumed.

use burn::tensor::{Device, Tensor};
use eda_align::{cep_loss, train_energy, AlignmentSet, Guided, QgpoConfig};
use eda_models::{Bdm, BdmConfig, DpmSolver, DpmSolverConfig, NetConfig, NoisePredictor, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// N(0, I) diffused by the VP schedule stays N(0, I): score `-a_t`, so `eps = sigma_t a_t`.
struct StandardNormalBehavior;

impl NoisePredictor for StandardNormalBehavior {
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

const W: [f32; 2] = [0.8, 0.0];

fn linear_q_set(groups: usize, k: usize, rng: &mut ChaCha8Rng) -> AlignmentSet {
    let actions: Vec<f32> = (0..groups * k * 2).map(|_| StandardNormal.sample(rng)).collect();
    let values = actions.chunks_exact(2).map(|a| W[0] * a[0] + W[1] * a[1]).collect();
    AlignmentSet { k, action_dim: 2, state_dim: 0, states: vec![], actions, values }
}

fn guided_mean(energy: &Bdm, scale: f64, device: &Device) -> [f64; 2] {
    let solver = DpmSolver::new(DpmSolverConfig::default(), VpSchedule::default()).unwrap();
    let guided = Guided { behavior: &StandardNormalBehavior, energy, scale };
    let samples = solver.sample(&guided, None, 20_000, 1, &mut ChaCha8Rng::seed_from_u64(9), device).unwrap();
    let v = samples.into_data().try_into_vec::<f32>().unwrap();
    let n = (v.len() / 2) as f64;
    [v.iter().step_by(2).map(|&x| x as f64).sum::<f64>() / n, v.iter().skip(1).step_by(2).map(|&x| x as f64).sum::<f64>() / n]
}

#[test]
fn cep_is_the_cross_entropy_of_the_softmax_labels() {
    let device = Device::flex();
    let e = Tensor::<2>::from_floats([[0.0, 1.0, -1.0]], &device);
    let q = Tensor::<2>::from_floats([[1.0, 0.0, 2.0]], &device);
    let loss: f32 = cep_loss(e, q, 2.0).into_scalar();
    let labels: Vec<f64> = [2.0f64, 0.0, 4.0].iter().map(|x| x.exp() / (2.0f64.exp() + 1.0 + 4.0f64.exp())).collect();
    let log_z = (1.0f64 + 1.0f64.exp() + (-1.0f64).exp()).ln();
    let expected: f64 = -labels.iter().zip([0.0, 1.0, -1.0]).map(|(l, e)| l * (e - log_z)).sum::<f64>();
    assert!((loss as f64 - expected).abs() < 1e-5, "{loss} vs {expected}");
}

#[test]
fn guided_samples_have_the_tilted_mean() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let set = linear_q_set(4096, 16, &mut rng);
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    let energy = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 4, &device).unwrap();
    let config = QgpoConfig { beta_q: 1.0, learning_rate: 3e-3, steps: 2000, ..QgpoConfig::default() };
    let energy = train_energy(energy, &set, &config, 5, &device, None, |_, _| {}).unwrap();
    let target = config.beta_q * W[0] as f64;
    let [x, y] = guided_mean(&energy, 1.0, &device);
    eprintln!("guided mean at scale 1: ({x:.3}, {y:.3}), target ({target}, 0)");
    // Sampling error of the mean is 0.007; the rest is the fit of E_t (0.84 measured; 0.65
    // after 800 steps) and finite K.
    assert!((x - target).abs() < 0.15 && y.abs() < 0.1, "guided mean ({x:.3}, {y:.3}), target ({target}, 0)");
    let [x2, _] = guided_mean(&energy, 2.0, &device);
    eprintln!("scale 2: {x2:.3}");
    assert!((x2 - 2.0 * target).abs() < 0.3, "scale 2: mean {x2:.3}, expected {}", 2.0 * target);
    let [x0, _] = guided_mean(&energy, 0.0, &device);
    assert!(x0.abs() < 0.05, "scale 0 samples the behavior: mean {x0:.3}");
}

/// On a toy task with exact energies (TOY.md), guided samples close the mean-energy gap to
/// the target mu exp(e) as EDA's do (tests/aligner.rs asserts >= 0.8 there), and the flipped
/// guidance moves the samples the other way. The TV to the target is printed.
#[test]
fn qgpo_guidance_closes_the_mean_energy_gap_on_moons() {
    use burn::module::Module;
    use eda_align::toy_pipeline::{measure, pretrain_toy_behavior, toy_alignment_set, toy_dataset, toy_reference, ToyConfig};
    use eda_data::ToyTask;

    let (device, train) = (Device::flex(), Device::flex().autodiff());
    let mut config = ToyConfig { task: ToyTask::Moons, dataset_size: 200_000, alignment_groups: 20_000, eval_samples: 30_000, reference_size: 300_000, ..ToyConfig::default() };
    config.net = NetConfig { action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    config.pretrain.steps = 1500;
    config.align.beta = 1.0;
    let behavior = pretrain_toy_behavior(&config, &toy_dataset(&config).unwrap(), &train, None, |_, _| {}).unwrap().valid();
    let set = toy_alignment_set(&config).unwrap();
    let energy = Bdm::new(BdmConfig { net: config.net.clone(), schedule: VpSchedule::default() }, 8, &train).unwrap();
    let qgpo = QgpoConfig { beta_q: config.align.alpha / config.align.beta, learning_rate: 1e-3, steps: 1000, ..QgpoConfig::default() };
    let energy = train_energy(energy, &set, &qgpo, 2, &train, None, |_, _| {}).unwrap().valid();
    let solver = DpmSolver::new(config.sampler.clone(), VpSchedule::default()).unwrap();
    let sample = |scale: f64| {
        let guided = Guided { behavior: &behavior, energy: &energy, scale };
        let x = solver.sample(&guided, None, config.eval_samples, 1, &mut ChaCha8Rng::seed_from_u64(11), &device).unwrap();
        x.into_data().try_into_vec::<f32>().unwrap()
    };
    let reference = toy_reference(&config).unwrap();
    let target = Some(config.reweighting());
    let (unguided, guided, flipped) = (measure(&reference, target, &sample(0.0), 1), measure(&reference, target, &sample(1.0), 1), measure(&reference, target, &sample(-1.0), 1));
    let gap = |m: &eda_align::toy_pipeline::ToyMeasurement| (m.mean_energy - unguided.mean_energy) / (m.target_mean_energy - unguided.mean_energy);
    eprintln!(
        "moons, target mu exp(e): energy behavior {:.3} / guided {:.3} / target {:.3}, gap closed {:.2}; TV to target behavior {:.3}, guided {:.3} (floor {:.3}); flipped guidance closes {:.2}",
        unguided.mean_energy, guided.mean_energy, guided.target_mean_energy, gap(&guided), unguided.tv, guided.tv, guided.noise_floor, gap(&flipped)
    );
    // 1.28 measured: the energy overshoots a little; twice the guidance would overshoot more.
    assert!((0.7..1.6).contains(&gap(&guided)), "QGPO closed {:.2} of the gap", gap(&guided));
    assert!(gap(&flipped) < 0.0, "flipped guidance closed {:.2} of the gap", gap(&flipped));
    assert!(guided.tv < unguided.tv, "guided TV {:.3} not below the behavior's {:.3}", guided.tv, unguided.tv);
}

#[test]
fn a_killed_energy_fit_resumes_to_the_uninterrupted_weights() {
    use burn::module::Module;
    let device = Device::flex().autodiff();
    let set = linear_q_set(64, 8, &mut ChaCha8Rng::seed_from_u64(1));
    let net = NetConfig { action_width: 16, hidden: 48, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    let fresh = || Bdm::new(BdmConfig { net: net.clone(), schedule: VpSchedule::default() }, 2, &device).unwrap();
    let config = QgpoConfig { learning_rate: 1e-2, batch_states: 16, steps: 12, ..QgpoConfig::default() };
    let dir = std::env::temp_dir().join(format!("eda-qgpo-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let checkpoint = eda_models::TrainingCheckpoint { path: dir.join("energy.partial"), every: 5, stop: None };
    let run = |checkpoint: Option<&eda_models::TrainingCheckpoint>, kill_at: usize| train_energy(fresh(), &set, &config, 3, &device, checkpoint, |step, _| assert!(step < kill_at, "killed"));
    let bytes = |m: &Bdm| m.clone().into_record().into_bytes().unwrap().to_vec();
    let whole = run(None, usize::MAX).unwrap();
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(Some(&checkpoint), 7)));
    assert!(killed.is_err() && checkpoint.path.exists());
    let resumed = run(Some(&checkpoint), usize::MAX).unwrap();
    assert!(!checkpoint.path.exists(), "the state file is removed at the end");
    assert_eq!(bytes(&resumed), bytes(&whole));
    assert_ne!(bytes(&whole), bytes(&fresh()));
}
