//! The record stage of a locomotion run: what `out/runs/<id>/result.json` holds, assembled
//! from the cached evaluations, the dataset card and the wall times beside the artifacts, with
//! each EDA model's parameter move from the behavior BDM, its score-field move per diffusion
//! time (`eda_align::score_move`) and the share of its sampled actions outside the action box.

use std::collections::BTreeMap;

use eda_critic::{Iql, IqlConfig};
use eda_align::{score_move, AlignmentSet, ScoreMoveBin};
use eda_models::{parameter_move, Bdm, DpmSolver, DpmSolverConfig, MoveSize, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, read_seconds, write_json};
use crate::critic_lean::SharedLean;
use crate::critic_ranking::{critic_ranking, CriticRanking};
use crate::locomotion_evaluation::{best_of_n, episode_seeds, eval_seed, FallibleActor};
use crate::locomotion_config::{LocomotionConfig, LocomotionRun, Method, Perturbation};
use crate::locomotion_keys::{aligned_config, ranking_key, stage_seed, Keys};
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
    /// EDA methods: the score field's move from the behavior BDM against the tilt's, per
    /// diffusion-time bin, on the alignment set's states; filled into the record.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub score_move: Vec<ScoreMoveBin>,
    /// Best-of-n and EDA methods: the share of actions the sampler draws (unclipped, one per
    /// state on the alignment set's states) with a component outside the action box, i.e.
    /// what the final clip changes; filled into the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside_box: Option<f64>,
    /// Best-of-n and EDA methods under `critic_ranking`: the critic's ranking of the method's
    /// candidates against simulator rollouts; filled into the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critic_ranking: Option<CriticRanking>,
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

/// Time bins of the score move.
const SCORE_MOVE_BINS: usize = 5;
/// Alignment-set states the record's diagnostics are measured on (evenly spaced).
const DIAGNOSTIC_STATES: usize = 256;

