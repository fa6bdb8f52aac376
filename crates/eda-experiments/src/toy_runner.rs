//! Runs a toy experiment stage by stage: behavior pretraining, alignment, sampling, metrics.
//!
//! Each stage first collects the distinct artifacts its runs need (a beta sweep needs one
//! behavior model per task and seed), skips those already in the cache, and computes the rest
//! on `workers` threads (burn's CPU kernels are single-threaded at these sizes, so two tasks on
//! two cores run twice as fast). An interrupted run restarts at the first missing artifact.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use burn::module::Module;
use burn::tensor::Device;
use eda_align::toy_pipeline::{align_toy, pretrain_toy_behavior, sample_toy_model, toy_alignment_set, toy_dataset, toy_reference, ToyConfig, ToyResult};
use eda_models::checkpoint::{self, Checkpointable};
use eda_models::{Bdm, TrainingCheckpoint};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_points, stage_key, write_json, write_points, write_seconds, ArtifactCache};
use crate::sweep::RunSpec;
use crate::ExperimentError;

/// A training curve: the mean loss over each window of `every` steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Window length in steps.
    pub every: usize,
    /// The last step of each window.
    pub steps: Vec<usize>,
    /// The mean loss of each window.
    pub values: Vec<f64>,
}

impl Curve {
    /// Adds one step's loss; true when it completed a window. Windows end at multiples of
    /// `every`; a resumed stage first drops the windows past its saved step (they are replayed).
    fn record(&mut self, window: &mut Vec<f64>, step: usize, loss: f64) -> bool {
        if window.is_empty() {
            let replayed = self.steps.iter().position(|&end| end > step).unwrap_or(self.steps.len());
            self.steps.truncate(replayed);
            self.values.truncate(replayed);
        }
        window.push(loss);
        if (step + 1) % self.every != 0 {
            return false;
        }
        self.steps.push(step + 1);
        self.values.push(window.iter().sum::<f64>() / window.len() as f64);
        window.clear();
        true
    }
}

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
    /// The samples behind the metrics (little-endian f32 pairs).
    pub behavior_samples: PathBuf,
    /// The aligned policy's samples.
    pub aligned_samples: PathBuf,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Cache and per-run records.
    pub out: PathBuf,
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

/// Logging that goes above the progress bars when they are drawn, to stderr otherwise.
#[derive(Clone)]
pub struct Log {
    bars: MultiProgress,
}

impl Default for Log {
    fn default() -> Self {
        Self { bars: MultiProgress::new() }
    }
}

impl Log {
    /// Prints one line.
    pub fn line(&self, text: impl AsRef<str>) {
        if self.bars.is_hidden() {
            eprintln!("{}", text.as_ref());
        } else {
            let _ = self.bars.println(text.as_ref());
        }
    }

    pub(crate) fn bar(&self, prefix: String, steps: usize) -> ProgressBar {
        let bar = self.bars.add(ProgressBar::new(steps as u64));
        let style = ProgressStyle::with_template("{prefix:>28} [{bar:30}] {pos}/{len} {per_sec} ETA {eta} loss {msg}")
            .expect("a valid template")
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(prefix);
        bar
    }
}

/// Runs `job` on every item with up to `workers` threads; the first error wins.
pub(crate) fn parallel<T: Sync, R: Send>(items: &[T], workers: usize, job: impl Fn(&T) -> Result<R, ExperimentError> + Sync) -> Result<Vec<R>, ExperimentError> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<R, ExperimentError>>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= items.len() {
                    break;
                }
                let result = job(&items[i]);
                let failed = result.is_err();
                results.lock().unwrap()[i] = Some(result);
                if failed {
                    next.store(items.len(), Ordering::SeqCst);
                }
            });
        }
    });
    let mut out = Vec::with_capacity(items.len());
    for result in results.into_inner().unwrap() {
        match result {
            Some(r) => out.push(r?),
            None => return Err(ExperimentError::Stage { stage: "worker".into(), why: "stopped after an earlier error".into() }),
        }
    }
    Ok(out)
}

/// The distinct items under `key`, first occurrence kept.
pub(crate) fn distinct_by<T>(items: &[T], key: impl Fn(&T) -> String) -> Vec<&T> {
    let mut seen = std::collections::BTreeSet::new();
    items.iter().filter(|item| seen.insert(key(item))).collect()
}

fn distinct<'a>(runs: &'a [(RunSpec, RunKeys)], key: impl Fn(&RunKeys) -> &String) -> Vec<&'a (RunSpec, RunKeys)> {
    distinct_by(runs, |(_, keys)| key(keys).clone())
}

pub(crate) fn stage_failed(stage: &str, id: &str, error: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Stage { stage: format!("{stage} [{id}]"), why: error.to_string() }
}

