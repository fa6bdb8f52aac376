//! The locomotion experiment file (issue 7): D4RL-style datasets x seeds x a sweep, each run
//! a typed [`LocomotionConfig`]. The defaults are the CPU budget; `configs/locomotion/paper/`
//! sets the published one.
//!
//! ```yaml
//! include: base.yaml
//! name: hopper-medium-cpu
//! datasets: [hopper-medium]        # <env>-<recipe>, generated from the SAC snapshots
//! seeds: [0, 1, 2]
//! locomotion:                      # LocomotionConfig fields
//!   snapshot_root: ../../../snapshots/sac   # relative to this file; holds <env>/
//! dataset_overrides:               # per dataset, merged over `locomotion`
//!   hopper-medium: {align: {beta: 0.2}}
//! sweep:                           # dotted LocomotionConfig fields, Cartesian product
//!   k: [2, 4, 8, 16, 32]
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use eda_align::{AlignConfig, LossKind, QgpoConfig};
use eda_critic::{AwrConfig, DiffusionQlConfig, IdqlSelection, IqlConfig};
use eda_envs::{LocomotionTask, Recipe};
use eda_models::{DpmSolverConfig, LearningRateDecay, NetConfig, PretrainConfig};
use serde::{Deserialize, Serialize};
use serde_yaml::Value;

use crate::config::{check_name, check_sweep, config_error, merge, read_merged, typed, typed_over_defaults};
use crate::critic_ranking::CriticRankingConfig;
use crate::sweep::{combinations, run_suffix, set_path};
use crate::ExperimentError;

/// A method of the locomotion table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Gaussian BC, acting with its mean.
    GaussianBc,
    /// GMM BC, acting with a sample.
    GmmBc,
    /// Diffusion BC (an eps-prediction net), one sample.
    DiffusionBc,
    /// IQL's AWR policy (deterministic).
    IqlAwr,
    /// Best-of-N by Q from the behavior BDM, no fine-tuning.
    BestOfN,
    /// IDQL: N candidates from diffusion BC (or the BDM), one drawn with the expectile
    /// weights of the IQL critic (`idql`).
    Idql,
    /// QGPO: an energy model fitted by contrastive energy prediction on the alignment set,
    /// guiding the behavior BDM's sampler (`qgpo`); one sample.
    Qgpo,
    /// Diffusion-QL's policy: a 5-step diffusion chain trained with its BC loss plus the IQL
    /// critic's Q through the chain (`diffusion_ql`), best-of-N by Q.
    DiffusionQl,
    /// EDA value alignment (M7), best-of-N by Q.
    EdaValue,
    /// EDA preference alignment (M8), best-of-N by Q.
    EdaPreference,
    /// DPO on the best/worst pair.
    EdaDpo,
    /// Plackett-Luce over the Q-ranking.
    EdaPlackettLuce,
    /// IPO on the best/worst pair.
    EdaIpo,
}

impl Method {
    /// Every method, in table order.
    pub const ALL: [Method; 13] = [
        Method::GaussianBc,
        Method::GmmBc,
        Method::DiffusionBc,
        Method::IqlAwr,
        Method::BestOfN,
        Method::Idql,
        Method::Qgpo,
        Method::DiffusionQl,
        Method::EdaValue,
        Method::EdaPreference,
        Method::EdaDpo,
        Method::EdaPlackettLuce,
        Method::EdaIpo,
    ];

    /// The alignment loss of an EDA method.
    pub fn alignment_loss(self) -> Option<LossKind> {
        match self {
            Method::EdaValue => Some(LossKind::Value),
            Method::EdaPreference => Some(LossKind::Preference),
            Method::EdaDpo => Some(LossKind::Dpo),
            Method::EdaPlackettLuce => Some(LossKind::PlackettLuce),
            Method::EdaIpo => Some(LossKind::Ipo),
            _ => None,
        }
    }

