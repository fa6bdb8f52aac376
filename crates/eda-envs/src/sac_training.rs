//! Online SAC training in a native environment, resumable exactly, with a series of policy
//! snapshots evaluated along the way (the raw material of the D4RL recipes).
//!
//! Output folder:
//! - `run.json`: the environment, seed and config (a resume must match them, except for
//!   `total_steps`: a run can be continued to a longer budget, even after it finished);
//! - `state.train` (agent + Adam + RNG + step, eda-models' training-state format), with
//!   `buffer-<step>.parquet` and `progress-<step>.json` beside it: written at the first episode
//!   end after every `checkpoint_every` steps, buffer and progress first, the state last (the
//!   commit point), older pairs removed after. Saving only between episodes means the
//!   environment's state never needs saving: the next episode starts from its seed.
//! - `snapshots/policy-<step>.ckpt` and `snapshots/manifest.json`: the actor at every
//!   `eval_every` steps (at the next episode end), its evaluated return and normalised score.
//! - at the end, `replay.parquet` (everything it saw) and then `agent.ckpt` (the final agent);
//!   a folder with `agent.ckpt` has finished the budget in `run.json`. The last saved state
//!   stays, for a longer budget.

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use eda_data::{Transitions, TransitionsMeta};
use eda_models::checkpoint::write_atomic;
use eda_models::{load_training_state, save_training_state, standard_normal, Adam};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::replay_buffer::ReplayBuffer;
use crate::sac_agent::{SacAgent, SacLosses, SacNetConfig, SacPolicy, UpdateSettings};
use crate::{evaluate, EnvError, LocomotionEnv, LocomotionTask};

/// SAC's hyperparameters and budget (defaults: the reference values of issue 12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Hidden widths of the actor and the critics.
    pub hidden: Vec<usize>,
    /// Adam's learning rate (all networks and the temperature).
    pub learning_rate: f64,
    /// Transitions per update.
    pub batch_size: usize,
    /// gamma.
    pub discount: f64,
    /// EMA rate of the target Q.
    pub target_rate: f64,
    /// Uniform-random steps before the first update.
    pub warmup_steps: usize,
    /// Environment steps (one update per step after the warm-up).
    pub total_steps: usize,
    /// alpha at the start.
    pub initial_temperature: f64,
    /// Snapshot and evaluate the actor every this many steps.
    pub eval_every: usize,
    /// Episodes per evaluation.
    pub eval_episodes: usize,
    /// Save the resumable state every this many steps (at the next episode end).
    pub checkpoint_every: usize,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256],
            learning_rate: 3e-4,
            batch_size: 256,
            discount: 0.99,
            target_rate: 0.005,
            warmup_steps: 5000,
            total_steps: 1_000_000,
            initial_temperature: 1.0,
            eval_every: 10_000,
            eval_episodes: 10,
            checkpoint_every: 20_000,
        }
    }
}

impl SacConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), EnvError> {
        let fail = |field: &str, why: &str| Err(EnvError::Config { field: field.into(), why: why.into() });
        for (field, value) in [("batch_size", self.batch_size), ("total_steps", self.total_steps), ("eval_every", self.eval_every), ("eval_episodes", self.eval_episodes), ("checkpoint_every", self.checkpoint_every)] {
            if value == 0 {
                return fail(field, "must be at least 1");
            }
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return fail("learning_rate", "must be a positive number");
        }
        if !(0.0..1.0).contains(&self.discount) {
            return fail("discount", "must lie in [0, 1)");
        }
        if !(self.target_rate > 0.0 && self.target_rate <= 1.0) {
            return fail("target_rate", "must lie in (0, 1]");
        }
        Ok(())
    }
}

/// One evaluated snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// The environment.
    pub env: String,
    /// Environment steps of training when it was taken.
    pub step: usize,
    /// The training seed.
    pub seed: u64,
    /// The policy file, relative to the snapshots folder.
    pub file: String,
    /// Mean evaluated return (deterministic actions).
    pub return_mean: f64,
    /// Its standard deviation over the episodes.
    pub return_std: f64,
    /// Mean D4RL normalised score.
    pub score: f64,
    /// Episodes evaluated.
    pub episodes: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Progress {
    step: usize,
    episodes: u64,
    next_eval: usize,
}

