//! IQL against answers computed exactly by dynamic programming over the dataset.
//!
//! A 5-state chain with one continuous action, three actions in the data at every state:
//! left (-0.8), stay (0, reward 0.05) and right (0.8; from the last state: reward 1 and the
//! episode terminates). Every (state, action) pair appears equally often, so the tau-expectile
//! over the dataset's actions is that of three equally weighted values, and
//! - tau -> 1 gives the in-support optimum V*(s) = max_a [r + gamma (1 - d) V*(s')],
//! - tau = 0.5 gives the uniform behavior policy's value (SARSA).
//! A second, crafted set checks terminals (no bootstrap) against time-limit cuts (bootstrap).

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::{train_iql, Critic, Iql, IqlConfig, IqlNetConfig};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};

const GAMMA: f64 = 0.9;
const STATES: usize = 5;
const ACTIONS: [f32; 3] = [-0.8, 0.0, 0.8];

fn one_hot(s: usize, n: usize) -> Vec<f32> {
    (0..n).map(|i| if i == s { 1.0 } else { 0.0 }).collect()
}

/// `(reward, next state, terminal)` of action `a` in state `s`.
fn chain_step(s: usize, a: usize) -> (f32, usize, bool) {
    match a {
        0 => (0.0, s.saturating_sub(1), false),
        1 => (0.05, s, false),
        _ if s == STATES - 1 => (1.0, s, true),
        _ => (0.0, s + 1, false),
    }
}

/// `(state, action, reward, next state, terminal, timeout)` rows as a transition set.
fn transitions(rows: &[(usize, f32, f32, usize, bool, bool)], states: usize, copies: usize) -> Transitions {
    let mut c = TransitionColumns::default();
    for (i, &(s, a, r, s2, terminal, timeout)) in rows.iter().cycle().take(rows.len() * copies).enumerate() {
        c.observations.extend(one_hot(s, states));
        c.actions.push(a);
        c.rewards.push(r);
        c.next_observations.extend(one_hot(s2, states));
        c.terminals.push(terminal);
        c.timeouts.push(timeout);
        c.episode_ids.push(i as u64);
    }
    let meta = TransitionsMeta { environment: "test/chain".into(), source: "crafted".into(), seed: 0, observation_dim: states, action_dim: 1 };
    Transitions::new(meta, c, "crafted chain").unwrap()
}

