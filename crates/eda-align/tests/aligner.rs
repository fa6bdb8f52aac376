//! The aligner on a real BDM: at initialisation the value loss is exactly log K, the policy
//! moves, the frozen behavior model never does, and on two toy tasks alignment closes most of
//! the gap between the behavior model's mean energy and the reweighted target's.

use burn::module::Module;
use burn::tensor::Device;
use eda_align::toy_pipeline::{align_toy, measure, pretrain_toy_behavior, sample_toy_model, toy_alignment_set, toy_dataset, toy_reference, ToyConfig, ToyResult};
use eda_align::{AlignConfig, Aligner, AlignmentSet, CandidateBatch};
use eda_data::ToyTask;
use eda_models::{Bdm, BdmConfig, LearningRateDecay, NetConfig, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tiny_bdm(device: &Device) -> Bdm {
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 5, device).unwrap()
}

fn bytes(model: &Bdm) -> Vec<u8> {
    model.clone().into_record().into_bytes().unwrap().to_vec()
}

#[test]
fn at_initialisation_the_value_loss_is_log_k_and_only_the_policy_moves() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let k = 8;
    let set = AlignmentSet::from_toy(ToyTask::Moons, 64, k, &mut rng).unwrap();
    let behavior = tiny_bdm(&device);
    let behavior_bytes = bytes(&behavior);
    let config = AlignConfig { alpha: 1.0, beta: 0.3, learning_rate: 1e-3, batch_states: 32, ..AlignConfig::default() };
    let mut aligner = Aligner::new(behavior, config).unwrap();
    let schedule = VpSchedule::default();
    for labels in 0..3 {
        // Any labels: the set's energies, then random ones.
        let mut set = set.clone();
        if labels > 0 {
            set.values.iter_mut().for_each(|v| *v = rng.random_range(-5.0..5.0));
        }
        let rows: Vec<usize> = (0..32).collect();
        let batch = CandidateBatch::draw(&set, &rows, &schedule, 1.0, &mut rng, &device);
        let loss = aligner.loss(&batch).into_scalar::<f64>();
        println!("labels {labels}: loss at initialisation {loss:.7}, log K = {:.7}", (k as f64).ln());
        assert!((loss - (k as f64).ln()).abs() < 1e-6);
    }
    let rows: Vec<usize> = (0..32).collect();
    for step in 0..5 {
        let batch = CandidateBatch::draw(&set, &rows, &schedule, 1.0, &mut rng, &device);
        aligner.step(&batch, step).unwrap();
    }
    assert_ne!(bytes(aligner.policy()), behavior_bytes, "the policy did not move");
    // A shorter time range draws every state's time inside it, shared by its K candidates.
    let batch = CandidateBatch::draw(&set, &rows, &schedule, 0.1, &mut rng, &device);
    let times = batch.noised.t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap();
    assert!(times.iter().all(|&t| t > 1e-3 - 1e-7 && t < 0.1), "{times:?}");
    assert!(times.chunks(k).all(|c| c.iter().all(|&t| t == c[0])), "one time per state");
    assert_eq!(bytes(aligner.behavior()), behavior_bytes, "the frozen behavior model changed");
}

#[test]
fn impossible_alignment_settings_name_their_field() {
    let device = Device::flex().autodiff();
    let bad = |config: AlignConfig| Aligner::new(tiny_bdm(&device), config).err().unwrap().to_string();
    assert_eq!(bad(AlignConfig { beta: 0.0, ..AlignConfig::default() }), "invalid alignment config: field `beta`: must be a positive number");
    assert_eq!(bad(AlignConfig { steps: 0, ..AlignConfig::default() }), "invalid alignment config: field `steps`: must be at least 1");
    assert_eq!(bad(AlignConfig { max_time: 1.5, ..AlignConfig::default() }), "invalid alignment config: field `max_time`: must be in (0.001, 1]");
    let config = ToyConfig { data_fraction: 0.0, ..ToyConfig::default() };
    assert_eq!(config.validate().unwrap_err().to_string(), "invalid alignment config: field `data_fraction`: must be in (0, 1], got 0");
    let config = ToyConfig { align: AlignConfig { beta: -1.0, ..ToyConfig::default().align }, ..ToyConfig::default() };
    assert_eq!(config.validate().unwrap_err().to_string(), "invalid alignment config: field `align.beta`: must be a positive number");
    let config = ToyConfig { pretrain_on_target: true, dataset: Some("toy.parquet".into()), ..ToyConfig::default() };
    assert_eq!(
        config.validate().unwrap_err().to_string(),
        "invalid alignment config: field `pretrain_on_target`: draws the target from the task's generator; it cannot be combined with `dataset`"
    );
}

