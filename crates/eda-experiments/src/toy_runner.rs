//! Runs a toy experiment stage by stage: behavior pretraining, alignment, sampling, metrics.
//!
//! Each stage first collects the distinct artifacts its runs need (a beta sweep needs one
//! behavior model per task and seed), skips those already in the cache, and computes the rest
//! on `workers` threads (burn's CPU kernels are single-threaded at these sizes, so two tasks on
//! two cores run twice as fast). An interrupted run restarts at the first missing artifact.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::tensor::Device;
use eda_align::{score_move, ScoreMoveBin};
use eda_align::toy_pipeline::{align_toy, stage_seed, pretrain_toy_behavior, sample_toy_model, toy_alignment_set, toy_dataset, toy_reference, ToyConfig, ToyResult};
use eda_models::checkpoint;
use eda_models::Bdm;
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_points, stage_key, write_json, write_points, ArtifactCache};
use crate::progress_log::Log;
use crate::run_scope::{check_complete, PlannedArtifact, PlannedLevel, RunScope};
use crate::sweep::RunSpec;
use crate::toy_image::SampleImage;
use crate::training_stage::{stage_failed, Curve, TrainingStage};
use crate::worker_pool::{distinct_by, parallel};
use crate::ExperimentError;

/// The stage keys of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunKeys {
    /// Behavior model: task, data, net, pretraining, seed.
    pub behavior: String,
    /// Aligned policy: the behavior key, alignment set and alignment config.
    pub aligned: String,
    /// Behavior samples: the behavior key and sampler.
    pub behavior_samples: String,
    /// Aligned samples: the aligned key and sampler.
    pub aligned_samples: String,
    /// Metrics: both sample keys, the reference and the target.
    pub metrics: String,
}

impl RunKeys {
    /// The keys of `config`, each over exactly the fields its stage reads;
    /// `dataset_digest` stands for the content of `config.dataset`, when there is one.
    pub fn of(config: &ToyConfig, dataset_digest: Option<&str>) -> Self {
        let c = config;
        let data = match dataset_digest {
            Some(digest) => format!("file:{digest}"),
            None if c.pretrain_on_target => format!("target:{}:{}:{}", c.dataset_size, c.align.alpha, c.align.beta),
            None => format!("generator:{}", c.dataset_size),
        };
        let behavior = stage_key("behavior", &(c.task, data, c.data_fraction, &c.net, &c.pretrain, c.seed));
        let aligned = stage_key("aligned", &(&behavior, c.alignment_groups, c.k, &c.align));
        let behavior_samples = stage_key("samples", &(&behavior, &c.sampler, c.eval_samples));
        let aligned_samples = stage_key("samples", &(&aligned, &c.sampler, c.eval_samples));
        let metrics = stage_key("metrics", &(&behavior_samples, &aligned_samples, c.reference_size, c.align.alpha, c.align.beta));
        Self { behavior, aligned, behavior_samples, aligned_samples, metrics }
    }
}

/// What a finished run leaves in `out/runs/<id>/result.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's name.
    pub id: String,
    /// Its full configuration.
    pub config: ToyConfig,
    /// Swept fields and their values in this run.
    pub swept: BTreeMap<String, serde_yaml::Value>,
    /// Its stage keys.
    pub keys: RunKeys,
    /// TOY.md's metrics.
    pub result: ToyResult,
    /// Behavior pretraining loss.
    pub pretrain_curve: Curve,
    /// Alignment loss.
    pub align_curve: Curve,
    /// The behavior model's samples behind the metrics, binned for the toy grid.
    pub behavior_image: SampleImage,
    /// The aligned policy's samples, binned.
    pub aligned_image: SampleImage,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Per-run records.
    pub out: PathBuf,
    /// The artifact cache (`out/cache` unless shared with other experiments or machines).
    pub cache: PathBuf,
    /// The part of the experiment to compute: all of it, one level (or one artifact), or only
    /// the records from a complete cache.
    pub scope: RunScope,
    /// Worker threads.
    pub workers: usize,
    /// The compute device.
    pub device: Device,
    /// Print the plan and stop.
    pub dry_run: bool,
}

/// How many artifacts each stage computed or found in the cache.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StageCounts {
    /// Stage name -> (computed, cached).
    pub stages: BTreeMap<String, (usize, usize)>,
}

