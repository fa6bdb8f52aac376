//! The stage graph of a locomotion experiment as levels of artifacts: every artifact of a level
//! reads only artifacts of earlier levels, so a level's artifacts can be computed in any order
//! and at once. Each level lists its distinct artifacts (by stage and key) in the order of the
//! runs that need them, the first run that needs one standing for all.

use std::path::PathBuf;

use crate::artifact_cache::ArtifactCache;
use crate::locomotion_config::{LocomotionRun, Method};
use crate::locomotion_keys::Keys;
use crate::run_scope::{PlannedArtifact, PlannedLevel};
use crate::worker_pool::distinct_by;

/// What an artifact is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stage {
    /// The D4RL recipe rolled out from the SAC snapshots.
    Dataset,
    /// The behavior BDM (M4).
    Behavior,
    /// The IQL critic (M5, M6).
    Critic,
    /// Gaussian, GMM or diffusion BC: trained on the dataset alone.
    Baseline(Method),
    /// IQL's AWR policy (needs the critic).
    Awr,
    /// Diffusion-QL's policy (needs the critic).
    DiffusionQl,
    /// K behavior candidates per state, labelled by the critic.
    AlignmentSet,
    /// The behavior BDM aligned by one EDA method (or trained on, `finetune: behavior-cloning`).
    Aligned(Method),
    /// QGPO's energy model, fitted on the alignment set.
    QgpoEnergy,
    /// One method's episodes in the simulator.
    Eval(Method),
}

impl Stage {
    /// The artifact's file-name prefix in the cache (and the name its stage seed is drawn from).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Stage::Dataset => "dataset",
            Stage::Behavior => "behavior",
            Stage::Critic => "critic",
            Stage::Baseline(method) => method.model_stage(),
            Stage::Awr => "awr",
            Stage::DiffusionQl => "diffusion_ql",
            Stage::AlignmentSet => "alignment_set",
            Stage::Aligned(_) => "aligned",
            Stage::QgpoEnergy => "qgpo_energy",
            Stage::Eval(_) => "eval",
        }
    }
}

/// One artifact to compute: its stage, its key and the run that needs it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Job<'a> {
    pub(crate) stage: Stage,
    pub(crate) key: &'a str,
    pub(crate) run: &'a LocomotionRun,
    pub(crate) keys: &'a Keys,
}

/// The names of the five levels (what `eda run --stage` takes); `alignment-sets` holds AWR and
/// Diffusion-QL too.
pub(crate) const LEVEL_NAMES: [&str; 5] = ["dataset", "models", "alignment-sets", "aligned", "eval"];

impl Job<'_> {
    /// The artifact's name in the cache, `<stage>-<key>`.
    pub(crate) fn label(&self) -> String {
        format!("{}-{}", self.stage.name(), self.key)
    }

    /// The file that marks the artifact as done: the data file of a data stage, the curve
    /// (published after the checkpoint) of a training stage, the result of an evaluation.
    pub(crate) fn done(&self, cache: &ArtifactCache) -> PathBuf {
        let ext = match self.stage {
            Stage::Dataset | Stage::AlignmentSet => "parquet",
            _ => "json",
        };
        cache.path(self.stage.name(), self.key, ext)
    }
}

/// The five levels of `runs`: datasets; models trained on the dataset (behavior BDM, critic,
/// BC baselines); what needs the critic (AWR, Diffusion-QL, alignment sets); aligned BDMs;
/// evaluations.
pub(crate) fn levels<'a>(runs: &'a [(LocomotionRun, Keys)]) -> [Vec<Job<'a>>; 5] {
    let mut levels: [Vec<Job<'a>>; 5] = Default::default();
    for (run, keys) in runs {
        let job = |stage, key: &'a str| Job { stage, key, run, keys };
        let methods = &run.config.methods;
        levels[0].push(job(Stage::Dataset, &keys.dataset));
        levels[1].push(job(Stage::Behavior, &keys.behavior));
        levels[1].push(job(Stage::Critic, &keys.critic));
        for &method in methods.iter().filter(|m| matches!(m, Method::GaussianBc | Method::GmmBc | Method::DiffusionBc)) {
            levels[1].push(job(Stage::Baseline(method), &keys.models[&method]));
        }
        // IDQL's candidates come from diffusion BC, trained here even when its column is not asked for.
        if methods.contains(&Method::Idql) && run.config.model_stage(Method::Idql) == "diffusion_bc" {
            levels[1].push(job(Stage::Baseline(Method::DiffusionBc), &keys.models[&Method::Idql]));
        }
        // Best-of-n's record reads the set too (the share of samples outside the box, the
        // critic-ranking diagnostic's states).
        if methods.iter().any(|m| m.alignment_loss().is_some() || matches!(m, Method::Qgpo | Method::BestOfN)) {
            levels[2].push(job(Stage::AlignmentSet, &keys.set));
        }
        if let Some(key) = keys.models.get(&Method::IqlAwr) {
            levels[2].push(job(Stage::Awr, key));
        }
        if let Some(key) = keys.models.get(&Method::DiffusionQl) {
            levels[2].push(job(Stage::DiffusionQl, key));
        }
        for &method in methods.iter().filter(|m| m.alignment_loss().is_some()) {
            levels[3].push(job(Stage::Aligned(method), &keys.models[&method]));
        }
        if let Some(key) = keys.models.get(&Method::Qgpo) {
            levels[3].push(job(Stage::QgpoEnergy, key));
        }
        for &method in methods {
            levels[4].push(job(Stage::Eval(method), &keys.evals[&method]));
        }
    }
    levels.map(|level| distinct_by(&level, Job::label).into_iter().copied().collect())
}

/// Every artifact of [`levels`] in one list, levels in order, with the longest stages of a level
/// first (the critics, then Diffusion-QL), and for each the artifacts it waits for: every
/// artifact of an earlier level that its run needs (for [`crate::worker_pool::dataflow`]).
pub(crate) fn schedule<'a>(runs: &'a [(LocomotionRun, Keys)]) -> (Vec<Job<'a>>, Vec<Vec<usize>>) {
    let longest_first = |job: &Job<'_>| match job.stage {
        Stage::Critic => 0,
        Stage::DiffusionQl => 1,
        _ => 2,
    };
    let mut jobs: Vec<(usize, Job<'a>)> = Vec::new();
    for (level, mut list) in levels(runs).into_iter().enumerate() {
        list.sort_by_key(longest_first);
        jobs.extend(list.into_iter().map(|job| (level, job)));
    }
    let index: std::collections::BTreeMap<String, usize> = jobs.iter().enumerate().map(|(i, (_, job))| (job.label(), i)).collect();
    let waits_for = jobs
        .iter()
        .map(|(level, job)| {
            let own = runs.iter().position(|(run, _)| run.id == job.run.id).expect("a job of one of the runs");
            levels(&runs[own..own + 1])[..*level].iter().flatten().map(|input| index[&input.label()]).collect()
        })
        .collect();
    (jobs.into_iter().map(|(_, job)| job).collect(), waits_for)
}

/// [`levels`] as a plan: each artifact's label and the file that marks it as done.
pub(crate) fn plan(runs: &[(LocomotionRun, Keys)], cache: &ArtifactCache) -> Vec<PlannedLevel> {
    LEVEL_NAMES
        .iter()
        .zip(levels(runs))
        .map(|(name, jobs)| PlannedLevel {
            name: name.to_string(),
            artifacts: jobs.iter().map(|job| PlannedArtifact { label: job.label(), run: job.run.id.clone(), done: job.done(cache) }).collect(),
        })
        .collect()
}