/// A stage that trains one model: cached as `<name>-<key>.ckpt` plus its loss curve in
/// `<name>-<key>.json`, written after the checkpoint (the JSON marks the stage as done).
pub(crate) struct TrainingStage<'a> {
    pub(crate) cache: &'a ArtifactCache,
    pub(crate) log: &'a Log,
    pub(crate) name: &'static str,
    pub(crate) key: &'a str,
    pub(crate) run: &'a str,
}

impl TrainingStage<'_> {
    /// Trains with `train` (which reports each step's loss) unless cached; true if it trained.
    pub(crate) fn run<M: Module + Checkpointable>(
        &self,
        label: String,
        steps: usize,
        curve_every: usize,
        train: impl FnOnce(&TrainingCheckpoint, &mut dyn FnMut(usize, f64)) -> Result<M, String>,
    ) -> Result<bool, ExperimentError> {
        self.run_saving(label, steps, curve_every, |checkpoint, on_step, model_path| {
            let model = train(checkpoint, on_step)?;
            checkpoint::save(&model.valid(), model_path).map_err(|e| e.to_string())
        })
    }

    /// [`TrainingStage::run`] where `train` saves the model to the path it is given itself.
    pub(crate) fn run_saving(
        &self,
        label: String,
        steps: usize,
        curve_every: usize,
        train: impl FnOnce(&TrainingCheckpoint, &mut dyn FnMut(usize, f64), &Path) -> Result<(), String>,
    ) -> Result<bool, ExperimentError> {
        let done = self.cache.path(self.name, self.key, "json");
        let model_path = self.cache.path(self.name, self.key, "ckpt");
        if done.exists() && model_path.exists() {
            self.log.line(format!("[{}] {}: cached {}", self.run, self.name, model_path.display()));
            return Ok(false);
        }
        let bar = self.log.bar(label, steps);
        // The curve so far travels with the in-stage state, so that a resumed stage's curve
        // is the uninterrupted one: states are saved on window boundaries, the curve at every
        // window's end.
        let curve_path = self.cache.path(self.name, self.key, "curve.partial");
        let mut curve = match curve_path.exists() {
            true => read_json::<Curve>(&curve_path)?,
            false => Curve { every: curve_every, ..Curve::default() },
        };
        let mut window = Vec::with_capacity(curve_every);
        let mut curve_error = None;
        let start = Instant::now();
        let tenth = (steps / 10).max(1);
        let mut on_step = |step: usize, loss: f64| {
            if curve.record(&mut window, step, loss) && curve_error.is_none() {
                curve_error = write_json(&curve_path, &curve).err();
            }
            if step % 10 == 0 {
                bar.set_position(step as u64);
                bar.set_message(format!("{loss:.4}"));
            }
            // Without a terminal the bar is hidden; a log needs a sign of life.
            if bar.is_hidden() && (step + 1) % tenth == 0 {
                let rate = (step + 1) as f64 / start.elapsed().as_secs_f64();
                self.log.line(format!("[{}] {}: step {}/{steps}, loss {loss:.4}, {rate:.0} steps/s", self.run, self.name, step + 1));
            }
        };
        // In-stage state every ~10 % of the steps (a whole number of curve windows): a kill
        // loses at most that much work.
        let every = ((steps / 10) / curve_every * curve_every).max(curve_every);
        let checkpoint = TrainingCheckpoint { path: self.cache.path(self.name, self.key, "partial"), every };
        train(&checkpoint, &mut on_step, &model_path).map_err(|e| stage_failed(self.name, self.run, e))?;
        bar.finish_and_clear();
        if let Some(e) = curve_error {
            return Err(e);
        }
        // Wall time beside the artifact, not in it: the artifacts stay bit-identical across runs.
        write_seconds(&self.cache.path(self.name, self.key, "seconds"), start.elapsed().as_secs_f64())?;
        write_json(&done, &curve)?;
        let _ = std::fs::remove_file(&curve_path);
        self.log.line(format!("[{}] {}: trained in {:.1?} -> {}", self.run, self.name, start.elapsed(), model_path.display()));
        Ok(true)
    }
}

