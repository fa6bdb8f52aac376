//! Speed of the critic's hot path, in eda-models' table format: one IQL update (V step, Q step,
//! target EMA) and one AWR step at the reference locomotion sizes.
//!
//! GEMM FLOPs only: the target Q forward, V forward on s and s', the online Q forward, and
//! twice the forward again for each backward pass.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use eda_models::benchmark::{time_median, BenchRow};
use eda_models::{standard_normal, Adam};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::awr::awr_loss;
use crate::iql_training::{graph_update, update};
use crate::transition_batch::TransitionBatch;
use crate::{diffusion_ql_loss, diffusion_ql_loss_and_gradients, Critic, DeterministicPolicy, DeterministicPolicyConfig, DiffusionQlConfig, Iql, IqlConfig, IqlNetConfig};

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
        uniform_inputs: None,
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
    let normed = if net.layer_norm { ", LayerNorm in Q" } else { "" };
    BenchRow { name: format!("IQL update (V, twin Q, EMA), batch {batch}{normed}{label}"), millis, gflop: 2.0 * macs * batch as f64 / 1e9, throughput: None }
}

/// One Diffusion-QL policy step at `batch` (BC loss, the 5-step chain, the critic's Q and the
/// backward pass through all of it, Adam) on a frozen IQL critic of `critic` widths, as
/// `train_diffusion_ql` takes it on Flex (on the host), or through burn's autodiff for the A/B
/// row. GEMM FLOPs: six forward passes of the net (BC and five chain steps) and twice each
/// again for their backward passes, plus the twin Q's forward and input-gradient passes.
pub fn diffusion_ql_step(net: &eda_models::NetConfig, critic: &[usize], batch: usize, device: &Device, autodiff: bool) -> BenchRow {
    use eda_models::{EpsNet, EpsNetConfig, HostEpsNet};
    let ad = device.clone().autodiff();
    let config = DiffusionQlConfig::default();
    let chain = config.chain();
    let (s, a) = (net.state_dim, net.action_dim);
    let iql = Iql::new(IqlNetConfig { state_dim: s, action_dim: a, hidden: critic.to_vec(), layer_norm: false }, 0, &ad).expect("benchmark config is valid").no_grad();
    let host_critic = iql.host().expect("IQL has a host path");
    let mut policy = Some(EpsNet::new(EpsNetConfig { net: net.clone(), schedule: chain.schedule }, 0, &ad).expect("benchmark config is valid"));
    let mut adam = Adam::new(3e-4);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (low, high) = (vec![-1.0f32; a], vec![1.0f32; a]);
    let millis = time_median(2, 7, || {
        let states = standard_normal(batch, s, &mut rng, &ad);
        let actions = standard_normal(batch, a, &mut rng, &ad).clamp(-1.0, 1.0);
        let p = policy.take().unwrap();
        policy = Some(if autodiff {
            let loss = diffusion_ql_loss(&p, &chain, &iql, states, actions, config.eta, (&low, &high), &mut rng);
            adam.step(p, loss).expect("finite loss").0
        } else {
            let host = |t: Tensor<2>| t.into_data().iter::<f32>().collect::<Vec<f32>>();
            let (loss, grads) = diffusion_ql_loss_and_gradients(&HostEpsNet::of(&p), &chain, &host_critic, &host(states), &host(actions), config.eta, (&low, &high), &mut rng);
            adam.apply(p, grads, loss).expect("finite loss").0
        });
    });
    let q = mlp_macs(&[&[s + a], critic, &[1]].concat());
    let macs = 3.0 * 6.0 * eda_models::benchmark::forward_macs(net, a) + 2.0 * 2.0 * q;
    let label = if autodiff { ", burn's autodiff" } else { "" };
    BenchRow { name: format!("Diffusion-QL step (T = {}), batch {batch}{label}", config.chain_steps), millis, gflop: 2.0 * macs * batch as f64 / 1e9, throughput: None }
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

/// The crate's table at the reference sizes (|S| = 17, |A| = 6, 256-256 networks), plain and
/// with LayerNorm in the Q networks (`IqlNetConfig::layer_norm`).
pub fn reference_table(device: &Device) -> Vec<BenchRow> {
    let net = IqlNetConfig::default();
    let normed = IqlNetConfig { layer_norm: true, ..net.clone() };
    vec![
        iql_update(&net, 256, device),
        iql_update_autodiff(&net, 256, device),
        iql_update(&normed, 256, device),
        iql_update_autodiff(&normed, 256, device),
        iql_update(&net, 1024, device),
        iql_update_autodiff(&net, 1024, device),
        awr_step(&net, 256, device),
    ]
}
