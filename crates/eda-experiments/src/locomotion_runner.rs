//! Runs a locomotion experiment stage by stage (issue 7):
//! dataset (rolled out from the SAC snapshots) -> behavior BDM, IQL critic and the baselines ->
//! alignment set (K BDM candidates per state, labelled by the critic) and AWR -> one aligned
//! BDM per alignment loss -> evaluation of every method in the simulator -> the records.
//!
//! As in the toy runner, every artifact lives in the cache under a hash of exactly the fields
//! it depends on (`locomotion_keys`), the stage graph is a list of levels (`locomotion_plan`),
//! and training stages save their state every tenth of their steps, so a killed run continues
//! where it stopped. A local run computes the distinct missing artifacts on `workers` threads,
//! each as soon as its run's earlier levels are done, the critics first (so no core waits for
//! the slowest artifact of a level); a Slurm task computes one level, or one artifact of it.
//! The stages themselves are in `locomotion_training`, `locomotion_evaluation` and
//! `locomotion_record`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use burn::tensor::Device;
use eda_critic::IqlConfig;
use eda_data::{locomotion_reward_scale, Transitions};
use eda_envs::{LocomotionEnv, LocomotionTask};
use eda_models::checkpoint::{self, Checkpointable};
use eda_models::{BehaviorData, DpmSolver, DpmSolverConfig, ModelError, VpSchedule};

use crate::artifact_cache::ArtifactCache;
use crate::locomotion_config::{LocomotionConfig, LocomotionRun};
use crate::locomotion_keys::Keys;
use crate::locomotion_plan::{levels, plan, schedule, Job, Stage, LEVEL_NAMES};
use crate::progress_log::Log;
use crate::run_scope::{check_complete, PlannedLevel, RunScope};
use crate::worker_pool::{dataflow, parallel};
use crate::ExperimentError;

pub use crate::locomotion_record::{LocomotionRecord, MethodResult};

/// How to run.
#[derive(Debug, Clone)]
pub struct LocomotionOptions {
    /// Per-run records.
    pub out: PathBuf,
    /// The artifact cache (experiments can share one: the keys are content hashes).
    pub cache: PathBuf,
    /// Worker threads.
    pub workers: usize,
    /// The compute device.
    pub device: Device,
    /// The part of the experiment to compute: all of it, one level (or one artifact of it), or
    /// only the records from a complete cache.
    pub scope: RunScope,
}

fn keyed(runs: &[LocomotionRun]) -> Result<Vec<(LocomotionRun, Keys)>, ExperimentError> {
    runs.iter().map(|r| Ok((r.clone(), Keys::of(&r.config)?))).collect()
}

/// The stage graph of `runs` as levels, with the cache at `cache` (the records are the report's).
pub fn locomotion_plan(runs: &[LocomotionRun], cache: &std::path::Path) -> Result<Vec<PlannedLevel>, ExperimentError> {
    Ok(plan(&keyed(runs)?, &ArtifactCache::at(cache.to_path_buf())))
}

/// Runs the stages of `runs` that `options.scope` asks for; returns one record per run (none
/// for a level-scoped run).
pub fn run_locomotion_experiment(runs: &[LocomotionRun], options: &LocomotionOptions, log: &Log) -> Result<Vec<LocomotionRecord>, ExperimentError> {
    let runs = keyed(runs)?;
    let stages = LocomotionStages::new(&runs, options, log)?;
    let scope = &options.scope;
    let planned = plan(&runs, &stages.cache);
    scope.check(&planned)?;
    if *scope == RunScope::Report {
        check_complete(&planned)?;
    }
    stages.cache.create()?;
    if *scope == RunScope::All {
        let (jobs, waits_for) = schedule(&runs);
        dataflow(&jobs, &waits_for, options.workers, |job| stages.compute(job))?;
    } else {
        for (name, level) in LEVEL_NAMES.iter().zip(levels(&runs)) {
            parallel(scope.pick(name, &level)?, options.workers, |job| stages.compute(job))?;
        }
    }
    if let RunScope::Level { .. } = scope {
        return Ok(vec![]);
    }
    let records = stages.records(&runs, &options.out)?;
    stages.cache.write_manifest()?;
    Ok(records)
}