impl StageCounts {
    /// Records a stage from one flag per artifact: true where it was computed.
    fn record(&mut self, stage: &str, computed: &[bool]) {
        let n = computed.iter().filter(|&&c| c).count();
        self.stages.insert(stage.into(), (n, computed.len() - n));
    }
}

type Keyed = (RunSpec, RunKeys);

fn distinct<'a>(runs: &'a [Keyed], key: impl Fn(&RunKeys) -> &String) -> Vec<&'a Keyed> {
    distinct_by(runs, |(_, keys)| key(keys).clone())
}

/// What every stage of one toy experiment reads.
struct ToyStages<'a> {
    cache: ArtifactCache,
    log: &'a Log,
    options: &'a RunOptions,
    train_device: Device,
}

/// The toy stage graph's levels, in order; `metrics` also writes each run's record.
const LEVELS: [&str; 4] = ["behavior", "aligned", "samples", "metrics"];

/// The distinct artifacts of each level of `runs`.
struct ToyLevels<'a> {
    behavior: Vec<&'a Keyed>,
    aligned: Vec<&'a Keyed>,
    samples: Vec<SampleJob>,
    metrics: &'a [Keyed],
}

impl<'a> ToyLevels<'a> {
    fn of(runs: &'a [Keyed], cache: &ArtifactCache) -> Self {
        Self { behavior: distinct(runs, |k| &k.behavior), aligned: distinct(runs, |k| &k.aligned), samples: sample_jobs(cache, runs), metrics: runs }
    }

    /// The levels as a plan: each artifact's label and the file that marks it as done.
    fn plan(&self, cache: &ArtifactCache, out: &Path) -> Vec<PlannedLevel> {
        let artifact = |stage: &str, key: &str, run: &str, done: PathBuf| PlannedArtifact { label: format!("{stage}-{key}"), run: run.into(), done };
        let model = |stage: &str, key: &str, run: &str| artifact(stage, key, run, cache.path(stage, key, "json"));
        let artifacts = [
            self.behavior.iter().map(|(run, keys)| model("behavior", &keys.behavior, &run.id)).collect(),
            self.aligned.iter().map(|(run, keys)| model("aligned", &keys.aligned, &run.id)).collect(),
            self.samples.iter().map(|(key, _, run, _)| artifact("samples", key, run, cache.path("samples", key, "f32"))).collect(),
            self.metrics.iter().map(|(run, keys)| artifact("metrics", &keys.metrics, &run.id, out.join("runs").join(&run.id).join("result.json"))).collect(),
        ];
        LEVELS.iter().zip(artifacts).map(|(name, artifacts)| PlannedLevel { name: name.to_string(), artifacts }).collect()
    }
}

fn keyed(runs: &[RunSpec]) -> Vec<Keyed> {
    runs.iter().map(|r| (r.clone(), RunKeys::of(&r.toy, r.dataset_digest.as_deref()))).collect()
}

/// The stage graph of `runs` as levels, with the cache at `cache` and the records under `out`.
pub fn toy_plan(runs: &[RunSpec], out: &Path, cache: &Path) -> Vec<PlannedLevel> {
    let runs = keyed(runs);
    let cache = ArtifactCache::at(cache.to_path_buf());
    ToyLevels::of(&runs, &cache).plan(&cache, out)
}

