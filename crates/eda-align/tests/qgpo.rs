//! QGPO's energy guidance against a closed form: behavior mu = N(0, I) in 2D (its score is
//! exact, `-a_t` at every t under the VP schedule) and Q(a) = w . a. The target
//! mu exp(beta_q Q) is N(beta_q w, I), so guided samples at scale 1 must have mean beta_q w; a
//! flipped sign gives -beta_q w, scale 0 the behavior's 0, scale 2 twice the shift.

use burn::tensor::{Device, Tensor};
use eda_align::{cep_loss, train_energy, AlignmentSet, Guided, QgpoConfig};
use eda_models::{Bdm, BdmConfig, DpmSolver, DpmSolverConfig, NetConfig, NoisePredictor, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// N(0, I) diffused by the VP schedule stays N(0, I): score `-a_t`, so `eps = sigma_t a_t`.
struct StandardNormalBehavior;

impl NoisePredictor for StandardNormalBehavior {
    fn action_dim(&self) -> usize {
        2
    }
    fn state_dim(&self) -> usize {
        0
    }
    fn predict_noise(&self, noised: Tensor<2>, _: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        noised * VpSchedule::default().sigma(t)
    }
}

const W: [f32; 2] = [0.8, 0.0];

fn linear_q_set(groups: usize, k: usize, rng: &mut ChaCha8Rng) -> AlignmentSet {
    let actions: Vec<f32> = (0..groups * k * 2).map(|_| StandardNormal.sample(rng)).collect();
    let values = actions.chunks_exact(2).map(|a| W[0] * a[0] + W[1] * a[1]).collect();
    AlignmentSet { k, action_dim: 2, state_dim: 0, states: vec![], actions, values }
}

fn guided_mean(energy: &Bdm, scale: f64, device: &Device) -> [f64; 2] {
    let solver = DpmSolver::new(DpmSolverConfig::default(), VpSchedule::default()).unwrap();
    let guided = Guided { behavior: &StandardNormalBehavior, energy, scale };
    let samples = solver.sample(&guided, None, 20_000, 1, &mut ChaCha8Rng::seed_from_u64(9), device).unwrap();
    let v = samples.into_data().try_into_vec::<f32>().unwrap();
    let n = (v.len() / 2) as f64;
    [v.iter().step_by(2).map(|&x| x as f64).sum::<f64>() / n, v.iter().skip(1).step_by(2).map(|&x| x as f64).sum::<f64>() / n]
}

#[test]
fn cep_is_the_cross_entropy_of_the_softmax_labels() {
    let device = Device::flex();
    let e = Tensor::<2>::from_floats([[0.0, 1.0, -1.0]], &device);
    let q = Tensor::<2>::from_floats([[1.0, 0.0, 2.0]], &device);
    let loss: f32 = cep_loss(e, q, 2.0).into_scalar();
    let labels: Vec<f64> = [2.0f64, 0.0, 4.0].iter().map(|x| x.exp() / (2.0f64.exp() + 1.0 + 4.0f64.exp())).collect();
    let log_z = (1.0f64 + 1.0f64.exp() + (-1.0f64).exp()).ln();
    let expected: f64 = -labels.iter().zip([0.0, 1.0, -1.0]).map(|(l, e)| l * (e - log_z)).sum::<f64>();
    assert!((loss as f64 - expected).abs() < 1e-5, "{loss} vs {expected}");
}

#[test]
fn guided_samples_have_the_tilted_mean() {
    let device = Device::flex().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let set = linear_q_set(4096, 16, &mut rng);
    let net = NetConfig { action_width: 32, hidden: 64, blocks: 1, expansion: 2, dropout: 0.0, ..NetConfig::toy() };
    let energy = Bdm::new(BdmConfig { net, schedule: VpSchedule::default() }, 4, &device).unwrap();
    let config = QgpoConfig { beta_q: 1.0, learning_rate: 3e-3, steps: 2000, ..QgpoConfig::default() };
    let energy = train_energy(energy, &set, &config, 5, &device, None, |_, _| {}).unwrap();
    let target = config.beta_q * W[0] as f64;
    let [x, y] = guided_mean(&energy, 1.0, &device);
    eprintln!("guided mean at scale 1: ({x:.3}, {y:.3}), target ({target}, 0)");
    // Sampling error of the mean is 0.007; the rest is the fit of E_t (0.84 measured; 0.65
    // after 800 steps) and finite K.
    assert!((x - target).abs() < 0.15 && y.abs() < 0.1, "guided mean ({x:.3}, {y:.3}), target ({target}, 0)");
    let [x2, _] = guided_mean(&energy, 2.0, &device);
    eprintln!("scale 2: {x2:.3}");
    assert!((x2 - 2.0 * target).abs() < 0.3, "scale 2: mean {x2:.3}, expected {}", 2.0 * target);
    let [x0, _] = guided_mean(&energy, 0.0, &device);
    assert!(x0.abs() < 0.05, "scale 0 samples the behavior: mean {x0:.3}");
}