    /// The cache stage of the model this method acts with (best-of-n: the behavior BDM; IDQL:
    /// diffusion BC, unless [`LocomotionConfig::model_stage`] says the BDM).
    pub fn model_stage(self) -> &'static str {
        match self {
            Method::GaussianBc => "gaussian",
            Method::GmmBc => "gmm",
            Method::DiffusionBc | Method::Idql => "diffusion_bc",
            Method::IqlAwr => "awr",
            Method::BestOfN => "behavior",
            Method::Qgpo => "qgpo_energy",
            Method::DiffusionQl => "diffusion_ql",
            _ => "aligned",
        }
    }

    /// Whether the method acts with a model another method trains (no training of its own).
    pub fn shares_its_model(self) -> bool {
        matches!(self, Method::BestOfN | Method::Idql)
    }

    /// The name in configs and tables.
    pub fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(String::from)).expect("a unit variant")
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// A diagnostic move of the BDM's parameters before evaluation, to tell whether sampling
/// breaks under any small move or only under the alignment's. Written `none`,
/// `alignment-sizes` or `{random-signs: <size>}`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Perturbation {
    /// Evaluate the models as trained.
    #[default]
    None,
    /// Every parameter of the BDM that best-of-n and the EDA methods act with moved by this
    /// much, each in a random direction (Adam's first steps move each parameter by about its
    /// learning rate).
    RandomSigns(f64),
    /// The EDA methods act with the behavior BDM moved by their alignment's per-parameter
    /// sizes, each in a random direction: the alignment's magnitudes without its direction.
    AlignmentSizes,
}

/// What the EDA methods' fine-tuning of the behavior BDM is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Finetune {
    /// The method's alignment loss on the alignment set.
    #[default]
    Alignment,
    /// A control: the BDM's own denoising loss (M4) on the dataset, for the alignment's steps
    /// at its learning rate (a fresh Adam, constant rate, the pretraining's batch size): a
    /// gradient move of the alignment's size that should keep the behavior.
    BehaviorCloning,
}

const RANDOM_SIGNS: &str = "random-signs";

impl Serialize for Perturbation {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Perturbation::None => s.serialize_str("none"),
            Perturbation::AlignmentSizes => s.serialize_str("alignment-sizes"),
            Perturbation::RandomSigns(size) => {
                let mut map = s.serialize_map(Some(1))?;
                map.serialize_entry(RANDOM_SIGNS, size)?;
                map.end()
            }
        }
    }
}

// By hand: serde_yaml wants `!tag` syntax for an enum with data, a map reads better.
impl<'de> Deserialize<'de> for Perturbation {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let expected = "none, alignment-sizes or {random-signs: <size>}";
        match Value::deserialize(d)? {
            Value::String(name) if name == "none" => Ok(Perturbation::None),
            Value::String(name) if name == "alignment-sizes" => Ok(Perturbation::AlignmentSizes),
            Value::Mapping(map) if map.len() == 1 => match map.get(RANDOM_SIGNS).map(|v| v.as_f64()) {
                Some(Some(size)) => Ok(Perturbation::RandomSigns(size)),
                Some(None) => Err(serde::de::Error::custom("random-signs: expected a number")),
                None => Err(serde::de::Error::custom(format!("expected {expected}"))),
            },
            other => Err(serde::de::Error::custom(format!("expected {expected}, got {}", crate::sweep::value_text(&other)))),
        }
    }
}

/// Diagnostic (issue 25): best-of-N picks, among each state's N candidates, the one with the
/// largest `sign * a[dimension]` instead of the highest Q; the critic is not asked. It leans
/// every step's pick the same way along one action coordinate, as a critic with that
/// preference would (`critic_ranking.csv`'s `shift_t`), and nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BestOfLean {
    /// The action coordinate (0-based).
    pub dimension: usize,
    /// 1 picks the largest value, -1 the smallest.
    pub sign: f64,
}

/// Diagnostic: how best-of-N picks among a state's candidates without the critic, to tell a
/// critic's gain from what any pick toward the behavior's mode would give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CriticFreePick {
    /// The candidate the acting model finds likeliest: the highest energy `f(a, s, t_end)`,
    /// its log-density up to a per-state constant ((M3) and its optimum).
    Likelihood,
    /// The candidate nearest (Euclidean) the mean of its state's candidates.
    Central,
}

