//! DPM-Solver against a distribution whose diffused score is known in closed form: a 2D
//! Gaussian mixture, diffused to `N(alpha mu_k, (alpha^2 s_k^2 + sigma^2) I)` per component.

use burn::tensor::{Device, Tensor, TensorData};
use eda_models::{DpmSolver, DpmSolverConfig, NoisePredictor, StepSpacing, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

struct Mixture {
    weights: Vec<f64>,
    means: Vec<[f64; 2]>,
    stds: Vec<f64>,
    schedule: VpSchedule,
}

impl Mixture {
    fn three_modes() -> Self {
        Self {
            weights: vec![0.5, 0.3, 0.2],
            means: vec![[-2.0, 0.0], [2.0, 1.0], [0.0, -2.0]],
            stds: vec![0.3, 0.4, 0.5],
            schedule: VpSchedule::default(),
        }
    }

    /// The exact `eps = -sigma_t * grad log p_t(x)` of the diffused mixture.
    fn eps(&self, x: [f64; 2], t: f64) -> [f64; 2] {
        let (alpha, sigma) = (self.schedule.alpha(t), self.schedule.sigma(t));
        let mut log_terms = Vec::new();
        let mut scores = Vec::new();
        for k in 0..self.weights.len() {
            let var = alpha * alpha * self.stds[k] * self.stds[k] + sigma * sigma;
            let d = [x[0] - alpha * self.means[k][0], x[1] - alpha * self.means[k][1]];
            log_terms.push(self.weights[k].ln() - (d[0] * d[0] + d[1] * d[1]) / (2.0 * var) - var.ln());
            scores.push([-d[0] / var, -d[1] / var]);
        }
        let max = log_terms.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = log_terms.iter().map(|l| (l - max).exp()).collect();
        let total: f64 = w.iter().sum();
        let mut score = [0.0; 2];
        for k in 0..w.len() {
            score[0] += w[k] / total * scores[k][0];
            score[1] += w[k] / total * scores[k][1];
        }
        [-sigma * score[0], -sigma * score[1]]
    }

    /// Weight and mean of the samples nearest each mode.
    fn summarise(&self, samples: &[f32]) -> Vec<(f64, [f64; 2])> {
        let n = samples.len() / 2;
        let mut stats = vec![(0.0, [0.0, 0.0]); self.means.len()];
        for p in samples.chunks(2) {
            let (x, y) = (p[0] as f64, p[1] as f64);
            let k = (0..self.means.len())
                .min_by(|&a, &b| {
                    let da = (x - self.means[a][0]).powi(2) + (y - self.means[a][1]).powi(2);
                    let db = (x - self.means[b][0]).powi(2) + (y - self.means[b][1]).powi(2);
                    da.total_cmp(&db)
                })
                .unwrap();
            stats[k].0 += 1.0;
            stats[k].1[0] += x;
            stats[k].1[1] += y;
        }
        stats.iter().map(|(c, s)| (c / n as f64, [s[0] / c, s[1] / c])).collect()
    }
}

impl NoisePredictor for Mixture {
    fn action_dim(&self) -> usize {
        2
    }
    fn state_dim(&self) -> usize {
        0
    }
    fn predict_noise(&self, noised: Tensor<2>, _states: Option<Tensor<2>>, t: f64) -> Tensor<2> {
        let device = noised.device();
        let rows = noised.dims()[0];
        let x = noised.into_data().try_to_vec::<f32>().unwrap();
        let out: Vec<f32> = x
            .chunks(2)
            .flat_map(|p| {
                let e = self.eps([p[0] as f64, p[1] as f64], t);
                [e[0] as f32, e[1] as f32]
            })
            .collect();
        Tensor::from_data(TensorData::new(out, [rows, 2]), &device)
    }
}

fn solver(order: usize, steps: usize, spacing: StepSpacing) -> DpmSolver {
    DpmSolver::new(DpmSolverConfig { order, steps, spacing, ..Default::default() }, VpSchedule::default()).unwrap()
}

#[test]
fn reference_configuration_reproduces_the_mixture() {
    let device = Device::flex();
    let mixture = Mixture::three_modes();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let samples = solver(2, 15, StepSpacing::TimeUniform).sample(&mixture, None, 20_000, 1, &mut rng, &device).unwrap();
    let samples = samples.into_data().try_to_vec::<f32>().unwrap();
    for (k, (weight, mean)) in mixture.summarise(&samples).iter().enumerate() {
        println!("mode {k}: weight {weight:.4} (true {}), mean ({:.4}, {:.4}) (true {:?})", mixture.weights[k], mean[0], mean[1], mixture.means[k]);
        assert!((weight - mixture.weights[k]).abs() < 0.02);
        assert!((mean[0] - mixture.means[k][0]).abs() < 0.05 && (mean[1] - mixture.means[k][1]).abs() < 0.05);
    }
}

#[test]
fn error_to_the_exact_ode_solution_shrinks_with_order_and_steps() {
    let device = Device::flex();
    let mixture = Mixture::three_modes();
    let n = 2000;
    let start = {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        eda_models::standard_normal(n, 2, &mut rng, &device)
    };
    let run = |s: &DpmSolver| s.solve(&mixture, start.clone(), None).into_data().try_to_vec::<f32>().unwrap();
    // The ODE's solution from the same start, by a much finer third-order solve.
    let reference = run(&solver(3, 300, StepSpacing::LogSnr));
    let error = |x: &[f32]| {
        x.chunks(2).zip(reference.chunks(2)).map(|(a, b)| (((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)) as f64).sqrt()).sum::<f64>()
            / n as f64
    };
    let budgets = [6, 9, 15, 30, 60];
    println!("mean distance to the exact ODE solution (time-uniform spacing / log-SNR spacing)");
    println!("{:>6} | {:>19} | {:>19} | {:>19}", "NFE", "order 1", "order 2", "order 3");
    // table[spacing][order - 1][budget]
    let mut table = vec![vec![vec![0.0; budgets.len()]; 3]; 2];
    for (j, &steps) in budgets.iter().enumerate() {
        let mut line = format!("{steps:>6}");
        for order in 1..=3 {
            let uniform = error(&run(&solver(order, steps, StepSpacing::TimeUniform)));
            let logsnr = error(&run(&solver(order, steps, StepSpacing::LogSnr)));
            table[0][order - 1][j] = uniform;
            table[1][order - 1][j] = logsnr;
            line += &format!(" | {uniform:>8.5} / {logsnr:>8.5}");
        }
        println!("{line}");
    }
    for spacing in &table {
        for (order, row) in spacing.iter().enumerate() {
            for j in 1..budgets.len() {
                assert!(row[j] < row[j - 1], "order {} does not improve from {} to {} steps", order + 1, budgets[j - 1], budgets[j]);
            }
        }
    }
    // With log-SNR spacing every step covers the same lambda range, so higher orders win at every
    // budget from 15 up. (With time-uniform spacing the last, first-order step spans most of the
    // lambda range and dominates the error at odd budgets: that is the reference's trade-off.)
    let logsnr = &table[1];
    for j in 2..budgets.len() {
        assert!(logsnr[1][j] < 0.6 * logsnr[0][j] && logsnr[2][j] < logsnr[1][j], "orders at {} evaluations", budgets[j]);
    }
    // Second order converges faster than first: doubling 30 -> 60 evaluations cuts its error by
    // more than 2.5x, against about 2x for first order.
    assert!(logsnr[1][3] / logsnr[1][4] > 2.5 && table[0][1][3] / table[0][1][4] > 2.5);
}

#[test]
fn evaluation_budget_is_split_as_in_the_reference() {
    let orders = |o, s| solver(o, s, StepSpacing::TimeUniform).step_orders();
    assert_eq!(orders(2, 15), [vec![2; 7], vec![1]].concat());
    assert_eq!(orders(2, 10), vec![2; 5]);
    assert_eq!(orders(3, 15), [vec![3; 4], vec![2, 1]].concat());
    assert_eq!(orders(3, 16), [vec![3; 5], vec![1]].concat());
    assert_eq!(orders(1, 4), vec![1; 4]);
    for o in 1..=3 {
        for s in 1..40 {
            assert_eq!(orders(o, s).iter().sum::<usize>(), s, "order {o}, {s} evaluations");
        }
    }
}

/// The sampler solves a batch in pieces on several threads; every row must come out bit for
/// bit as one `solve` of the whole batch gives it (a BDM at the reference width, so the pieces'
/// GEMMs are the real ones; 1300 rows: two full pieces and a ragged one).
#[test]
fn pieces_on_two_threads_give_the_whole_batch_bit_for_bit() {
    use burn::module::Module;
    use eda_models::{standard_normal, Bdm, BdmConfig, NetConfig};
    let device = Device::flex();
    let net = NetConfig { action_dim: 3, state_dim: 11, ..NetConfig::default() };
    let model = Bdm::new(BdmConfig { net, ..Default::default() }, 7, &device.clone().autodiff()).unwrap().valid();
    let dpm = DpmSolver::new(DpmSolverConfig { steps: 4, ..DpmSolverConfig::default() }, VpSchedule::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let states = standard_normal(1300, 11, &mut rng, &device);
    let x = standard_normal(1300, 3, &mut rng, &device);
    let whole: Vec<u32> = dpm.solve(&model, x.clone(), Some(states.clone())).into_data().iter::<f32>().map(f32::to_bits).collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let pieces: Vec<u32> = pool.install(|| dpm.solve_in_chunks(&model, x, Some(states))).into_data().iter::<f32>().map(f32::to_bits).collect();
    assert_eq!(pieces.len(), 1300 * 3);
    let differing = whole.iter().zip(&pieces).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "{differing} of {} values differ", whole.len());
}