/// A budget a test can afford; far below the quickstart's.
fn test_config(task: ToyTask) -> ToyConfig {
    let mut config = ToyConfig { task, dataset_size: 200_000, alignment_groups: 20_000, eval_samples: 30_000, reference_size: 300_000, ..ToyConfig::default() };
    config.net = NetConfig { action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    config.pretrain.steps = 1500;
    config.align = AlignConfig { learning_rate: 3e-4, decay: LearningRateDecay::Linear, steps: 300, ..config.align };
    config
}

/// One task's rows of the table: its behavior model aligned at three betas (and, at 0.1, the
/// same target as (1 / beta, 1)), each asserted as it goes.
fn align_at_three_betas(task: ToyTask) -> Vec<String> {
    let device = Device::flex();
    let train = device.clone().autodiff();
    let mut rows = Vec::new();
    let config = test_config(task);
    let behavior = pretrain_toy_behavior(&config, &toy_dataset(&config).unwrap(), &train, None, |_, _| {}).unwrap();
    let behavior_points = sample_toy_model(&config, &behavior.valid(), "behavior", &device).unwrap();
    let reference = toy_reference(&config).unwrap();
    let set = toy_alignment_set(&config).unwrap();
    for beta in [0.1, 0.3, 1.0] {
        let config = ToyConfig { align: AlignConfig { beta, ..config.align.clone() }, ..config.clone() };
        let aligned = align_toy(&config, behavior.clone(), &set, &train, None, |_, _| {}).unwrap();
        let aligned_points = sample_toy_model(&config, &aligned.valid(), "aligned", &device).unwrap();
        let r = ToyResult::measure(&config, &reference, &behavior_points, &aligned_points);
        rows.push(format!(
            "| {task} | {beta} | {:.3} ({:.3}) | {:.3} | {:.3} ({:.3}) | {:.3} / {:.3} / {:.3} | {:.2} |",
            r.behavior_vs_data.tv, r.behavior_vs_data.noise_floor, r.behavior_vs_target.tv, r.aligned_vs_target.tv,
            r.aligned_vs_target.noise_floor, r.behavior_vs_target.mean_energy, r.aligned_vs_target.mean_energy,
            r.aligned_vs_target.target_mean_energy, r.gap_closed()
        ));
        assert!(r.gap_closed() >= 0.8, "{task} beta {beta}: gap closed {:.2}", r.gap_closed());
        if beta == 0.1 {
            // As written, (M7) at beta < 1 overshoots its target (its t > 0 optimum is not the
            // diffused target: tests/time_bias.rs), so its TV is not asserted. The same target
            // written as (alpha / beta, 1) has the diffused target as its optimum at every t,
            // which shows most at the smallest beta.
            let rescaled = ToyConfig { align: AlignConfig { alpha: 1.0 / beta, beta: 1.0, ..config.align.clone() }, ..config.clone() };
            let aligned = align_toy(&rescaled, behavior.clone(), &set, &train, None, |_, _| {}).unwrap();
            let points = sample_toy_model(&rescaled, &aligned.valid(), "aligned", &device).unwrap();
            let q = ToyResult::measure(&rescaled, &reference, &behavior_points, &points);
            rows.push(format!("| {task} | alpha {:.1}, beta 1 | | {:.3} | {:.3} | {:.3} / {:.3} / {:.3} | {:.2} |", 1.0 / beta, q.behavior_vs_target.tv, q.aligned_vs_target.tv, q.behavior_vs_target.mean_energy, q.aligned_vs_target.mean_energy, q.aligned_vs_target.target_mean_energy, q.gap_closed()));
            assert!((q.aligned_vs_target.target_mean_energy - r.aligned_vs_target.target_mean_energy).abs() < 1e-12, "not the same target");
            assert!(q.aligned_vs_target.tv < r.aligned_vs_target.tv, "{task} beta {beta}: (1/beta, 1) TV {:.3} not below (1, beta)'s {:.3}", q.aligned_vs_target.tv, r.aligned_vs_target.tv);
        }
    }
    rows
}

#[test]
fn value_alignment_closes_the_mean_energy_gap_on_two_tasks() {
    // The two tasks are independent: one thread each (a failed assertion fails the test as is).
    let rows: Vec<String> = std::thread::scope(|scope| {
        let tasks = [ToyTask::Moons, ToyTask::TwoSpirals].map(|task| scope.spawn(move || align_at_three_betas(task)));
        tasks.into_iter().flat_map(|task| task.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))).collect()
    });
    println!("| task | beta | behavior TV to data (floor) | behavior TV to target | aligned TV to target (floor) | energy behavior / aligned / target | gap closed |");
    rows.iter().for_each(|row| println!("{row}"));
    // The metric itself: the behavior data scores exactly its own mean energy.
    let config = test_config(ToyTask::Moons);
    let reference = toy_reference(&config).unwrap();
    let data = toy_dataset(&config).unwrap();
    let m = measure(&reference, None, &data.points[..60_000], 0);
    assert!((m.mean_energy - m.target_mean_energy).abs() < 0.01);
}
