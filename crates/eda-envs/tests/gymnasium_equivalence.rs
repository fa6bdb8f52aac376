//! The Rust environments against Gymnasium's own (Python, same MuJoCo 3.17): same initial
//! state, same actions, and the observations, rewards and flags must agree at every step to
//! 1e-6 relative (1e-9 absolute), over 1000+ steps per (task, seed, action pattern), through
//! terminations (Hopper, Walker2d) and the 1000-step truncation (HalfCheetah).
#![cfg(feature = "mujoco")]

use std::io::Write;
use std::process::{Command, Stdio};

use eda_envs::{LocomotionEnv, LocomotionTask, Step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

fn python() -> String {
    std::env::var("EDA_PYTHON").ok().or_else(|| option_env!("EDA_PYTHON").map(String::from)).unwrap_or_else(|| "python3".into())
}

/// One episode run in Rust: its initial state, the actions tried and the steps taken.
struct Episode {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    actions: Vec<Vec<f32>>,
    steps: Vec<Step>,
}

fn action(pattern: &str, t: usize, low: &[f32], high: &[f32], rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..low.len())
        .map(|j| match pattern {
            "random" => rng.random_range(low[j]..high[j]),
            _ => {
                let phase = (2.0 * std::f64::consts::PI * t as f64 / 25.0 + j as f64 * 1.3).sin();
                (0.5 * (low[j] + high[j]) as f64 + 0.45 * (high[j] - low[j]) as f64 * phase) as f32
            }
        })
        .collect()
}

/// Episodes of at most 1000 steps until at least 1000 steps were taken.
fn rust_episodes(task: LocomotionTask, seed: u64, pattern: &str) -> Vec<Episode> {
    let mut env = LocomotionEnv::new(task).unwrap();
    let (low, high) = (env.action_box().0.to_vec(), env.action_box().1.to_vec());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut episodes = Vec::new();
    let mut total = 0;
    while total < 1000 {
        env.reset(seed * 10_000 + episodes.len() as u64);
        let (qpos, qvel) = (env.qpos().to_vec(), env.qvel().to_vec());
        let actions: Vec<Vec<f32>> = (0..1000).map(|t| action(pattern, t, &low, &high, &mut rng)).collect();
        let mut steps = Vec::new();
        for a in &actions {
            let step = env.step(a).unwrap();
            let over = step.terminated || step.truncated;
            steps.push(step);
            if over {
                break;
            }
        }
        total += steps.len();
        episodes.push(Episode { qpos, qvel, actions, steps });
    }
    episodes
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs() + 1e-9
}

#[test]
fn rust_environments_step_exactly_like_gymnasium() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/gymnasium_reference.py");
    for task in LocomotionTask::ALL {
        let runs: Vec<(u64, &str, Vec<Episode>)> =
            (0..3).flat_map(|seed| ["random", "sinusoid"].map(|p| (seed, p, rust_episodes(task, seed, p)))).collect();
        let episodes: Vec<Value> = runs
            .iter()
            .flat_map(|(_, _, eps)| eps.iter().map(|e| json!({"qpos": e.qpos, "qvel": e.qvel, "actions": e.actions.iter().map(|a| a.iter().map(|&x| x as f64).collect::<Vec<f64>>()).collect::<Vec<_>>()})))
            .collect();
        let request = json!({"mode": "steps", "env": task.gymnasium_id(), "episodes": episodes});
        let mut child = Command::new(python())
            .arg(script)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {} (run scripts/setup.sh): {e}", python()));
        child.stdin.take().unwrap().write_all(request.to_string().as_bytes()).unwrap();
        let output = child.wait_with_output().unwrap();
        assert!(output.status.success(), "Gymnasium reference failed: {}", String::from_utf8_lossy(&output.stderr));
        let reply: Value = serde_json::from_slice(&output.stdout).unwrap();
        let mut python_episodes = reply["episodes"].as_array().unwrap().iter();

        for (seed, pattern, eps) in &runs {
            let (mut steps, mut terminations, mut truncations, mut worst) = (0, 0, 0, 0.0f64);
            for (e, episode) in eps.iter().enumerate() {
                let reference = python_episodes.next().unwrap().as_array().unwrap();
                assert_eq!(reference.len(), episode.steps.len(), "{task} seed {seed} {pattern} episode {e}: episode lengths differ");
                for (t, (ours, theirs)) in episode.steps.iter().zip(reference).enumerate() {
                    let at = format!("{task} seed {seed} {pattern} episode {e} step {t}");
                    let obs: Vec<f64> = theirs["obs"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
                    assert_eq!(obs.len(), ours.observation.len(), "{at}: observation sizes");
                    for (i, (&a, &b)) in ours.observation.iter().zip(&obs).enumerate() {
                        assert!(close(a, b), "{at}: observation[{i}] {a} vs Gymnasium {b}");
                        worst = worst.max((a - b).abs() / b.abs().max(1e-3));
                    }
                    let reward = theirs["reward"].as_f64().unwrap();
                    assert!(close(ours.reward, reward), "{at}: reward {} vs Gymnasium {reward}", ours.reward);
                    worst = worst.max((ours.reward - reward).abs() / reward.abs().max(1e-3));
                    assert_eq!(ours.terminated, theirs["terminated"].as_bool().unwrap(), "{at}: terminated");
                    assert_eq!(ours.truncated, theirs["truncated"].as_bool().unwrap(), "{at}: truncated");
                    let info = &theirs["info"];
                    for (name, value) in [("reward_forward", ours.info.forward), ("reward_ctrl", ours.info.ctrl), ("x_position", ours.info.x_position), ("x_velocity", ours.info.x_velocity)] {
                        assert!(close(value, info[name].as_f64().unwrap()), "{at}: info {name} {value} vs {}", info[name]);
                    }
                    if let Some(survive) = info.get("reward_survive") {
                        assert!(close(ours.info.survive, survive.as_f64().unwrap()), "{at}: info reward_survive");
                    }
                    terminations += ours.terminated as usize;
                    truncations += ours.truncated as usize;
                    steps += 1;
                }
            }
            eprintln!("{task} seed {seed} {pattern}: {steps} steps in {} episodes, {terminations} terminations, {truncations} truncations, worst relative deviation {worst:.1e}", eps.len());
            assert!(steps >= 1000);
            match task {
                LocomotionTask::HalfCheetah => assert!(truncations >= 1, "HalfCheetah must run into the time limit"),
                _ if *pattern == "random" => assert!(terminations >= 1, "{task} must terminate under random actions"),
                _ => {}
            }
        }
    }
}