/// What every stage of one locomotion experiment reads.
pub(crate) struct LocomotionStages<'a> {
    pub(crate) cache: ArtifactCache,
    pub(crate) log: &'a Log,
    /// Inference (sampling, evaluation, alignment sets).
    pub(crate) device: Device,
    /// Training: the same device with autodiff.
    pub(crate) train_device: Device,
    /// Each task's action box, read once from its model file.
    pub(crate) boxes: BTreeMap<LocomotionTask, (Vec<f32>, Vec<f32>)>,
}

impl<'a> LocomotionStages<'a> {
    pub(crate) fn new(runs: &[(LocomotionRun, Keys)], options: &LocomotionOptions, log: &'a Log) -> Result<Self, ExperimentError> {
        let mut boxes = BTreeMap::new();
        for (run, _) in runs {
            if let std::collections::btree_map::Entry::Vacant(entry) = boxes.entry(run.config.dataset.task) {
                entry.insert(action_box(run.config.dataset.task)?);
            }
        }
        let cache = ArtifactCache::at(options.cache.clone());
        Ok(Self { cache, log, device: options.device.clone(), train_device: options.device.clone().autodiff(), boxes })
    }

    /// Computes one artifact, unless it is cached.
    pub(crate) fn compute(&self, job: &Job<'_>) -> Result<(), ExperimentError> {
        match job.stage {
            Stage::Dataset => self.dataset_stage(job),
            Stage::Behavior | Stage::Critic | Stage::Baseline(_) => self.dataset_model_stage(job),
            Stage::Awr => self.awr_stage(job),
            Stage::DiffusionQl => self.diffusion_ql_stage(job),
            Stage::AlignmentSet => self.alignment_set_stage(job),
            Stage::Aligned(method) => self.aligned_stage(method, job),
            Stage::QgpoEnergy => self.qgpo_energy_stage(job),
            Stage::Eval(method) => self.eval_stage(method, job),
        }
    }

    /// A cached checkpoint, `<stage>-<key>.ckpt`, loaded onto `device`.
    pub(crate) fn load<M: Checkpointable>(&self, stage: &str, key: &str, device: &Device) -> Result<M, ModelError> {
        checkpoint::load(&self.cache.path(stage, key, "ckpt"), device)
    }

    /// The run's cached dataset.
    pub(crate) fn dataset(&self, keys: &Keys) -> Result<Transitions, String> {
        Transitions::read_parquet(&self.cache.path("dataset", &keys.dataset, "parquet")).map_err(|e| e.to_string())
    }

    /// The config's sampler, clipped to its task's action box.
    pub(crate) fn sampler(&self, c: &LocomotionConfig) -> Result<DpmSolver, String> {
        let (low, high) = &self.boxes[&c.dataset.task];
        let config = DpmSolverConfig { clip: Some((low.clone(), high.clone())), ..c.sampler.clone() };
        DpmSolver::new(config, VpSchedule::default()).map_err(|e| e.to_string())
    }
}

/// The action box of a task (from its model file).
fn action_box(task: LocomotionTask) -> Result<(Vec<f32>, Vec<f32>), ExperimentError> {
    let env = LocomotionEnv::new(task).map_err(|e| ExperimentError::Stage { stage: "environment".into(), why: e.to_string() })?;
    let (low, high) = env.action_box();
    Ok((low.to_vec(), high.to_vec()))
}

/// A dataset as behavior-cloning data.
pub(crate) fn behavior_data(set: &Transitions) -> BehaviorData<'_> {
    BehaviorData { actions: set.actions(), states: set.observations(), action_dim: set.meta().action_dim, state_dim: set.meta().observation_dim }
}

/// IQL's config with the dataset's reward scale (LOCOMOTION.md, preprocessing).
pub(crate) fn critic_config(c: &LocomotionConfig, set: &Transitions) -> Result<IqlConfig, String> {
    Ok(IqlConfig { reward_scale: locomotion_reward_scale(set).map_err(|e| e.to_string())?, ..c.critic.clone() })
}
