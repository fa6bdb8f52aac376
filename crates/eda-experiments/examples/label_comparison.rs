//! How several IQL critics label the same alignment set (issue 25; docs/robust-alignment.md,
//! "What the LayerNorm critic changes in the labels"). Each critic's Q on the set's candidates,
//! less its own shared lean (`critic_lean`), is turned into the recipe's labels
//! `softmax_k(tilt Q / std)`, `std` the mean within-state spread (the matched tilt of
//! `AlignConfig::matched_to`), and for each critic the example prints:
//!
//! - the label mass on candidates at the action box's edge (a coordinate with |a| >= 0.999),
//!   beside the share of such candidates (the mass of uniform labels);
//! - the mean within-state Spearman of Q with the candidates' closeness to the dataset's own
//!   action at the state (`-||a_k - a_data||`; each state is found in the dataset by its bits);
//!
//! - the mean within-state Spearman of Q with the candidates' smallness, `-||a_k||^2`, and the
//!   top-Q candidate's `||a||^2` against its state's mean (a preference for gentle actions
//!   shows as both positive and below), also for the set's stored labels (Q as trained);
//! - the within-state standard deviation of Q over the states: its mean (what the matched tilt
//!   divides by), median and 90th percentile, so a heavy tail that under-tilts the typical state
//!   shows;
//!
//! and for each pair of critics the mean within-state Spearman of their Qs.
//!
//! `label_comparison <tilt> <alignment_set.parquet> <dataset.parquet> <critic.ckpt>...`; a
//! locomotion run's log names each artifact's path.

use std::collections::HashMap;
use std::path::Path;

use burn::tensor::Device;
use eda_align::AlignmentSet;
use eda_critic::{Critic, Iql};
use eda_data::Transitions;
use eda_experiments::critic_lean::shared_lean;
use eda_experiments::critic_ranking::spearman;

/// A coordinate this close to +-1 counts as on the box's edge (the sampler clips there).
const EDGE: f32 = 0.999;

/// `critic`'s Q on every candidate of `set`, less its shared lean.
fn lean_free_q(critic: &Iql, set: &AlignmentSet, device: &Device) -> Result<Vec<f32>, String> {
    let states: Vec<f32> = set.states.chunks_exact(set.state_dim).flat_map(|s| s.iter().copied().cycle().take(set.k * set.state_dim)).collect();
    let q = critic.q_values(&states, &set.actions, 8192, device).map_err(|e| e.to_string())?;
    let lean = shared_lean(&AlignmentSet { values: q.clone(), ..set.clone() })?;
    Ok(lean.remove(&q, &set.actions))
}

/// The recipe's labels on `set` with `q` as its values: `softmax_k(tilt q / std)`, `std` the
/// spread that the matched tilt reads ([`eda_align::LabelStatistics::within_state_std`]).
fn labels(set: &AlignmentSet, q: &[f32], tilt: f64) -> Vec<f64> {
    let set = AlignmentSet { values: q.to_vec(), ..set.clone() };
    let std = set.label_statistics(1.0).within_state_std;
    set.values.chunks_exact(set.k).flat_map(|g| {
        let top = g.iter().map(|&v| f64::from(v)).fold(f64::NEG_INFINITY, f64::max);
        let weights: Vec<f64> = g.iter().map(|&v| (tilt * (f64::from(v) - top) / std).exp()).collect();
        let total: f64 = weights.iter().sum();
        weights.into_iter().map(move |w| w / total)
    }).collect()
}

/// The mean over states of `spearman(x, y)` within each state's K candidates.
fn within_state_spearman(x: &[f64], y: &[f64], k: usize) -> f64 {
    let states = x.len() / k;
    (0..states).map(|i| spearman(&x[i * k..(i + 1) * k], &y[i * k..(i + 1) * k])).sum::<f64>() / states as f64
}