/// Runs every stage of `runs`, caching under `options.out`; returns the records and counts.
pub fn run_toy_experiment(runs: &[RunSpec], options: &RunOptions, log: &Log) -> Result<(Vec<RunRecord>, StageCounts), ExperimentError> {
    let cache = ArtifactCache::new(&options.out);
    let runs: Vec<(RunSpec, RunKeys)> = runs.iter().map(|r| (r.clone(), RunKeys::of(&r.toy, r.dataset_digest.as_deref()))).collect();
    let mut counts = StageCounts::default();
    if options.dry_run {
        for (run, keys) in &runs {
            let cached = |stage: &str, key: &str, ext: &str| if cache.path(stage, key, ext).exists() { "cached" } else { "to run" };
            log.line(format!(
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
        return Ok((vec![], counts));
    }
    cache.create()?;
    let train_device = options.device.clone().autodiff();

    // Stage 1: behavior pretraining, once per distinct behavior key.
    let todo = distinct(&runs, |k| &k.behavior);
    let computed = parallel(&todo, options.workers, |(run, keys)| {
        let c = &run.toy;
        let stage = TrainingStage { cache: &cache, log, name: "behavior", key: &keys.behavior, run: &run.id };
        stage.run(format!("{} behavior", c.task), c.pretrain.steps, 50, |checkpoint, on_step| {
            let data = toy_dataset(c).map_err(|e| e.to_string())?;
            pretrain_toy_behavior(c, &data, &train_device, Some(checkpoint), on_step).map_err(|e| e.to_string())
        })
    })?;
    counts.record("behavior", &computed);

    // Stage 2: alignment, once per distinct aligned key.
    let todo = distinct(&runs, |k| &k.aligned);
    let computed = parallel(&todo, options.workers, |(run, keys)| {
        let c = &run.toy;
        let stage = TrainingStage { cache: &cache, log, name: "aligned", key: &keys.aligned, run: &run.id };
        stage.run(format!("{} align beta={}", c.task, c.align.beta), c.align.steps, 20, |checkpoint, on_step| {
            let behavior: Bdm = checkpoint::load(&cache.path("behavior", &keys.behavior, "ckpt"), &train_device).map_err(|e| e.to_string())?;
            let set = toy_alignment_set(c).map_err(|e| e.to_string())?;
            align_toy(c, behavior, &set, &train_device, Some(checkpoint), on_step).map_err(|e| e.to_string())
        })
    })?;
    counts.record("align", &computed);

    // Stage 3: samples of every distinct model.
    let mut sample_jobs: Vec<(String, PathBuf, String, ToyConfig)> = Vec::new();
    for (run, keys) in &runs {
        for (model_stage, model_key, sample_key) in [("behavior", &keys.behavior, &keys.behavior_samples), ("aligned", &keys.aligned, &keys.aligned_samples)] {
            if !sample_jobs.iter().any(|(k, ..)| k == sample_key) {
                sample_jobs.push((sample_key.clone(), cache.path(model_stage, model_key, "ckpt"), run.id.clone(), run.toy.clone()));
            }
        }
    }
    let computed = parallel(&sample_jobs, options.workers, |(key, model_path, id, c)| {
        let path = cache.path("samples", key, "f32");
        if path.exists() {
            return Ok(false);
        }
        let start = Instant::now();
        let model: Bdm = checkpoint::load(model_path, &options.device).map_err(|e| stage_failed("samples", id, e))?;
        let points = sample_toy_model(c, &model, &format!("samples-{key}"), &options.device).map_err(|e| stage_failed("samples", id, e))?;
        write_points(&path, &points)?;
        log.line(format!("[{id}] samples: {} points in {:.1?} -> {}", c.eval_samples, start.elapsed(), path.display()));
        Ok(true)
    })?;
    counts.record("samples", &computed);

    // Stage 4: metrics and the per-run record.
    let records = parallel(&runs, options.workers, |(run, keys)| {
        let c = &run.toy;
        let metrics_path = cache.path("metrics", &keys.metrics, "json");
        let behavior_samples = cache.path("samples", &keys.behavior_samples, "f32");
        let aligned_samples = cache.path("samples", &keys.aligned_samples, "f32");
        let cached = metrics_path.exists();
        let result: ToyResult = if cached {
            read_json(&metrics_path)?
        } else {
            let reference = toy_reference(c).map_err(|e| stage_failed("metrics", &run.id, e))?;
            let b = read_points(&behavior_samples, c.eval_samples)?;
            let a = read_points(&aligned_samples, c.eval_samples)?;
            let result = ToyResult::measure(c, &reference, &b, &a);
            write_json(&metrics_path, &result)?;
            result
        };
        let record = RunRecord {
            id: run.id.clone(),
            config: c.clone(),
            swept: run.swept.clone(),
            keys: keys.clone(),
            result,
            pretrain_curve: read_json(&cache.path("behavior", &keys.behavior, "json"))?,
            align_curve: read_json(&cache.path("aligned", &keys.aligned, "json"))?,
            behavior_samples,
            aligned_samples,
        };
        let run_dir = options.out.join("runs").join(&run.id);
        std::fs::create_dir_all(&run_dir).map_err(|e| ExperimentError::io(&run_dir, e))?;
        write_json(&run_dir.join("result.json"), &record)?;
        Ok((record, !cached))
    })?;
    let (records, computed): (Vec<RunRecord>, Vec<bool>) = records.into_iter().unzip();
    counts.record("metrics", &computed);
    cache.write_manifest()?;
    Ok((records, counts))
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
