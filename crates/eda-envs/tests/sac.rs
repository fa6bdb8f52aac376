//! SAC: the tanh-Gaussian log-density against the change-of-variables formula in f64, and a
//! training run interrupted at a random step and resumed, and one finished on a shorter budget
//! and extended, against an uninterrupted one.
#![cfg(feature = "mujoco")]

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_envs::{read_snapshots, train_sac, LocomotionTask, SacAgent, SacConfig, SacNetConfig};
use eda_models::checkpoint::load;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn matrix(values: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values, [rows, cols]), device)
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f64> {
    t.into_data().iter::<f32>().map(f64::from).collect()
}

#[test]
fn the_log_density_is_the_gaussian_one_through_the_scaled_tanh() {
    let device = Device::flex();
    let config = SacNetConfig { state_dim: 3, action_dim: 2, hidden: vec![16], action_low: vec![-2.0, 0.0], action_high: vec![2.0, 0.5] };
    let agent = SacAgent::new(config, 1.0, 4, &device).unwrap();
    let policy = agent.policy();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let rows = 64;
    let states = matrix((0..rows * 3).map(|_| rng.random_range(-2.0..2.0)).collect(), rows, 3, &device);
    let eps = matrix((0..rows * 2).map(|_| rng.random_range(-2.5..2.5)).collect(), rows, 2, &device);
    let drawn = policy.sample(states.clone(), eps.clone());
    let (mean, log_std) = policy.gaussian(states.clone());
    let (mean, log_std, eps) = (to_vec(mean), to_vec(log_std), to_vec(eps));
    let (actions, log_prob) = (to_vec(drawn.actions), to_vec(drawn.log_prob));
    let (center, half) = ([0.0, 0.25], [2.0, 0.25]);
    for i in 0..rows {
        let mut expected = 0.0;
        for j in 0..2 {
            let k = 2 * i + j;
            let u = mean[k] + log_std[k].exp() * eps[k];
            let a = center[j] + half[j] * u.tanh();
            assert!((actions[k] - a).abs() < 1e-5, "row {i}: action {} vs {a}", actions[k]);
            // log N(u; m, s) - log |da/du|, da/du = half (1 - tanh(u)^2).
            let gaussian = -0.5 * eps[k] * eps[k] - log_std[k] - 0.5 * (2.0 * std::f64::consts::PI).ln();
            expected += gaussian - (half[j] * (1.0 - u.tanh().powi(2))).ln();
        }
        assert!((log_prob[i] - expected).abs() < 2e-4 * expected.abs().max(1.0), "row {i}: log pi {} vs {expected}", log_prob[i]);
    }
    let deterministic = to_vec(policy.mean_action(states));
    for (k, d) in deterministic.iter().enumerate() {
        let j = k % 2;
        assert!((d - (center[j] + half[j] * mean[k].tanh())).abs() < 1e-5);
    }
}

fn tiny() -> SacConfig {
    SacConfig { hidden: vec![32, 32], batch_size: 64, warmup_steps: 400, total_steps: 2500, eval_every: 1000, eval_episodes: 2, checkpoint_every: 300, ..SacConfig::default() }
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eda-sac-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn an_interrupted_run_resumes_to_the_uninterrupted_result() {
    let device = Device::flex().autodiff();
    let task = LocomotionTask::Hopper;
    let whole = scratch("whole");
    let snapshots = train_sac(task, &tiny(), 7, &whole, &device, |_, _| {}, |_| {}).unwrap();
    assert_eq!(snapshots.iter().map(|s| s.step / 1000).collect::<Vec<_>>(), vec![1, 2], "one snapshot per 1000 steps");

    // Killed at a random step after the first saved state, then rerun to the end.
    let kill_at = ChaCha8Rng::seed_from_u64(std::process::id() as u64).random_range(900..2400);
    let killed = scratch("killed");
    let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        train_sac(task, &tiny(), 7, &killed, &device, |step, _| assert!(step < kill_at, "killed"), |_| {}).ok();
    }));
    assert!(panicked.is_err() && killed.join("state.train").exists(), "killed at {kill_at} after a saved state");
    let e = train_sac(task, &tiny(), 8, &killed, &device, |_, _| {}, |_| {}).unwrap_err().to_string();
    assert!(e.contains("run.json") && e.contains("refusing"), "a resume with another seed must be refused: {e}");
    let resumed = train_sac(task, &tiny(), 7, &killed, &device, |_, _| {}, |_| {}).unwrap();
    eprintln!("killed at step {kill_at}; snapshots {:?}", resumed.iter().map(|s| (s.step, s.return_mean)).collect::<Vec<_>>());
    assert_eq!(resumed, snapshots);
    assert_eq!(read_snapshots(&killed).unwrap(), snapshots);

    let plain = Device::flex();
    let outputs = |dir: &std::path::Path| {
        let agent: SacAgent = load(&dir.join("agent.ckpt"), &plain).unwrap();
        let states = matrix((0..5 * 11).map(|i| (i as f32 * 0.37).sin()).collect(), 5, 11, &plain);
        let (mean, log_std) = agent.valid().policy().gaussian(states);
        (to_vec(mean), to_vec(log_std), agent.alpha())
    };
    assert!(outputs(&killed) == outputs(&whole), "the resumed agent differs");
    let replay = |dir: &std::path::Path| eda_data::Transitions::read_parquet(&dir.join("replay.parquet")).unwrap();
    assert_eq!(replay(&killed), replay(&whole));
    assert_eq!(replay(&whole).len(), 2500);

    // A shorter budget that finishes, then the longer one: the same run as the whole one.
    let extended = scratch("extended");
    let short = SacConfig { total_steps: 1600, ..tiny() };
    train_sac(task, &short, 7, &extended, &device, |_, _| {}, |_| {}).unwrap();
    assert_eq!(replay(&extended).len(), 1600);
    let e = train_sac(task, &SacConfig { total_steps: 1000, ..tiny() }, 7, &extended, &device, |_, _| {}, |_| {}).unwrap_err().to_string();
    assert!(e.contains("finished at 1600"), "a finished run cannot be cut: {e}");
    assert_eq!(train_sac(task, &tiny(), 7, &extended, &device, |_, _| {}, |_| {}).unwrap(), snapshots);
    assert!(outputs(&extended) == outputs(&whole), "the extended agent differs");
    assert_eq!(replay(&extended), replay(&whole));
}
