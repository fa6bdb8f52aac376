//! AWR against its analytic target, and its weights against their definition.
//!
//! For one state, the weighted squared error E_i w_i ||pi - a_i||^2 is minimised by the
//! weighted mean sum_i w_i a_i / sum_i w_i; advantage weights are exp(beta (Q - V)) clipped.

use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::{advantage_weights, train_awr, AwrConfig, Critic, DeterministicPolicy, DeterministicPolicyConfig, Iql, IqlNetConfig};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use eda_models::LearningRateDecay;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Two states (one-hot), actions scattered around a different center in each.
fn two_state_data(rows: usize, rng: &mut ChaCha8Rng) -> Transitions {
    let mut c = TransitionColumns::default();
    for i in 0..rows {
        let s = i % 2;
        c.observations.extend(if s == 0 { [1.0, 0.0] } else { [0.0, 1.0] });
        c.next_observations.extend([0.0, 0.0]);
        let center = if s == 0 { -0.3 } else { 0.4 };
        c.actions.push(center + rng.random_range(-0.5f32..0.5));
        c.rewards.push(0.0);
        c.terminals.push(true);
        c.timeouts.push(false);
        c.episode_ids.push(i as u64);
    }
    let meta = TransitionsMeta { environment: "test".into(), source: "two states".into(), seed: 0, observation_dim: 2, action_dim: 1 };
    Transitions::new(meta, c, "two states").unwrap()
}

#[test]
fn awr_converges_to_the_weighted_mean_action() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let data = two_state_data(2000, &mut rng);
    // Weights favouring large actions, spread over two orders of magnitude.
    let weights: Vec<f32> = data.actions().iter().map(|a| (3.0 * a).exp()).collect();
    let expected: Vec<f64> = (0..2)
        .map(|s| {
            let (num, den) = data.actions().iter().zip(&weights).skip(s).step_by(2).fold((0.0, 0.0), |(n, d), (&a, &w)| (n + (w * a) as f64, d + w as f64));
            num / den
        })
        .collect();
    let device = Device::flex().autodiff();
    let policy = DeterministicPolicy::new(DeterministicPolicyConfig { state_dim: 2, action_dim: 1, hidden: vec![32], action_box: Some((vec![-1.0], vec![1.0])) }, 0, &device).unwrap();
    let config = AwrConfig { steps: 1500, batch_size: 256, learning_rate: 3e-3, decay: LearningRateDecay::Linear, ..AwrConfig::default() };
    let policy = train_awr(policy, &data, &weights, &config, 0, &device, None, |_, _| {}).unwrap();
    let states = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0.0, 0.0, 1.0], [2, 2]), &device);
    let acted: Vec<f32> = policy.act(states).into_data().iter::<f32>().collect();
    let plain_means = [-0.3, 0.4];
    eprintln!("AWR actions {acted:.4?}, weighted means {expected:.4?}, unweighted centers {plain_means:?}");
    for s in 0..2 {
        assert!((acted[s] as f64 - expected[s]).abs() < 0.01, "state {s}: {} vs weighted mean {}", acted[s], expected[s]);
        assert!((expected[s] - plain_means[s]).abs() > 0.1, "the weighting must matter");
    }
}

#[test]
fn advantage_weights_are_clipped_exponentiated_advantages() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let data = two_state_data(64, &mut rng);
    let device = Device::flex();
    let critic = Iql::new(IqlNetConfig { state_dim: 2, action_dim: 1, hidden: vec![8], layer_norm: false }, 3, &device).unwrap();
    // The clip set at the median unclipped weight, so half the rows hit it.
    let unclipped = advantage_weights(&critic, &data, &AwrConfig { inverse_temperature: 10.0, max_weight: 1e30, ..AwrConfig::default() }, &device).unwrap();
    let mut sorted = unclipped.clone();
    sorted.sort_by(f32::total_cmp);
    let max_weight = sorted[32] as f64;
    let config = AwrConfig { inverse_temperature: 10.0, max_weight, ..AwrConfig::default() };
    let weights = advantage_weights(&critic, &data, &config, &device).unwrap();
    let q = critic.q_values(data.observations(), data.actions(), 16, &device).unwrap();
    let v: Vec<f32> = critic.value(Tensor::from_data(TensorData::new(data.observations().to_vec(), [64, 2]), &device)).into_data().iter::<f32>().collect();
    let mut clipped = 0;
    for i in 0..64 {
        let hand = ((10.0 * (q[i] - v[i]) as f64).exp()).min(max_weight);
        clipped += (hand == max_weight) as usize;
        assert!((weights[i] as f64 - hand).abs() <= 1e-4 * hand + 1e-30, "row {i}: {} vs {hand}", weights[i]);
    }
    assert!(clipped > 0 && clipped < 64, "the test should see both clipped and unclipped weights ({clipped} clipped)");
}
