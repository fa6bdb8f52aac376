//! Speed of the model crate's hot paths, as a table: BDM and EpsNet train steps, DPM-Solver
//! sampling, and the machine's f32 GEMM rate beside them.
//!
//! FLOP counts are GEMM multiply-adds only (x2), from the layer sizes: a forward pass, the
//! explicit VJP (BDM only), and twice that again for autodiff's backward pass. Element-wise work
//! is not counted, so achieved GFLOP/s understates what the CPU does.

use std::time::Instant;

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{standard_normal, Adam, Bdm, BdmConfig, BehaviorModel, DpmSolver, DpmSolverConfig, EpsNet, EpsNetConfig, NetConfig, NoisePredictor};

/// One measured line of the table.
#[derive(Debug, Clone)]
pub struct BenchRow {
    /// What was measured.
    pub name: String,
    /// Median wall time of one call, in milliseconds.
    pub millis: f64,
    /// Work per call in GFLOP (GEMMs only).
    pub gflop: f64,
    /// An extra throughput figure with its unit (e.g. actions per second), if any.
    pub throughput: Option<(f64, &'static str)>,
}

impl BenchRow {
    /// Achieved GFLOP/s.
    pub fn gflops(&self) -> f64 {
        self.gflop / (self.millis / 1e3)
    }
}

/// Median time in ms of `f` over `reps` calls after `warmup` calls.
pub fn time_median(warmup: usize, reps: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..warmup {
        f();
    }
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Multiply-adds of one forward pass per sample (GEMMs only).
pub fn forward_macs(net: &NetConfig, out: usize) -> f64 {
    let (h, t) = (net.hidden, net.time_width());
    let inner = h * net.expansion;
    (net.action_dim * net.action_width + net.state_dim * net.state_width + 2 * t * t + h * h + net.blocks * 2 * h * inner + h * out) as f64
}

/// Multiply-adds of the BDM's explicit action-gradient per sample.
pub fn vjp_macs(net: &NetConfig) -> f64 {
    let h = net.hidden;
    (net.blocks * 2 * h * h * net.expansion + h * net.action_width + net.action_width * net.action_dim) as f64
}

/// The f32 GEMM rate of this device on an `[m, k] x [k, n]` product, in GFLOP/s.
pub fn gemm_rate(m: usize, k: usize, n: usize, device: &Device) -> BenchRow {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let a = standard_normal(m, k, &mut rng, device);
    let b = standard_normal(k, n, &mut rng, device);
    let millis = time_median(2, 10, || {
        let _ = a.clone().matmul(b.clone()).into_data();
    });
    BenchRow { name: format!("f32 GEMM {m}x{k} @ {k}x{n}"), millis, gflop: 2.0 * (m * k * n) as f64 / 1e9, throughput: None }
}

/// Median ms of one Adam update of `model` by `update` on fresh minibatches of standard-normal
/// actions (and states).
fn time_train_step<M>(
    model: M,
    mut adam: Adam,
    net: &NetConfig,
    batch: usize,
    device: &Device,
    update: impl Fn(M, &mut Adam, Tensor<2>, Option<Tensor<2>>, &mut ChaCha8Rng) -> M,
) -> f64 {
    let mut model = Some(model);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    time_median(2, 7, || {
        let m = model.take().unwrap();
        let actions = standard_normal(batch, net.action_dim, &mut rng, device);
        let states = (net.state_dim > 0).then(|| standard_normal(batch, net.state_dim, &mut rng, device));
        model = Some(update(m, &mut adam, actions, states, &mut rng));
    })
}

/// One pretraining step of a behavior model, as [`crate::pretrain`] takes it.
fn training_step<M: BehaviorModel>(model: M, adam: &mut Adam, actions: Tensor<2>, states: Option<Tensor<2>>, rng: &mut ChaCha8Rng) -> M {
    model.training_step(adam, actions, states, rng).expect("finite loss").0
}

/// One BDM update (M4 through the explicit action-gradient, Adam) at `batch`, as pretraining
/// takes it (on Flex, the written-out gradients of [`crate::HostBdm`]).
pub fn bdm_train_step(net: &NetConfig, batch: usize, device: &Device) -> BenchRow {
    bdm_train_step_with(net, batch, Adam::new(3e-4), device, training_step)
}

/// [`bdm_train_step`] with burn's unfused Adam ([`Adam::unfused`]), for the A/B row.
pub fn bdm_train_step_unfused(net: &NetConfig, batch: usize, device: &Device) -> BenchRow {
    let row = bdm_train_step_with(net, batch, Adam::unfused(3e-4), device, training_step);
    BenchRow { name: format!("{}, burn's unfused Adam", row.name), ..row }
}

/// [`bdm_train_step`] with the gradients from burn's autodiff, for the A/B row.
pub fn bdm_train_step_autodiff(net: &NetConfig, batch: usize, device: &Device) -> BenchRow {
    let row = bdm_train_step_with(net, batch, Adam::new(3e-4), device, |m: Bdm, adam, actions, states, rng| {
        let loss = m.training_loss(actions, states, rng);
        adam.step(m, loss).expect("finite loss").0
    });
    BenchRow { name: format!("{}, burn's autodiff", row.name), ..row }
}

fn bdm_train_step_with(
    net: &NetConfig,
    batch: usize,
    adam: Adam,
    device: &Device,
    update: impl Fn(Bdm, &mut Adam, Tensor<2>, Option<Tensor<2>>, &mut ChaCha8Rng) -> Bdm,
) -> BenchRow {
    let ad = device.clone().autodiff();
    let model = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, 0, &ad).expect("benchmark config is valid");
    let millis = time_train_step(model, adam, net, batch, &ad, update);
    let gflop = 6.0 * (forward_macs(net, 1) + vjp_macs(net)) * batch as f64 / 1e9;
    BenchRow { name: format!("BDM train step, batch {batch}"), millis, gflop, throughput: None }
}

/// One EpsNet (diffusion BC) update at `batch`.
pub fn eps_net_train_step(net: &NetConfig, batch: usize, device: &Device) -> BenchRow {
    let ad = device.clone().autodiff();
    let model = EpsNet::new(EpsNetConfig { net: net.clone(), ..Default::default() }, 0, &ad).expect("benchmark config is valid");
    let millis = time_train_step(model, Adam::new(3e-4), net, batch, &ad, training_step);
    let gflop = 6.0 * forward_macs(net, net.action_dim) * batch as f64 / 1e9;
    BenchRow { name: format!("EpsNet train step, batch {batch}"), millis, gflop, throughput: None }
}

/// [`eps_net_train_step`] with the gradients from burn's autodiff, for the A/B row.
pub fn eps_net_train_step_autodiff(net: &NetConfig, batch: usize, device: &Device) -> BenchRow {
    let ad = device.clone().autodiff();
    let model = EpsNet::new(EpsNetConfig { net: net.clone(), ..Default::default() }, 0, &ad).expect("benchmark config is valid");
    let millis = time_train_step(model, Adam::new(3e-4), net, batch, &ad, |m: EpsNet, adam, actions, states, rng| {
        let loss = m.training_loss(actions, states, rng);
        adam.step(m, loss).expect("finite loss").0
    });
    let gflop = 6.0 * forward_macs(net, net.action_dim) * batch as f64 / 1e9;
    BenchRow { name: format!("EpsNet train step, batch {batch}, burn's autodiff"), millis, gflop, throughput: None }
}

/// DPM-Solver sampling of `per_state` actions for each of `states` states with a BDM, in the
/// sampler's pieces ([`DpmSolver::solve_in_chunks`], what [`DpmSolver::sample`] runs).
pub fn bdm_sampling(net: &NetConfig, states: usize, per_state: usize, solver: &DpmSolverConfig, device: &Device) -> BenchRow {
    sampling_row(net, states, per_state, solver, device, DpmSolver::solve_in_chunks)
}

/// [`bdm_sampling`] as one piece ([`DpmSolver::solve`] on the whole batch), for the A/B row.
pub fn bdm_sampling_one_piece(net: &NetConfig, states: usize, per_state: usize, solver: &DpmSolverConfig, device: &Device) -> BenchRow {
    let row = sampling_row(net, states, per_state, solver, device, DpmSolver::solve);
    BenchRow { name: format!("{}, one piece", row.name), ..row }
}

/// [`bdm_sampling`] with the network's passes as burn tensor ops ([`Bdm::noise`]) instead of
/// the host pass [`Bdm`]'s `predict_noise` takes on Flex, for the A/B row.
pub fn bdm_sampling_tensor_ops(net: &NetConfig, states: usize, per_state: usize, solver: &DpmSolverConfig, device: &Device) -> BenchRow {
    struct TensorOps<'a>(&'a Bdm);
    impl NoisePredictor for TensorOps<'_> {
        fn action_dim(&self) -> usize {
            self.0.action_dim()
        }
        fn state_dim(&self) -> usize {
            self.0.state_dim()
        }
        fn predict_noise(&self, noised: Tensor<2>, states: Option<Tensor<2>>, t: f64) -> Tensor<2> {
            let [rows, _] = noised.dims();
            let device = noised.device();
            let sigma = Tensor::full([rows, 1], self.0.config().schedule.sigma(t) as f32, &device);
            self.0.noise(noised, states, Tensor::full([rows, 1], t as f32, &device), sigma, &[])
        }
    }
    let row = sampling_row(net, states, per_state, solver, device, |dpm, model, x, s| dpm.solve_in_chunks(&TensorOps(model), x, s));
    BenchRow { name: format!("{}, burn's tensor ops", row.name), ..row }
}

