//! The alignment losses against their definitions, and the value loss's optimum against the
//! closed form `pi ∝ mu exp(alpha e / beta)` on a problem the parametrisation represents exactly.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use eda_align::{dpo_loss, ipo_loss, plackett_luce_loss, preference_loss, value_loss};
use eda_models::Adam;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tensor(values: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values, [rows, cols]), device)
}

fn scalar(t: Tensor<1>) -> f64 {
    t.into_scalar::<f64>()
}

fn random(rows: usize, cols: usize, rng: &mut impl Rng) -> Vec<f32> {
    (0..rows * cols).map(|_| rng.random_range(-2.0..2.0)).collect()
}

fn log_sigmoid(x: f64) -> f64 {
    -(-x).exp().ln_1p()
}

#[test]
fn value_loss_is_log_k_when_all_logits_are_equal_whatever_the_labels() {
    let device = Device::flex();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for k in [2, 5, 16] {
        let q = tensor(random(8, k, &mut rng), 8, k, &device);
        let loss = scalar(value_loss(Tensor::zeros([8, k], &device), q, 3.0));
        assert!((loss - (k as f64).ln()).abs() < 1e-6, "K = {k}: {loss}");
    }
}

#[test]
fn with_two_candidates_the_preference_loss_is_dpo() {
    let device = Device::flex();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (logits, q) = (random(64, 2, &mut rng), random(64, 2, &mut rng));
    let expected: f64 = (0..64)
        .map(|i| {
            let (w, l) = if q[2 * i] >= q[2 * i + 1] { (2 * i, 2 * i + 1) } else { (2 * i + 1, 2 * i) };
            -log_sigmoid(logits[w] as f64 - logits[l] as f64)
        })
        .sum::<f64>()
        / 64.0;
    let t = |v: &Vec<f32>| tensor(v.clone(), 64, 2, &device);
    for (name, loss) in [
        ("preference (M8)", preference_loss(t(&logits), t(&q))),
        ("DPO best/worst", dpo_loss(t(&logits), t(&q))),
        ("Plackett-Luce", plackett_luce_loss(t(&logits), t(&q))),
    ] {
        let loss = scalar(loss);
        println!("{name}: {loss:.7} vs -log sigmoid(l_w - l_l) {expected:.7}");
        assert!((loss - expected).abs() < 1e-6);
    }
}

#[test]
fn listwise_and_pairwise_losses_match_a_direct_computation() {
    let device = Device::flex();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (b, k) = (16, 5);
    let (logits, q) = (random(b, k, &mut rng), random(b, k, &mut rng));
    let (mut pl, mut ipo, mut pref, mut value) = (0.0, 0.0, 0.0, 0.0);
    let (alpha, tau) = (3.0, 0.25);
    for i in 0..b {
        let l: Vec<f64> = logits[i * k..(i + 1) * k].iter().map(|&v| v as f64).collect();
        let v: Vec<f64> = q[i * k..(i + 1) * k].iter().map(|&v| v as f64).collect();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &c| v[c].partial_cmp(&v[a]).unwrap());
        for j in 0..k {
            let rest: f64 = order[j..].iter().map(|&m| l[m].exp()).sum();
            pl -= l[order[j]] - rest.ln();
        }
        let (best, worst) = (order[0], order[k - 1]);
        ipo += (l[best] - l[worst] - 1.0 / (2.0 * tau)).powi(2);
        let lse = l.iter().map(|x| x.exp()).sum::<f64>().ln();
        pref -= l[best] - lse;
        let z: f64 = v.iter().map(|x| (alpha * x).exp()).sum();
        value -= (0..k).map(|m| (alpha * v[m]).exp() / z * (l[m] - lse)).sum::<f64>();
    }
    let t = |v: &Vec<f32>| tensor(v.clone(), b, k, &device);
    let cases = [
        ("Plackett-Luce", scalar(plackett_luce_loss(t(&logits), t(&q))), pl / b as f64),
        ("IPO", scalar(ipo_loss(t(&logits), t(&q), tau)), ipo / b as f64),
        ("preference (M8)", scalar(preference_loss(t(&logits), t(&q))), pref / b as f64),
        ("value (M7)", scalar(value_loss(t(&logits), t(&q), alpha)), value / b as f64),
    ];
    for (name, got, expected) in cases {
        println!("{name}: {got:.6} vs {expected:.6}");
        assert!((got - expected).abs() < 1e-5 * expected.abs().max(1.0));
    }
}

/// Per-mode log-ratios `theta_m = log pi(mode m) / mu(mode m)`: with candidates labelled by their
/// mode, `f_pi - f_mu = theta_m` is exactly representable.
#[derive(Module, Debug)]
struct ModeRatios {
    theta: Param<Tensor<2>>,
}

#[test]
fn value_alignment_reaches_mode_weights_proportional_to_w_exp_alpha_e_over_beta() {
    let device = Device::flex().autodiff();
    let weights = [0.5, 0.3, 0.2];
    let energies = [0.0f32, 0.5, 1.0];
    let (b, k, alpha) = (256, 16, 1.0);
    for beta in [0.3, 1.0] {
        let mut model = ModeRatios { theta: Param::from_tensor(Tensor::zeros([3, 1], &device)) };
        let mut adam = Adam::new(0.02);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for step in 0..1500 {
            adam.set_learning_rate(0.02 * (1.0 - step as f64 / 1500.0));
            let modes: Vec<usize> = (0..b * k)
                .map(|_| {
                    let u: f64 = rng.random();
                    if u < weights[0] { 0 } else if u < weights[0] + weights[1] { 1 } else { 2 }
                })
                .collect();
            let one_hot: Vec<f32> = modes.iter().flat_map(|&m| (0..3).map(move |j| (j == m) as u8 as f32)).collect();
            let q: Vec<f32> = modes.iter().map(|&m| energies[m]).collect();
            let logits = tensor(one_hot, b * k, 3, &device).matmul(model.theta.val()).reshape([b, k]) * beta;
            let loss = value_loss(logits, tensor(q, b, k, &device), alpha);
            model = adam.step(model, loss).unwrap().0;
        }
        let theta = model.theta.val().into_data().convert::<f64>().try_to_vec::<f64>().unwrap();
        let aligned: Vec<f64> = (0..3).map(|m| weights[m] * theta[m].exp()).collect();
        let target: Vec<f64> = (0..3).map(|m| weights[m] * (alpha * energies[m] as f64 / beta).exp()).collect();
        let (za, zt) = (aligned.iter().sum::<f64>(), target.iter().sum::<f64>());
        for m in 0..3 {
            println!("beta {beta}, mode {m}: aligned {:.4}, target {:.4}", aligned[m] / za, target[m] / zt);
            assert!((aligned[m] / za - target[m] / zt).abs() < 0.02);
        }
    }
}