impl Default for BestOfLean {
    fn default() -> Self {
        Self { dimension: 0, sign: 1.0 }
    }
}

/// The behavior model IDQL draws its candidates from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IdqlModel {
    /// Diffusion BC's eps-prediction net (IDQL's own choice).
    #[default]
    DiffusionBc,
    /// The behavior BDM that EDA aligns.
    Behavior,
}

/// IDQL's policy extraction (Hansen-Estruch et al., 2023), on the run's IQL critic (whose
/// `critic.expectile` is the tau of the weights).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdqlConfig {
    /// Candidates per state: 64, as IDQL's offline launcher.
    pub candidates: usize,
    /// The model the candidates come from.
    pub model: IdqlModel,
    /// The expectile-weighted draw (IDQL's policy) or the argmax of Q.
    pub selection: IdqlSelection,
}

impl Default for IdqlConfig {
    fn default() -> Self {
        Self { candidates: 64, model: IdqlModel::DiffusionBc, selection: IdqlSelection::Draw }
    }
}

/// A generated dataset: `<env>-<recipe>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct DatasetName {
    /// The environment.
    pub task: LocomotionTask,
    /// The D4RL recipe.
    pub recipe: Recipe,
}

impl fmt::Display for DatasetName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-{}", self.task, self.recipe)
    }
}

impl FromStr for DatasetName {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        let (task, recipe) = LocomotionTask::ALL
            .into_iter()
            .find_map(|t| name.strip_prefix(&format!("{t}-")).map(|r| (t, r)))
            .ok_or_else(|| format!("`{name}` is not <env>-<recipe> with env hopper, halfcheetah or walker2d"))?;
        let recipe = recipe.parse().map_err(|e: eda_envs::EnvError| e.to_string())?;
        Ok(Self { task, recipe })
    }
}

impl Serialize for DatasetName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for DatasetName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?.parse().map_err(serde::de::Error::custom)
    }
}

