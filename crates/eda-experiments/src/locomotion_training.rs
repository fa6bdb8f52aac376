//! The locomotion stages that make a model or a data file: the dataset, the models trained on
//! it (behavior BDM, critic, BC baselines), those that need the critic (AWR, the alignment
//! set) and the aligned BDMs. Each reads its inputs from the cache by the keys of its run and
//! publishes one artifact under its own key; a cached artifact is not computed again, and a
//! training stage continues from its in-stage state.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use eda_align::{align, train_energy, AlignmentSet};
use eda_critic::{advantage_weights, train_awr, train_diffusion_ql, train_iql, DeterministicPolicy, DeterministicPolicyConfig, Iql, IqlNetConfig};
use eda_data::fraction_subset;
use eda_models::checkpoint::{self, Checkpointable};
use eda_models::{pretrain, Bdm, BdmConfig, EpsNet, EpsNetConfig, GaussianPolicy, GaussianPolicyConfig, Gmm, GmmConfig, TrainingCheckpoint, VpSchedule};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::artifact_cache::{write_json, write_seconds};
use crate::locomotion_config::{Finetune, LocomotionConfig, Method};
use crate::locomotion_keys::{aligned_config, behavior_cloning_config, stage_seed};
use crate::locomotion_plan::{Job, Stage};
use crate::locomotion_runner::{behavior_data, critic_config, LocomotionStages};
use crate::training_stage::{stage_failed, TrainingStage};
use crate::ExperimentError;

/// Every model a locomotion stage trains, so that one training helper serves them all.
enum AnyModel {
    Bdm(Bdm),
    EpsNet(EpsNet),
    Gaussian(GaussianPolicy),
    Gmm(Gmm),
    Iql(Iql),
    Awr(DeterministicPolicy),
}

/// What a training closure gets: the in-stage state to save and continue from, and the
/// per-step loss callback.
type Trainer<'a> = dyn FnOnce(&TrainingCheckpoint, &mut dyn FnMut(usize, f64)) -> Result<AnyModel, String> + 'a;

