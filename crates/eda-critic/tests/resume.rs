//! An IQL run (and an AWR and a Diffusion-QL run) killed after a saved state and continued ends
//! with exactly the weights of an uninterrupted run.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::{advantage_weights, train_awr, train_diffusion_ql, train_iql, AwrConfig, Critic, DeterministicPolicy, DeterministicPolicyConfig, DiffusionQlConfig, Iql, IqlConfig, IqlNetConfig};
use eda_models::{EpsNet, EpsNetConfig, NetConfig, NoisePredictor, TrainingCheckpoint};

mod common;
use common::random_transitions;

fn probe(device: &Device) -> (Tensor<2>, Tensor<2>) {
    let s = Tensor::from_data(TensorData::new((0..30).map(|i| (i as f32 - 15.0) / 10.0).collect::<Vec<_>>(), [10, 3]), device);
    let a = Tensor::from_data(TensorData::new((0..20).map(|i| (i as f32 - 10.0) / 10.0).collect::<Vec<_>>(), [10, 2]), device);
    (s, a)
}

/// Target Q, online Q and V on fixed inputs: equal weights give bitwise-equal outputs.
fn iql_outputs(iql: &Iql) -> Vec<f32> {
    let device = iql.devices()[0].clone();
    let (s, a) = probe(&device);
    let (q1, q2) = iql.online_q().both(s.clone(), a.clone());
    Tensor::cat(vec![iql.q(s.clone(), a), q1, q2, iql.value(s)], 0).into_data().iter::<f32>().collect()
}

fn scratch(name: &str) -> TrainingCheckpoint {
    let dir = std::env::temp_dir().join(format!("eda-critic-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    TrainingCheckpoint { path: dir.join("state.partial"), every: 10, stop: None }
}

/// Runs `train` until it is killed at step 23, then again to the end.
fn killed_and_resumed<T>(checkpoint: &TrainingCheckpoint, train: impl Fn(Option<&TrainingCheckpoint>, &mut dyn FnMut(usize)) -> T) -> T {
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        train(Some(checkpoint), &mut |step| assert!(step < 23, "killed"));
    }));
    assert!(killed.is_err() && checkpoint.path.exists());
    let mut first = None;
    let resumed = train(Some(checkpoint), &mut |step| {
        first.get_or_insert(step);
    });
    assert_eq!(first, Some(20), "continues after the last saved step");
    assert!(!checkpoint.path.exists(), "the state file is removed at the end");
    resumed
}

#[test]
fn resumed_iql_and_awr_runs_equal_uninterrupted_ones() {
    let device = Device::flex().autodiff();
    let data = random_transitions(200, 3, 2, Some(7), 4);
    let net = IqlNetConfig { state_dim: 3, action_dim: 2, hidden: vec![32, 32], layer_norm: false };
    let config = IqlConfig { steps: 40, batch_size: 32, learning_rate: 1e-3, target_rate: 0.05, ..IqlConfig::default() };
    let iql_run = |checkpoint: Option<&TrainingCheckpoint>, on_step: &mut dyn FnMut(usize)| {
        train_iql(Iql::new(net.clone(), 1, &device).unwrap(), &data, &config, 9, &device, checkpoint, |s, _| on_step(s)).unwrap()
    };
    let whole = iql_run(None, &mut |_| {});
    let resumed = killed_and_resumed(&scratch("iql"), iql_run);
    assert!(iql_outputs(&resumed) == iql_outputs(&whole), "resumed IQL differs from the uninterrupted run");
    assert!(iql_outputs(&whole) != iql_outputs(&Iql::new(net.clone(), 1, &device).unwrap()));

    let awr = AwrConfig { steps: 40, batch_size: 32, learning_rate: 1e-3, ..AwrConfig::default() };
    let weights = advantage_weights(&whole.valid(), &data, &awr, &Device::flex()).unwrap();
    let policy = DeterministicPolicyConfig { state_dim: 3, action_dim: 2, hidden: vec![32], action_box: None };
    let awr_run = |checkpoint: Option<&TrainingCheckpoint>, on_step: &mut dyn FnMut(usize)| {
        train_awr(DeterministicPolicy::new(policy.clone(), 2, &device).unwrap(), &data, &weights, &awr, 5, &device, checkpoint, |s, _| on_step(s)).unwrap()
    };
    let act = |p: &DeterministicPolicy| p.act(probe(&device).0).into_data().iter::<f32>().collect::<Vec<f32>>();
    let whole = awr_run(None, &mut |_| {});
    let resumed = killed_and_resumed(&scratch("awr"), awr_run);
    assert!(act(&resumed) == act(&whole), "resumed AWR differs from the uninterrupted run");
}

/// Diffusion-QL draws its noise (steps, eps, the chain's) from an RNG that the saved state
/// carries, so a resumed run also draws the same noise.
#[test]
fn a_resumed_diffusion_ql_run_equals_an_uninterrupted_one() {
    let device = Device::flex().autodiff();
    let data = random_transitions(200, 3, 2, Some(7), 4);
    let critic = Iql::new(IqlNetConfig { state_dim: 3, action_dim: 2, hidden: vec![16], layer_norm: false }, 3, &device).unwrap().no_grad();
    let config = DiffusionQlConfig { steps: 40, batch_size: 32, learning_rate: 1e-3, ..DiffusionQlConfig::default() };
    let net = NetConfig { action_dim: 2, state_dim: 3, action_width: 16, state_width: 16, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let fresh = || EpsNet::new(EpsNetConfig { net: net.clone(), schedule: config.chain().schedule }, 6, &device).unwrap();
    let (low, high) = (vec![-1.0f32; 2], vec![1.0f32; 2]);
    let run = |checkpoint: Option<&TrainingCheckpoint>, on_step: &mut dyn FnMut(usize)| {
        train_diffusion_ql(fresh(), &data, &critic, &config, (&low, &high), 7, &device, checkpoint, |s, _| on_step(s)).unwrap()
    };
    let (s, a) = probe(&device);
    let noise = |p: &EpsNet| p.predict_noise(a.clone(), Some(s.clone()), 0.4).into_data().iter::<f32>().collect::<Vec<f32>>();
    let whole = run(None, &mut |_| {});
    let resumed = killed_and_resumed(&scratch("diffusion-ql"), run);
    assert!(noise(&resumed) == noise(&whole), "resumed Diffusion-QL differs from the uninterrupted run");
    assert!(noise(&whole) != noise(&fresh()));
}
