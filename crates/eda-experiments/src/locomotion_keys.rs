//! The cache keys of a locomotion run: each artifact's key is a hash of exactly the fields its
//! stage reads, and of the keys of the artifacts it reads (a K sweep shares the behavior model
//! and the critic). The diagnostic fields (`perturbation`, `shuffled_labels`, `finetune`,
//! `best_of_lean`) change only the keys of the artifacts they touch, and only when set, so the
//! table's cache serves them.

use std::collections::BTreeMap;

use eda_align::{AlignConfig, QgpoConfig};
use eda_models::checkpoint::fnv1a64;
use eda_models::{LearningRateDecay, PretrainConfig};
use serde::{Deserialize, Serialize};

use crate::artifact_cache::stage_key;
use crate::locomotion_config::{Finetune, LocomotionConfig, Method, Perturbation};
use crate::ExperimentError;

/// The cache keys of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Keys {
    pub(crate) dataset: String,
    pub(crate) behavior: String,
    pub(crate) critic: String,
    pub(crate) set: String,
    /// Method -> the key of the model it acts with (its own or a shared one).
    pub(crate) models: BTreeMap<Method, String>,
    /// Method -> its evaluation key.
    pub(crate) evals: BTreeMap<Method, String>,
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
    pub(crate) fn of(c: &LocomotionConfig) -> Result<Self, ExperimentError> {
        let dataset = stage_key("dataset", &(c.dataset, snapshot_digest(c)?, c.dataset_size, c.dataset_seed));
        let behavior = stage_key("behavior", &(&dataset, c.task_net(), &c.pretrain, c.seed));
        let critic = match c.critic_layer_norm {
            false => stage_key("critic", &(&dataset, &c.hidden, &c.critic, c.seed)),
            true => stage_key("critic", &(&dataset, &c.hidden, &c.critic, c.seed, "layer-norm")),
        };
        let set = stage_key("alignment_set", &(&behavior, &critic, c.k, c.alignment_fraction, &c.sampler, c.seed));
        let mut models = BTreeMap::new();
        for &method in &c.methods {
            let stage = c.model_stage(method);
            let key = match method {
                Method::GaussianBc => stage_key(stage, &(&dataset, &c.hidden, &c.pretrain, c.seed)),
                Method::GmmBc => stage_key(stage, &(&dataset, &c.hidden, c.gmm_components, &c.pretrain, c.seed)),
                // IDQL's candidates come from the BDM or from diffusion BC's own model.
                Method::Idql if stage == "behavior" => behavior.clone(),
                Method::DiffusionBc | Method::Idql => stage_key(stage, &(&dataset, c.task_net(), &c.pretrain, c.seed)),
                Method::DiffusionQl => stage_key(stage, &(&critic, c.task_net(), &c.diffusion_ql, c.seed)),
                Method::IqlAwr if c.awr_on_labelled_states => stage_key(stage, &(&critic, &c.hidden, &c.awr, c.seed, "labelled-states", c.alignment_fraction)),
                Method::IqlAwr => stage_key(stage, &(&critic, &c.hidden, &c.awr, c.seed)),
                Method::BestOfN => behavior.clone(),
                // The guidance scale is the evaluation's, not the energy model's.
                Method::Qgpo => stage_key(stage, &(&set, c.task_net(), QgpoConfig { scale: 0.0, ..c.qgpo.clone() }, c.seed)),
                _ if c.finetune == Finetune::BehaviorCloning => stage_key(stage, &(&behavior, behavior_cloning_config(c), c.seed)),
                // Critic labels keep the key they had before shuffling existed.
                eda if c.shuffled_labels => stage_key(stage, &(&set, &aligned_config(c, eda), "shuffled-labels")),
                eda if c.remove_critic_lean => stage_key(stage, &(&set, &aligned_config(c, eda), "remove-lean")),
                eda => stage_key(stage, &(&set, &aligned_config(c, eda))),
            };
            models.insert(method, key);
        }
        let evals = models
            .iter()
            .map(|(&m, model)| {
                let uses_critic = matches!(m, Method::BestOfN | Method::Idql | Method::DiffusionQl) || m.alignment_loss().is_some();
                let critic_key = uses_critic.then_some(&critic);
                let best_of = if uses_critic { c.best_of } else { 1 };
                // Unperturbed evaluations keep the keys they had before perturbations existed.
                let key = match c.perturbation {
                    _ if m == Method::Idql => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, &c.idql, c.seed)),
                    _ if m == Method::Qgpo => stage_key("eval", &(m, model, &behavior, &c.sampler, c.episodes, c.qgpo.scale, c.seed)),
                    // The lean replaces the critic's pick in best-of-n and the EDA methods (not
                    // Diffusion-QL's own pick): their own key, only when set.
                    _ if (m == Method::BestOfN || m.alignment_loss().is_some()) && c.best_of_lean.is_some() => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed, c.perturbation, c.best_of_lean)),
                    // A critic-free pick asks no critic: its own key, only when set.
                    _ if (m == Method::BestOfN || m.alignment_loss().is_some()) && c.best_of_without_critic.is_some() => stage_key("eval", &(m, model, &c.sampler, c.episodes, best_of, c.seed, c.perturbation, c.best_of_without_critic)),
                    // Without the lean, a pick among several candidates also reads the
                    // alignment set the lean is fitted on.
                    _ if (m == Method::BestOfN || m.alignment_loss().is_some()) && c.remove_critic_lean && best_of > 1 => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed, c.perturbation, "remove-lean", &set)),
                    Perturbation::None => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed)),
                    moved => stage_key("eval", &(m, model, critic_key, &c.sampler, c.episodes, best_of, c.seed, moved)),
                };
                // The reported episodes keep the keys they had before validation episodes existed.
                let key = if c.validation_episodes { stage_key("eval", &(key, "validation-episodes")) } else { key };
                let key = if c.eval_noise != 0 { stage_key("eval", &(key, "eval-noise", c.eval_noise)) } else { key };
                (m, key)
            })
            .collect();
        Ok(Self { dataset, behavior, critic, set, models, evals })
    }
}

