//! Runs a locomotion experiment stage by stage (issue 7):
//! dataset (rolled out from the SAC snapshots) -> behavior BDM, IQL critic and the baselines ->
//! alignment set (K BDM candidates per state, labelled by the critic) -> one aligned BDM per
//! alignment loss -> evaluation of every method in the simulator.
//!
//! As in the toy runner, every artifact lives in the cache under a hash of exactly the fields
//! it depends on (a K sweep shares the behavior model and the critic), each stage computes its
//! distinct missing artifacts on `workers` threads, and training stages save their state every
//! tenth of their steps, so a killed run continues where it stopped. The diagnostic fields
//! (`perturbation`, `shuffled_labels`, `finetune`) change only the keys of the artifacts they
//! touch, and only when set, so the table's cache serves them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use eda_align::{align, sample_best_of_n, AlignConfig, AlignmentSet};
use eda_critic::{advantage_weights, train_awr, train_iql, Critic, DeterministicPolicy, DeterministicPolicyConfig, Iql, IqlConfig, IqlNetConfig};
use eda_data::{fraction_subset, locomotion_reward_scale, Transitions};
use eda_envs::{evaluate, BatchPolicy, EnvError, LocomotionEnv, LocomotionTask};
use eda_models::checkpoint::{self, fnv1a64, Checkpointable};
use eda_models::{clip_to_box, parameter_move, pretrain, random_sign_move, sign_randomised_move, Bdm, BdmConfig, BehaviorData, DpmSolver, DpmSolverConfig, EpsNet, EpsNetConfig, GaussianPolicy, GaussianPolicyConfig, Gmm, GmmConfig, LearningRateDecay, MoveSize, NoisePredictor, PretrainConfig, VpSchedule};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_seconds, stage_key, write_json, write_seconds, ArtifactCache};
use crate::locomotion_config::{Finetune, LocomotionConfig, LocomotionRun, Method, Perturbation};
use crate::toy_runner::{distinct_by, parallel, stage_failed, Log, TrainingStage};
use crate::ExperimentError;

/// One method's evaluation: every episode's normalised score and return.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    /// The method.
    pub method: Method,
    /// Normalised score per episode.
    pub scores: Vec<f64>,
    /// Return per episode.
    pub returns: Vec<f64>,
    /// Wall time of training this method's own model (0 for shared ones), seconds.
    pub train_seconds: f64,
    /// Wall time of the evaluation, seconds.
    pub eval_seconds: f64,
    /// How far the BDM this method acts with lies from the behavior BDM (EDA methods, and
    /// best-of-n under a perturbation); filled into the record, not the cached evaluation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameter_move: Option<MoveSize>,
}

impl MethodResult {
    /// The mean normalised score over the episodes.
    pub fn mean_score(&self) -> f64 {
        self.scores.iter().sum::<f64>() / self.scores.len().max(1) as f64
    }
}

/// What a finished run leaves in `out/runs/<id>/result.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LocomotionRecord {
    /// The run's name.
    pub id: String,
    /// Its configuration (as run: sampler clip and critic reward scale filled in).
    pub config: LocomotionConfig,
    /// The swept fields and this run's values.
    pub swept: BTreeMap<String, serde_yaml::Value>,
    /// Transitions in the dataset and its normalised score (mean over its episodes).
    pub dataset_rows: usize,
    /// The dataset's mean episode score.
    pub dataset_score: f64,
    /// Wall times of the shared stages (behavior, critic, alignment set), seconds.
    pub shared_seconds: BTreeMap<String, f64>,
    /// One entry per method, in the config's order.
    pub methods: Vec<MethodResult>,
}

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
}

/// The cache keys of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Keys {
    dataset: String,
    behavior: String,
    critic: String,
    set: String,
    /// Method -> the key of the model it acts with (its own or a shared one).
    models: BTreeMap<Method, String>,
    /// Method -> its evaluation key.
    evals: BTreeMap<Method, String>,
}

