//! A training loop whose steps form their gradients by hand (IQL's host step) keeps its memory
//! flat: burn frees orphaned autodiff graph entries only inside a backward pass, which those
//! steps never make, and before `TrainingLoop` swept them every IQL step left about 74 KB behind
//! at the reference sizes (7 GB over a 100k-step critic). Linux only: it reads the resident set
//! size from /proc.
#![cfg(target_os = "linux")]

use burn::tensor::Device;
use eda_critic::{train_iql, Iql, IqlConfig, IqlNetConfig};

mod common;
use common::random_transitions;

fn resident_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() / 1024.0
}

#[test]
fn host_iql_steps_leave_no_autodiff_graph_behind() {
    let rows = 20_000;
    let data = random_transitions(rows, 17, 6, Some(500), 4);
    let device = Device::flex().autodiff();
    let iql = Iql::new(IqlNetConfig { state_dim: 17, action_dim: 6, hidden: vec![256, 256], layer_norm: false }, 0, &device).unwrap();
    let config = IqlConfig { steps: 2000, ..IqlConfig::default() };
    let mut at = (0.0, 0.0);
    train_iql(iql, &data, &config, 0, &device, None, |step, _| match step {
        200 => at.0 = resident_mb(),
        1999 => at.1 = resident_mb(),
        _ => {}
    })
    .unwrap();
    // Without the sweep: about 133 MB more over these 1800 steps.
    assert!(at.1 - at.0 < 30.0, "resident memory grew from {:.0} MB to {:.0} MB", at.0, at.1);
}
