//! Uniform random actions on Hopper, HalfCheetah and Walker2d, 10 episodes each, evaluated in
//! one batch per environment: returns and D4RL normalised scores (random should score near 0).

use eda_envs::{evaluate, LocomotionEnv, LocomotionTask};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    for task in LocomotionTask::ALL {
        let env = LocomotionEnv::new(task).expect("run scripts/setup.sh first");
        let (low, high) = (env.action_box().0.to_vec(), env.action_box().1.to_vec());
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut random = |_: &[f32], rows: usize| (0..rows).flat_map(|_| low.iter().zip(&high).map(|(l, h)| rng.random_range(*l..*h)).collect::<Vec<f32>>()).collect::<Vec<f32>>();
        let seeds: Vec<u64> = (0..10).collect();
        let evaluation = evaluate(task, &mut random, &seeds, |_, _| {}).expect("evaluation");
        let (mean, std) = evaluation.returns();
        let lengths: usize = evaluation.episodes.iter().map(|e| e.length).sum();
        println!("{:<15} return {mean:>8.1} +- {std:>6.1}   score {:>6.2}   ({lengths} steps)", task.gymnasium_id(), evaluation.scores().0);
    }
}