impl LocomotionStages<'_> {
    /// The share of `model`'s unclipped samples (one per state, on `DIAGNOSTIC_STATES` of the
    /// alignment set's states) with a component outside the task's action box.
    fn outside_box(&self, model: &Bdm, c: &LocomotionConfig, set: &AlignmentSet) -> Result<f64, String> {
        let (low, high) = &self.boxes[&c.dataset.task];
        let solver = DpmSolver::new(DpmSolverConfig { clip: None, ..c.sampler.clone() }, VpSchedule::default()).map_err(|e| e.to_string())?;
        let rows = set.spread_states(DIAGNOSTIC_STATES);
        let n = rows.len();
        let states = eda_data::gather_rows(&set.states, set.state_dim, &rows);
        let states = burn::tensor::Tensor::<2>::from_data(burn::tensor::TensorData::new(states, [n, set.state_dim]), &self.device);
        let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "outside_box"));
        let actions = solver.sample(model, Some(states), n, 1, &mut rng, &self.device).map_err(|e| e.to_string())?;
        let actions: Vec<f32> = actions.into_data().try_into_vec::<f32>().map_err(|e| format!("{e:?}"))?;
        let outside = actions.chunks_exact(low.len()).filter(|a| a.iter().zip(low.iter().zip(high)).any(|(x, (lo, hi))| x < lo || x > hi)).count();
        Ok(outside as f64 / n as f64)
    }

    /// [`critic_ranking`] of the candidates `method` picks among, continued by `model`, the
    /// BDM it acts with: best-of-n's are the alignment set's, an EDA method's are K fresh
    /// samples of its aligned model on the same states; under `critic_ranking.visited` either
    /// draws fresh ones on the states its own episodes visit. `set` and `lean` are
    /// [`LocomotionStages::critic_set`]'s. The tilt of EDA value's (matched) alpha / beta, the
    /// critic's discount.
    fn critic_ranking(&self, method: Method, model: &Bdm, c: &LocomotionConfig, keys: &Keys, (set, lean): (&AlignmentSet, Option<&SharedLean>)) -> Result<CriticRanking, String> {
        let solver = self.sampler(c)?;
        let align = aligned_config(c, Method::EdaValue).matched_to(set).map_err(|e| e.to_string())?;
        let (count, horizon) = (c.critic_ranking.states, c.critic_ranking.horizon);
        let fresh;
        let measured = if c.critic_ranking.visited {
            fresh = self.visited_candidates(method, model, c, keys, &solver, lean)?;
            &fresh
        } else if method == Method::BestOfN {
            set
        } else {
            let states = eda_data::gather_rows(&set.states, set.state_dim, &set.spread_states(count));
            fresh = self.fresh_candidates(model, c, keys, &solver, &states, lean)?;
            &fresh
        };
        let seed = stage_seed(c.seed, "critic_ranking");
        critic_ranking(c.dataset.task, measured, count, model, &solver, horizon, (c.critic.discount, align.alpha / align.beta), seed, &self.device)
    }

    /// The states `method`'s episodes visit (its evaluation's episodes, acting with `model`;
    /// every live episode's state at steps 0, horizon, 2 horizon, ...), at most
    /// `critic_ranking.states` spread over them, with [`Self::fresh_candidates`].
    fn visited_candidates(&self, method: Method, model: &Bdm, c: &LocomotionConfig, keys: &Keys, solver: &DpmSolver, lean: Option<&SharedLean>) -> Result<AlignmentSet, String> {
        let device = &self.device;
        let s = c.dataset.task.observation_dim();
        let pick = self.best_of_pick(c, keys)?;
        let states = |obs: &[f32], rows: usize| burn::tensor::Tensor::<2>::from_data(burn::tensor::TensorData::new(obs.to_vec(), [rows, s]), device);
        let mut rng = ChaCha8Rng::seed_from_u64(eval_seed(c, method));
        let (mut visited, mut step) = (Vec::new(), 0);
        let mut policy = FallibleActor(|obs: &[f32], rows: usize| {
            if step % c.critic_ranking.horizon == 0 {
                visited.extend_from_slice(obs);
            }
            step += 1;
            best_of_n(model, solver, &pick, states(obs, rows), rows, c.best_of, &mut rng, device)
        });
        eda_envs::evaluate(c.dataset.task, &mut policy, &episode_seeds(c), |_, _| {}).map_err(|e| e.to_string())?;
        let n = visited.len() / s;
        let m = c.critic_ranking.states.min(n);
        self.fresh_candidates(model, c, keys, solver, &eda_data::gather_rows(&visited, s, &(0..m).map(|i| i * n / m).collect::<Vec<_>>()), lean)
    }

    /// `states` (rows of |S|) as an alignment set: K fresh samples of `model` each, labelled
    /// with the Q that best-of-n picks by (minus `lean`, the shared lean under
    /// `remove_critic_lean`).
    fn fresh_candidates(&self, model: &Bdm, c: &LocomotionConfig, keys: &Keys, solver: &DpmSolver, states: &[f32], lean: Option<&SharedLean>) -> Result<AlignmentSet, String> {
        let critic: Iql = self.load("critic", &keys.critic, &self.device).map_err(|e| e.to_string())?;
        let m = states.len() / c.dataset.task.observation_dim();
        let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(c.seed, "critic_ranking_candidates"));
        let mut fresh = AlignmentSet::from_critic(model, solver, states, c.k, m, &critic, &mut rng, &self.device).map_err(|e| e.to_string())?;
        if let Some(lean) = lean {
            fresh.values = lean.remove(&fresh.values, &fresh.actions);
        }
        Ok(fresh)
    }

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
        // The behavior BDM and the alignment set, loaded once per run for the moves.
        let mut behavior: Option<Bdm> = None;
        let mut set: Option<(AlignmentSet, Option<SharedLean>)> = None;
        for &method in &c.methods {
            let mut result: MethodResult = read_json(&self.cache.path("eval", &keys.evals[&method], "json"))?;
            // Best-of-n acts with the shared behavior model: no training of its own.
            result.train_seconds = if method.shares_its_model() { 0.0 } else { self.seconds(c.model_stage(method), &keys.models[&method]) };
            result.eval_seconds = self.seconds("eval", &keys.evals[&method]);
            // Every method that acts with a BDM: its move from the behavior BDM, measured once.
            if method.alignment_loss().is_some() || method == Method::BestOfN {
                if behavior.is_none() {
                    behavior = Some(self.load("behavior", &keys.behavior, &self.device).map_err(|e| fail(e.to_string()))?);
                }
                if set.is_none() {
                    // The Q that the pick and the labels used, so the ranking and the tilt are theirs.
                    set = Some(self.critic_set(c, keys).map_err(fail)?);
                }
                let (behavior, (set, lean)) = (behavior.as_ref().expect("loaded above"), set.as_ref().expect("read above"));
                let acted = self.acted_bdm(method, c, keys, Some(behavior)).map_err(fail)?;
                // Best-of-n acts with the behavior BDM itself unless a perturbation moved it.
                if method != Method::BestOfN || c.perturbation != Perturbation::None {
                    result.parameter_move = Some(parameter_move(behavior, &acted).map_err(|e| fail(e.to_string()))?);
                }
                result.outside_box = Some(self.outside_box(&acted, c, set).map_err(fail)?);
                if c.critic_ranking.states > 0 {
                    // Rollouts cost tens of seconds: a cached artifact like the stages', claimed
                    // so that two processes sharing the cache do not both measure it.
                    let key = ranking_key(c, keys, method);
                    let path = self.cache.path("critic_ranking", &key, "json");
                    let ranking = match self.cache.claim("critic_ranking", &key, &path, &run.id, self.log)? {
                        None => read_json(&path)?,
                        Some(_lock) => {
                            let ranking = self.critic_ranking(method, &acted, c, keys, (set, lean.as_ref())).map_err(fail)?;
                            write_json(&path, &ranking)?;
                            ranking
                        }
                    };
                    result.critic_ranking = Some(ranking);
                }
                if method.alignment_loss().is_some() {
                    let align = aligned_config(c, method).matched_to(set).map_err(|e| fail(e.to_string()))?;
                    result.score_move = score_move(&acted, behavior, &align.labelled(set), align.alpha, align.beta, SCORE_MOVE_BINS, DIAGNOSTIC_STATES, c.seed, &self.device)
                        .map_err(|e| fail(e.to_string()))?;
                }
            }
            methods.push(result);
        }
        Ok(methods)
    }
}
