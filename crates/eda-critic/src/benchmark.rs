//! Speed of the critic's hot path, in eda-models' table format: one IQL update (V step, Q step,
//! target EMA) and one AWR step at the reference locomotion sizes.
//!
//! GEMM FLOPs only: the target Q forward, V forward on s and s', the online Q forward, and
//! twice the forward again for each backward pass.

use burn::tensor::{Device, Tensor};
use eda_models::benchmark::{time_median, BenchRow};
use eda_models::{standard_normal, Adam};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::awr::awr_loss;
use crate::iql_training::{graph_update, update};
use crate::transition_batch::TransitionBatch;
use crate::{DeterministicPolicy, DeterministicPolicyConfig, Iql, IqlConfig, IqlNetConfig};

fn mlp_macs(sizes: &[usize]) -> f64 {
    sizes.windows(2).map(|w| (w[0] * w[1]) as f64).sum()
}

fn random_batch(batch: usize, net: &IqlNetConfig, rng: &mut ChaCha8Rng, device: &Device) -> TransitionBatch {
    TransitionBatch {
        states: standard_normal(batch, net.state_dim, rng, device),
        actions: standard_normal(batch, net.action_dim, rng, device).clamp(-1.0, 1.0),
        rewards: standard_normal(batch, 1, rng, device).squeeze_dim(1),
        next_states: standard_normal(batch, net.state_dim, rng, device),
        dones: Tensor::zeros([batch], device),
    }
}

/// One IQL update at `batch`.
pub fn iql_update(net: &IqlNetConfig, batch: usize, device: &Device) -> BenchRow {
    timed_update(net, batch, device, update, "")
}

/// The same update with burn's autodiff forming the gradients, for the A/B row.
pub fn iql_update_autodiff(net: &IqlNetConfig, batch: usize, device: &Device) -> BenchRow {
    timed_update(net, batch, device, graph_update, ", burn's autodiff")
}

type Update = fn(Iql, &mut Adam, TransitionBatch, &IqlConfig) -> Result<(Iql, crate::IqlLosses), crate::CriticError>;

fn timed_update(net: &IqlNetConfig, batch: usize, device: &Device, update: Update, label: &str) -> BenchRow {
    let ad = device.clone().autodiff();
    let mut iql = Some(Iql::new(net.clone(), 0, &ad).expect("benchmark config is valid"));
    let mut adam = Adam::new(3e-4);
    let config = IqlConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let millis = time_median(3, 15, || {
        let b = random_batch(batch, net, &mut rng, &ad);
        iql = Some(update(iql.take().unwrap(), &mut adam, b, &config).expect("finite losses").0);
    });
    let q = mlp_macs(&[&[net.state_dim + net.action_dim], net.hidden.as_slice(), &[1]].concat());
    let v = mlp_macs(&[&[net.state_dim], net.hidden.as_slice(), &[1]].concat());
    let macs = 2.0 * q + 3.0 * v + v + 2.0 * 3.0 * q;
    BenchRow { name: format!("IQL update (V, twin Q, EMA), batch {batch}{label}"), millis, gflop: 2.0 * macs * batch as f64 / 1e9, throughput: None }
}

/// One AWR policy step at `batch`.
pub fn awr_step(net: &IqlNetConfig, batch: usize, device: &Device) -> BenchRow {
    let ad = device.clone().autodiff();
    let config = DeterministicPolicyConfig { state_dim: net.state_dim, action_dim: net.action_dim, hidden: net.hidden.clone(), action_box: None };
    let mut policy = Some(DeterministicPolicy::new(config, 0, &ad).expect("benchmark config is valid"));
    let mut adam = Adam::new(3e-4);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let millis = time_median(3, 15, || {
        let s = standard_normal(batch, net.state_dim, &mut rng, &ad);
        let a = standard_normal(batch, net.action_dim, &mut rng, &ad);
        let loss = awr_loss(policy.as_ref().unwrap(), s, a, Tensor::ones([batch], &ad));
        policy = Some(adam.step(policy.take().unwrap(), loss).expect("finite loss").0);
    });
    let macs = 3.0 * mlp_macs(&[&[net.state_dim], net.hidden.as_slice(), &[net.action_dim]].concat());
    BenchRow { name: format!("AWR policy step, batch {batch}"), millis, gflop: 2.0 * macs * batch as f64 / 1e9, throughput: None }
}

/// The crate's table at the reference sizes (|S| = 17, |A| = 6, 256-256 networks).
pub fn reference_table(device: &Device) -> Vec<BenchRow> {
    let net = IqlNetConfig::default();
    vec![iql_update(&net, 256, device), iql_update_autodiff(&net, 256, device), iql_update(&net, 1024, device), iql_update_autodiff(&net, 1024, device), awr_step(&net, 256, device)]
}