/// The snapshot series a dataset is rolled out from: its manifest and run record.
fn snapshot_digest(config: &LocomotionConfig) -> Result<String, ExperimentError> {
    let run = config.snapshot_run();
    let mut bytes = Vec::new();
    // Random data reads no snapshots.
    let files = if config.dataset.recipe == eda_envs::Recipe::Random { vec![] } else { vec![run.join("run.json"), run.join("snapshots").join("manifest.json")] };
    for file in files {
        bytes.extend(std::fs::read(&file).map_err(|e| {
            ExperimentError::Stage { stage: "dataset".into(), why: format!("{}: {e} (the SAC snapshots of {}; see snapshots/README.md)", file.display(), config.dataset.task) }
        })?);
    }
    Ok(format!("{:016x}", fnv1a64(&bytes)))
}

impl Keys {
    fn of(c: &LocomotionConfig) -> Result<Self, ExperimentError> {
        let dataset = stage_key("dataset", &(c.dataset, snapshot_digest(c)?, c.dataset_size, c.dataset_seed));
        let behavior = stage_key("behavior", &(&dataset, c.task_net(), &c.pretrain, c.seed));
        let critic = stage_key("critic", &(&dataset, &c.hidden, &c.critic, c.seed));
        let set = stage_key("alignment_set", &(&behavior, &critic, c.k, c.alignment_fraction, &c.sampler, c.seed));
        let mut models = BTreeMap::new();
        for &method in &c.methods {
            let stage = method.model_stage();
            let key = match method {
                Method::GaussianBc => stage_key(stage, &(&dataset, &c.hidden, &c.pretrain, c.seed)),
                Method::GmmBc => stage_key(stage, &(&dataset, &c.hidden, c.gmm_components, &c.pretrain, c.seed)),
                Method::DiffusionBc => stage_key(stage, &(&dataset, c.task_net(), &c.pretrain, c.seed)),
                Method::IqlAwr => stage_key(stage, &(&critic, &c.hidden, &c.awr, c.seed)),
                Method::BestOfN => behavior.clone(),
                _ if c.finetune == Finetune::BehaviorCloning => stage_key(stage, &(&behavior, behavior_cloning_config(c), c.seed)),
                // Critic labels keep the key they had before shuffling existed.
                eda if c.shuffled_labels => stage_key(stage, &(&set, &aligned_config(c, eda), "shuffled-labels")),
                eda => stage_key(stage, &(&set, &aligned_config(c, eda))),
            };
            models.insert(method, key);
        }
        let evals = models
            .iter()
            .map(|(&m, model)| {
                let uses_critic = matches!(m, Method::BestOfN) || m.alignment_loss().is_some();
                let critic_key = uses_critic.then_some(&critic);
                let best_of = if uses_critic { c.best_of } else { 1 };
                // Unperturbed evaluations keep the keys they had before perturbations existed.
                let key = match c.perturbation {
                    Perturbation::None => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed)),
                    moved => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed, moved)),
                };
                (m, key)
            })
            .collect();
        Ok(Self { dataset, behavior, critic, set, models, evals })
    }
}

/// The alignment config of an EDA method (its loss set).
fn aligned_config(c: &LocomotionConfig, method: Method) -> AlignConfig {
    AlignConfig { loss: method.alignment_loss().expect("an EDA method"), ..c.align.clone() }
}

/// The pretraining continued for the alignment's steps at its rate (`finetune: behavior-cloning`).
fn behavior_cloning_config(c: &LocomotionConfig) -> PretrainConfig {
    PretrainConfig { steps: c.align.steps, batch_size: c.pretrain.batch_size, learning_rate: c.align.learning_rate, decay: LearningRateDecay::Constant }
}

/// Independent seeds per stage (FNV-1a of the stage name, the seed folded in).
fn stage_seed(seed: u64, stage: &str) -> u64 {
    fnv1a64(format!("{stage}:{seed}").as_bytes())
}

/// The action box of a task (from its model file).
fn action_box(task: LocomotionTask) -> Result<(Vec<f32>, Vec<f32>), ExperimentError> {
    let env = LocomotionEnv::new(task).map_err(|e| ExperimentError::Stage { stage: "environment".into(), why: e.to_string() })?;
    let (low, high) = env.action_box();
    Ok((low.to_vec(), high.to_vec()))
}