/// Times `solve` from fresh noise, each state repeated `per_state` times as `sample` does.
fn sampling_row(
    net: &NetConfig,
    states: usize,
    per_state: usize,
    solver: &DpmSolverConfig,
    device: &Device,
    solve: fn(&DpmSolver, &Bdm, Tensor<2>, Option<Tensor<2>>) -> Tensor<2>,
) -> BenchRow {
    let model = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, 0, device).expect("valid").valid();
    let dpm = DpmSolver::new(solver.clone(), Default::default()).expect("valid solver");
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let n = states * per_state;
    let s: Option<Tensor<2>> = (net.state_dim > 0)
        .then(|| standard_normal(states, net.state_dim, &mut rng, device).unsqueeze_dim::<3>(1).repeat_dim(1, per_state).reshape([n, net.state_dim]));
    let millis = time_median(1, 3, || {
        let _ = solve(&dpm, &model, standard_normal(n, net.action_dim, &mut rng, device), s.clone()).into_data();
    });
    let gflop = 2.0 * (forward_macs(net, 1) + vjp_macs(net)) * n as f64 * solver.steps as f64 / 1e9;
    BenchRow {
        name: format!("BDM sampling {states} states x {per_state} actions, {} NFE", solver.steps),
        millis,
        gflop,
        throughput: Some((n as f64 / (millis / 1e3), "actions/s")),
    }
}

