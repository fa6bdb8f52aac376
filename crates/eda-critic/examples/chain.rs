//! IQL on a 5-state chain (three dataset actions per state): learned V at expectile 0.9 next to
//! the in-support optimum (max over dataset actions) and the uniform behavior value, both
//! computed exactly by value iteration.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::{train_iql, Iql, IqlConfig, IqlNetConfig};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};

const N: usize = 5;
const GAMMA: f64 = 0.9;

/// `(reward, next state, terminal)` for action 0 (left), 1 (stay), 2 (right).
fn step(s: usize, a: usize) -> (f64, usize, bool) {
    match a {
        0 => (0.0, s.saturating_sub(1), false),
        1 => (0.05, s, false),
        _ if s == N - 1 => (1.0, s, true),
        _ => (0.0, s + 1, false),
    }
}

fn one_hot(s: usize) -> Vec<f32> {
    (0..N).map(|i| (i == s) as u8 as f32).collect()
}

fn values(backup: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let mut v = vec![0.0; N];
    for _ in 0..500 {
        v = (0..N).map(|s| backup(&(0..3).map(|a| step(s, a)).map(|(r, s2, d)| r + if d { 0.0 } else { GAMMA * v[s2] }).collect::<Vec<_>>())).collect();
    }
    v
}

fn main() {
    let mut c = TransitionColumns::default();
    for i in 0..1500 {
        let (s, a) = ((i / 3) % N, i % 3);
        let (r, s2, d) = step(s, a);
        c.observations.extend(one_hot(s));
        c.actions.push([-0.8, 0.0, 0.8][a]);
        c.rewards.push(r as f32);
        c.next_observations.extend(one_hot(s2));
        c.terminals.push(d);
        c.timeouts.push(false);
        c.episode_ids.push(i as u64);
    }
    let meta = TransitionsMeta { environment: "chain".into(), source: "example".into(), seed: 0, observation_dim: N, action_dim: 1 };
    let data = Transitions::new(meta, c, "chain").expect("a valid set");
    let device = Device::flex().autodiff();
    let iql = Iql::new(IqlNetConfig { state_dim: N, action_dim: 1, hidden: vec![64, 64], layer_norm: false }, 0, &device).expect("valid");
    let config = IqlConfig { expectile: 0.9, discount: GAMMA, target_rate: 0.01, learning_rate: 1e-3, batch_size: 256, steps: 4000, reward_scale: 1.0, conservative: None };
    let iql = train_iql(iql, &data, &config, 0, &device, None, |_, _| {}).expect("training").valid();
    let eye: Vec<f32> = (0..N).flat_map(one_hot).collect();
    let learned: Vec<f32> = iql.value(Tensor::from_data(TensorData::new(eye, [N, N]), &Device::flex())).into_data().iter::<f32>().collect();
    let optimum = values(|q| q.iter().cloned().fold(f64::MIN, f64::max));
    let behavior = values(|q| q.iter().sum::<f64>() / 3.0);
    println!("state | IQL V (tau 0.9) | in-support optimum | behavior value");
    for s in 0..N {
        println!("{s:>5} | {:>15.4} | {:>18.4} | {:>14.4}", learned[s], optimum[s], behavior[s]);
    }
}