/// Everything one locomotion run depends on. The defaults are the CPU budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocomotionConfig {
    /// The dataset (set from the experiment's `datasets` list).
    pub dataset: DatasetName,
    /// The folder holding one SAC run folder per environment (`<root>/<env>/snapshots/...`);
    /// a relative path in an experiment file is relative to the file that holds it (an
    /// included file's to the included file), the default to the working directory.
    pub snapshot_root: PathBuf,
    /// Transitions generated (medium-replay: as the recipe gives).
    pub dataset_size: usize,
    /// Seed of the dataset rollouts (the same data for every training seed, as with D4RL).
    pub dataset_seed: u64,
    /// Share of the dataset's states that get K candidates and Q labels for alignment.
    pub alignment_fraction: f64,
    /// Trunk sizes of the BDM and of diffusion BC (|S|, |A| are set from the task).
    pub net: NetConfig,
    /// Pretraining budget of every behavior model (BDM, diffusion BC, Gaussian, GMM).
    pub pretrain: PretrainConfig,
    /// Hidden widths of the Gaussian and GMM policies, the AWR policy and the critics.
    pub hidden: Vec<usize>,
    /// The IQL critic's Q networks with a LayerNorm after every hidden layer
    /// (`IqlNetConfig::layer_norm`; default: off, as in IQL's reference code).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub critic_layer_norm: bool,
    /// GMM components.
    pub gmm_components: usize,
    /// IQL (its `reward_scale` is set from the dataset: 1000 / (max - min episode return)).
    pub critic: IqlConfig,
    /// IQL's AWR policy.
    pub awr: AwrConfig,
    /// AWR's policy is fitted on the alignment set's states only (the same seeded
    /// `alignment_fraction` of the rows, with their dataset actions), as in the paper's
    /// data-efficiency comparison (Fig. 5a); the critic still sees every transition.
    pub awr_on_labelled_states: bool,
    /// Candidates per state in the alignment set.
    pub k: usize,
    /// Alignment (alpha, beta, optimiser, budget; `loss` is set per method).
    pub align: AlignConfig,
    /// The sampler of every diffusion policy (`clip` is set to the task's action box).
    pub sampler: DpmSolverConfig,
    /// Evaluation episodes per model.
    pub episodes: usize,
    /// Evaluate on the validation episodes instead of the reported ones: other reset seeds,
    /// apart from every run's reported episodes, for choosing a setting (a tilt per row, say)
    /// without the episodes it is then reported on (default: off).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub validation_episodes: bool,
    /// Diagnostic: the evaluation's sampler-noise stream. 0 (the default, the reported
    /// evaluation) draws each method's samples from its own seed; n > 0 from another
    /// independent stream per n, on the same episodes and models, so a sweep over it measures
    /// how far a score moves with the sampler's draw alone.
    #[serde(skip_serializing_if = "is_zero")]
    pub eval_noise: u64,
    /// N of best-of-N by Q at evaluation (best-of-n and EDA methods).
    pub best_of: usize,
    /// Diagnostic: best-of-N picks by one action coordinate instead of Q (default: off). With
    /// `remove_critic_lean` the EDA methods' labels stay lean-free; only the pick changes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_of_lean: Option<BestOfLean>,
    /// Diagnostic: best-of-N picks without the critic, as the variant says, instead of by Q
    /// (default: off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_of_without_critic: Option<CriticFreePick>,
    /// The critic's Q, where best-of-N and the EDA methods use it (the pick among candidates,
    /// the alignment's labels), minus `w . a`: its lean shared by every state, fitted offline
    /// on the alignment set (`critic_lean.rs`; default: off).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub remove_critic_lean: bool,
    /// IDQL's candidates and selection.
    pub idql: IdqlConfig,
    /// QGPO's energy model (its net is the BDM's shape) and guidance scale.
    pub qgpo: QgpoConfig,
    /// Diffusion-QL's chain, Q weight and budget (its net is diffusion BC's shape).
    pub diffusion_ql: DiffusionQlConfig,
    /// The methods to train and evaluate.
    pub methods: Vec<Method>,
    /// A diagnostic move of the BDM's parameters before evaluation (default: none).
    pub perturbation: Perturbation,
    /// Diagnostic: the alignment set's Q labels shuffled among each state's K candidates
    /// before alignment, so that the loss keeps its form and its targets' sharpness but
    /// carries no information from the critic.
    pub shuffled_labels: bool,
    /// Diagnostic: what the EDA methods' fine-tuning is (default: their alignment).
    pub finetune: Finetune,
    /// Diagnostic: the records of best-of-n and the EDA methods measure the critic's ranking
    /// of their candidates (best-of-n's: the alignment set's; an EDA method's: fresh samples of
    /// its aligned model on the same states) against simulator rollouts (off by default; no
    /// stage key depends on it).
    pub critic_ranking: CriticRankingConfig,
    /// Training seed.
    pub seed: u64,
}

impl Default for LocomotionConfig {
    fn default() -> Self {
        Self {
            dataset: DatasetName { task: LocomotionTask::Hopper, recipe: Recipe::Medium },
            snapshot_root: PathBuf::from("snapshots/sac"),
            dataset_size: 100_000,
            dataset_seed: 0,
            alignment_fraction: 0.1,
            // A quarter of the reference width, two blocks: about 11x cheaper per row.
            net: NetConfig { action_width: 64, state_width: 32, hidden: 128, blocks: 2, expansion: 2, ..NetConfig::default() },
            pretrain: PretrainConfig { steps: 5000, batch_size: 256, learning_rate: 1e-3, decay: LearningRateDecay::Linear },
            hidden: vec![256, 256],
            gmm_components: 5,
            critic: IqlConfig { steps: 20_000, ..IqlConfig::default() },
            awr: AwrConfig { steps: 10_000, ..AwrConfig::default() },
            awr_on_labelled_states: false,
            k: 16,
            align: AlignConfig { alpha: 3.0, beta: 1.0, learning_rate: 1e-4, batch_states: 64, steps: 1500, ..AlignConfig::default() },
            sampler: DpmSolverConfig::default(),
            episodes: 10,
            validation_episodes: false,
            eval_noise: 0,
            best_of: 4,
            best_of_lean: None,
            best_of_without_critic: None,
            remove_critic_lean: false,
            critic_layer_norm: false,
            idql: IdqlConfig::default(),
            qgpo: QgpoConfig::default(),
            // The behavior models' 5000 steps x 256.
            diffusion_ql: DiffusionQlConfig { steps: 5000, ..DiffusionQlConfig::default() },
            methods: Method::ALL.to_vec(),
            perturbation: Perturbation::None,
            shuffled_labels: false,
            finetune: Finetune::Alignment,
            critic_ranking: CriticRankingConfig::default(),
            seed: 0,
        }
    }
}