/// The mean within-state Spearman of `q` with the candidates' smallness `-||a_k||^2`, and the
/// mean `||a||^2` of each state's top-`q` candidate and of all its candidates.
fn smallness_preference(set: &AlignmentSet, q: &[f64]) -> (f64, f64, f64) {
    let (k, a) = (set.k, set.action_dim);
    let smallness: Vec<f64> = set.actions.chunks_exact(a).map(|x| -x.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>()).collect();
    let (mut top_norm, mut mean_norm) = (0.0, 0.0);
    for (g, n) in q.chunks_exact(k).zip(smallness.chunks_exact(k)) {
        let top = (0..k).max_by(|&x, &y| g[x].total_cmp(&g[y])).expect("k >= 1");
        top_norm -= n[top];
        mean_norm -= n.iter().sum::<f64>() / k as f64;
    }
    (within_state_spearman(q, &smallness, k), top_norm / set.len() as f64, mean_norm / set.len() as f64)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [tilt, set_path, data_path, critics @ ..] = args.as_slice() else {
        eprintln!("usage: label_comparison <tilt> <alignment_set.parquet> <dataset.parquet> <critic.ckpt>...");
        std::process::exit(2)
    };
    let fail = |what: &str, e: String| -> ! {
        eprintln!("error: {what}: {e}");
        std::process::exit(1)
    };
    let tilt: f64 = tilt.parse().unwrap_or_else(|e: std::num::ParseFloatError| fail("tilt", e.to_string()));
    let device = Device::default();
    let set = AlignmentSet::read_parquet(Path::new(set_path)).unwrap_or_else(|e| fail(set_path, e.to_string()));
    let data = Transitions::read_parquet(Path::new(data_path)).unwrap_or_else(|e| fail(data_path, e.to_string()));
    let (k, a, s) = (set.k, set.action_dim, set.state_dim);
    if (data.meta().observation_dim, data.meta().action_dim) != (s, a) {
        fail(data_path, format!("|S|, |A| = {}, {}; the alignment set has {s}, {a}", data.meta().observation_dim, data.meta().action_dim));
    }

    // Each state's dataset action, found by the state's bits.
    let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<u32>>();
    let index: HashMap<Vec<u32>, usize> = data.observations().chunks_exact(s).enumerate().map(|(i, x)| (bits(x), i)).collect();
    let found: Vec<Option<usize>> = set.states.chunks_exact(s).map(|x| index.get(&bits(x)).copied()).collect();
    let closeness: Vec<f64> = (0..set.len() * k).map(|row| match found[row / k] {
        Some(t) => -set.actions[row * a..(row + 1) * a].iter().zip(&data.actions()[t * a..(t + 1) * a]).map(|(x, y)| f64::from(x - y).powi(2)).sum::<f64>().sqrt(),
        None => 0.0,
    }).collect();
    let with_data: Vec<usize> = (0..set.len()).filter(|&i| found[i].is_some()).collect();
    let pick = |v: &[f64]| with_data.iter().flat_map(|&i| v[i * k..(i + 1) * k].to_vec()).collect::<Vec<f64>>();
    let edge: Vec<f64> = set.actions.chunks_exact(a).map(|x| f64::from(u8::from(x.iter().any(|v| v.abs() >= EDGE)))).collect();
    println!("{} states x {k} candidates, {} found in the dataset; {:.3} of the candidates at the box's edge", set.len(), with_data.len(), edge.iter().sum::<f64>() / edge.len() as f64);

    let stored: Vec<f64> = set.values.iter().map(|&v| f64::from(v)).collect();
    let (rho, top, mean) = smallness_preference(&set, &stored);
    println!("the set's own labels (Q as trained): spearman(Q, -|a|^2) {rho:.3} | |a|^2 of the top-Q candidate {top:.3} against the candidates' {mean:.3}");

    let lean_free: Vec<Vec<f32>> = critics.iter().map(|path| {
        let critic: Iql = eda_models::checkpoint::load(Path::new(path), &device).unwrap_or_else(|e| fail(path, e.to_string()));
        lean_free_q(&critic, &set, &device).unwrap_or_else(|e| fail(path, e))
    }).collect();
    let qs: Vec<Vec<f64>> = lean_free.iter().map(|q| q.iter().map(|&v| f64::from(v)).collect()).collect();
    for (i, q) in qs.iter().enumerate() {
        let w = labels(&set, &lean_free[i], tilt);
        let edge_mass = w.iter().zip(&edge).map(|(w, e)| w * e).sum::<f64>() / set.len() as f64;
        println!("critic {i} ({}): label mass at the edge {edge_mass:.3} | spearman(Q, closeness to the data's action) {:.3}", critics[i], within_state_spearman(&pick(q), &pick(&closeness), k));
        let (rho, top, mean) = smallness_preference(&set, q);
        println!("  less its lean: spearman(Q, -|a|^2) {rho:.3} | |a|^2 of the top-Q candidate {top:.3} against the candidates' {mean:.3}");
        let mut spread: Vec<f64> = q.chunks_exact(k).map(|g| {
            let mean = g.iter().sum::<f64>() / k as f64;
            (g.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / k as f64).sqrt()
        }).collect();
        spread.sort_by(f64::total_cmp);
        let at = |p: f64| spread[((spread.len() - 1) as f64 * p).round() as usize];
        println!("  within-state std of Q: mean {:.4}, median {:.4}, 90th percentile {:.4}", spread.iter().sum::<f64>() / spread.len() as f64, at(0.5), at(0.9));
    }
    for i in 0..qs.len() {
        for j in i + 1..qs.len() {
            println!("critics {i} and {j}: within-state spearman {:.3}", within_state_spearman(&qs[i], &qs[j], k));
        }
    }
}