/// The sampler clipped to the task's box.
fn sampler(c: &LocomotionConfig, low: &[f32], high: &[f32]) -> Result<DpmSolver, String> {
    let config = DpmSolverConfig { clip: Some((low.to_vec(), high.to_vec())), ..c.sampler.clone() };
    DpmSolver::new(config, VpSchedule::default()).map_err(|e| e.to_string())
}

fn read_dataset(cache: &ArtifactCache, keys: &Keys) -> Result<Transitions, String> {
    Transitions::read_parquet(&cache.path("dataset", &keys.dataset, "parquet")).map_err(|e| e.to_string())
}

fn behavior_data(set: &Transitions) -> BehaviorData<'_> {
    BehaviorData { actions: set.actions(), states: set.observations(), action_dim: set.meta().action_dim, state_dim: set.meta().observation_dim }
}

/// IQL's config with the dataset's reward scale (LOCOMOTION.md, preprocessing).
fn critic_config(c: &LocomotionConfig, set: &Transitions) -> Result<IqlConfig, String> {
    Ok(IqlConfig { reward_scale: locomotion_reward_scale(set).map_err(|e| e.to_string())?, ..c.critic.clone() })
}

/// A policy that can fail, as the evaluator's `BatchPolicy`.
struct FallibleActor<F>(F);

impl<F: FnMut(&[f32], usize) -> Result<Vec<f32>, String>> BatchPolicy for FallibleActor<F> {
    fn act(&mut self, observations: &[f32], rows: usize) -> Result<Vec<f32>, EnvError> {
        (self.0)(observations, rows).map_err(|what| EnvError::Invalid { what })
    }
}

fn to_vec(t: Tensor<2>) -> Result<Vec<f32>, String> {
    t.into_data().try_into_vec::<f32>().map_err(|e| format!("{e:?}"))
}

