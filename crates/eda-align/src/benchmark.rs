//! Speed of alignment at the reference locomotion sizes: one aligner step at B states x K
//! candidates (both energies forward, the policy's backward, Adam) and the alignment-set
//! generation rate (K behavior samples per state with the reference sampler).

use burn::tensor::Device;
use eda_critic::{Iql, IqlNetConfig};
use eda_models::benchmark::{forward_macs, time_median, BenchRow};
use eda_models::{standard_normal, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, NetConfig, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::aligner::{AlignConfig, Aligner, CandidateBatch};
use crate::alignment_set::AlignmentSet;

/// A random alignment set of `states` states (values uniform noise).
fn random_set(net: &NetConfig, states: usize, k: usize, rng: &mut ChaCha8Rng) -> AlignmentSet {
    use rand::Rng;
    let mut values = |n: usize| (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect::<Vec<f32>>();
    AlignmentSet {
        k,
        action_dim: net.action_dim,
        state_dim: net.state_dim,
        states: values(states * net.state_dim),
        actions: values(states * k * net.action_dim),
        values: values(states * k),
    }
}

/// One alignment step (M7) at `states` x `k`, as alignment runs take it (on Flex, with the
/// networks on the host).
pub fn alignment_step(net: &NetConfig, states: usize, k: usize, device: &Device) -> BenchRow {
    alignment_step_with(net, states, k, device, |aligner, batch, step| aligner.step(batch, step))
}

/// [`alignment_step`] through burn's autodiff, for the A/B row.
pub fn alignment_step_autodiff(net: &NetConfig, states: usize, k: usize, device: &Device) -> BenchRow {
    let row = alignment_step_with(net, states, k, device, |aligner, batch, step| aligner.step_through_autodiff(batch, step, &aligner.config().loss_fn()));
    BenchRow { name: format!("{}, burn's autodiff", row.name), ..row }
}

fn alignment_step_with(
    net: &NetConfig,
    states: usize,
    k: usize,
    device: &Device,
    step_once: impl Fn(&mut Aligner, &CandidateBatch, usize) -> Result<f64, crate::AlignError>,
) -> BenchRow {
    let ad = device.clone().autodiff();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let set = random_set(net, states, k, &mut rng);
    let behavior = Bdm::new(BdmConfig { net: NetConfig { dropout: 0.0, ..net.clone() }, ..Default::default() }, 0, &ad).expect("valid");
    let mut aligner = Aligner::new(behavior, AlignConfig { batch_states: states, ..AlignConfig::default() }).expect("valid");
    let rows: Vec<usize> = (0..states).collect();
    let schedule = VpSchedule::default();
    let mut step = 0;
    let millis = time_median(2, 5, || {
        let batch = CandidateBatch::draw(&set, &rows, &schedule, 1.0, &mut rng, &ad);
        step_once(&mut aligner, &batch, step).expect("finite loss");
        step += 1;
    });
    // Two energy forwards, the policy's backward (~2x forward).
    let gflop = 2.0 * 4.0 * forward_macs(net, 1) * (states * k) as f64 / 1e9;
    BenchRow { name: format!("alignment step (M7), {states} states x K = {k}"), millis, gflop, throughput: None }
}

/// Alignment-set generation: `k` candidates for each of `states` states with `solver`,
/// labelled by an IQL critic of the reference size.
pub fn alignment_set_generation(net: &NetConfig, states: usize, k: usize, solver: &DpmSolverConfig, device: &Device) -> BenchRow {
    let model = Bdm::new(BdmConfig { net: net.clone(), ..Default::default() }, 0, device).expect("valid");
    let dpm = DpmSolver::new(solver.clone(), VpSchedule::default()).expect("valid solver");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let s = standard_normal(states, net.state_dim, &mut rng, device).into_data().try_into_vec::<f32>().expect("f32");
    let critic = Iql::new(IqlNetConfig { state_dim: net.state_dim, action_dim: net.action_dim, ..Default::default() }, 0, device).expect("valid");
    let millis = time_median(1, 3, || {
        AlignmentSet::from_critic(&model, &dpm, &s, k, states, &critic, &mut rng, device).expect("shapes");
    });
    let n = (states * k) as f64;
    BenchRow {
        name: format!("alignment set, {states} states x K = {k}, {} NFE", solver.steps),
        millis,
        gflop: 0.0,
        throughput: Some((n / (millis / 1e3), "candidates/s")),
    }
}

/// The crate's table at the reference locomotion sizes.
pub fn reference_table(device: &Device) -> Vec<BenchRow> {
    let net = NetConfig::default();
    vec![alignment_step(&net, 256, 16, device), alignment_step_autodiff(&net, 256, 16, device), alignment_set_generation(&net, 256, 16, &DpmSolverConfig::default(), device)]
}
