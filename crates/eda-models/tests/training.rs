//! Training on a 2D Gaussian mixture: the BDM and the EpsNet learn the distribution (TV on the
//! 30x30 grid of TOY.md), and the BDM's bottleneck is a log-density.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_models::{Adam, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, EpsNet, EpsNetConfig, NetConfig, NoisedBatch, NoisePredictor, StepSpacing, VpSchedule};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const WEIGHTS: [f64; 3] = [0.5, 0.3, 0.2];
const MEANS: [[f64; 2]; 3] = [[-2.5, 0.0], [2.5, 1.0], [0.0, -2.5]];
const STDS: [f64; 3] = [0.5, 0.5, 0.6];

fn draw(n: usize, rng: &mut impl Rng) -> Vec<f32> {
    let mut out = Vec::with_capacity(2 * n);
    for _ in 0..n {
        let u: f64 = rng.random();
        let k = if u < WEIGHTS[0] { 0 } else if u < WEIGHTS[0] + WEIGHTS[1] { 1 } else { 2 };
        for d in 0..2 {
            let z: f64 = StandardNormal.sample(rng);
            out.push((MEANS[k][d] + STDS[k] * z) as f32);
        }
    }
    out
}

/// log p_t(x) of the mixture diffused to time t (up to nothing: exact).
fn log_density(x: [f64; 2], t: f64, schedule: &VpSchedule) -> f64 {
    let (alpha, sigma) = (schedule.alpha(t), schedule.sigma(t));
    let terms: Vec<f64> = (0..3)
        .map(|k| {
            let var = alpha * alpha * STDS[k] * STDS[k] + sigma * sigma;
            let d2 = (x[0] - alpha * MEANS[k][0]).powi(2) + (x[1] - alpha * MEANS[k][1]).powi(2);
            WEIGHTS[k].ln() - d2 / (2.0 * var) - (2.0 * std::f64::consts::PI * var).ln()
        })
        .collect();
    let max = terms.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    max + terms.iter().map(|t| (t - max).exp()).sum::<f64>().ln()
}

/// Histogram on 30x30 bins over [-4.5, 4.5]^2 plus one outside bin (TOY.md), normalised.
fn histogram(points: &[f32]) -> Vec<f64> {
    let mut h = vec![0.0; 901];
    for p in points.chunks(2) {
        let bin = |v: f32| ((v as f64 + 4.5) / 0.3).floor();
        let (i, j) = (bin(p[0]), bin(p[1]));
        let index = if (0.0..30.0).contains(&i) && (0.0..30.0).contains(&j) { i as usize * 30 + j as usize } else { 900 };
        h[index] += 1.0;
    }
    let n = (points.len() / 2) as f64;
    h.iter().map(|c| c / n).collect()
}

fn tv(a: &[f32], b: &[f32]) -> f64 {
    0.5 * histogram(a).iter().zip(histogram(b)).map(|(p, q)| (p - q).abs()).sum::<f64>()
}

fn toy_net() -> NetConfig {
    // A small trunk: the reference toy width (256) learns the same mixture but costs ~15x more
    // per step, too much for a test.
    NetConfig { action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, ..NetConfig::toy() }
}

const STEPS: usize = 6000;
const LEARNING_RATE: f64 = 3e-3;
const BATCH: usize = 512;

fn batches(seed: u64) -> impl Iterator<Item = Vec<f32>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..STEPS).map(move |_| draw(BATCH, &mut rng))
}