/// Runs every stage of `runs`; returns one record per run.
pub fn run_locomotion_experiment(runs: &[LocomotionRun], options: &LocomotionOptions, log: &Log) -> Result<Vec<LocomotionRecord>, ExperimentError> {
    let cache = ArtifactCache::at(options.cache.clone());
    cache.create()?;
    let runs: Vec<(LocomotionRun, Keys)> = runs.iter().map(|r| Ok((r.clone(), Keys::of(&r.config)?))).collect::<Result<_, ExperimentError>>()?;
    let device = &options.device;
    let train_device = device.clone().autodiff();
    let workers = options.workers;
    // Each task's action box, read once from its model file.
    let mut boxes = BTreeMap::new();
    for (run, _) in &runs {
        if let std::collections::btree_map::Entry::Vacant(entry) = boxes.entry(run.config.dataset.task) {
            entry.insert(action_box(run.config.dataset.task)?);
        }
    }

    // Stage 1: datasets, rolled out from the SAC snapshots.
    parallel(&distinct_by(&runs, |(_, k)| k.dataset.clone()), workers, |(run, keys)| {
        let c = &run.config;
        let path = cache.path("dataset", &keys.dataset, "parquet");
        if path.exists() {
            return Ok(());
        }
        let start = Instant::now();
        log.line(format!("[{}] dataset: rolling out {} ({} transitions, seed {}) from {}", run.id, c.dataset, c.dataset_size, c.dataset_seed, c.snapshot_run().display()));
        let (set, card) = eda_envs::generate(c.dataset.task, c.dataset.recipe, &c.snapshot_run(), c.dataset_size, c.dataset_seed, device).map_err(|e| stage_failed("dataset", &run.id, e))?;
        write_json(&cache.path("dataset", &keys.dataset, "card.json"), &card)?;
        set.write_parquet(&path).map_err(|e| stage_failed("dataset", &run.id, e))?;
        write_seconds(&cache.path("dataset", &keys.dataset, "seconds"), start.elapsed().as_secs_f64())?;
        log.line(format!("[{}] dataset: {} transitions, score {:.1}, in {:.1?} -> {}", run.id, set.len(), card.score, start.elapsed(), path.display()));
        Ok(())
    })?;

    // Stage 2: the models trained on the dataset alone or with the critic, one job per
    // distinct artifact: behavior BDM, critic, then the baselines (AWR needs the critic).
    let mut jobs: Vec<(&'static str, String, &(LocomotionRun, Keys))> = Vec::new();
    for entry in &runs {
        let (run, keys) = entry;
        jobs.push(("behavior", keys.behavior.clone(), entry));
        jobs.push(("critic", keys.critic.clone(), entry));
        for &method in run.config.methods.iter().filter(|m| matches!(m, Method::GaussianBc | Method::GmmBc | Method::DiffusionBc)) {
            jobs.push((method.model_stage(), keys.models[&method].clone(), entry));
        }
    }
    let jobs = distinct_by(&jobs, |(name, key, _)| format!("{name}-{key}"));
    parallel(&jobs, workers, |(name, key, (run, keys))| {
        let c = &run.config;
        let stage = TrainingStage { cache: &cache, log, name, key, run: &run.id };
        let label = format!("{} {name}", c.dataset);
        let seed = stage_seed(c.seed, name);
        let (low, high) = &boxes[&c.dataset.task];
        let (s, a) = (c.dataset.task.observation_dim(), c.dataset.task.action_dim());
        let steps = if *name == "critic" { c.critic.steps } else { c.pretrain.steps };
        let every = (steps / 100).max(1);
        stage.run_any(label, steps, every, |checkpoint, on_step| {
            let set = read_dataset(&cache, keys)?;
            let data = behavior_data(&set);
            let err = |e: &dyn std::fmt::Display| e.to_string();
            match *name {
                "behavior" => {
                    let model = Bdm::new(BdmConfig { net: c.task_net(), schedule: VpSchedule::default() }, seed, &train_device).map_err(|e| err(&e))?;
                    pretrain(model, data, &c.pretrain, seed, &train_device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| err(&e))
                }
                "diffusion_bc" => {
                    let model = EpsNet::new(EpsNetConfig { net: c.task_net(), schedule: VpSchedule::default() }, seed, &train_device).map_err(|e| err(&e))?;
                    pretrain(model, data, &c.pretrain, seed, &train_device, Some(checkpoint), on_step).map(AnyModel::EpsNet).map_err(|e| err(&e))
                }
                "gaussian" => {
                    let config = GaussianPolicyConfig { state_dim: s, action_dim: a, hidden: c.hidden.clone(), action_box: Some((low.clone(), high.clone())) };
                    let model = GaussianPolicy::new(config, seed, &train_device).map_err(|e| err(&e))?;
                    pretrain(model, data, &c.pretrain, seed, &train_device, Some(checkpoint), on_step).map(AnyModel::Gaussian).map_err(|e| err(&e))
                }
                "gmm" => {
                    let config = GmmConfig { state_dim: s, action_dim: a, components: c.gmm_components, hidden: c.hidden.clone() };
                    let model = Gmm::new(config, seed, &train_device).map_err(|e| err(&e))?;
                    pretrain(model, data, &c.pretrain, seed, &train_device, Some(checkpoint), on_step).map(AnyModel::Gmm).map_err(|e| err(&e))
                }
                _ => {
                    let iql = Iql::new(IqlNetConfig { state_dim: s, action_dim: a, hidden: c.hidden.clone() }, seed, &train_device).map_err(|e| err(&e))?;
                    let config = critic_config(c, &set)?;
                    train_iql(iql, &set, &config, seed, &train_device, Some(checkpoint), |step, l| on_step(step, l.q)).map(AnyModel::Iql).map_err(|e| err(&e))
                }
            }
        })
    })?;

    // Stage 3: AWR policies (on the critic) and alignment sets (behavior candidates, Q labels).
    let mut jobs: Vec<(&'static str, String, &(LocomotionRun, Keys))> = Vec::new();
    for entry in &runs {
        let (run, keys) = entry;
        if run.config.methods.iter().any(|m| m.alignment_loss().is_some()) {
            jobs.push(("alignment_set", keys.set.clone(), entry));
        }
        if let Some(key) = keys.models.get(&Method::IqlAwr) {
            jobs.push(("awr", key.clone(), entry));
        }
    }
    let jobs = distinct_by(&jobs, |(name, key, _)| format!("{name}-{key}"));
    parallel(&jobs, workers, |(name, key, (run, keys))| {
        let c = &run.config;
        let (low, high) = &boxes[&c.dataset.task];
        let load_critic = || checkpoint::load::<Iql>(&cache.path("critic", &keys.critic, "ckpt"), device);
        if *name == "awr" {
            let stage = TrainingStage { cache: &cache, log, name: "awr", key, run: &run.id };
            let seed = stage_seed(c.seed, "awr");
            return stage
                .run_any(format!("{} awr", c.dataset), c.awr.steps, (c.awr.steps / 100).max(1), |checkpoint, on_step| {
                    let set = read_dataset(&cache, keys)?;
                    let critic = load_critic().map_err(|e| e.to_string())?;
                    let weights = advantage_weights(&critic, &set, &c.awr, device).map_err(|e| e.to_string())?;
                    let config = DeterministicPolicyConfig { state_dim: set.meta().observation_dim, action_dim: set.meta().action_dim, hidden: c.hidden.clone(), action_box: Some((low.clone(), high.clone())) };
                    let policy = DeterministicPolicy::new(config, seed, &train_device).map_err(|e| e.to_string())?;
                    train_awr(policy, &set, &weights, &c.awr, seed, &train_device, Some(checkpoint), on_step).map(AnyModel::Awr).map_err(|e| e.to_string())
                })
                .map(|_| ());
        }
        let path = cache.path("alignment_set", key, "parquet");
        if path.exists() {
            return Ok(());
        }
        let start = Instant::now();
        let fail = |e: &dyn std::fmt::Display| stage_failed("alignment_set", &run.id, e);
        let set = read_dataset(&cache, keys).map_err(|e| fail(&e))?;
        let rows = fraction_subset(set.len(), c.alignment_fraction, stage_seed(c.seed, "alignment_states")).map_err(|e| fail(&e))?;
        let s = set.meta().observation_dim;
        let states: Vec<f32> = rows.iter().flat_map(|&i| set.observations()[i * s..(i + 1) * s].iter().copied()).collect();
        let behavior: Bdm = checkpoint::load(&cache.path("behavior", &keys.behavior, "ckpt"), device).map_err(|e| fail(&e))?;
        let critic = load_critic().map_err(|e| fail(&e))?;
        let solver = sampler(c, low, high).map_err(|e| fail(&e))?;
        log.line(format!("[{}] alignment set: {} states x K = {} candidates", run.id, rows.len(), c.k));
        let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "alignment_set"));
        let aligned = AlignmentSet::from_critic(&behavior, &solver, &states, c.k, 256, &critic, &mut rng, device).map_err(|e| fail(&e))?;
        aligned.write_parquet(&path).map_err(|e| fail(&e))?;
        write_seconds(&cache.path("alignment_set", key, "seconds"), start.elapsed().as_secs_f64())?;
        log.line(format!("[{}] alignment set: {} candidates in {:.1?} -> {}", run.id, rows.len() * c.k, start.elapsed(), path.display()));
        Ok(())
    })?;

    // Stage 4: one aligned BDM per EDA method.
    let mut jobs: Vec<(Method, String, &(LocomotionRun, Keys))> = Vec::new();
    for entry in &runs {
        for &method in entry.0.config.methods.iter().filter(|m| m.alignment_loss().is_some()) {
            jobs.push((method, entry.1.models[&method].clone(), entry));
        }
    }
    let jobs = distinct_by(&jobs, |(_, key, _)| key.clone());
    parallel(&jobs, workers, |(method, key, (run, keys))| {
        let c = &run.config;
        let stage = TrainingStage { cache: &cache, log, name: "aligned", key, run: &run.id };
        let config = aligned_config(c, *method);
        stage
            .run_any(format!("{} {method}", c.dataset), config.steps, (config.steps / 100).max(1), |checkpoint, on_step| {
                let behavior: Bdm = checkpoint::load(&cache.path("behavior", &keys.behavior, "ckpt"), &train_device).map_err(|e| e.to_string())?;
                if c.finetune == Finetune::BehaviorCloning {
                    let set = read_dataset(&cache, keys)?;
                    let seed = stage_seed(c.seed, "behavior_cloning");
                    return pretrain(behavior, behavior_data(&set), &behavior_cloning_config(c), seed, &train_device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| e.to_string());
                }
                let mut set = AlignmentSet::read_parquet(&cache.path("alignment_set", &keys.set, "parquet")).map_err(|e| e.to_string())?;
                if c.shuffled_labels {
                    let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "shuffled_labels"));
                    set.values.chunks_mut(set.k).for_each(|labels| labels.shuffle(&mut rng));
                }
                align(behavior, &set, &config, stage_seed(c.seed, &format!("align-{method}")), &train_device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| e.to_string())
            })
            .map(|_| ())
    })?;

    // Stage 5: evaluation of every (run, method) in the simulator.
    let mut jobs: Vec<(Method, &(LocomotionRun, Keys))> = Vec::new();
    for entry in &runs {
        for &method in &entry.0.config.methods {
            jobs.push((method, entry));
        }
    }
    let jobs = distinct_by(&jobs, |(m, (_, keys))| keys.evals[m].clone());
    parallel(&jobs, workers, |(method, (run, keys))| evaluate_method(&cache, log, *method, run, keys, &boxes[&run.config.dataset.task], device))?;

    // Records.
    let mut records = Vec::new();
    let mut critic_configs: BTreeMap<String, IqlConfig> = BTreeMap::new();
    for (run, keys) in &runs {
        let c = &run.config;
        let card: eda_envs::DatasetCard = read_json(&cache.path("dataset", &keys.dataset, "card.json"))?;
        let seconds = |stage: &str, key: &str| read_seconds(&cache.path(stage, key, "seconds")).unwrap_or(0.0);
        let mut shared_seconds = BTreeMap::new();
        shared_seconds.insert("dataset".to_string(), seconds("dataset", &keys.dataset));
        shared_seconds.insert("behavior".to_string(), seconds("behavior", &keys.behavior));
        shared_seconds.insert("critic".to_string(), seconds("critic", &keys.critic));
        shared_seconds.insert("alignment_set".to_string(), seconds("alignment_set", &keys.set));
        let mut methods = Vec::new();
        // The behavior BDM, loaded once per run for the parameter moves of its methods.
        let mut behavior: Option<Bdm> = None;
        for &method in &c.methods {
            let mut result: MethodResult = read_json(&cache.path("eval", &keys.evals[&method], "json"))?;
            // Best-of-n acts with the shared behavior model: no training of its own.
            result.train_seconds = if method == Method::BestOfN { 0.0 } else { seconds(method.model_stage(), &keys.models[&method]) };
            result.eval_seconds = seconds("eval", &keys.evals[&method]);
            if method.alignment_loss().is_some() || (method == Method::BestOfN && c.perturbation != Perturbation::None) {
                if behavior.is_none() {
                    behavior = Some(checkpoint::load(&cache.path("behavior", &keys.behavior, "ckpt"), device).map_err(|e| stage_failed("record", &run.id, e))?);
                }
                let behavior = behavior.as_ref().expect("loaded above");
                let acted = acted_bdm(&cache, method, c, keys, Some(behavior), device).map_err(|e| stage_failed("record", &run.id, e))?;
                result.parameter_move = Some(parameter_move(behavior, &acted).map_err(|e| stage_failed("record", &run.id, e))?);
            }
            methods.push(result);
        }
        let mut config = c.clone();
        config.sampler.clip = Some(boxes[&c.dataset.task].clone());
        // Runs of a sweep share their dataset: read each one once for its reward scale.
        if !critic_configs.contains_key(&keys.dataset) {
            let set = read_dataset(&cache, keys).map_err(|e| stage_failed("record", &run.id, e))?;
            critic_configs.insert(keys.dataset.clone(), critic_config(c, &set).map_err(|e| stage_failed("record", &run.id, e))?);
        }
        config.critic = IqlConfig { reward_scale: critic_configs[&keys.dataset].reward_scale, ..c.critic.clone() };
        let record = LocomotionRecord { id: run.id.clone(), config, swept: run.swept.clone(), dataset_rows: card.size, dataset_score: card.score, shared_seconds, methods };
        let dir = options.out.join("runs").join(&run.id);
        std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::io(&dir, e))?;
        write_json(&dir.join("result.json"), &record)?;
        records.push(record);
    }
    cache.write_manifest()?;
    Ok(records)
}

