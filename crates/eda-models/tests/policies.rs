//! The behavior-cloning baselines recover distributions they can represent exactly.

use burn::tensor::{Device, Tensor, TensorData};
use eda_models::{Adam, GaussianPolicy, GaussianPolicyConfig, Gmm, GmmConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn normal(rng: &mut impl Rng) -> f32 {
    StandardNormal.sample(rng)
}

#[test]
fn gmm_recovers_a_three_component_mixture() {
    let weights = [0.5, 0.3, 0.2];
    let means = [[-2.0f32, 0.0], [2.0, 1.0], [0.0, -2.0]];
    let stds = [0.3f32, 0.4, 0.5];
    let device = Device::flex().autodiff();
    let config = GmmConfig { state_dim: 0, action_dim: 2, components: 3, hidden: vec![32] };
    let mut model = Gmm::new(config, 0, &device).unwrap();
    let mut adam = Adam::new(1e-2);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let batch = 512;
    for _ in 0..1500 {
        let mut data = Vec::with_capacity(2 * batch);
        for _ in 0..batch {
            let u: f64 = rng.random();
            let k = if u < 0.5 { 0 } else if u < 0.8 { 1 } else { 2 };
            data.push(means[k][0] + stds[k] * normal(&mut rng));
            data.push(means[k][1] + stds[k] * normal(&mut rng));
        }
        let actions = Tensor::from_data(TensorData::new(data, [batch, 2]), &device);
        let loss = model.nll(None, actions).unwrap();
        model = adam.step(model, loss).unwrap().0;
    }
    let p = model.params(None, 1, &device).unwrap();
    let w: Vec<f32> = p.log_weights.exp().into_data().try_to_vec().unwrap();
    let mu: Vec<f32> = p.means.reshape([1, 6]).into_data().try_to_vec().unwrap();
    let sd: Vec<f32> = p.log_scales.exp().reshape([1, 6]).into_data().try_to_vec().unwrap();
    // Match learned components to true ones by nearest mean.
    for k in 0..3 {
        let c = (0..3)
            .min_by(|&a, &b| {
                let d = |c: usize| (mu[2 * c] - means[k][0]).powi(2) + (mu[2 * c + 1] - means[k][1]).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        println!("component {k}: weight {:.3} (true {}), mean ({:.3}, {:.3}) (true {:?}), std ({:.3}, {:.3}) (true {})", w[c], weights[k], mu[2 * c], mu[2 * c + 1], means[k], sd[2 * c], sd[2 * c + 1], stds[k]);
        assert!((w[c] as f64 - weights[k]).abs() < 0.03);
        assert!((mu[2 * c] - means[k][0]).abs() < 0.05 && (mu[2 * c + 1] - means[k][1]).abs() < 0.05);
        assert!((sd[2 * c] / stds[k] - 1.0).abs() < 0.1 && (sd[2 * c + 1] / stds[k] - 1.0).abs() < 0.1);
    }
}

#[test]
fn gaussian_policy_recovers_a_linear_gaussian_behavior() {
    // a = W s + b + N(0, diag(0.2, 0.5)^2), s ~ N(0, I_3).
    let w = [[0.5f32, -1.0, 0.3], [0.0, 0.8, -0.6]];
    let b = [0.1f32, -0.2];
    let noise = [0.2f32, 0.5];
    let device = Device::flex().autodiff();
    let config = GaussianPolicyConfig { state_dim: 3, action_dim: 2, hidden: vec![64, 64], action_box: None };
    let mut model = GaussianPolicy::new(config, 0, &device).unwrap();
    let mut adam = Adam::new(3e-3);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let batch = 256;
    let draw = |rng: &mut ChaCha8Rng, n: usize| {
        let (mut s, mut a, mut m) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n {
            let x = [normal(rng), normal(rng), normal(rng)];
            for d in 0..2 {
                let mean = b[d] + (0..3).map(|j| w[d][j] * x[j]).sum::<f32>();
                m.push(mean);
                a.push(mean + noise[d] * normal(rng));
            }
            s.extend(x);
        }
        (s, a, m)
    };
    for _ in 0..1500 {
        let (s, a, _) = draw(&mut rng, batch);
        let states = Tensor::from_data(TensorData::new(s, [batch, 3]), &device);
        let actions = Tensor::from_data(TensorData::new(a, [batch, 2]), &device);
        let loss = model.nll(Some(states), actions).unwrap();
        model = adam.step(model, loss).unwrap().0;
    }
    let (s, _, m) = draw(&mut rng, 2000);
    let states = Tensor::from_data(TensorData::new(s, [2000, 3]), &device);
    let predicted: Vec<f32> = model.mean(Some(states), 2000, &device).unwrap().into_data().try_to_vec().unwrap();
    let rmse = (predicted.iter().zip(&m).map(|(p, t)| (p - t).powi(2)).sum::<f32>() / m.len() as f32).sqrt();
    let std: Vec<f32> = model.log_std().exp().into_data().try_to_vec().unwrap();
    println!("Gaussian BC: mean RMSE {rmse:.4} on held-out states; std ({:.3}, {:.3}) (true {noise:?})", std[0], std[1]);
    assert!(rmse < 0.05);
    assert!((std[0] / noise[0] - 1.0).abs() < 0.05 && (std[1] / noise[1] - 1.0).abs() < 0.05);
}