/// A failure at `path`.
pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> EnvError {
    EnvError::Invalid { what: format!("{}: {e}", path.display()) }
}

/// The seed of training episode `episode` of a run seeded `seed`.
fn episode_seed(seed: u64, episode: u64) -> u64 {
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(episode)
}

/// Evaluation episodes use seeds of their own, the same for every snapshot.
const EVAL_SEED_BASE: u64 = 1 << 40;

fn buffer_meta(task: LocomotionTask, seed: u64) -> TransitionsMeta {
    TransitionsMeta { environment: task.name().into(), source: "sac-replay".into(), seed, observation_dim: task.observation_dim(), action_dim: task.action_dim() }
}

/// Evaluates `policy`'s deterministic actions over `episodes` fixed seeds.
pub fn evaluate_policy(task: LocomotionTask, policy: &SacPolicy, episodes: usize, device: &Device) -> Result<crate::Evaluation, EnvError> {
    let seeds: Vec<u64> = (0..episodes as u64).map(|i| EVAL_SEED_BASE + i).collect();
    let s = task.observation_dim();
    let mut act = |obs: &[f32], rows: usize| {
        let states = Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [rows, s]), device);
        policy.mean_action(states).into_data().iter::<f32>().collect::<Vec<f32>>()
    };
    evaluate(task, &mut act, &seeds, |_, _| {})
}

