//! Diffusion-QL against a bandit whose answer is known: the data are two equal modes at
//! a = -0.5 and a = +0.5, the critic is Q(s, a) = a. Behavior cloning alone (eta = 0) keeps both
//! modes; the Q term, differentiated through the 5-step chain, moves the mass onto the side the
//! critic prefers (with eta = 1 and a Q that rises to the box's edge, up to that edge: the Q
//! term's normalised size outweighs the BC loss there). A sign error in the Q term sends the mass
//! to the other side; a chain that did not pass gradients leaves the two modes as BC does.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::{train_diffusion_ql, Critic, DiffusionQlConfig};
use eda_data::{TransitionColumns, Transitions, TransitionsMeta};
use eda_models::{EpsNet, EpsNetConfig, NetConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Q(s, a) = a, on any device.
struct RisingQ;

impl Critic for RisingQ {
    fn dims(&self) -> (usize, usize) {
        (1, 1)
    }
    fn q(&self, _states: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
        actions.squeeze_dim(1)
    }
}

fn two_modes(rows: usize, rng: &mut ChaCha8Rng) -> Transitions {
    let mut c = TransitionColumns::default();
    for i in 0..rows {
        c.observations.push(0.0);
        c.next_observations.push(0.0);
        let mode = if i % 2 == 0 { -0.5 } else { 0.5 };
        c.actions.push(mode + rng.random_range(-0.05f32..0.05));
        c.rewards.push(0.0);
        c.terminals.push(true);
        c.timeouts.push(false);
        c.episode_ids.push(i as u64);
    }
    let meta = TransitionsMeta { environment: "test".into(), source: "two modes".into(), seed: 0, observation_dim: 1, action_dim: 1 };
    Transitions::new(meta, c, "two modes").unwrap()
}

/// The share of the trained policy's actions above 0, and their mean.
fn trained_share(eta: f64) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let data = two_modes(4096, &mut rng);
    let device = Device::flex().autodiff();
    let net = NetConfig { action_dim: 1, state_dim: 1, action_width: 24, state_width: 8, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let config = DiffusionQlConfig { eta, steps: 400, batch_size: 256, learning_rate: 2e-3, ..DiffusionQlConfig::default() };
    let policy = EpsNet::new(EpsNetConfig { net, schedule: config.chain().schedule }, 1, &device).unwrap();
    let policy = train_diffusion_ql(policy, &data, &RisingQ, &config, (&[-1.0], &[1.0]), 2, &device, None, |_, _| {}).unwrap();
    let plain = Device::flex();
    let policy = policy.valid();
    let n = 4000;
    let states = Tensor::<2>::from_data(TensorData::new(vec![0.0f32; n], [n, 1]), &plain);
    let actions: Vec<f32> = config.chain().sample(&policy, Some(states), n, &[-1.0], &[1.0], &mut rng, &plain).into_data().iter::<f32>().collect();
    let positive = actions.iter().filter(|&&a| a > 0.0).count();
    (positive as f64 / n as f64, actions.iter().map(|&a| a as f64).sum::<f64>() / n as f64)
}

#[test]
fn the_q_term_moves_the_mass_onto_the_preferred_mode() {
    let (bc_share, bc_mean) = trained_share(0.0);
    let (ql_share, ql_mean) = trained_share(1.0);
    eprintln!("share above 0 (mean action): BC {bc_share:.3} ({bc_mean:.3}), Diffusion-QL {ql_share:.3} ({ql_mean:.3})");
    assert!((0.35..0.65).contains(&bc_share) && bc_mean.abs() < 0.15, "behavior cloning keeps both modes: {bc_share}, mean {bc_mean}");
    assert!(ql_share > 0.9 && ql_mean > 0.45, "eta = 1 puts the mass on the side Q prefers: {ql_share}, mean {ql_mean}");
}