/// The key of `method`'s critic-ranking diagnostic (`critic_ranking`): the model it acts with,
/// the set and critic its candidates and labels come from, the ranking's own fields and the
/// tilt's. On visited states the episodes that visit them count too (its evaluation's key); on
/// dataset states they do not, so a sweep over `best_of` measures the ranking once.
pub(crate) fn ranking_key(c: &LocomotionConfig, keys: &Keys, method: Method) -> String {
    let episodes = c.critic_ranking.visited.then(|| &keys.evals[&method]);
    let tilt = (&c.align, c.critic.discount);
    stage_key("critic_ranking", &(method, &keys.models[&method], &keys.set, &keys.critic, c.perturbation, c.remove_critic_lean, &c.critic_ranking, tilt, c.seed, episodes))
}

/// The alignment config of an EDA method (its loss set).
pub(crate) fn aligned_config(c: &LocomotionConfig, method: Method) -> AlignConfig {
    AlignConfig { loss: method.alignment_loss().expect("an EDA method"), ..c.align.clone() }
}

/// The pretraining continued for the alignment's steps at its rate (`finetune: behavior-cloning`).
pub(crate) fn behavior_cloning_config(c: &LocomotionConfig) -> PretrainConfig {
    PretrainConfig { steps: c.align.steps, batch_size: c.pretrain.batch_size, learning_rate: c.align.learning_rate, decay: LearningRateDecay::Constant }
}

/// Independent seeds per stage (FNV-1a of the stage name, the seed folded in).
pub(crate) fn stage_seed(seed: u64, stage: &str) -> u64 {
    fnv1a64(format!("{stage}:{seed}").as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::locomotion_config::DatasetName;
    use crate::locomotion_evaluation::{episode_seeds, eval_seed};

    /// Validation episodes are other episodes of the same trained models: every evaluation
    /// key changes and no model's, and no validation reset seed is a reported one of any seed.
    #[test]
    fn validation_episodes_change_only_the_evaluations() {
        let mut c = LocomotionConfig { dataset: DatasetName { task: eda_envs::LocomotionTask::Hopper, recipe: eda_envs::Recipe::Random }, ..LocomotionConfig::default() };
        let reported = Keys::of(&c).unwrap();
        c.validation_episodes = true;
        let validation = Keys::of(&c).unwrap();
        assert_eq!((&reported.behavior, &reported.critic, &reported.set, &reported.models), (&validation.behavior, &validation.critic, &validation.set, &validation.models));
        assert_eq!(reported.evals.len(), validation.evals.len());
        assert!(reported.evals.iter().all(|(m, key)| validation.evals[m] != *key));

        let seeds = |validation_episodes: bool| -> Vec<u64> {
            (0..4).flat_map(|seed| episode_seeds(&LocomotionConfig { seed, validation_episodes, ..c.clone() })).collect()
        };
        let (reported, validation) = (seeds(false), seeds(true));
        assert_eq!(validation.len(), 40);
        assert!(validation.iter().all(|s| !reported.contains(s)), "{validation:?} against {reported:?}");
    }

    /// Another noise stream evaluates the same models on the same episodes with other draws:
    /// every evaluation key and every method's sampler seed changes, each stream's differently,
    /// and nothing else does.
    #[test]
    fn a_noise_stream_changes_only_the_evaluations_draws() {
        let c = LocomotionConfig { dataset: DatasetName { task: eda_envs::LocomotionTask::Hopper, recipe: eda_envs::Recipe::Random }, ..LocomotionConfig::default() };
        let streams: Vec<LocomotionConfig> = (0..3).map(|eval_noise| LocomotionConfig { eval_noise, ..c.clone() }).collect();
        let keys: Vec<Keys> = streams.iter().map(|c| Keys::of(c).unwrap()).collect();
        for (i, k) in keys.iter().enumerate() {
            assert_eq!((&k.behavior, &k.critic, &k.set, &k.models), (&keys[0].behavior, &keys[0].critic, &keys[0].set, &keys[0].models));
            assert_eq!(episode_seeds(&streams[i]), episode_seeds(&c));
            for other in &keys[i + 1..] {
                assert!(k.evals.iter().all(|(m, key)| other.evals[m] != *key));
            }
        }
        for &m in &c.methods {
            let seeds: std::collections::BTreeSet<u64> = streams.iter().map(|c| eval_seed(c, m)).collect();
            assert_eq!(seeds.len(), 3, "{m}");
        }
        // The reported stream's keys and seeds are the ones every committed record was made with.
        assert_eq!(eval_seed(&streams[0], Method::EdaValue), stage_seed(0, "eval-eda-value"));
    }
}
