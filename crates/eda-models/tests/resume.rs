//! A pretraining run interrupted at a saved state and continued ends with exactly the weights
//! of an uninterrupted run.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_models::{pretrain, BehaviorData, Bdm, BdmConfig, LearningRateDecay, NetConfig, PretrainConfig, TrainingCheckpoint, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The model's energies on fixed points: equal weights give bitwise-equal outputs (the record
/// bytes also hold parameter ids, which differ between instances).
fn outputs(model: &Bdm) -> Vec<f32> {
    let device = model.devices()[0].clone();
    let x = Tensor::<2>::from_data(TensorData::new((0..64).map(|i| (i as f32 - 32.0) / 10.0).collect::<Vec<_>>(), [32, 2]), &device);
    let t = Tensor::<2>::full([32, 1], 0.3, &device);
    model.energy(x, None, t).into_data().try_into_vec::<f32>().unwrap()
}

#[test]
fn resuming_from_a_saved_state_reproduces_the_uninterrupted_weights() {
    let device = Device::flex().autodiff();
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.1, ..NetConfig::toy() };
    let fresh = || Bdm::new(BdmConfig { net: net.clone(), schedule: VpSchedule::default() }, 3, &device).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..2 * 300).map(|_| rng.random_range(-1.0..1.0)).collect();
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 2, state_dim: 0 };
    let config = PretrainConfig { steps: 40, batch_size: 64, learning_rate: 1e-3, decay: LearningRateDecay::Linear };

    let whole = pretrain(fresh(), data, &config, 7, &device, None, |_, _| {}).unwrap();

    // A run killed at step 23: the last state saved is the one after step 20.
    let dir = std::env::temp_dir().join(format!("eda-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let checkpoint = TrainingCheckpoint { path: dir.join("state.partial"), every: 10, stop: None };
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pretrain(fresh(), data, &config, 7, &device, Some(&checkpoint), |step, _| assert!(step < 23, "killed")).ok();
    }));
    assert!(killed.is_err());
    assert!(checkpoint.path.exists());
    let mut steps_after_resume = Vec::new();
    let resumed = pretrain(fresh(), data, &config, 7, &device, Some(&checkpoint), |step, _| steps_after_resume.push(step)).unwrap();
    assert_eq!(steps_after_resume.first(), Some(&20));
    assert!(!checkpoint.path.exists(), "the state file is removed at the end");
    assert!(outputs(&resumed) == outputs(&whole), "resumed weights differ from the uninterrupted run");
    assert!(outputs(&resumed) != outputs(&fresh()));

    // A corrupted state file is an error that names it, not a silent restart.
    std::fs::write(&checkpoint.path, b"EDATRAIN garbage").unwrap();
    let error = pretrain(fresh(), data, &config, 7, &device, Some(&checkpoint), |_, _| {}).err().unwrap().to_string();
    assert!(error.contains("state.partial"), "{error}");
}
