//! A 1D bandit aligned with EDA's value loss, from the library crates alone: the behavior
//! policy puts half its mass near -1 and half near +1, the reward is 1 near +1 and 0 near -1,
//! and (M1) says the aligned policy at alpha = beta = 1 puts e / (1 + e) = 0.731 of its mass
//! near +1. Exits non-zero if the aligned share is off by more than 0.1.

use burn::module::Module;
use burn::tensor::Device;
use eda_align::{align, AlignConfig, AlignmentSet};
use eda_models::{pretrain, BehaviorData, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, LearningRateDecay, NetConfig, PretrainConfig, StepSpacing, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn behavior_action(rng: &mut impl Rng) -> f32 {
    let centre = if rng.random::<bool>() { 1.0 } else { -1.0 };
    centre + rng.random_range(-0.1..0.1)
}

fn share_positive(model: &Bdm, device: &Device) -> f64 {
    let solver = DpmSolver::new(DpmSolverConfig { order: 3, steps: 20, spacing: StepSpacing::LogSnr, ..DpmSolverConfig::default() }, VpSchedule::default()).expect("a valid sampler");
    let actions = solver.sample(model, None, 1, 4000, &mut ChaCha8Rng::seed_from_u64(9), device).expect("sampling");
    let values = actions.into_data().iter::<f32>().collect::<Vec<_>>();
    values.iter().filter(|&&a| a > 0.0).count() as f64 / values.len() as f64
}

fn main() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<f32> = (0..20_000).map(|_| behavior_action(&mut rng)).collect();
    let net = NetConfig { action_dim: 1, state_dim: 0, action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let behavior = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 0, &device).expect("a valid net");
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 1, state_dim: 0 };
    let pretraining = PretrainConfig { steps: 1500, batch_size: 256, learning_rate: 3e-3, decay: LearningRateDecay::Linear };
    let behavior = pretrain(behavior, data, &pretraining, 0, &device, None, |_, _| {}).expect("pretraining");

    // K = 16 behavior samples per group, labelled by the reward.
    let k = 16;
    let candidates: Vec<f32> = (0..4000 * k).map(|_| behavior_action(&mut rng)).collect();
    let values = candidates.iter().map(|&a| if a > 0.0 { 1.0 } else { 0.0 }).collect();
    let set = AlignmentSet { k, action_dim: 1, state_dim: 0, states: vec![], actions: candidates, values };
    let config = AlignConfig { alpha: 1.0, beta: 1.0, learning_rate: 1e-3, decay: LearningRateDecay::Linear, batch_states: 64, steps: 600, ..AlignConfig::default() };
    let aligned = align(behavior.clone(), &set, &config, 0, &device, None, |_, _| {}).expect("alignment");

    let before = share_positive(&behavior.valid(), &Device::flex());
    let after = share_positive(&aligned.valid(), &Device::flex());
    let exact = std::f64::consts::E / (1.0 + std::f64::consts::E);
    println!("share of actions near +1: behavior {before:.3}, aligned {after:.3}, (M1) target {exact:.3}");
    if (after - exact).abs() > 0.1 {
        eprintln!("the aligned share is more than 0.1 from the target");
        std::process::exit(1);
    }
}
