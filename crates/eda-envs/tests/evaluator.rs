//! The batched evaluator against episodes run one at a time, and the environments' refusals of
//! bad actions.
#![cfg(feature = "mujoco")]

use eda_envs::{evaluate, LocomotionEnv, LocomotionTask};

mod fixed_policy;
use fixed_policy::act_row;

#[test]
fn batched_returns_equal_the_same_episodes_run_alone() {
    let task = LocomotionTask::Hopper;
    let (s, a) = (task.observation_dim(), task.action_dim());
    let seeds: Vec<u64> = (0..10).collect();
    let mut batch_sizes = Vec::new();
    let mut policy = |obs: &[f32], rows: usize| {
        batch_sizes.push(rows);
        obs.chunks(s).flat_map(|row| act_row(row, a)).collect::<Vec<f32>>()
    };
    let evaluation = evaluate(task, &mut policy, &seeds, |_, _| {}).unwrap();
    assert_eq!(batch_sizes[0], seeds.len(), "the first call batches every episode");
    assert!(batch_sizes.windows(2).all(|w| w[1] <= w[0]), "finished episodes leave the batch");

    for outcome in &evaluation.episodes {
        let mut env = LocomotionEnv::new(task).unwrap();
        let mut obs = env.reset(outcome.seed);
        let (mut total, mut length) = (0.0, 0);
        loop {
            let row: Vec<f32> = obs.iter().map(|&x| x as f32).collect();
            let step = env.step(&act_row(&row, a)).unwrap();
            total += step.reward;
            length += 1;
            obs = step.observation;
            if step.terminated || step.truncated {
                break;
            }
        }
        assert_eq!((outcome.episode_return, outcome.length), (total, length), "seed {}", outcome.seed);
    }
    let lengths: Vec<usize> = evaluation.episodes.iter().map(|e| e.length).collect();
    let (mean, std) = evaluation.returns();
    eprintln!("episode lengths {lengths:?}, return {mean:.2} +- {std:.2}, score {:.2} +- {:.2}", evaluation.scores().0, evaluation.scores().1);
    assert!(lengths.iter().any(|&l| l != lengths[0]), "episodes should end independently: {lengths:?}");
    assert_eq!(batch_sizes.len(), *lengths.iter().max().unwrap(), "one policy call per step");
}

#[test]
fn bad_actions_are_errors_that_say_what_is_wrong() {
    let mut env = LocomotionEnv::new(LocomotionTask::Walker2d).unwrap();
    let e = env.step(&[0.0; 6]).unwrap_err().to_string();
    assert!(e.contains("reset"), "stepping before reset: {e}");
    env.reset(0);
    let e = env.step(&[0.0; 5]).unwrap_err().to_string();
    assert!(e.contains("Walker2d-v5") && e.contains("5 values") && e.contains("6"), "{e}");
    let e = env.step(&[0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("non-finite") && e.contains("index 2"), "{e}");
    let e = env.step(&[0.0, 0.0, 0.0, f32::INFINITY, 0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("inf"), "{e}");
    assert!(env.step(&[0.0; 6]).is_ok(), "a refused action leaves the episode usable");

    let mut wrong = |_: &[f32], rows: usize| vec![0.0f32; rows * 2];
    let e = evaluate(LocomotionTask::Hopper, &mut wrong, &[0, 1], |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("policy returned 4 values"), "{e}");
}