/// The crate's table at the reference locomotion sizes (|S| = 17, |A| = 6).
pub fn reference_table(device: &Device) -> Vec<BenchRow> {
    let net = NetConfig::default();
    vec![
        gemm_rate(2048, 256, 1024, device),
        gemm_rate(256, 256, 1024, device),
        bdm_train_step(&net, 256, device),
        bdm_train_step_unfused(&net, 256, device),
        bdm_train_step_autodiff(&net, 256, device),
        bdm_train_step(&net, 2048, device),
        bdm_train_step_autodiff(&net, 2048, device),
        eps_net_train_step(&net, 256, device),
        eps_net_train_step(&net, 2048, device),
        bdm_sampling(&net, 256, 16, &DpmSolverConfig::default(), device),
        bdm_sampling_one_piece(&net, 256, 16, &DpmSolverConfig::default(), device),
        bdm_sampling_tensor_ops(&net, 256, 16, &DpmSolverConfig::default(), device),
    ]
}

/// Formats rows as a Markdown table.
pub fn markdown(rows: &[BenchRow]) -> String {
    let mut out = String::from("| what | ms | GFLOP | GFLOP/s | throughput |\n|---|---:|---:|---:|---:|\n");
    for r in rows {
        let throughput = r.throughput.map(|(v, unit)| format!("{v:.0} {unit}")).unwrap_or_default();
        out += &format!("| {} | {:.2} | {:.3} | {:.1} | {} |\n", r.name, r.millis, r.gflop, r.gflops(), throughput);
    }
    out
}

