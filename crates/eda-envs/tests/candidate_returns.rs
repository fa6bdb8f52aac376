//! Candidate returns against the simulator stepped by hand: a state restored from its
//! observation continues exactly as the original (x does not matter), and each candidate's
//! value is the discounted return of that candidate followed by the policy, zero after a fall.
#![cfg(feature = "mujoco")]

use eda_envs::{candidate_returns, LocomotionEnv, LocomotionTask};

mod fixed_policy;
use fixed_policy::act_row;

/// An environment some steps into an episode (moved in x, with velocities).
fn walked(task: LocomotionTask, steps: usize) -> LocomotionEnv {
    let mut env = LocomotionEnv::new(task).unwrap();
    let mut obs = env.reset(3);
    for _ in 0..steps {
        let row: Vec<f32> = obs.iter().map(|&x| x as f32).collect();
        let gentle: Vec<f32> = act_row(&row, task.action_dim()).iter().map(|x| 0.25 * x).collect();
        let step = env.step(&gentle).unwrap();
        assert!(!step.terminated, "{task}: the walk stays healthy");
        obs = step.observation;
    }
    env
}

#[test]
fn a_restored_state_continues_as_the_original() {
    for task in [LocomotionTask::Hopper, LocomotionTask::HalfCheetah, LocomotionTask::Walker2d] {
        let mut original = walked(task, 8);
        // Far along x, as late in an episode; the observation does not say where.
        // (Velocities held below the observation's clip of 10, where the restore is exact.)
        let (mut qpos, qvel) = (original.qpos().to_vec(), original.qvel().iter().map(|v| v.clamp(-9.0, 9.0)).collect::<Vec<_>>());
        qpos[0] += 3.7;
        original.set_state(&qpos, &qvel).unwrap();
        let observation = original.observation();
        let mut restored = LocomotionEnv::new(task).unwrap();
        assert_eq!(restored.set_observation(&observation).unwrap(), observation, "{task}");
        for h in 0..20 {
            let row: Vec<f32> = original.observation().iter().map(|&x| x as f32).collect();
            let action = act_row(&row, task.action_dim());
            let (a, b) = (original.step(&action).unwrap(), restored.step(&action).unwrap());
            assert!((a.reward - b.reward).abs() < 1e-9, "{task} step {h}: reward {} against {}", a.reward, b.reward);
            assert_eq!(a.terminated, b.terminated, "{task} step {h}");
            for (x, y) in a.observation.iter().zip(&b.observation) {
                assert!((x - y).abs() < 1e-9, "{task} step {h}: observation {x} against {y}");
            }
            if a.terminated {
                break;
            }
        }
    }
}

#[test]
fn candidate_values_are_discounted_returns_of_the_candidate_then_the_policy() {
    let task = LocomotionTask::Hopper;
    let (s, a) = (task.observation_dim(), task.action_dim());
    let (k, horizon, discount) = (3, 300, 0.97);
    let states: Vec<f32> = [walked(task, 5), walked(task, 12)].iter().flat_map(|e| e.observation()).map(|x| x as f32).collect();
    let candidates: Vec<f32> = (0..2 * k).flat_map(|i| (0..a).map(move |j| ((i * 5 + j * 3) % 7) as f32 / 3.5 - 1.0)).collect();
    let mut calls = 0;
    let values = candidate_returns(task, &states, &candidates, k, horizon, discount, |obs, groups| {
        calls += 1;
        assert_eq!(obs.len(), groups.len() * s);
        assert!(groups.windows(2).all(|w| w[0] <= w[1]) && groups.iter().all(|&g| g < 2), "rows grouped by state");
        Ok(obs.chunks(s).flat_map(|row| act_row(row, a)).collect())
    })
    .unwrap();
    assert!(calls > 0);
    let mut fell = 0;
    for (i, &value) in values.iter().enumerate() {
        let mut env = LocomotionEnv::new(task).unwrap();
        let state: Vec<f64> = states[(i / k) * s..(i / k + 1) * s].iter().map(|&x| x as f64).collect();
        env.set_observation(&state).unwrap();
        let (mut expected, mut weight) = (0.0, 1.0);
        let mut action = candidates[i * a..(i + 1) * a].to_vec();
        for _ in 0..horizon {
            let step = env.step(&action).unwrap();
            expected += weight * step.reward;
            weight *= discount;
            if step.terminated {
                fell += 1;
                break;
            }
            let row: Vec<f32> = step.observation.iter().map(|&x| x as f32).collect();
            action = act_row(&row, a);
        }
        assert!((value - expected).abs() < 1e-9 * expected.abs().max(1.0), "candidate {i}: {value} against {expected}");
    }
    assert!(fell > 0, "some rollouts fall, so the zero after a fall is checked");
    // Different candidates of one state give different values: the candidate is what is executed first.
    assert!((values[0] - values[1]).abs() > 1e-6 || (values[1] - values[2]).abs() > 1e-6);
}