/// The tau-expectile of equally weighted `values` (bisection on the first-order condition).
fn expectile(values: &[f64], tau: f64) -> f64 {
    let (mut lo, mut hi) = (values.iter().cloned().fold(f64::MAX, f64::min), values.iter().cloned().fold(f64::MIN, f64::max));
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        let slope: f64 = values.iter().map(|&x| if x > m { tau * (x - m) } else { (1.0 - tau) * (x - m) }).sum();
        if slope > 0.0 { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// Value iteration over the chain with `backup` combining the three action values of a state.
fn chain_values(backup: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let mut v = vec![0.0; STATES];
    for _ in 0..2000 {
        v = (0..STATES)
            .map(|s| {
                let q: Vec<f64> = (0..3).map(|a| chain_step(s, a)).map(|(r, s2, d)| r as f64 + if d { 0.0 } else { GAMMA * v[s2] }).collect();
                backup(&q)
            })
            .collect();
    }
    v
}

fn chain_data() -> Transitions {
    let rows: Vec<_> = (0..STATES)
        .flat_map(|s| (0..3).map(move |a| (s, a)))
        .map(|(s, a)| {
            let (r, s2, d) = chain_step(s, a);
            (s, ACTIONS[a], r, s2, d, false)
        })
        .collect();
    transitions(&rows, STATES, 100)
}

fn config(expectile: f64, steps: usize) -> IqlConfig {
    IqlConfig { expectile, discount: GAMMA, target_rate: 0.01, learning_rate: 1e-3, batch_size: 256, steps, reward_scale: 1.0, conservative: None }
}

fn net(states: usize, layer_norm: bool) -> IqlNetConfig {
    IqlNetConfig { state_dim: states, action_dim: 1, hidden: vec![64, 64], layer_norm }
}

/// V(s) of the trained critic for every one-hot state.
fn learned_values(iql: &Iql, states: usize) -> Vec<f64> {
    let device = Device::flex();
    let eye: Vec<f32> = (0..states).flat_map(|s| one_hot(s, states)).collect();
    let v = iql.value(Tensor::from_data(TensorData::new(eye, [states, states]), &device));
    v.into_data().iter::<f32>().map(f64::from).collect()
}

fn max_relative_error(learned: &[f64], exact: &[f64]) -> f64 {
    learned.iter().zip(exact).map(|(l, e)| ((l - e) / e).abs()).fold(0.0, f64::max)
}

fn train(data: &Transitions, states: usize, config: &IqlConfig) -> Iql {
    train_with(data, states, config, false)
}

fn train_with(data: &Transitions, states: usize, config: &IqlConfig, layer_norm: bool) -> Iql {
    let device = Device::flex().autodiff();
    let iql = Iql::new(net(states, layer_norm), 1, &device).unwrap();
    train_iql(iql, data, config, 2, &device, None, |_, _| {}).unwrap().valid()
}

#[test]
fn high_expectile_approaches_the_in_support_optimum() {
    let tau = 0.99;
    let optimal = chain_values(|q| q.iter().cloned().fold(f64::MIN, f64::max));
    let expectile_fixed_point = chain_values(|q| expectile(q, tau));
    let learned = learned_values(&train(&chain_data(), STATES, &config(tau, 6000)), STATES);
    let vs_optimal = max_relative_error(&learned, &optimal);
    let vs_fixed_point = max_relative_error(&learned, &expectile_fixed_point);
    eprintln!("tau {tau}: learned V {learned:.4?}\n  in-support optimum {optimal:.4?}: max relative error {vs_optimal:.4}\n  exact tau-expectile DP {expectile_fixed_point:.4?}: max relative error {vs_fixed_point:.4}");
    assert!(vs_fixed_point < 0.03, "IQL misses its own fixed point by {vs_fixed_point}");
    assert!(vs_optimal < 0.04, "IQL at tau {tau} misses the in-support optimum by {vs_optimal}");
}

/// The same fixed point with LayerNorm in both Q networks (`IqlNetConfig::layer_norm`, trained
/// by the host step), a checkpoint of it that gives the same Q after loading, and its host
/// critic's Q equal to burn's to rounding.
#[test]
fn a_critic_with_layer_norm_reaches_the_same_fixed_point_and_survives_a_checkpoint() {
    let tau = 0.99;
    let expectile_fixed_point = chain_values(|q| expectile(q, tau));
    let iql = train_with(&chain_data(), STATES, &config(tau, 6000), true);
    let learned = learned_values(&iql, STATES);
    let error = max_relative_error(&learned, &expectile_fixed_point);
    eprintln!("layer norm, tau {tau}: learned V {learned:.4?}, exact {expectile_fixed_point:.4?}: max relative error {error:.4}");
    assert!(error < 0.03, "IQL with LayerNorm misses its fixed point by {error}");

    let device = Device::flex();
    let path = std::env::temp_dir().join(format!("eda-iql-layer-norm-{}.ckpt", std::process::id()));
    eda_models::checkpoint::save(&iql, &path).unwrap();
    let loaded: Iql = eda_models::checkpoint::load(&path, &device).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert!(loaded.config().layer_norm);
    let states: Vec<f32> = (0..STATES).flat_map(|s| one_hot(s, STATES)).collect();
    let q = |c: &Iql| -> Vec<f32> {
        let s = Tensor::from_data(TensorData::new(states.clone(), [STATES, STATES]), &device);
        let a = Tensor::from_data(TensorData::new(vec![0.8f32; STATES], [STATES, 1]), &device);
        c.q(s, a).into_data().iter::<f32>().collect()
    };
    assert_eq!(q(&iql), q(&loaded));
    let (host_q, _) = iql.host().expect("a host critic").q_and_action_gradient(&states, &vec![0.8f32; STATES], STATES);
    let burn_q = q(&iql);
    assert!(host_q.iter().zip(&burn_q).all(|(h, b)| (h - b).abs() <= 1e-5 * (1.0 + b.abs())), "host Q {host_q:?} against {burn_q:?}");
}

#[test]
fn median_expectile_gives_the_behavior_value() {
    let sarsa = chain_values(|q| q.iter().sum::<f64>() / q.len() as f64);
    let optimal = chain_values(|q| q.iter().cloned().fold(f64::MIN, f64::max));
    let learned = learned_values(&train(&chain_data(), STATES, &config(0.5, 4000)), STATES);
    let vs_sarsa = max_relative_error(&learned, &sarsa);
    eprintln!("tau 0.5: learned V {learned:.4?}\n  behavior (SARSA) value {sarsa:.4?}: max relative error {vs_sarsa:.4}\n  (in-support optimum {optimal:.4?})");
    assert!(vs_sarsa < 0.03, "IQL at tau 0.5 misses the behavior value by {vs_sarsa}");
    assert!(max_relative_error(&learned, &optimal) > 0.2, "the two answers must be distinguishable");
}

/// States 0 -> 1 end in a terminal; states 2 -> 3 end in a time-limit cut. States 1 and 3 both
/// loop on themselves with reward 0.5, worth 0.5 / (1 - gamma) = 5. So Q(0) = 1 (no
/// bootstrap through the terminal) and Q(2) = 1 + gamma 5 = 5.5 (bootstrap through the cut).
#[test]
fn terminals_stop_bootstrapping_and_timeouts_do_not() {
    let rows = [(0, 0.0, 1.0, 1, true, false), (1, 0.0, 0.5, 1, false, false), (2, 0.0, 1.0, 3, false, true), (3, 0.0, 0.5, 3, false, false)];
    let data = transitions(&rows, 4, 64);
    let iql = train(&data, 4, &IqlConfig { target_rate: 0.02, ..config(0.5, 3000) });
    let device = Device::flex();
    let states: Vec<f32> = (0..4).flat_map(|s| one_hot(s, 4)).collect();
    let q = iql.q_values(&states, &[0.0; 4], 64, &device).unwrap();
    let loop_value = 0.5 / (1.0 - GAMMA);
    let expected = [1.0, loop_value, 1.0 + GAMMA * loop_value, loop_value];
    eprintln!("Q {q:.4?}, expected {expected:.4?}");
    for (s, (&q, e)) in q.iter().zip(expected).enumerate() {
        assert!((q as f64 - e).abs() < 0.03 * e, "state {s}: Q = {q}, expected {e}");
    }
}