/// The largest relative difference between `device` and the Flex CPU backend in a BDM's
/// energies and action-gradients (the scores, up to `-sigma`) on fixed inputs, same weights.
/// Returns `(energy, gradient)`.
pub fn agreement_with_flex(net: &NetConfig, rows: usize, device: &Device) -> (f64, f64) {
    use burn::tensor::TensorData;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let values = |n: usize, rng: &mut ChaCha8Rng| (0..n).map(|_| rand_distr::Distribution::<f32>::sample(&rand_distr::StandardNormal, rng)).collect::<Vec<f32>>();
    let (actions, states) = (values(rows * net.action_dim, &mut rng), values(rows * net.state_dim, &mut rng));
    let times: Vec<f32> = (0..rows).map(|i| 0.001 + 0.998 * i as f32 / rows as f32).collect();
    let run = |device: &Device| {
        let model = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, 0, device).expect("valid");
        let tensor = |v: &[f32], w: usize| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, w]), device);
        let s = (net.state_dim > 0).then(|| tensor(&states, net.state_dim));
        let (energy, gradient) = model.energy_and_gradient(tensor(&actions, net.action_dim), s, tensor(&times, 1), &[]);
        (energy.into_data().iter::<f32>().collect::<Vec<f32>>(), gradient.into_data().iter::<f32>().collect::<Vec<f32>>())
    };
    let (reference, other) = (run(&Device::flex()), run(device));
    let worst = |a: &[f32], b: &[f32]| {
        let scale = a.iter().map(|x| x.abs()).fold(0.0f32, f32::max).max(1e-12);
        a.iter().zip(b).map(|(x, y)| ((x - y).abs() / x.abs().max(1e-3 * scale)) as f64).fold(0.0, f64::max)
    };
    (worst(&reference.0, &other.0), worst(&reference.1, &other.1))
}

/// This core's measured f32 FMA peak in GFLOP/s: 12 independent FMA chains (enough to cover
/// the FMA latency on two pipes) over registers only, so nothing but the FMA units is timed. The
/// chains are 16-lane AVX-512 where the CPU has it (the width gemm then uses; a core that splits
/// 512-bit FMAs in halves, as Zen 4, shows the same peak as with 8 lanes), else 8-lane AVX2.
/// `None` where the CPU has neither.
pub fn fma_peak_gflops() -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    {
        let iterations = 20_000_000u64;
        let best = |chains: &dyn Fn() -> f64| (0..5).map(|_| chains()).fold(f64::INFINITY, f64::min);
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the feature the function enables was detected just above.
            let seconds = best(&|| unsafe { fma_chains_512(iterations) });
            return Some(12.0 * 16.0 * 2.0 * iterations as f64 / seconds / 1e9);
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features the function enables were detected just above.
            let seconds = best(&|| unsafe { fma_chains(iterations) });
            return Some(12.0 * 8.0 * 2.0 * iterations as f64 / seconds / 1e9);
        }
    }
    None
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fma_chains_512(iterations: u64) -> f64 {
    use std::arch::x86_64::*;
    let (x, y) = (_mm512_set1_ps(0.999_999), _mm512_set1_ps(1e-7));
    let mut acc = [_mm512_set1_ps(1.0); 12];
    let start = Instant::now();
    for _ in 0..iterations {
        for a in acc.iter_mut() {
            *a = _mm512_fmadd_ps(*a, x, y);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(acc.iter().map(|&a| _mm512_reduce_add_ps(a)).sum::<f32>());
    seconds
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fma_chains(iterations: u64) -> f64 {
    use std::arch::x86_64::*;
    let (x, y) = (_mm256_set1_ps(0.999_999), _mm256_set1_ps(1e-7));
    let mut acc = [_mm256_set1_ps(1.0); 12];
    let start = Instant::now();
    for _ in 0..iterations {
        for a in acc.iter_mut() {
            *a = _mm256_fmadd_ps(*a, x, y);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let mut sum = 0.0;
    for a in acc {
        let mut lanes = [0.0f32; 8];
        // SAFETY: `lanes` holds the 8 f32 the unaligned store writes.
        unsafe { _mm256_storeu_ps(lanes.as_mut_ptr(), a) };
        sum += lanes.iter().sum::<f32>();
    }
    std::hint::black_box(sum);
    seconds
}