impl LocomotionConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let fail = |field: &str, why: String| Err((field.to_string(), why));
        if !(self.alignment_fraction > 0.0 && self.alignment_fraction <= 1.0) {
            return fail("alignment_fraction", format!("must be in (0, 1], got {}", self.alignment_fraction));
        }
        if self.dataset_size == 0 {
            return fail("dataset_size", "must be at least 1".into());
        }
        if self.k < 2 {
            return fail("k", "must be at least 2".into());
        }
        for (field, value) in [("episodes", self.episodes), ("best_of", self.best_of), ("gmm_components", self.gmm_components), ("idql.candidates", self.idql.candidates)] {
            if value == 0 {
                return fail(field, "must be at least 1".into());
            }
        }
        if self.critic_ranking.states > 0 && !(1..=eda_envs::EPISODE_LIMIT).contains(&self.critic_ranking.horizon) {
            return fail("critic_ranking.horizon", format!("must be in 1..={}, got {}", eda_envs::EPISODE_LIMIT, self.critic_ranking.horizon));
        }
        if let Some(lean) = self.best_of_lean {
            if lean.dimension >= self.dataset.task.action_dim() {
                return fail("best_of_lean.dimension", format!("{} has {} action coordinates (0-based), got {}", self.dataset.task, self.dataset.task.action_dim(), lean.dimension));
            }
            if lean.sign != 1.0 && lean.sign != -1.0 {
                return fail("best_of_lean.sign", format!("must be 1 or -1, got {}", lean.sign));
            }
            if self.best_of < 2 {
                return fail("best_of_lean", "picks among best_of candidates: set best_of to at least 2".into());
            }
        }
        if self.best_of_without_critic.is_some() {
            if self.best_of_lean.is_some() {
                return fail("best_of_without_critic", "best_of_lean also replaces the critic's pick: set one of them".into());
            }
            if self.best_of < 2 {
                return fail("best_of_without_critic", "picks among best_of candidates: set best_of to at least 2".into());
            }
        }
        if self.remove_critic_lean && self.shuffled_labels {
            return fail("remove_critic_lean", "shuffled_labels carry no information from the critic, so there is no lean to remove: set one of them".into());
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return fail("hidden", "needs at least one layer, each at least 1 wide".into());
        }
        if self.methods.is_empty() {
            return fail("methods", "empty list: name at least one method".into());
        }
        let unmoved = |m: &&Method| match self.perturbation {
            Perturbation::None => false,
            Perturbation::RandomSigns(_) => m.alignment_loss().is_none() && **m != Method::BestOfN,
            Perturbation::AlignmentSizes => m.alignment_loss().is_none(),
        };
        if let Some(m) = self.methods.iter().find(unmoved) {
            return fail("perturbation", format!("moves the BDM of {}; method {m} acts with another model (narrow `methods`)", if self.perturbation == Perturbation::AlignmentSizes { "the EDA methods" } else { "best-of-n and the EDA methods" }));
        }
        if self.finetune == Finetune::BehaviorCloning && self.methods.iter().filter(|m| m.alignment_loss().is_some()).count() > 1 {
            return fail("finetune", "behavior-cloning gives every EDA method the same model; name one of them in `methods`".into());
        }
        if let Perturbation::RandomSigns(size) = self.perturbation
            && !(size.is_finite() && size > 0.0)
        {
            return fail("perturbation.random-signs", format!("must be a positive number, got {size}"));
        }
        let within = |section: &str, field: String, why: String| Err((format!("{section}.{field}"), why));
        if let Err(eda_models::ModelError::Config { field, why }) = self.task_net().validate() {
            return within("net", field, why);
        }
        if let Err(eda_models::ModelError::Config { field, why }) = self.pretrain.validate() {
            return within("pretrain", field, why);
        }
        if let Err(eda_critic::CriticError::Config { field, why }) = self.critic.validate() {
            return within("critic", field, why);
        }
        if let Err(eda_critic::CriticError::Config { field, why }) = self.awr.validate() {
            return within("awr", field, why);
        }
        if let Err(eda_align::AlignError::Config { field, why }) = self.align.validate() {
            return within("align", field, why);
        }
        if let Err(eda_align::AlignError::Config { field, why }) = self.qgpo.validate() {
            return within("qgpo", field, why);
        }
        if let Err(eda_critic::CriticError::Config { field, why }) = self.diffusion_ql.validate() {
            return within("diffusion_ql", field, why);
        }
        if let Err(e) = eda_models::DpmSolver::new(self.sampler.clone(), eda_models::VpSchedule::default()) {
            return fail("sampler", e.to_string());
        }
        Ok(())
    }

    /// The cache stage of the model `method` acts with.
    pub fn model_stage(&self, method: Method) -> &'static str {
        match (method, self.idql.model) {
            (Method::Idql, IdqlModel::Behavior) => "behavior",
            (m, _) => m.model_stage(),
        }
    }

    /// The diffusion nets' sizes for this task.
    pub fn task_net(&self) -> NetConfig {
        NetConfig { state_dim: self.dataset.task.observation_dim(), action_dim: self.dataset.task.action_dim(), ..self.net.clone() }
    }

    /// The SAC run folder of this run's environment.
    pub fn snapshot_run(&self) -> PathBuf {
        self.snapshot_root.join(self.dataset.task.name())
    }
}

