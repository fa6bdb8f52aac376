//! Trains a BDM on a 2D Gaussian mixture with weights 1/2, 1/3, 1/6 and prints the model's
//! log-density ratios between the component centres (from one energy evaluation each, at a
//! small diffusion time) beside the exact ones.

use burn::tensor::{Device, Tensor, TensorData};
use eda_models::{pretrain, BehaviorData, Bdm, BdmConfig, LearningRateDecay, NetConfig, PretrainConfig, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn main() {
    let centres = [(-2.0f32, 0.0f32), (2.0, 0.0), (0.0, 2.0)];
    let weights = [0.5f64, 1.0 / 3.0, 1.0 / 6.0];
    let std = 0.3f32;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut actions = Vec::new();
    for _ in 0..50_000 {
        let u: f64 = rng.random();
        let k = if u < weights[0] { 0 } else if u < weights[0] + weights[1] { 1 } else { 2 };
        let (nx, ny): (f32, f32) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
        actions.extend([centres[k].0 + std * nx, centres[k].1 + std * ny]);
    }
    let net = NetConfig { action_dim: 2, state_dim: 0, action_width: 96, hidden: 128, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::default() };
    let device = Device::flex().autodiff();
    let bdm = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 0, &device).expect("a valid config");
    let config = PretrainConfig { steps: 4000, batch_size: 512, learning_rate: 3e-3, decay: LearningRateDecay::Linear };
    let data = BehaviorData { actions: &actions, states: &[], action_dim: 2, state_dim: 0 };
    let bdm = pretrain(bdm, data, &config, 0, &device, None, |step, loss| {
        if (step + 1) % 1000 == 0 {
            println!("step {}: denoising loss {loss:.4}", step + 1);
        }
    })
    .expect("training");
    let energy = |(x, y): (f32, f32)| {
        let a = Tensor::<2>::from_data(TensorData::new(vec![x, y], [1, 2]), &device);
        let t = Tensor::<2>::from_data(TensorData::new(vec![0.02f32], [1, 1]), &device);
        bdm.energy(a, None, t).into_scalar::<f32>() as f64
    };
    println!("log-density ratio between centres (the equal widths make it the log weight ratio):");
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let model = energy(centres[i]) - energy(centres[j]);
        let exact = (weights[i] / weights[j]).ln();
        println!("  log mu(c{i}) / mu(c{j}): model {model:.3}, exact {exact:.3}");
    }
}
