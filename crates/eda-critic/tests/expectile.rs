//! The expectile loss (M5) recovers expectiles of a known distribution, Exponential(1), whose
//! tau-expectile m solves tau E(X - m)+ = (1 - tau) E(m - X)+, i.e.
//! tau e^-m = (1 - tau) (m - 1 + e^-m).

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use eda_critic::expectile_loss;
use eda_models::Adam;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One fitted number.
#[derive(Module, Debug)]
struct Location {
    m: Param<Tensor<1>>,
}

fn exponential_expectile(tau: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let m: f64 = 0.5 * (lo + hi);
        if tau * (-m).exp() > (1.0 - tau) * (m - 1.0 + (-m).exp()) { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// Minimises (M5) over a constant on minibatches of fresh Exponential(1) samples.
fn fit(tau: f64) -> f64 {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut model = Location { m: Param::from_tensor(Tensor::zeros([1], &device)) };
    let mut adam = Adam::new(0.05);
    let steps = 1500;
    for step in 0..steps {
        adam.set_learning_rate(0.05 * (1.0 - step as f64 / steps as f64));
        let x: Vec<f32> = (0..4096).map(|_| -(1.0 - rng.random::<f32>()).ln()).collect();
        let x = Tensor::<1>::from_data(TensorData::new(x, [4096]), &device);
        let u = x - model.m.val().expand([4096]);
        model = adam.step(model, expectile_loss(u, tau)).unwrap().0;
    }
    model.m.val().into_scalar::<f64>()
}

#[test]
fn the_expectile_loss_recovers_the_mean_and_the_upper_expectile() {
    let mean = fit(0.5);
    eprintln!("tau 0.5: fitted {mean:.4}, mean 1");
    assert!((mean - 1.0).abs() < 0.01, "tau 0.5 should give the mean 1, got {mean}");

    let exact = exponential_expectile(0.9);
    let fitted = fit(0.9);
    eprintln!("tau 0.9: fitted {fitted:.4}, exact {exact:.4} ({:+.2} %)", 100.0 * (fitted / exact - 1.0));
    assert!((fitted / exact - 1.0).abs() < 0.02, "tau 0.9: fitted {fitted}, exact expectile {exact}");
    assert!(fitted > 1.5, "the 0.9-expectile lies well above the mean");
}