/// A locomotion experiment as written (after includes are merged).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocomotionExperiment {
    /// `runs/<name>` holds its cache, `results/<name>` its report.
    pub name: String,
    /// The datasets, `<env>-<recipe>`.
    pub datasets: Vec<DatasetName>,
    /// Training seeds.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Overrides of the run defaults (a partial [`LocomotionConfig`]).
    pub locomotion: Value,
    /// Further overrides for single datasets (e.g. EDA's beta per task), merged over
    /// `locomotion`; datasets not in `datasets` are ignored, so a file can narrow the list.
    #[serde(default)]
    pub dataset_overrides: BTreeMap<DatasetName, Value>,
    /// Lists of values for dotted `LocomotionConfig` fields.
    #[serde(default)]
    pub sweep: BTreeMap<String, Vec<Value>>,
    /// Draw curves of the scores over this swept field.
    #[serde(default)]
    pub ablation: Option<String>,
}

fn default_seeds() -> Vec<u64> {
    vec![0, 1, 2]
}

/// The reported evaluation's noise stream is left out of the records, as before it existed.
fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// One run of a locomotion experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocomotionRun {
    /// Dataset, seed and swept values.
    pub id: String,
    /// Everything it depends on.
    pub config: LocomotionConfig,
    /// The swept fields and this run's values.
    pub swept: BTreeMap<String, Value>,
}

/// Whether `path` (with its includes) is a locomotion experiment (it has a `locomotion` key).
pub fn is_locomotion(path: &Path) -> Result<bool, ExperimentError> {
    Ok(matches!(read_merged(path, 0)?, Value::Mapping(map) if map.contains_key("locomotion")))
}