impl TrainingStage<'_> {
    /// [`TrainingStage::run`] for a stage whose model type is chosen at run time.
    fn run_any(&self, label: String, steps: usize, train: Box<Trainer<'_>>) -> Result<(), ExperimentError> {
        // The concrete type only matters for saving.
        self.run_saving(label, steps, (steps / 100).max(1), |checkpoint, on_step, path| {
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
        .map(|_| ())
    }
}

/// The dataset rows whose states are Q-labelled: a seeded `alignment_fraction` of them.
fn labelled_rows(c: &LocomotionConfig, len: usize) -> Result<Vec<usize>, String> {
    fraction_subset(len, c.alignment_fraction, stage_seed(c.seed, "alignment_states")).map_err(|e| e.to_string())
}

impl LocomotionStages<'_> {
    /// Level 1: the dataset, rolled out from the SAC snapshots (with its card).
    pub(crate) fn dataset_stage(&self, Job { run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let path = self.cache.path("dataset", &keys.dataset, "parquet");
        let Some(_lock) = self.cache.claim("dataset", &keys.dataset, &path, &run.id, self.log)? else {
            return Ok(());
        };
        let start = Instant::now();
        self.log.line(format!("[{}] dataset: rolling out {} ({} transitions, seed {}) from {}", run.id, c.dataset, c.dataset_size, c.dataset_seed, c.snapshot_run().display()));
        let (set, card) = eda_envs::generate(c.dataset.task, c.dataset.recipe, &c.snapshot_run(), c.dataset_size, c.dataset_seed, &self.device).map_err(|e| stage_failed("dataset", &run.id, e))?;
        write_json(&self.cache.path("dataset", &keys.dataset, "card.json"), &card)?;
        set.write_parquet(&path).map_err(|e| stage_failed("dataset", &run.id, e))?;
        write_seconds(&self.cache.path("dataset", &keys.dataset, "seconds"), start.elapsed().as_secs_f64())?;
        self.log.line(format!("[{}] dataset: {} transitions, score {:.1}, in {:.1?} -> {}", run.id, set.len(), card.score, start.elapsed(), path.display()));
        Ok(())
    }

    /// Level 2: a model trained on the dataset alone: the behavior BDM, the critic, or a BC
    /// baseline (Gaussian, GMM, diffusion BC).
    pub(crate) fn dataset_model_stage(&self, job: &Job<'_>) -> Result<(), ExperimentError> {
        let Job { stage, key, run, keys } = *job;
        let c = &run.config;
        let name = stage.name();
        let seed = stage_seed(c.seed, name);
        let (low, high) = &self.boxes[&c.dataset.task];
        let (s, a) = (c.dataset.task.observation_dim(), c.dataset.task.action_dim());
        let steps = if stage == Stage::Critic { c.critic.steps } else { c.pretrain.steps };
        let device = &self.train_device;
        let training = TrainingStage { cache: &self.cache, log: self.log, name, key, run: &run.id };
        training.run_any(
            format!("{} {name}", c.dataset),
            steps,
            Box::new(move |checkpoint, on_step| {
                let set = self.dataset(keys)?;
                let data = behavior_data(&set);
                let err = |e: &dyn std::fmt::Display| e.to_string();
                match stage {
                    Stage::Behavior => {
                        let model = Bdm::new(BdmConfig { net: c.task_net(), schedule: VpSchedule::default() }, seed, device).map_err(|e| err(&e))?;
                        pretrain(model, data, &c.pretrain, seed, device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| err(&e))
                    }
                    Stage::Baseline(Method::DiffusionBc) => {
                        let model = EpsNet::new(EpsNetConfig { net: c.task_net(), schedule: VpSchedule::default() }, seed, device).map_err(|e| err(&e))?;
                        pretrain(model, data, &c.pretrain, seed, device, Some(checkpoint), on_step).map(AnyModel::EpsNet).map_err(|e| err(&e))
                    }
                    Stage::Baseline(Method::GaussianBc) => {
                        let config = GaussianPolicyConfig { state_dim: s, action_dim: a, hidden: c.hidden.clone(), action_box: Some((low.clone(), high.clone())) };
                        let model = GaussianPolicy::new(config, seed, device).map_err(|e| err(&e))?;
                        pretrain(model, data, &c.pretrain, seed, device, Some(checkpoint), on_step).map(AnyModel::Gaussian).map_err(|e| err(&e))
                    }
                    Stage::Baseline(Method::GmmBc) => {
                        let config = GmmConfig { state_dim: s, action_dim: a, components: c.gmm_components, hidden: c.hidden.clone() };
                        let model = Gmm::new(config, seed, device).map_err(|e| err(&e))?;
                        pretrain(model, data, &c.pretrain, seed, device, Some(checkpoint), on_step).map(AnyModel::Gmm).map_err(|e| err(&e))
                    }
                    Stage::Critic => {
                        let iql = Iql::new(IqlNetConfig { state_dim: s, action_dim: a, hidden: c.hidden.clone(), layer_norm: c.critic_layer_norm }, seed, device).map_err(|e| err(&e))?;
                        let config = critic_config(c, &set)?;
                        train_iql(iql, &set, &config, seed, device, Some(checkpoint), |step, l| on_step(step, l.q)).map(AnyModel::Iql).map_err(|e| err(&e))
                    }
                    other => Err(format!("{} is not trained on the dataset alone", other.name())),
                }
            }),
        )
    }

    /// Level 3: IQL's AWR policy, on the dataset (or the alignment set's rows of it, under
    /// `awr_on_labelled_states`) weighted by the critic's advantages.
    pub(crate) fn awr_stage(&self, Job { key, run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let (low, high) = &self.boxes[&c.dataset.task];
        let seed = stage_seed(c.seed, "awr");
        let training = TrainingStage { cache: &self.cache, log: self.log, name: "awr", key, run: &run.id };
        training.run_any(
            format!("{} awr", c.dataset),
            c.awr.steps,
            Box::new(move |checkpoint, on_step| {
                let mut set = self.dataset(keys)?;
                if c.awr_on_labelled_states {
                    set = set.subset(&labelled_rows(c, set.len())?).map_err(|e| e.to_string())?;
                }
                let critic: Iql = self.load("critic", &keys.critic, &self.device).map_err(|e| e.to_string())?;
                let weights = advantage_weights(&critic, &set, &c.awr, &self.device).map_err(|e| e.to_string())?;
                let config = DeterministicPolicyConfig { state_dim: set.meta().observation_dim, action_dim: set.meta().action_dim, hidden: c.hidden.clone(), action_box: Some((low.clone(), high.clone())) };
                let policy = DeterministicPolicy::new(config, seed, &self.train_device).map_err(|e| e.to_string())?;
                train_awr(policy, &set, &weights, &c.awr, seed, &self.train_device, Some(checkpoint), on_step).map(AnyModel::Awr).map_err(|e| e.to_string())
            }),
        )
    }

    /// Level 3: Diffusion-QL's policy, diffusion BC's net on Diffusion-QL's chain, trained
    /// against the run's critic (loaded for gradients to the actions, its parameters frozen).
    pub(crate) fn diffusion_ql_stage(&self, Job { key, run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let (low, high) = &self.boxes[&c.dataset.task];
        let device = &self.train_device;
        let training = TrainingStage { cache: &self.cache, log: self.log, name: "diffusion_ql", key, run: &run.id };
        training.run_any(
            format!("{} diffusion-ql", c.dataset),
            c.diffusion_ql.steps,
            Box::new(move |checkpoint, on_step| {
                let set = self.dataset(keys)?;
                let critic: Iql = self.load("critic", &keys.critic, device).map_err(|e| e.to_string())?;
                let critic = critic.no_grad();
                let seed = stage_seed(c.seed, "diffusion_ql");
                let policy = EpsNet::new(EpsNetConfig { net: c.task_net(), schedule: c.diffusion_ql.chain().schedule }, seed, device).map_err(|e| e.to_string())?;
                train_diffusion_ql(policy, &set, &critic, &c.diffusion_ql, (low, high), seed, device, Some(checkpoint), on_step).map(AnyModel::EpsNet).map_err(|e| e.to_string())
            }),
        )
    }

    /// Level 3: the alignment set: K behavior candidates for a seeded `alignment_fraction` of
    /// the dataset's states, labelled by the critic.
    pub(crate) fn alignment_set_stage(&self, Job { key, run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let path = self.cache.path("alignment_set", key, "parquet");
        let Some(_lock) = self.cache.claim("alignment_set", key, &path, &run.id, self.log)? else {
            return Ok(());
        };
        let start = Instant::now();
        let fail = |e: &dyn std::fmt::Display| stage_failed("alignment_set", &run.id, e);
        let set = self.dataset(keys).map_err(|e| fail(&e))?;
        let rows = labelled_rows(c, set.len()).map_err(|e| fail(&e))?;
        let s = set.meta().observation_dim;
        let states: Vec<f32> = rows.iter().flat_map(|&i| set.observations()[i * s..(i + 1) * s].iter().copied()).collect();
        let behavior: Bdm = self.load("behavior", &keys.behavior, &self.device).map_err(|e| fail(&e))?;
        let critic: Iql = self.load("critic", &keys.critic, &self.device).map_err(|e| fail(&e))?;
        let solver = self.sampler(c).map_err(|e| fail(&e))?;
        self.log.line(format!("[{}] alignment set: {} states x K = {} candidates", run.id, rows.len(), c.k));
        let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "alignment_set"));
        let aligned = AlignmentSet::from_critic(&behavior, &solver, &states, c.k, 256, &critic, &mut rng, &self.device).map_err(|e| fail(&e))?;
        aligned.write_parquet(&path).map_err(|e| fail(&e))?;
        write_seconds(&self.cache.path("alignment_set", key, "seconds"), start.elapsed().as_secs_f64())?;
        self.log.line(format!("[{}] alignment set: {} candidates in {:.1?} -> {}", run.id, rows.len() * c.k, start.elapsed(), path.display()));
        Ok(())
    }

    /// Level 4: the behavior BDM aligned by one EDA method on the alignment set (labels
    /// shuffled among each state's candidates under `shuffled_labels`, without the critic's
    /// shared lean under `remove_critic_lean`), or trained on with its
    /// own denoising loss under `finetune: behavior-cloning`.
    pub(crate) fn aligned_stage(&self, method: Method, Job { key, run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let config = aligned_config(c, method);
        let device = &self.train_device;
        let training = TrainingStage { cache: &self.cache, log: self.log, name: "aligned", key, run: &run.id };
        training.run_any(
            format!("{} {method}", c.dataset),
            config.steps,
            Box::new(move |checkpoint, on_step| {
                let behavior: Bdm = self.load("behavior", &keys.behavior, device).map_err(|e| e.to_string())?;
                if c.finetune == Finetune::BehaviorCloning {
                    let set = self.dataset(keys)?;
                    let seed = stage_seed(c.seed, "behavior_cloning");
                    return pretrain(behavior, behavior_data(&set), &behavior_cloning_config(c), seed, device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| e.to_string());
                }
                let (mut set, lean) = self.critic_set(c, keys)?;
                if let Some(lean) = lean {
                    self.log.line(format!("[{}] {method}: labels from Q minus its shared lean, slope {:?}, {:.1} % of the within-state Q variance", run.id, lean.slope, 100.0 * lean.explained));
                }
                if c.shuffled_labels {
                    let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "shuffled_labels"));
                    set.values.chunks_mut(set.k).for_each(|labels| labels.shuffle(&mut rng));
                }
                align(behavior, &set, &config, stage_seed(c.seed, &format!("align-{method}")), device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| e.to_string())
            }),
        )
    }

    /// Level 4: QGPO's energy model, a fresh BDM-shaped net fitted by CEP on the alignment set.
    pub(crate) fn qgpo_energy_stage(&self, Job { key, run, keys, .. }: &Job<'_>) -> Result<(), ExperimentError> {
        let c = &run.config;
        let device = &self.train_device;
        let training = TrainingStage { cache: &self.cache, log: self.log, name: "qgpo_energy", key, run: &run.id };
        training.run_any(
            format!("{} qgpo energy", c.dataset),
            c.qgpo.steps,
            Box::new(move |checkpoint, on_step| {
                let set = AlignmentSet::read_parquet(&self.cache.path("alignment_set", &keys.set, "parquet")).map_err(|e| e.to_string())?;
                let seed = stage_seed(c.seed, "qgpo_energy");
                let energy = Bdm::new(BdmConfig { net: c.task_net(), schedule: VpSchedule::default() }, seed, device).map_err(|e| e.to_string())?;
                train_energy(energy, &set, &c.qgpo, seed, device, Some(checkpoint), on_step).map(AnyModel::Bdm).map_err(|e| e.to_string())
            }),
        )
    }
}