/// Every model a locomotion stage trains, so that one training helper serves them all.
enum AnyModel {
    Bdm(Bdm),
    EpsNet(EpsNet),
    Gaussian(GaussianPolicy),
    Gmm(Gmm),
    Iql(Iql),
    Awr(DeterministicPolicy),
}

impl TrainingStage<'_> {
    /// [`TrainingStage::run`] for a stage whose model type is chosen at run time.
    fn run_any(
        &self,
        label: String,
        steps: usize,
        curve_every: usize,
        train: impl FnOnce(&eda_models::TrainingCheckpoint, &mut dyn FnMut(usize, f64)) -> Result<AnyModel, String>,
    ) -> Result<bool, ExperimentError> {
        // The concrete type only matters for saving.
        self.run_saving(label, steps, curve_every, |checkpoint, on_step, path| {
            fn save<M: Module + Checkpointable>(model: M, path: &Path) -> Result<(), String> {
                checkpoint::save(&model.valid(), path).map_err(|e| e.to_string())
            }
            match train(checkpoint, on_step)? {
                AnyModel::Bdm(m) => save(m, path),
                AnyModel::EpsNet(m) => save(m, path),
                AnyModel::Gaussian(m) => save(m, path),
                AnyModel::Gmm(m) => save(m, path),
                AnyModel::Iql(m) => save(m, path),
                AnyModel::Awr(m) => save(m, path),
            }
        })
    }
}