/// Trains SAC on `task` into `out`, continuing from a saved state when there is one; calls
/// `on_step(step, losses)` after every update and `on_snapshot` after every evaluation.
/// Returns the snapshot series.
pub fn train_sac(
    task: LocomotionTask,
    config: &SacConfig,
    seed: u64,
    out: &Path,
    device: &Device,
    mut on_step: impl FnMut(usize, Option<SacLosses>),
    mut on_snapshot: impl FnMut(&Snapshot),
) -> Result<Vec<Snapshot>, EnvError> {
    config.validate()?;
    let snapshots_dir = out.join("snapshots");
    let state_path = out.join("state.train");
    let manifest_path = snapshots_dir.join("manifest.json");
    let model_error = |e: eda_models::ModelError| EnvError::Invalid { what: e.to_string() };

    let mut env = LocomotionEnv::new(task)?;
    let (low, high) = (env.action_box().0.to_vec(), env.action_box().1.to_vec());
    let net = SacNetConfig { state_dim: task.observation_dim(), action_dim: task.action_dim(), hidden: config.hidden.clone(), action_low: low.clone(), action_high: high.clone() };
    let settings = UpdateSettings { discount: config.discount, target_rate: config.target_rate, target_entropy: -(task.action_dim() as f64) };

    // The run's config and seed are part of it: a resume with others would mix two runs. The
    // budget is not: a run may be given more steps (or fewer, while it has not passed them).
    let final_path = out.join("agent.ckpt");
    let run_path = out.join("run.json");
    let identity = |c: &SacConfig| serde_json::json!({"env": task.name(), "seed": seed, "config": SacConfig { total_steps: 0, ..c.clone() }});
    let saved_budget = match std::fs::read(&run_path) {
        Ok(bytes) => {
            let saved: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| io(&run_path, e))?;
            let saved_config: SacConfig = serde_json::from_value(saved["config"].clone()).map_err(|e| io(&run_path, e))?;
            let saved_identity = serde_json::json!({"env": saved["env"], "seed": saved["seed"], "config": SacConfig { total_steps: 0, ..saved_config.clone() }});
            if saved_identity != identity(config) {
                return Err(EnvError::Invalid { what: format!("{}: this folder holds a run of {saved}; refusing to continue it as {}", run_path.display(), identity(config)) });
            }
            Some(saved_config.total_steps)
        }
        Err(_) => None,
    };
    if final_path.exists() {
        match saved_budget {
            Some(done) if done == config.total_steps => return read_manifest(&manifest_path),
            Some(done) if done > config.total_steps => {
                return Err(EnvError::Invalid { what: format!("{}: the run finished at {done} steps; it cannot be cut to total_steps {}", run_path.display(), config.total_steps) })
            }
            // A longer budget: go on from the last saved state, replaying the steps after it.
            _ => {
                for finished in [&final_path, &out.join("replay.parquet")] {
                    std::fs::remove_file(finished).map_err(|e| io(finished, e))?;
                }
            }
        }
    }
    if saved_budget != Some(config.total_steps) {
        let record = serde_json::json!({"env": task.name(), "seed": seed, "config": config});
        write_atomic(&run_path, &serde_json::to_vec_pretty(&record).expect("serialises")).map_err(model_error)?;
    }
    std::fs::create_dir_all(&snapshots_dir).map_err(|e| io(&snapshots_dir, e))?;
    let (mut agent, mut adam, mut rng, mut buffer, mut progress) = match load_training_state::<SacAgent>(&state_path, device, config.learning_rate).map_err(model_error)? {
        Some(state) => {
            let progress_path = out.join(format!("progress-{}.json", state.step));
            let progress: Progress = serde_json::from_slice(&std::fs::read(&progress_path).map_err(|e| io(&progress_path, e))?).map_err(|e| io(&progress_path, e))?;
            let buffer_path = out.join(format!("buffer-{}.parquet", state.step));
            let set = Transitions::read_parquet(&buffer_path).map_err(|e| io(&buffer_path, e))?;
            if state.step > config.total_steps {
                return Err(EnvError::Invalid { what: format!("{}: the saved state is at step {}, past total_steps {}", state_path.display(), state.step, config.total_steps) });
            }
            (state.model, state.adam, state.rng, ReplayBuffer::from_transitions(&set, state.step)?, progress)
        }
        None => (
            SacAgent::new(net, config.initial_temperature, seed, device).map_err(model_error)?,
            Adam::new(config.learning_rate),
            ChaCha8Rng::seed_from_u64(seed ^ 0x5ac),
            ReplayBuffer::new(task.observation_dim(), task.action_dim()),
            Progress { step: 0, episodes: 0, next_eval: config.eval_every },
        ),
    };
    let mut snapshots = read_manifest(&manifest_path)?;
    // Snapshots past the saved state are redone (with the same result) as training replays.
    snapshots.retain(|s| s.step < progress.next_eval);

    let mut observation = env.reset(episode_seed(seed, progress.episodes));
    let mut step = progress.step;
    let mut last_save = step;
    while step < config.total_steps {
        let action: Vec<f32> = if step < config.warmup_steps {
            low.iter().zip(&high).map(|(l, h)| rng.random_range(*l..*h)).collect()
        } else {
            let state = Tensor::<2>::from_data(TensorData::new(observation.iter().map(|&x| x as f32).collect::<Vec<_>>(), [1, task.observation_dim()]), device);
            let eps = standard_normal(1, task.action_dim(), &mut rng, device);
            agent.policy().sample_actions(state, eps).into_data().iter::<f32>().collect()
        };
        let result = env.step(&action)?;
        buffer.push(&observation, &action, result.reward, &result.observation, result.terminated, result.truncated, progress.episodes);
        observation = result.observation;
        step += 1;

        let losses = if step > config.warmup_steps {
            let batch = buffer.sample(config.batch_size, &mut rng, device);
            let eps_next = standard_normal(config.batch_size, task.action_dim(), &mut rng, device);
            let eps = standard_normal(config.batch_size, task.action_dim(), &mut rng, device);
            let (next, losses) = agent.update(&mut adam, batch, eps_next, eps, settings).map_err(model_error)?;
            agent = next;
            Some(losses)
        } else {
            None
        };
        on_step(step, losses);

        if result.terminated || result.truncated {
            progress.episodes += 1;
            if step >= progress.next_eval {
                let evaluation = evaluate_policy(task, agent.policy(), config.eval_episodes, device)?;
                let file = format!("policy-{step:08}.ckpt");
                eda_models::checkpoint::save(agent.policy(), &snapshots_dir.join(&file)).map_err(model_error)?;
                let (return_mean, return_std) = evaluation.returns();
                let snapshot = Snapshot { env: task.name().into(), step, seed, file, return_mean, return_std, score: evaluation.scores().0, episodes: config.eval_episodes };
                on_snapshot(&snapshot);
                snapshots.push(snapshot);
                write_atomic(&manifest_path, &serde_json::to_vec_pretty(&snapshots).expect("snapshots serialise")).map_err(model_error)?;
                progress.next_eval = (step / config.eval_every + 1) * config.eval_every;
            }
            progress.step = step;
            if step - last_save >= config.checkpoint_every && step < config.total_steps {
                save_state(out, &agent, &adam, &rng, &buffer, &progress, task, seed)?;
                last_save = step;
            }
            observation = env.reset(episode_seed(seed, progress.episodes));
        }
    }
    // The final agent is the run's result. The last saved state stays, so that a longer budget
    // can continue the run (replaying from that state gives the same steps again).
    let final_buffer = out.join("replay.parquet");
    buffer.to_transitions(buffer_meta(task, seed))?.write_parquet(&final_buffer).map_err(|e| io(&final_buffer, e))?;
    eda_models::checkpoint::save(&agent, &final_path).map_err(model_error)?;
    Ok(snapshots)
}