impl LocomotionExperiment {
    /// Loads `path` and expands it into its runs (`seeds` replaces the file's list when given),
    /// every run type-checked and validated.
    pub fn load(path: &Path, seeds: Option<&[u64]>) -> Result<(Self, Vec<LocomotionRun>), ExperimentError> {
        let experiment: Self = typed(path, "", read_merged(path, 0)?)?;
        check_name(path, &experiment.name)?;
        if experiment.datasets.is_empty() {
            return Err(config_error(path, "datasets", "empty list: name at least one dataset"));
        }
        let seeds = seeds.unwrap_or(&experiment.seeds);
        if seeds.is_empty() {
            return Err(config_error(path, "seeds", "empty list: give at least one seed"));
        }
        if !matches!(experiment.locomotion, Value::Mapping(_)) {
            return Err(config_error(path, "locomotion", "expected a mapping of LocomotionConfig fields"));
        }
        check_sweep(path, &experiment.sweep, "dataset", "ablation", experiment.ablation.as_ref())?;
        // Every override is type-checked on its own (used or not), so that an unknown or
        // mistyped field is named where it was written.
        for (dataset, over) in &experiment.dataset_overrides {
            let key = format!("dataset_overrides.{dataset}");
            if !matches!(over, Value::Mapping(_)) {
                return Err(config_error(path, key, "expected a mapping of LocomotionConfig fields"));
            }
            typed_over_defaults::<LocomotionConfig>(path, &key, over.clone())?;
        }
        let mut runs = Vec::new();
        for dataset in &experiment.datasets {
            let over = experiment.dataset_overrides.get(dataset);
            for &seed in seeds {
                for combo in combinations(&experiment.sweep) {
                    let mut section = experiment.locomotion.clone();
                    if let Some(over) = over {
                        merge(&mut section, over.clone());
                    }
                    for (key, value) in &combo {
                        set_path(&mut section, key, value.clone()).map_err(|why| config_error(path, format!("sweep.{key}"), why))?;
                    }
                    set_path(&mut section, "dataset", Value::String(dataset.to_string())).expect("a mapping");
                    set_path(&mut section, "seed", Value::Number(seed.into())).expect("a mapping");
                    for dim in ["action_dim", "state_dim"] {
                        if section.get("net").and_then(|net| net.get(dim)).is_some() {
                            let key = origin(&format!("net.{dim}"), &combo, dataset, over);
                            return Err(config_error(path, key, "is set from the dataset's environment; leave it out"));
                        }
                    }
                    let config: LocomotionConfig = typed_over_defaults(path, "locomotion", section)?;
                    // The record shows the sizes the nets are built with.
                    let config = LocomotionConfig { net: config.task_net(), ..config };
                    config.validate().map_err(|(field, why)| config_error(path, origin(&field, &combo, dataset, over), why))?;
                    let id = format!("{dataset}-seed{seed}{}", run_suffix(&combo));
                    runs.push(LocomotionRun { id, config, swept: combo });
                }
            }
        }
        Ok((experiment, runs))
    }
}

/// The key a run's field was written under, for its error message: the sweep when a swept
/// field is (or lies within) it, else the dataset's override when that sets it, else the
/// `locomotion` section.
fn origin(field: &str, combo: &BTreeMap<String, Value>, dataset: &DatasetName, over: Option<&Value>) -> String {
    let within = |outer: &str, inner: &str| outer == inner || outer.starts_with(&format!("{inner}."));
    if let Some(key) = combo.keys().find(|k| within(field, k) || within(k, field)) {
        return format!("sweep.{key}");
    }
    let mut node = over;
    for part in field.split('.') {
        node = node.and_then(|n| n.get(part));
    }
    if node.is_some() {
        format!("dataset_overrides.{dataset}.{field}")
    } else {
        format!("locomotion.{field}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each perturbation reads back as written, from YAML (configs) and JSON (run records),
    /// and a wrong one says what is expected.
    #[test]
    fn a_perturbation_reads_back_as_written() {
        for (yaml, expected) in [("none", Perturbation::None), ("alignment-sizes", Perturbation::AlignmentSizes), ("{random-signs: 0.003}", Perturbation::RandomSigns(0.003))] {
            let read: Perturbation = serde_yaml::from_str(yaml).unwrap();
            assert_eq!(read, expected, "{yaml}");
            let json = serde_json::to_string(&read).unwrap();
            assert_eq!(serde_json::from_str::<Perturbation>(&json).unwrap(), expected, "{json}");
        }
        for bad in ["sideways", "{random-signs: big}", "{random-sign: 0.1}", "{random-signs: 0.1, alignment-sizes: 1}"] {
            let why = serde_yaml::from_str::<Perturbation>(bad).unwrap_err().to_string();
            assert!(why.contains("random-signs"), "{bad}: {why}");
        }
    }
}
