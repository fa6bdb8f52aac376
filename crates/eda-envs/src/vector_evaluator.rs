//! Batched evaluation: N episodes at once, every live episode's observation in one policy call
//! per step, each episode seeded, each ending on its own (termination or the time limit).

use crate::locomotion_env::load_model;
use crate::{normalized_score, EnvError, LocomotionEnv, LocomotionTask};

/// A policy that acts on a batch of observations.
pub trait BatchPolicy {
    /// Actions `[rows, |A|]` (row-major) for observations `[rows, |S|]` (row-major, f32).
    fn act(&mut self, observations: &[f32], rows: usize) -> Result<Vec<f32>, EnvError>;
}

impl<F: FnMut(&[f32], usize) -> Vec<f32>> BatchPolicy for F {
    fn act(&mut self, observations: &[f32], rows: usize) -> Result<Vec<f32>, EnvError> {
        Ok(self(observations, rows))
    }
}

/// One finished episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeOutcome {
    /// The reset seed.
    pub seed: u64,
    /// Sum of the rewards.
    pub episode_return: f64,
    /// Steps taken.
    pub length: usize,
    /// Whether it ended by termination (else by the time limit).
    pub terminated: bool,
    /// The D4RL normalised score of the return.
    pub score: f64,
}

/// The episodes of one evaluation, in seed order.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The task.
    pub task: LocomotionTask,
    /// One outcome per seed.
    pub episodes: Vec<EpisodeOutcome>,
}

fn mean_std(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    (mean, (values.map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt())
}

impl Evaluation {
    /// Mean and (population) standard deviation of the returns.
    pub fn returns(&self) -> (f64, f64) {
        mean_std(self.episodes.iter().map(|e| e.episode_return))
    }

    /// Mean and (population) standard deviation of the normalised scores.
    pub fn scores(&self) -> (f64, f64) {
        mean_std(self.episodes.iter().map(|e| e.score))
    }
}

/// Runs one episode per seed of `task` under `policy`, all at once; `on_step(step, live)` after
/// every batched step (for a progress bar).
pub fn evaluate(task: LocomotionTask, policy: &mut impl BatchPolicy, seeds: &[u64], mut on_step: impl FnMut(usize, usize)) -> Result<Evaluation, EnvError> {
    if seeds.is_empty() {
        return Err(EnvError::Invalid { what: "evaluation: no episode seeds given".into() });
    }
    let model = load_model(task)?;
    let mut envs: Vec<LocomotionEnv> = seeds.iter().map(|_| LocomotionEnv::with_model(task, model.clone())).collect();
    let mut observations: Vec<Vec<f64>> = envs.iter_mut().zip(seeds).map(|(env, &seed)| env.reset(seed)).collect();
    let mut returns = vec![0.0; seeds.len()];
    let mut outcomes: Vec<Option<EpisodeOutcome>> = vec![None; seeds.len()];
    let (state_dim, action_dim) = (task.observation_dim(), task.action_dim());
    let mut step = 0;
    loop {
        let live: Vec<usize> = (0..seeds.len()).filter(|&i| outcomes[i].is_none()).collect();
        if live.is_empty() {
            break;
        }
        let batch: Vec<f32> = live.iter().flat_map(|&i| observations[i].iter().map(|&x| x as f32)).collect();
        debug_assert_eq!(batch.len(), live.len() * state_dim);
        let actions = policy.act(&batch, live.len())?;
        if actions.len() != live.len() * action_dim {
            return Err(EnvError::Invalid { what: format!("policy returned {} values for {} observations of {task}, expected {} x {action_dim}", actions.len(), live.len(), live.len()) });
        }
        for (&i, action) in live.iter().zip(actions.chunks(action_dim)) {
            let result = envs[i].step(action)?;
            returns[i] += result.reward;
            if result.terminated || result.truncated {
                let episode_return = returns[i];
                let score = normalized_score(episode_return, task.reference_returns());
                outcomes[i] = Some(EpisodeOutcome { seed: seeds[i], episode_return, length: envs[i].episode_steps(), terminated: result.terminated, score });
            }
            observations[i] = result.observation;
        }
        step += 1;
        on_step(step, live.len());
    }
    Ok(Evaluation { task, episodes: outcomes.into_iter().map(|o| o.expect("every episode ended")).collect() })
}
