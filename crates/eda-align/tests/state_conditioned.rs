//! Alignment through the state branch, against (M1) in closed form. The 2D toys have no states,
//! so this is the only test that reaches the path locomotion uses: states repeated per
//! candidate in the aligner's batches and in the sampler.
//!
//! Two states, s = -1 and s = +1. The behavior policy ignores the state: half its mass near
//! a = -1, half near a = +1. The reward is 1 where sign(a) = sign(s), else 0. With alpha = 2 and
//! beta = 1, (M1) puts e^2 / (1 + e^2) = 0.881 of the policy's mass on the rewarded side in
//! each state. A policy that ignored its state, or candidates paired with the wrong states,
//! would stay at 0.5 in both; labels flipped between states would go to 0.119.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_align::{align, AlignConfig, AlignmentSet};
use eda_models::{pretrain, BehaviorData, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, LearningRateDecay, NetConfig, PretrainConfig, StepSpacing, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn behavior_action(rng: &mut impl Rng) -> f32 {
    let centre = if rng.random::<bool>() { 1.0 } else { -1.0 };
    centre + rng.random_range(-0.1..0.1)
}

fn random_state(rng: &mut impl Rng) -> f32 {
    if rng.random::<bool>() {
        1.0
    } else {
        -1.0
    }
}

/// The share of sampled actions with the sign of `state`.
fn rewarded_share(model: &Bdm, state: f32, device: &Device) -> f64 {
    let solver = DpmSolver::new(DpmSolverConfig { order: 3, steps: 20, spacing: StepSpacing::LogSnr, ..DpmSolverConfig::default() }, VpSchedule::default()).unwrap();
    let states = Tensor::<2>::from_data(TensorData::new(vec![state], [1, 1]), device);
    let actions = solver.sample(model, Some(states), 1, 3000, &mut ChaCha8Rng::seed_from_u64(9), device).unwrap();
    let actions: Vec<f32> = actions.into_data().iter::<f32>().collect();
    actions.iter().filter(|&&a| a * state > 0.0).count() as f64 / actions.len() as f64
}

#[test]
fn value_alignment_reaches_the_tilted_policy_in_each_state() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let n = 20_000;
    let states: Vec<f32> = (0..n).map(|_| random_state(&mut rng)).collect();
    let actions: Vec<f32> = (0..n).map(|_| behavior_action(&mut rng)).collect();
    let net = NetConfig { action_dim: 1, state_dim: 1, action_width: 32, state_width: 16, hidden: 80, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let behavior = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 0, &device).unwrap();
    let data = BehaviorData { actions: &actions, states: &states, action_dim: 1, state_dim: 1 };
    let pretraining = PretrainConfig { steps: 1500, batch_size: 256, learning_rate: 3e-3, decay: LearningRateDecay::Linear };
    let behavior = pretrain(behavior, data, &pretraining, 0, &device, None, |_, _| {}).unwrap();

    // K = 16 behavior draws per state, labelled by the state's reward.
    let (groups, k) = (4000, 16);
    let set_states: Vec<f32> = (0..groups).map(|_| random_state(&mut rng)).collect();
    let candidates: Vec<f32> = (0..groups * k).map(|_| behavior_action(&mut rng)).collect();
    let values = candidates.iter().enumerate().map(|(i, &a)| if a * set_states[i / k] > 0.0 { 1.0 } else { 0.0 }).collect();
    let set = AlignmentSet { k, action_dim: 1, state_dim: 1, states: set_states, actions: candidates, values };
    let config = AlignConfig { alpha: 2.0, beta: 1.0, learning_rate: 1e-3, decay: LearningRateDecay::Linear, batch_states: 64, steps: 800, ..AlignConfig::default() };
    let aligned = align(behavior.clone(), &set, &config, 0, &device, None, |_, _| {}).unwrap();

    let exact = 2f64.exp() / (1.0 + 2f64.exp());
    for state in [-1.0, 1.0] {
        let before = rewarded_share(&behavior.valid(), state, &Device::flex());
        let after = rewarded_share(&aligned.valid(), state, &Device::flex());
        println!("s = {state:+}: rewarded share, behavior {before:.3}, aligned {after:.3}, (M1) {exact:.3}");
        assert!((before - 0.5).abs() < 0.08, "the behavior model should ignore the state: {before:.3}");
        assert!((after - exact).abs() < 0.08, "s = {state}: aligned share {after:.3}, (M1) says {exact:.3}");
    }
}