/// Runs the stages of `runs` that `options.scope` asks for; returns the records (none unless
/// the scope reaches them) and how many artifacts each level computed and found cached.
pub fn run_toy_experiment(runs: &[RunSpec], options: &RunOptions, log: &Log) -> Result<(Vec<RunRecord>, StageCounts), ExperimentError> {
    let runs = keyed(runs);
    let stages = ToyStages { cache: ArtifactCache::at(options.cache.clone()), log, options, train_device: options.device.clone().autodiff() };
    let mut counts = StageCounts::default();
    if options.dry_run {
        stages.print_plan(&runs);
        return Ok((vec![], counts));
    }
    let levels = ToyLevels::of(&runs, &stages.cache);
    let scope = &options.scope;
    let planned = levels.plan(&stages.cache, &options.out);
    scope.check(&planned)?;
    if *scope == RunScope::Report {
        check_complete(&planned)?;
    }
    stages.cache.create()?;
    let workers = options.workers;
    counts.record("behavior", &parallel(scope.pick("behavior", &levels.behavior)?, workers, |run| stages.behavior(run))?);
    counts.record("align", &parallel(scope.pick("aligned", &levels.aligned)?, workers, |run| stages.aligned(run))?);
    counts.record("samples", &parallel(scope.pick("samples", &levels.samples)?, workers, |job| stages.samples(job))?);
    // The report needs every run's record: reading them is the metrics level with all cached.
    let records_of = if *scope == RunScope::Report { levels.metrics } else { scope.pick("metrics", levels.metrics)? };
    let (records, computed): (Vec<RunRecord>, Vec<bool>) = parallel(records_of, workers, |run| stages.metrics_and_record(run))?.into_iter().unzip();
    counts.record("metrics", &computed);
    if matches!(scope, RunScope::All | RunScope::Report) {
        stages.cache.write_manifest()?;
    }
    Ok((records, counts))
}

/// One model to sample: its samples' key, its checkpoint, the run that asked, its config.
type SampleJob = (String, PathBuf, String, ToyConfig);

/// Every distinct model's samples (behavior and aligned), first asker kept.
fn sample_jobs(cache: &ArtifactCache, runs: &[Keyed]) -> Vec<SampleJob> {
    let mut jobs: Vec<SampleJob> = Vec::new();
    for (run, keys) in runs {
        for (model_stage, model_key, sample_key) in [("behavior", &keys.behavior, &keys.behavior_samples), ("aligned", &keys.aligned, &keys.aligned_samples)] {
            if !jobs.iter().any(|(k, ..)| k == sample_key) {
                jobs.push((sample_key.clone(), cache.path(model_stage, model_key, "ckpt"), run.id.clone(), run.toy.clone()));
            }
        }
    }
    jobs
}