fn read_manifest(path: &Path) -> Result<Vec<Snapshot>, EnvError> {
    match std::fs::read(path) {
        Ok(bytes) => serde_json::from_slice(&bytes).map_err(|e| io(path, e)),
        Err(_) => Ok(Vec::new()),
    }
}

/// Removes buffer/progress pairs other than `keep`'s.
fn remove_state_files(out: &Path, keep: usize) -> Result<(), EnvError> {
    for entry in std::fs::read_dir(out).map_err(|e| io(out, e))?.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let step = [("buffer-", ".parquet"), ("progress-", ".json")]
            .iter()
            .find_map(|(p, s)| name.strip_prefix(p).and_then(|r| r.strip_suffix(s)).and_then(|n| n.parse::<usize>().ok()));
        if step.is_some_and(|s| s != keep) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    Ok(())
}

/// Buffer and progress for `progress.step`, then the state that points at them, then the
/// older pairs go.
#[allow(clippy::too_many_arguments)]
fn save_state(out: &Path, agent: &SacAgent, adam: &Adam, rng: &ChaCha8Rng, buffer: &ReplayBuffer, progress: &Progress, task: LocomotionTask, seed: u64) -> Result<(), EnvError> {
    let step = progress.step;
    let buffer_path = out.join(format!("buffer-{step}.parquet"));
    buffer.to_transitions(buffer_meta(task, seed))?.write_parquet(&buffer_path).map_err(|e| io(&buffer_path, e))?;
    let progress_path = out.join(format!("progress-{step}.json"));
    write_atomic(&progress_path, &serde_json::to_vec(progress).expect("progress serialises")).map_err(|e| io(&progress_path, e))?;
    let state_path = out.join("state.train");
    save_training_state(&state_path, agent, adam, step, rng).map_err(|e| io(&state_path, e))?;
    remove_state_files(out, step)
}

/// The config a run folder was trained with (its `run.json`).
pub fn read_run_config(out: &Path) -> Result<SacConfig, EnvError> {
    let path = out.join("run.json");
    let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
    let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| io(&path, e))?;
    serde_json::from_value(value["config"].clone()).map_err(|e| io(&path, e))
}

/// The snapshot series of a run folder (empty when none was taken yet).
pub fn read_snapshots(out: &Path) -> Result<Vec<Snapshot>, EnvError> {
    read_manifest(&out.join("snapshots").join("manifest.json"))
}
