//! The D4RL dataset recipes (LOCOMOTION.md, "Datasets"), regenerated deterministically from a
//! SAC run's committed policy snapshots:
//! - random: uniform actions in the action box;
//! - medium: the first snapshot whose evaluated return reaches a third of the expert's;
//! - expert: the last snapshot;
//! - medium-replay: what the agent collected up to the medium snapshot, re-enacted: the
//!   warm-up's uniform actions, then, for each snapshot up to the medium one, that snapshot's
//!   stochastic policy for the training steps that led up to it (the policy at the end of each
//!   interval stands for the policies that changed through it);
//! - medium-expert: medium and expert together.
//!
//! Snapshot policies act stochastically (a seeded draw per step), as the data collectors did.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{episode_returns, TransitionColumns, Transitions, TransitionsMeta};
use eda_models::standard_normal;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::sac_training::{io, read_run_config, read_snapshots};
use crate::{normalized_score, EnvError, LocomotionEnv, LocomotionTask, SacPolicy, Snapshot};

/// A D4RL recipe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Recipe {
    /// Uniform-random actions.
    Random,
    /// A partially trained snapshot (a third of the expert's return).
    Medium,
    /// The fully trained snapshot.
    Expert,
    /// The agent's experience up to the medium snapshot.
    MediumReplay,
    /// Medium and expert data, half each.
    MediumExpert,
}

impl Recipe {
    /// All recipes.
    pub const ALL: [Recipe; 5] = [Recipe::Random, Recipe::Medium, Recipe::Expert, Recipe::MediumReplay, Recipe::MediumExpert];

    /// The D4RL name, e.g. `medium-replay`.
    pub fn name(self) -> &'static str {
        match self {
            Recipe::Random => "random",
            Recipe::Medium => "medium",
            Recipe::Expert => "expert",
            Recipe::MediumReplay => "medium-replay",
            Recipe::MediumExpert => "medium-expert",
        }
    }
}

impl fmt::Display for Recipe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Recipe {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self, EnvError> {
        Self::ALL.into_iter().find(|r| r.name() == s).ok_or_else(|| EnvError::Invalid { what: format!("unknown recipe `{s}`; known: random, medium, expert, medium-replay, medium-expert") })
    }
}

/// What a generated dataset is: its size, episodes and returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetCard {
    /// e.g. `hopper-medium`.
    pub name: String,
    /// Transitions.
    pub size: usize,
    /// Episodes (the last one may be cut by the size).
    pub episodes: usize,
    /// Mean, std, min and max episode return.
    pub return_mean: f64,
    /// Standard deviation of the episode returns.
    pub return_std: f64,
    /// Smallest episode return.
    pub return_min: f64,
    /// Largest episode return.
    pub return_max: f64,
    /// D4RL normalised score of the mean return.
    pub score: f64,
    /// Episodes per tenth of `[return_min, return_max]` (medium-expert's is bimodal).
    #[serde(default)]
    pub return_histogram: Vec<usize>,
    /// The snapshots the data came from (none for random).
    pub snapshots: Vec<usize>,
    /// The generation seed.
    pub seed: u64,
}

impl DatasetCard {
    /// The card of `set`.
    pub fn of(set: &Transitions, task: LocomotionTask, recipe: Recipe, snapshots: Vec<usize>, seed: u64) -> Self {
        let returns = episode_returns(set);
        let n = returns.len() as f64;
        let mean = returns.iter().sum::<f64>() / n;
        let std = (returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
        let (min, max) = returns.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| (a.min(r), b.max(r)));
        let mut return_histogram = vec![0; 10];
        for r in &returns {
            let bin = if max > min { (((r - min) / (max - min)) * 10.0) as usize } else { 0 };
            return_histogram[bin.min(9)] += 1;
        }
        Self {
            name: format!("{task}-{recipe}"),
            size: set.len(),
            episodes: returns.len(),
            return_mean: mean,
            return_std: std,
            return_min: min,
            return_max: max,
            score: normalized_score(mean, task.reference_returns()),
            return_histogram,
            snapshots,
            seed,
        }
    }
}

