//! The record stage of a locomotion run: what `out/runs/<id>/result.json` holds, assembled
//! from the cached evaluations, the dataset card and the wall times beside the artifacts, with
//! each EDA model's parameter move from the behavior BDM.

use std::collections::BTreeMap;

use eda_critic::IqlConfig;
use eda_models::{parameter_move, Bdm, MoveSize};
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_seconds, write_json};
use crate::locomotion_config::{LocomotionConfig, LocomotionRun, Method, Perturbation};
use crate::locomotion_keys::Keys;
use crate::locomotion_runner::{critic_config, LocomotionStages};
use crate::training_stage::stage_failed;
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

impl LocomotionStages<'_> {
    /// Every run's record, written to `out/runs/<id>/result.json`.
    pub(crate) fn records(&self, runs: &[(LocomotionRun, Keys)], out: &std::path::Path) -> Result<Vec<LocomotionRecord>, ExperimentError> {
        let mut records = Vec::new();
        // Runs of a sweep share their dataset: read each one once for its reward scale.
        let mut critic_configs: BTreeMap<String, IqlConfig> = BTreeMap::new();
        for (run, keys) in runs {
            let c = &run.config;
            let card: eda_envs::DatasetCard = read_json(&self.cache.path("dataset", &keys.dataset, "card.json"))?;
            let methods = self.method_results(run, keys)?;
            let mut config = c.clone();
            config.sampler.clip = Some(self.boxes[&c.dataset.task].clone());
            if !critic_configs.contains_key(&keys.dataset) {
                let set = self.dataset(keys).map_err(|e| stage_failed("record", &run.id, e))?;
                critic_configs.insert(keys.dataset.clone(), critic_config(c, &set).map_err(|e| stage_failed("record", &run.id, e))?);
            }
            config.critic = IqlConfig { reward_scale: critic_configs[&keys.dataset].reward_scale, ..c.critic.clone() };
            let shared_seconds = ["dataset", "behavior", "critic", "alignment_set"]
                .into_iter()
                .zip([&keys.dataset, &keys.behavior, &keys.critic, &keys.set])
                .map(|(stage, key)| (stage.to_string(), self.seconds(stage, key)))
                .collect();
            let record = LocomotionRecord { id: run.id.clone(), config, swept: run.swept.clone(), dataset_rows: card.size, dataset_score: card.score, shared_seconds, methods };
            let dir = out.join("runs").join(&run.id);
            std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::io(&dir, e))?;
            write_json(&dir.join("result.json"), &record)?;
            records.push(record);
        }
        Ok(records)
    }

    /// A stage's wall time, 0 where none was recorded.
    fn seconds(&self, stage: &str, key: &str) -> f64 {
        read_seconds(&self.cache.path(stage, key, "seconds")).unwrap_or(0.0)
    }

    /// One run's methods, in the config's order: cached evaluations with their wall times and
    /// parameter moves.
    fn method_results(&self, run: &LocomotionRun, keys: &Keys) -> Result<Vec<MethodResult>, ExperimentError> {
        let c = &run.config;
        let fail = |e| stage_failed("record", &run.id, e);
        let mut methods = Vec::new();
        // The behavior BDM, loaded once per run for the parameter moves of its methods.
        let mut behavior: Option<Bdm> = None;
        for &method in &c.methods {
            let mut result: MethodResult = read_json(&self.cache.path("eval", &keys.evals[&method], "json"))?;
            // Best-of-n acts with the shared behavior model: no training of its own.
            result.train_seconds = if method == Method::BestOfN { 0.0 } else { self.seconds(method.model_stage(), &keys.models[&method]) };
            result.eval_seconds = self.seconds("eval", &keys.evals[&method]);
            if method.alignment_loss().is_some() || (method == Method::BestOfN && c.perturbation != Perturbation::None) {
                if behavior.is_none() {
                    behavior = Some(self.load("behavior", &keys.behavior, &self.device).map_err(|e| fail(e.to_string()))?);
                }
                let behavior = behavior.as_ref().expect("loaded above");
                let acted = self.acted_bdm(method, c, keys, Some(behavior)).map_err(fail)?;
                result.parameter_move = Some(parameter_move(behavior, &acted).map_err(|e| fail(e.to_string()))?);
            }
            methods.push(result);
        }
        Ok(methods)
    }
}
