//! `cargo bench -p eda-envs --features mujoco`: environment steps per second in Rust and in
//! Gymnasium's Python environment (same MuJoCo, measured in the same run), and the batched
//! evaluator's throughput with a trivial policy.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use eda_envs::{evaluate, LocomotionEnv, LocomotionTask};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STEPS: usize = 20_000;

fn rust_steps_per_second(task: LocomotionTask) -> f64 {
    let mut env = LocomotionEnv::new(task).unwrap();
    let (low, high) = (env.action_box().0.to_vec(), env.action_box().1.to_vec());
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<Vec<f32>> = (0..STEPS).map(|_| low.iter().zip(&high).map(|(l, h)| rng.random_range(*l..*h)).collect()).collect();
    env.reset(0);
    let start = Instant::now();
    for (i, a) in actions.iter().enumerate() {
        let step = env.step(a).unwrap();
        if step.terminated || step.truncated {
            env.reset(i as u64);
        }
    }
    STEPS as f64 / start.elapsed().as_secs_f64()
}

fn python_steps_per_second(task: LocomotionTask) -> Option<f64> {
    let python = std::env::var("EDA_PYTHON").ok().or_else(|| option_env!("EDA_PYTHON").map(String::from))?;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/gymnasium_reference.py");
    let mut child = Command::new(python).arg(script).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().ok()?;
    let request = format!(r#"{{"mode": "bench", "env": "{}", "steps": {STEPS}, "seed": 0}}"#, task.gymnasium_id());
    child.stdin.take()?.write_all(request.as_bytes()).ok()?;
    let output = child.wait_with_output().ok()?;
    let text = String::from_utf8(output.stdout).ok()?;
    text.split(':').nth(1)?.trim().trim_end_matches('}').trim().parse().ok()
}

fn main() {
    println!("SAC (Flex backend)\n");
    print!("{}", eda_models::benchmark::markdown(&eda_envs::sac_timing::sac_rows(256, &burn::tensor::Device::flex())));
    println!();
    println!("eda-envs benchmark ({STEPS} random-action steps per environment, resets included)\n");
    println!("| environment | Rust steps/s | Gymnasium steps/s | ratio |\n|---|---:|---:|---:|");
    for task in LocomotionTask::ALL {
        let rust = rust_steps_per_second(task);
        match python_steps_per_second(task) {
            Some(python) => println!("| {} | {rust:.0} | {python:.0} | {:.2} |", task.gymnasium_id(), rust / python),
            None => println!("| {} | {rust:.0} | (no Python; run scripts/setup.sh) | |", task.gymnasium_id()),
        }
    }
    println!("\n| evaluator, trivial policy | episodes | episode-steps | s | episode-steps/s |\n|---|---:|---:|---:|---:|");
    for task in [LocomotionTask::HalfCheetah, LocomotionTask::Hopper] {
        for n in [1usize, 10, 50] {
            let seeds: Vec<u64> = (0..n as u64).collect();
            let a = task.action_dim();
            let mut zero = |_: &[f32], rows: usize| vec![0.0f32; rows * a];
            let start = Instant::now();
            let evaluation = evaluate(task, &mut zero, &seeds, |_, _| {}).unwrap();
            let seconds = start.elapsed().as_secs_f64();
            let steps: usize = evaluation.episodes.iter().map(|e| e.length).sum();
            println!("| {} N = {n} | {n} | {steps} | {seconds:.3} | {:.0} |", task.gymnasium_id(), steps as f64 / seconds);
        }
    }
}