/// Who acts during a rollout.
enum Actor<'a> {
    Uniform,
    Policy(&'a SacPolicy),
}

/// Appends `steps` transitions of `actor` to `columns`, episodes reset from `rng`; the last
/// episode, cut by the budget, ends with a timeout.
fn roll_out(env: &mut LocomotionEnv, actor: Actor<'_>, steps: usize, columns: &mut TransitionColumns, next_episode: &mut u64, rng: &mut ChaCha8Rng, device: &Device) -> Result<(), EnvError> {
    let task = env.task();
    let (low, high) = (env.action_box().0.to_vec(), env.action_box().1.to_vec());
    let mut observation = env.reset(rng.random());
    for t in 0..steps {
        let action: Vec<f32> = match &actor {
            Actor::Uniform => low.iter().zip(&high).map(|(l, h)| rng.random_range(*l..*h)).collect(),
            Actor::Policy(policy) => {
                let state = Tensor::<2>::from_data(TensorData::new(observation.iter().map(|&x| x as f32).collect::<Vec<_>>(), [1, task.observation_dim()]), device);
                policy.sample_actions(state, standard_normal(1, task.action_dim(), rng, device)).into_data().iter::<f32>().collect()
            }
        };
        let step = env.step(&action)?;
        let last = t + 1 == steps;
        columns.observations.extend(observation.iter().map(|&x| x as f32));
        columns.actions.extend_from_slice(&action);
        columns.rewards.push(step.reward as f32);
        columns.next_observations.extend(step.observation.iter().map(|&x| x as f32));
        columns.terminals.push(step.terminated);
        columns.timeouts.push(step.truncated || (last && !step.terminated));
        columns.episode_ids.push(*next_episode);
        observation = step.observation;
        if step.terminated || step.truncated {
            *next_episode += 1;
            if !last {
                observation = env.reset(rng.random());
            }
        }
    }
    *next_episode += 1;
    Ok(())
}

/// The medium snapshot: the first whose return reaches a third of the expert's (the last's).
pub fn medium_snapshot(snapshots: &[Snapshot]) -> Option<&Snapshot> {
    let expert = snapshots.last()?;
    snapshots.iter().find(|s| s.return_mean >= expert.return_mean / 3.0)
}

/// The snapshots any recipe reads: every one up to the medium snapshot (medium-replay) and the
/// last (expert). A published run needs only these files.
pub fn recipe_snapshots(snapshots: &[Snapshot]) -> Vec<&Snapshot> {
    let (Some(medium), Some(last)) = (medium_snapshot(snapshots), snapshots.last()) else { return Vec::new() };
    snapshots.iter().filter(|s| s.step <= medium.step || s.step == last.step).collect()
}

/// Copies what the recipes need from the SAC run folder `run` into `out`: `run.json`, the
/// whole manifest and the [`recipe_snapshots`] files. Returns the copied snapshots.
pub fn publish_snapshots(run: &Path, out: &Path) -> Result<Vec<Snapshot>, EnvError> {
    let snapshots = read_snapshots(run)?;
    let needed: Vec<Snapshot> = recipe_snapshots(&snapshots).into_iter().cloned().collect();
    if needed.is_empty() {
        return Err(EnvError::Invalid { what: format!("{}: no policy snapshots to publish", run.display()) });
    }
    std::fs::create_dir_all(out.join("snapshots")).map_err(|e| io(out, e))?;
    let mut files = vec![(run.join("run.json"), out.join("run.json"))];
    files.push((run.join("snapshots").join("manifest.json"), out.join("snapshots").join("manifest.json")));
    files.extend(needed.iter().map(|s| (run.join("snapshots").join(&s.file), out.join("snapshots").join(&s.file))));
    for (from, to) in files {
        let bytes = std::fs::read(&from).map_err(|e| io(&from, e))?;
        eda_models::checkpoint::write_atomic(&to, &bytes).map_err(|e| EnvError::Invalid { what: e.to_string() })?;
    }
    Ok(needed)
}

