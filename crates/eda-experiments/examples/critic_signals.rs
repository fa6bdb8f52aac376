//! Two offline signals of whether a trained IQL critic ranks a state's candidate actions
//! (issue 25; docs/robust-alignment.md, "Offline signals of the critic's ranking"):
//!
//! - the twin Qs' agreement on an alignment set: per state, Spearman's correlation of Q1 with Q2
//!   over its K candidates (each less its own shared lean, `critic_lean`), and the share of
//!   the within-state variance that is the twins' disagreement, `var((Q1 - Q2) / 2)` over
//!   `var((Q1 + Q2) / 2)`;
//! - on the dataset's own actions, the correlation of the critic's advantage `Q - V` with the
//!   realised return's excess `G - V` (discount 0.99, rewards times the critic's reward
//!   scale; transitions within 300 steps of a time-limit cut are left out, since their G is
//!   cut short).
//!
//! `critic_signals <critic.ckpt> <alignment_set.parquet> <dataset.parquet> <reward_scale>`; a
//! locomotion run's log names each artifact's path, its record the reward scale.

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use eda_align::AlignmentSet;
use eda_critic::{Critic, Iql};
use eda_data::Transitions;
use eda_experiments::critic_lean::shared_lean;
use eda_experiments::critic_ranking::{pearson, spearman};

const DISCOUNT: f64 = 0.99;
const CUT_MARGIN: usize = 300;

fn variance(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
}

/// `f` on `rows` rows of `states` and `actions`, in chunks.
fn batched(rows: usize, state_dim: usize, action_dim: usize, states: &[f32], actions: &[f32], device: &Device, mut f: impl FnMut(Tensor<2>, Tensor<2>)) {
    for start in (0..rows).step_by(8192) {
        let b = 8192.min(rows - start);
        let s = Tensor::from_data(TensorData::new(states[start * state_dim..(start + b) * state_dim].to_vec(), [b, state_dim]), device);
        let a = Tensor::from_data(TensorData::new(actions[start * action_dim..(start + b) * action_dim].to_vec(), [b, action_dim]), device);
        f(s, a);
    }
}

/// Mean within-state Spearman of Q1 against Q2, and the disagreement's share of the variance.
fn twin_agreement(iql: &Iql, set: &AlignmentSet, device: &Device) -> Result<(f64, f64), String> {
    let (k, n) = (set.k, set.len());
    let states: Vec<f32> = (0..n * k).flat_map(|row| set.states[row / k * set.state_dim..(row / k + 1) * set.state_dim].to_vec()).collect();
    let (mut q1, mut q2) = (Vec::new(), Vec::new());
    batched(n * k, set.state_dim, set.action_dim, &states, &set.actions, device, |s, a| {
        let (x, y) = iql.target_q().both(s, a);
        q1.extend(x.into_data().iter::<f32>());
        q2.extend(y.into_data().iter::<f32>());
    });
    let lean_free = |q: Vec<f32>| shared_lean(&AlignmentSet { values: q.clone(), ..set.clone() }).map(|lean| lean.remove(&q, &set.actions));
    let (q1, q2) = (lean_free(q1)?, lean_free(q2)?);
    let (mut agreement, mut disagreement, mut signal) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let x: Vec<f64> = q1[i * k..(i + 1) * k].iter().map(|&v| f64::from(v)).collect();
        let y: Vec<f64> = q2[i * k..(i + 1) * k].iter().map(|&v| f64::from(v)).collect();
        agreement += spearman(&x, &y);
        disagreement += variance(&x.iter().zip(&y).map(|(a, b)| (a - b) / 2.0).collect::<Vec<_>>());
        signal += variance(&x.iter().zip(&y).map(|(a, b)| (a + b) / 2.0).collect::<Vec<_>>());
    }
    Ok((agreement / n as f64, disagreement / signal))
}

/// Spearman and Pearson of `Q - V` against `G - V` on the dataset's transitions.
fn advantage_against_return(iql: &Iql, data: &Transitions, reward_scale: f64, device: &Device) -> (f64, f64, usize) {
    let (s, a, n) = (data.meta().observation_dim, data.meta().action_dim, data.len());
    let (mut q, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
    batched(n, s, a, data.observations(), data.actions(), device, |states, actions| {
        q.extend(iql.q(states.clone(), actions).into_data().iter::<f32>().map(f64::from));
        v.extend(iql.value(states).into_data().iter::<f32>().map(f64::from));
    });
    let (rewards, terminals, episodes) = (data.rewards(), data.terminals(), data.episode_ids());
    let (mut advantage, mut excess) = (Vec::new(), Vec::new());
    let mut end = n;
    while end > 0 {
        let mut start = end - 1;
        while start > 0 && episodes[start - 1] == episodes[end - 1] {
            start -= 1;
        }
        let mut g = 0.0;
        for i in (start..end).rev() {
            g = reward_scale * f64::from(rewards[i]) + DISCOUNT * g;
            if terminals[end - 1] || end - i > CUT_MARGIN {
                advantage.push(q[i] - v[i]);
                excess.push(g - v[i]);
            }
        }
        end = start;
    }
    (spearman(&advantage, &excess), pearson(&advantage, &excess), advantage.len())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [critic, set, data, scale] = args.as_slice() else {
        eprintln!("usage: critic_signals <critic.ckpt> <alignment_set.parquet> <dataset.parquet> <reward_scale>");
        std::process::exit(2)
    };
    let fail = |what: &str, e: String| -> ! {
        eprintln!("error: {what}: {e}");
        std::process::exit(1)
    };
    let device = Device::default();
    let iql: Iql = eda_models::checkpoint::load(Path::new(critic), &device).unwrap_or_else(|e| fail(critic, e.to_string()));
    let set = AlignmentSet::read_parquet(Path::new(set)).unwrap_or_else(|e| fail(set, e.to_string()));
    let data = Transitions::read_parquet(Path::new(data)).unwrap_or_else(|e| fail(data, e.to_string()));
    let scale: f64 = scale.parse().unwrap_or_else(|e: std::num::ParseFloatError| fail("reward_scale", e.to_string()));
    let (twin_spearman, disagreement) = twin_agreement(&iql, &set, &device).unwrap_or_else(|e| fail("alignment set", e));
    let (adv_spearman, adv_pearson, kept) = advantage_against_return(&iql, &data, scale, &device);
    println!("twin spearman {twin_spearman:.3} | twin disagreement / signal {disagreement:.3} | spearman(Q - V, G - V) {adv_spearman:.3} | pearson {adv_pearson:.3} | {kept} of {} transitions", data.len());
}
