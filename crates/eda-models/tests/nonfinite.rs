//! A training step whose loss is NaN or infinite stops the loop with an error and leaves the
//! last saved state intact: no NaN weights are ever written.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};
use eda_models::{load_training_state, pretrain, BehaviorData, Bdm, BdmConfig, LearningRateDecay, NetConfig, PretrainConfig, TrainingCheckpoint, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct AllFinite(bool);

impl ModuleVisitor for AllFinite {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.0 &= param.val().into_data().iter::<f32>().all(f32::is_finite);
    }
}

#[test]
fn a_diverging_run_stops_with_an_error_and_keeps_its_last_good_state() {
    let device = Device::flex().autodiff();
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    let model = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 0, &device).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let actions: Vec<f32> = (0..2 * 256).map(|_| rng.random_range(-1.0..1.0)).collect();
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 2, state_dim: 0 };
    // A learning rate that blows the weights up within a few steps.
    let config = PretrainConfig { steps: 200, batch_size: 64, learning_rate: 1e30, decay: LearningRateDecay::Constant };
    let dir = std::env::temp_dir().join(format!("eda-nonfinite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let checkpoint = TrainingCheckpoint { path: dir.join("state.partial"), every: 1, stop: None };
    let mut steps = 0;
    let error = pretrain(model, data, &config, 0, &device, Some(&checkpoint), |_, _| steps += 1).err().expect("the run must diverge").to_string();
    eprintln!("stopped after {steps} good steps: {error}");
    assert!(error.contains("non-finite") && error.contains("training loss"), "{error}");
    assert!(steps < 200);
    let state = load_training_state::<Bdm>(&checkpoint.path, &device, 1e-3).unwrap().expect("the last good state is there");
    assert_eq!(state.step, steps, "the state is that of the last finite step");
    let mut finite = AllFinite(true);
    state.model.visit(&mut finite);
    assert!(finite.0, "the saved weights are finite");
}