fn load_policy(run: &Path, snapshot: &Snapshot, device: &Device) -> Result<SacPolicy, EnvError> {
    eda_models::checkpoint::load(&run.join("snapshots").join(&snapshot.file), device).map_err(|e| EnvError::Invalid { what: e.to_string() })
}

/// Generates `recipe` for `task` with `size` transitions (medium-replay: as many as the agent
/// collected up to the medium snapshot, `size` ignored) from the SAC run folder `run`
/// (`snapshots/` with its manifest and `run.json`; unused for random), seeded by `seed`.
pub fn generate(task: LocomotionTask, recipe: Recipe, run: &Path, size: usize, seed: u64, device: &Device) -> Result<(Transitions, DatasetCard), EnvError> {
    if size == 0 {
        return Err(EnvError::Invalid { what: "dataset size must be at least 1".into() });
    }
    let mut env = LocomotionEnv::new(task)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut columns = TransitionColumns::default();
    let mut episode = 0;
    let snapshots = if recipe == Recipe::Random { Vec::new() } else { read_snapshots(run)? };
    let missing = || EnvError::Invalid { what: format!("{}: no policy snapshots; train one with `eda sac --env {task} --out {}`", run.display(), run.display()) };
    let mut used = Vec::new();
    match recipe {
        Recipe::Random => roll_out(&mut env, Actor::Uniform, size, &mut columns, &mut episode, &mut rng, device)?,
        Recipe::Medium | Recipe::Expert => {
            let snapshot = if recipe == Recipe::Medium { medium_snapshot(&snapshots) } else { snapshots.last() }.ok_or_else(missing)?;
            let policy = load_policy(run, snapshot, device)?;
            roll_out(&mut env, Actor::Policy(&policy), size, &mut columns, &mut episode, &mut rng, device)?;
            used.push(snapshot.step);
        }
        Recipe::MediumExpert => {
            let medium = medium_snapshot(&snapshots).ok_or_else(missing)?;
            let expert = snapshots.last().ok_or_else(missing)?;
            for (snapshot, steps) in [(medium, size / 2), (expert, size - size / 2)] {
                let policy = load_policy(run, snapshot, device)?;
                roll_out(&mut env, Actor::Policy(&policy), steps, &mut columns, &mut episode, &mut rng, device)?;
                used.push(snapshot.step);
            }
        }
        Recipe::MediumReplay => {
            let medium = medium_snapshot(&snapshots).ok_or_else(missing)?;
            let warmup_steps = read_run_config(run)?.warmup_steps;
            roll_out(&mut env, Actor::Uniform, warmup_steps.max(1), &mut columns, &mut episode, &mut rng, device)?;
            let mut previous = warmup_steps;
            for snapshot in snapshots.iter().take_while(|s| s.step <= medium.step) {
                let policy = load_policy(run, snapshot, device)?;
                let steps = snapshot.step.saturating_sub(previous).max(1);
                roll_out(&mut env, Actor::Policy(&policy), steps, &mut columns, &mut episode, &mut rng, device)?;
                used.push(snapshot.step);
                previous = snapshot.step;
            }
        }
    }
    let meta = TransitionsMeta {
        environment: task.name().into(),
        // Not the folder: the same snapshots give the same bytes wherever they are.
        source: format!("recipe:{recipe} snapshots {used:?}"),
        seed,
        observation_dim: task.observation_dim(),
        action_dim: task.action_dim(),
    };
    let set = Transitions::new(meta, columns, &format!("{task}-{recipe}")).map_err(|e| EnvError::Invalid { what: e.to_string() })?;
    let card = DatasetCard::of(&set, task, recipe, used, seed);
    Ok((set, card))
}