impl ToyStages<'_> {
    /// `--dry-run`: every run's keys and whether each is cached.
    fn print_plan(&self, runs: &[Keyed]) {
        for (run, keys) in runs {
            let cached = |stage: &str, key: &str, ext: &str| if self.cache.path(stage, key, ext).exists() { "cached" } else { "to run" };
            self.log.line(format!(
                "{}: behavior {} ({}), aligned {} ({}), metrics {} ({})",
                run.id,
                keys.behavior,
                cached("behavior", &keys.behavior, "json"),
                keys.aligned,
                cached("aligned", &keys.aligned, "json"),
                keys.metrics,
                cached("metrics", &keys.metrics, "json"),
            ));
        }
    }

    /// Stage 1: behavior pretraining, once per distinct behavior key; true if it trained.
    fn behavior(&self, (run, keys): &Keyed) -> Result<bool, ExperimentError> {
        let c = &run.toy;
        let stage = TrainingStage { cache: &self.cache, log: self.log, name: "behavior", key: &keys.behavior, run: &run.id };
        stage.run(format!("{} behavior", c.task), c.pretrain.steps, 50, |checkpoint, on_step| {
            let data = toy_dataset(c).map_err(|e| e.to_string())?;
            pretrain_toy_behavior(c, &data, &self.train_device, Some(checkpoint), on_step).map_err(|e| e.to_string())
        })
    }

    /// Stage 2: alignment, once per distinct aligned key; true if it trained.
    fn aligned(&self, (run, keys): &Keyed) -> Result<bool, ExperimentError> {
        let c = &run.toy;
        let stage = TrainingStage { cache: &self.cache, log: self.log, name: "aligned", key: &keys.aligned, run: &run.id };
        stage.run(format!("{} align beta={}", c.task, c.align.beta), c.align.steps, 20, |checkpoint, on_step| {
            let behavior: Bdm = checkpoint::load(&self.cache.path("behavior", &keys.behavior, "ckpt"), &self.train_device).map_err(|e| e.to_string())?;
            let set = toy_alignment_set(c).map_err(|e| e.to_string())?;
            align_toy(c, behavior, &set, &self.train_device, Some(checkpoint), on_step).map_err(|e| e.to_string())
        })
    }

    /// Stage 3: one model's samples; true if it sampled.
    fn samples(&self, (key, model_path, id, c): &SampleJob) -> Result<bool, ExperimentError> {
        let path = self.cache.path("samples", key, "f32");
        let Some(_lock) = self.cache.claim("samples", key, &path, id, self.log)? else {
            return Ok(false);
        };
        let start = Instant::now();
        let device = &self.options.device;
        let model: Bdm = checkpoint::load(model_path, device).map_err(|e| stage_failed("samples", id, e))?;
        let points = sample_toy_model(c, &model, &format!("samples-{key}"), device).map_err(|e| stage_failed("samples", id, e))?;
        write_points(&path, &points)?;
        self.log.line(format!("[{id}] samples: {} points in {:.1?} -> {}", c.eval_samples, start.elapsed(), path.display()));
        Ok(true)
    }

    /// The aligned model's score-field move from the behavior model, on the alignment set.
    fn score_move(&self, c: &ToyConfig, keys: &RunKeys) -> Result<Vec<ScoreMoveBin>, String> {
        let device = &self.options.device;
        let load = |stage: &str, key: &str| checkpoint::load::<Bdm>(&self.cache.path(stage, key, "ckpt"), device).map_err(|e| e.to_string());
        let (behavior, aligned) = (load("behavior", &keys.behavior)?, load("aligned", &keys.aligned)?);
        let set = toy_alignment_set(c).map_err(|e| e.to_string())?;
        score_move(&aligned, &behavior, &set, c.align.alpha, c.align.beta, 5, 256, stage_seed(c.seed, "score_move"), device).map_err(|e| e.to_string())
    }

    /// Stage 4: TOY.md's metrics and the run's record; true if the metrics were computed.
    fn metrics_and_record(&self, (run, keys): &Keyed) -> Result<(RunRecord, bool), ExperimentError> {
        let c = &run.toy;
        let cache = &self.cache;
        let metrics_path = cache.path("metrics", &keys.metrics, "json");
        let behavior_samples = cache.path("samples", &keys.behavior_samples, "f32");
        let aligned_samples = cache.path("samples", &keys.aligned_samples, "f32");
        let b = read_points(&behavior_samples, c.eval_samples)?;
        let a = read_points(&aligned_samples, c.eval_samples)?;
        let computed = match cache.claim("metrics", &keys.metrics, &metrics_path, &run.id, self.log)? {
            None => false,
            Some(_lock) => {
                let reference = toy_reference(c).map_err(|e| stage_failed("metrics", &run.id, e))?;
                let mut result = ToyResult::measure(c, &reference, &b, &a);
                result.score_move = self.score_move(c, keys).map_err(|e| stage_failed("metrics", &run.id, e))?;
                write_json(&metrics_path, &result)?;
                self.log.line(format!("[{}] metrics: measured -> {}", run.id, metrics_path.display()));
                true
            }
        };
        // Read back even when just written: JSON round-trips f64 bit for bit (`float_roundtrip`).
        let result: ToyResult = read_json(&metrics_path)?;
        let record = RunRecord {
            id: run.id.clone(),
            config: c.clone(),
            swept: run.swept.clone(),
            keys: keys.clone(),
            result,
            pretrain_curve: read_json(&cache.path("behavior", &keys.behavior, "json"))?,
            align_curve: read_json(&cache.path("aligned", &keys.aligned, "json"))?,
            behavior_image: SampleImage::of(&b),
            aligned_image: SampleImage::of(&a),
        };
        let run_dir = self.options.out.join("runs").join(&run.id);
        std::fs::create_dir_all(&run_dir).map_err(|e| ExperimentError::io(&run_dir, e))?;
        write_json(&run_dir.join("result.json"), &record)?;
        Ok((record, computed))
    }
}

/// Reads every `runs/*/result.json` under `out`, sorted by run name.
pub fn read_records(out: &Path) -> Result<Vec<RunRecord>, ExperimentError> {
    let runs = out.join("runs");
    let entries = std::fs::read_dir(&runs).map_err(|e| ExperimentError::io(&runs, e))?;
    let mut records = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| ExperimentError::io(&runs, e))?;
        let path = entry.path().join("result.json");
        if path.exists() {
            records.push(read_json::<RunRecord>(&path)?);
        }
    }
    records.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(records)
}