/// Evaluates one method of one run (cached as `eval-<key>.json`).
fn evaluate_method(cache: &ArtifactCache, log: &Log, method: Method, run: &LocomotionRun, keys: &Keys, (low, high): &(Vec<f32>, Vec<f32>), device: &Device) -> Result<(), ExperimentError> {
    let path = cache.path("eval", &keys.evals[&method], "json");
    if path.exists() {
        return Ok(());
    }
    let c = &run.config;
    let task = c.dataset.task;
    let fail = |e: &dyn std::fmt::Display| stage_failed(&format!("eval {method}"), &run.id, e);
    let solver = sampler(c, low, high).map_err(|e| fail(&e))?;
    let model_path = cache.path(method.model_stage(), &keys.models[&method], "ckpt");
    let s = task.observation_dim();
    let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, &format!("eval-{method}")));
    let states = |obs: &[f32], rows: usize| Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [rows, s]), device);
    let bar = log.bar(format!("{} {method} eval", c.dataset), c.episodes);
    let start = Instant::now();
    // Episode seeds apart from the SAC evaluations' and from each other training seed's.
    let seeds: Vec<u64> = (0..c.episodes as u64).map(|i| 1_000_000 + 1000 * c.seed + i).collect();
    let mut on_step = |step: usize, live: usize| {
        if step % 50 == 0 {
            bar.set_message(format!("step {step}, {live} live"));
            bar.set_position((c.episodes - live) as u64);
        }
    };
    let evaluation = match method {
        Method::GaussianBc => {
            let policy: GaussianPolicy = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
            evaluate(task, &mut FallibleActor(|obs: &[f32], rows| policy.mean(Some(states(obs, rows)), rows, device).map_err(|e| e.to_string()).and_then(to_vec)), &seeds, &mut on_step)
        }
        Method::GmmBc => {
            let policy: Gmm = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
            evaluate(
                task,
                &mut FallibleActor(|obs: &[f32], rows| policy.sample(Some(states(obs, rows)), rows, &mut rng, device).map_err(|e| e.to_string()).and_then(|a| to_vec(clip_to_box(a, low, high)))),
                &seeds,
                &mut on_step,
            )
        }
        Method::DiffusionBc => {
            let model: EpsNet = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
            evaluate(task, &mut FallibleActor(|obs: &[f32], rows| solver.sample(&model, Some(states(obs, rows)), rows, 1, &mut rng, device).map_err(|e| e.to_string()).and_then(to_vec)), &seeds, &mut on_step)
        }
        Method::IqlAwr => {
            let policy: DeterministicPolicy = checkpoint::load(&model_path, device).map_err(|e| fail(&e))?;
            evaluate(task, &mut FallibleActor(|obs: &[f32], rows| to_vec(policy.act(states(obs, rows)))), &seeds, &mut on_step)
        }
        _ => {
            let model = acted_bdm(cache, method, c, keys, None, device).map_err(|e| fail(&e))?;
            let critic: Iql = checkpoint::load(&cache.path("critic", &keys.critic, "ckpt"), device).map_err(|e| fail(&e))?;
            evaluate(task, &mut FallibleActor(|obs: &[f32], rows| best_of_n(&model, &solver, &critic, states(obs, rows), rows, c.best_of, &mut rng, device)), &seeds, &mut on_step)
        }
    }
    .map_err(|e| fail(&e))?;
    bar.finish_and_clear();
    let result = MethodResult {
        method,
        scores: evaluation.episodes.iter().map(|e| e.score).collect(),
        returns: evaluation.episodes.iter().map(|e| e.episode_return).collect(),
        train_seconds: 0.0,
        eval_seconds: 0.0,
        parameter_move: None,
    };
    // Times beside the artifact (filled into the record), so that the artifact is deterministic.
    write_seconds(&cache.path("eval", &keys.evals[&method], "seconds"), start.elapsed().as_secs_f64())?;
    write_json(&path, &result)?;
    let (mean, std) = evaluation.scores();
    log.line(format!("[{}] {method}: score {mean:.1} +- {std:.1} over {} episodes in {:.1?}", run.id, c.episodes, start.elapsed()));
    Ok(())
}