fn sample(model: &impl NoisePredictor, n: usize, seed: u64, device: &Device) -> Vec<f32> {
    // The reference time-uniform 15-step solver is too coarse for sharp 2D modes (TV 0.18 on this
    // mixture even with the exact score); third order on 60 log-SNR steps is at 0.064 with the
    // exact score, against a data-vs-data floor of 0.060.
    let config = DpmSolverConfig { order: 3, steps: 60, spacing: StepSpacing::LogSnr, ..Default::default() };
    let solver = DpmSolver::new(config, VpSchedule::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    solver.sample(model, None, n, 1, &mut rng, device).unwrap().into_data().try_to_vec::<f32>().unwrap()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Trains `model` for `STEPS` Adam steps on fresh mixture batches, learning rate decayed linearly
/// to zero (the last weights are far less noisy than at a constant rate); returns the model and
/// the mean loss of the first and last 100 steps.
fn train<M: Module>(mut model: M, device: &Device, loss: impl Fn(&M, &NoisedBatch) -> Tensor<1>) -> (M, f64, f64) {
    let schedule = VpSchedule::default();
    let mut adam = Adam::new(LEARNING_RATE);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut losses = Vec::new();
    for (step, data) in batches(2).enumerate() {
        adam.set_learning_rate(LEARNING_RATE * (1.0 - step as f64 / STEPS as f64));
        let actions = Tensor::from_data(TensorData::new(data, [BATCH, 2]), device);
        let batch = NoisedBatch::draw(actions, None, &schedule, &mut rng);
        let value = loss(&model, &batch);
        let (next, value) = adam.step(model, value).unwrap();
        model = next;
        losses.push(value);
    }
    (model, mean(&losses[..100]), mean(&losses[STEPS - 100..]))
}

#[test]
fn bdm_learns_the_mixture_and_its_energy_is_a_log_density() {
    let device = Device::flex().autodiff();
    let config = BdmConfig { net: toy_net(), schedule: VpSchedule::default() };
    let start = std::time::Instant::now();
    let (model, first, last) = train(Bdm::new(config.clone(), 0, &device).unwrap(), &device, |m, b| m.denoising_loss(b, &[]));
    println!("BDM: {STEPS} steps at batch {BATCH} in {:.1?}; loss {first:.4} -> {last:.4}", start.elapsed());
    assert!(last < 0.8 * first);

    let plain = Device::flex();
    let model = model.valid();
    let samples = sample(&model, 20_000, 3, &plain);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (fresh, other) = (draw(20_000, &mut rng), draw(20_000, &mut rng));
    let (tv_model, floor) = (tv(&samples, &fresh), tv(&other, &fresh));
    println!("BDM: TV(model, data) = {tv_model:.4}, noise floor TV(data, data) = {floor:.4}");
    assert!(tv_model < 0.1);

    // The bottleneck: f(a, t) - f(b, t) against log p_t(a) - log p_t(b), over grid points where
    // p_t is within 8 nats of its peak. At very small t the denoising loss weights the score by
    // sigma_t^2, so the energy is pinned down least there; t = 0.05 (sigma = 0.22) is "small"
    // against the modes' 0.5 spread, and t = 0.02 is reported beside it.
    let grid: Vec<[f64; 2]> = (0..40).flat_map(|i| (0..40).map(move |j| [-4.5 + 9.0 * i as f64 / 39.0, -4.5 + 9.0 * j as f64 / 39.0])).collect();
    let mut at = Vec::new();
    for t in [0.02, 0.05, 0.1] {
        let truth: Vec<f64> = grid.iter().map(|&x| log_density(x, t, &config.schedule)).collect();
        let peak = truth.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let kept: Vec<usize> = (0..grid.len()).filter(|&i| truth[i] > peak - 8.0).collect();
        let points: Vec<f32> = kept.iter().flat_map(|&i| [grid[i][0] as f32, grid[i][1] as f32]).collect();
        let n = kept.len();
        let energy = model
            .energy(Tensor::from_data(TensorData::new(points, [n, 2]), &plain), None, Tensor::full([n, 1], t as f32, &plain))
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        let f: Vec<f64> = energy.iter().map(|&e| e as f64).collect();
        let log_p: Vec<f64> = kept.iter().map(|&i| truth[i]).collect();
        let (mf, mp) = (mean(&f), mean(&log_p));
        let cov: f64 = f.iter().zip(&log_p).map(|(a, b)| (a - mf) * (b - mp)).sum();
        let var_f: f64 = f.iter().map(|a| (a - mf).powi(2)).sum();
        let var_p: f64 = log_p.iter().map(|b| (b - mp).powi(2)).sum();
        let pearson = cov / (var_f * var_p).sqrt();
        println!("BDM: Pearson(f(a, t={t}), log p_t(a)) = {pearson:.4} over {n} grid points within 8 nats of the peak");
        at.push(pearson);
    }
    assert!(at[1] > 0.95 && at[2] > 0.95);
}

#[test]
fn eps_net_learns_the_mixture() {
    let device = Device::flex().autodiff();
    let config = EpsNetConfig { net: toy_net(), schedule: VpSchedule::default() };
    let (model, first, last) = train(EpsNet::new(config.clone(), 0, &device).unwrap(), &device, |m, b| m.denoising_loss(b, &[]));
    let plain = Device::flex();
    let samples = sample(&model.valid(), 20_000, 3, &plain);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (fresh, other) = (draw(20_000, &mut rng), draw(20_000, &mut rng));
    let (tv_model, floor) = (tv(&samples, &fresh), tv(&other, &fresh));
    println!("EpsNet: loss {first:.4} -> {last:.4}; TV(model, data) = {tv_model:.4}, noise floor {floor:.4}");
    assert!(last < 0.8 * first);
    assert!(tv_model < 0.1);
}