/// The BDM that best-of-n or an EDA method acts with: its trained model, moved as the
/// config's perturbation says (from `behavior` when given, else from the cached one).
fn acted_bdm(cache: &ArtifactCache, method: Method, c: &LocomotionConfig, keys: &Keys, behavior: Option<&Bdm>, device: &Device) -> Result<Bdm, String> {
    let load = |stage: &str, key: &str| checkpoint::load::<Bdm>(&cache.path(stage, key, "ckpt"), device).map_err(|e| e.to_string());
    let model = load(method.model_stage(), &keys.models[&method])?;
    let seed = stage_seed(c.seed, "perturbation");
    match c.perturbation {
        Perturbation::None => Ok(model),
        Perturbation::RandomSigns(size) => Ok(random_sign_move(model, size, seed)),
        Perturbation::AlignmentSizes => {
            let behavior = match behavior {
                Some(b) => b.clone(),
                None => load("behavior", &keys.behavior)?,
            };
            sign_randomised_move(behavior, &model, seed).map_err(|e| e.to_string())
        }
    }
}

/// Best-of-N by the critic's Q from a diffusion policy.
#[allow(clippy::too_many_arguments)]
fn best_of_n(model: &impl NoisePredictor, solver: &DpmSolver, critic: &Iql, states: Tensor<2>, rows: usize, n: usize, rng: &mut ChaCha8Rng, device: &Device) -> Result<Vec<f32>, String> {
    let mut failure = None;
    let actions = sample_best_of_n(
        model,
        solver,
        Some(states),
        rows,
        n,
        |s, a| match critic.q_values(s.unwrap_or_default(), a, 4096, device) {
            Ok(q) => q,
            Err(e) => {
                failure = Some(e.to_string());
                vec![0.0; a.len() / model.action_dim()]
            }
        },
        rng,
        device,
    )
    .map_err(|e| e.to_string())?;
    match failure {
        Some(e) => Err(e),
        None => Ok(actions),
    }
}
