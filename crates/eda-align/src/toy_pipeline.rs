//! The 2D bandit pipeline (TOY.md) as stages the experiment runner can cache one by one:
//! behavior data -> behavior pretraining -> alignment set -> alignment -> evaluation.
//! [`run_toy`] chains them without caching.

use burn::module::Module;
use burn::tensor::Device;
use eda_data::{Transitions, GridHistogram, Reweighting, ToyReference, ToySamples, ToyTask, EVALUATION_SIZE, REFERENCE_SIZE};
use eda_models::{pretrain, ModelError, TrainingCheckpoint, BehaviorData, Bdm, BdmConfig, DpmSolver, DpmSolverConfig, LearningRateDecay, NetConfig, PretrainConfig, StepSpacing, VpSchedule};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::aligner::{align, AlignConfig};
use crate::alignment_set::AlignmentSet;
use crate::AlignError;

/// Everything one toy run depends on. The defaults are the quickstart budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ToyConfig {
    /// The bandit task.
    pub task: ToyTask,
    /// A toy dataset file (Parquet `Transitions`, e.g. from `eda data toy`) to pretrain on
    /// instead of a fresh generator draw; `dataset_size` is then ignored.
    pub dataset: Option<std::path::PathBuf>,
    /// Behavior samples drawn for pretraining before `data_fraction` is applied.
    pub dataset_size: usize,
    /// The share of the dataset the behavior model is trained on, in (0, 1].
    pub data_fraction: f64,
    /// The BDM's sizes.
    pub net: NetConfig,
    /// Behavior pretraining.
    pub pretrain: PretrainConfig,
    /// Number of candidate groups (bandit "states") in the alignment set.
    pub alignment_groups: usize,
    /// Candidates per group.
    pub k: usize,
    /// Alignment (loss, alpha, beta, optimiser, budget).
    pub align: AlignConfig,
    /// The sampler used for every model sample.
    pub sampler: DpmSolverConfig,
    /// Model samples per TV (TOY.md: 100,000).
    pub eval_samples: usize,
    /// Size of the reference draw (TOY.md: 1,000,000).
    pub reference_size: usize,
    /// Base seed of every stage.
    pub seed: u64,
    /// Diagnostic: pretrain the behavior model on exact samples of this run's alignment target
    /// `mu exp(alpha e / beta)` instead of the data (`dataset_size` of them, by rejection from
    /// the generator). Its TV to the target is then what a BDM of this budget reaches when it is
    /// fitted to the target directly: the floor for an alignment that starts from the data.
    pub pretrain_on_target: bool,
}

/// The quickstart's toy BDM: far narrower than the reference toy net (256 wide, 3 blocks x 4),
/// which costs about 15 times more per step on a CPU.
pub fn toy_net() -> NetConfig {
    // `state_width` is unused without states; NetConfig's default keeps the cache keys (and so
    // the sample streams, which are seeded from them) of the committed toy results.
    NetConfig { action_width: 32, hidden: 64, blocks: 2, expansion: 2, dropout: 0.0, state_width: NetConfig::default().state_width, ..NetConfig::toy() }
}

/// Third order on log-SNR steps: the reference 15-step time-uniform solver is too coarse for the
/// sharp 2D modes (see eda-models' sampler tests).
pub fn toy_sampler() -> DpmSolverConfig {
    DpmSolverConfig { order: 3, steps: 20, spacing: StepSpacing::LogSnr, ..DpmSolverConfig::default() }
}

impl Default for ToyConfig {
    fn default() -> Self {
        Self {
            task: ToyTask::EightGaussians,
            dataset: None,
            dataset_size: 1_000_000,
            data_fraction: 1.0,
            net: toy_net(),
            pretrain: PretrainConfig { steps: 4000, batch_size: 512, learning_rate: 3e-3, decay: LearningRateDecay::Linear },
            alignment_groups: 100_000,
            k: 16,
            align: AlignConfig {
                alpha: 1.0,
                beta: 0.3,
                learning_rate: 1e-3,
                decay: LearningRateDecay::Linear,
                batch_states: 64,
                steps: 600,
                ..AlignConfig::default()
            },
            sampler: toy_sampler(),
            eval_samples: EVALUATION_SIZE,
            reference_size: REFERENCE_SIZE,
            seed: 0,
            pretrain_on_target: false,
        }
    }
}

impl ToyConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), AlignError> {
        let fail = |field: &str, why: String| Err(AlignError::Config { field: field.into(), why });
        if !(self.data_fraction > 0.0 && self.data_fraction <= 1.0) {
            return fail("data_fraction", format!("must be in (0, 1], got {}", self.data_fraction));
        }
        if self.training_rows() == 0 {
            return fail("dataset_size", "leaves no training rows after data_fraction".into());
        }
        if self.k < 2 {
            return fail("k", format!("must be at least 2, got {}", self.k));
        }
        for (field, value) in [("alignment_groups", self.alignment_groups), ("eval_samples", self.eval_samples), ("reference_size", self.reference_size)] {
            if value == 0 {
                return fail(field, "must be at least 1".into());
            }
        }
        if (self.net.action_dim, self.net.state_dim) != (2, 0) {
            return fail("net", "a toy net has action_dim 2 and state_dim 0".into());
        }
        if self.pretrain_on_target && self.dataset.is_some() {
            return fail("pretrain_on_target", "draws the target from the task's generator; it cannot be combined with `dataset`".into());
        }
        if self.align.matched_tilt != 0.0 {
            // TOY.md's target is mu exp(e / beta) for the configured beta; exact energies need no matching.
            return fail("align.matched_tilt", "is for critic labels; a toy's target is set by align.beta".into());
        }
        // Sub-configs name their own fields; prefix them with the section.
        let within = |section: &str, error: AlignError| match error {
            AlignError::Config { field, why } | AlignError::Model(ModelError::Config { field, why }) => {
                AlignError::Config { field: format!("{section}.{field}"), why }
            }
            other => other,
        };
        self.net.validate().map_err(|e| within("net", e.into()))?;
        self.pretrain.validate().map_err(|e| within("pretrain", e.into()))?;
        self.align.validate().map_err(|e| within("align", e))?;
        DpmSolver::new(self.sampler.clone(), VpSchedule::default()).map_err(|e| within("sampler", e.into()))?;
        Ok(())
    }

    /// The number of behavior samples the model is trained on.
    pub fn training_rows(&self) -> usize {
        (self.dataset_size as f64 * self.data_fraction).round() as usize
    }

    /// The reweighting that defines this run's target.
    pub fn reweighting(&self) -> Reweighting {
        Reweighting { alpha: self.align.alpha, beta: self.align.beta }
    }
}

/// Independent seeds per stage from one base seed: FNV-1a over the stage name with the seed
/// folded into the offset basis (not `fnv1a64`: every committed toy result depends on these).
pub fn stage_seed(seed: u64, stage: &str) -> u64 {
    stage.bytes().fold(seed ^ 0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// Stage 1: the behavior dataset, from `config.dataset` or a generator draw, cut to its first
/// `data_fraction`. A draw's order is random, so the first 1 % of one seed's draw sits inside
/// its first 10 %: the subsets are nested.
pub fn toy_dataset(config: &ToyConfig) -> Result<ToySamples, AlignError> {
    let mut samples = match &config.dataset {
        Some(path) => {
            let set = Transitions::read_parquet(path)?;
            let expected = format!("toy/{}", config.task);
            if set.meta().environment != expected || set.meta().action_dim != 2 {
                return Err(AlignError::Invalid {
                    what: format!("{}: the dataset is for `{}` with |A| = {}, the run is {expected} with |A| = 2", path.display(), set.meta().environment, set.meta().action_dim),
                });
            }
            ToySamples { points: set.actions().to_vec(), energies: set.rewards().to_vec() }
        }
        None if config.pretrain_on_target => config.reweighting().sample(config.task, config.dataset_size, &mut ChaCha8Rng::seed_from_u64(stage_seed(config.seed, "dataset"))),
        None => config.task.sample(config.dataset_size, &mut ChaCha8Rng::seed_from_u64(stage_seed(config.seed, "dataset"))),
    };
    let rows = ((samples.len() as f64 * config.data_fraction).round() as usize).max(1);
    samples.points.truncate(2 * rows);
    samples.energies.truncate(rows);
    Ok(samples)
}

/// Stage 2: behavior pretraining on the dataset (an autodiff `device`).
pub fn pretrain_toy_behavior(
    config: &ToyConfig,
    data: &ToySamples,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<Bdm, AlignError> {
    let model = Bdm::new(BdmConfig { net: config.net.clone(), schedule: VpSchedule::default() }, stage_seed(config.seed, "init"), device)?;
    let data = BehaviorData { actions: &data.points, states: &[], action_dim: 2, state_dim: 0 };
    Ok(pretrain(model, data, &config.pretrain, stage_seed(config.seed, "pretrain"), device, checkpoint, on_step)?)
}

/// Stage 3: the alignment set (K generator samples per group, labelled by their energies).
pub fn toy_alignment_set(config: &ToyConfig) -> Result<AlignmentSet, AlignError> {
    let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(config.seed, "alignment_set"));
    AlignmentSet::from_toy(config.task, config.alignment_groups, config.k, &mut rng)
}

/// Stage 4: alignment of a copy of the behavior model (an autodiff `device`).
pub fn align_toy(
    config: &ToyConfig,
    behavior: Bdm,
    set: &AlignmentSet,
    device: &Device,
    checkpoint: Option<&TrainingCheckpoint>,
    on_step: impl FnMut(usize, f64),
) -> Result<Bdm, AlignError> {
    align(behavior, set, &config.align, stage_seed(config.seed, "align"), device, checkpoint, on_step)
}

/// One model measured against one target (TOY.md's metrics).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToyMeasurement {
    /// TV between the model's samples and the target's reference histogram.
    pub tv: f64,
    /// TV between two independent draws of the target of the same size.
    pub noise_floor: f64,
    /// Mean nearest-neighbour energy of the model's samples.
    pub mean_energy: f64,
    /// The target's mean energy.
    pub target_mean_energy: f64,
}

/// Draws `config.eval_samples` points from a (non-autodiff) model with the configured sampler.
pub fn sample_toy_model(config: &ToyConfig, model: &Bdm, stream: &str, device: &Device) -> Result<Vec<f32>, AlignError> {
    let solver = DpmSolver::new(config.sampler.clone(), model.config().schedule)?;
    let mut rng = ChaCha8Rng::seed_from_u64(stage_seed(config.seed, stream));
    let mut points = Vec::with_capacity(2 * config.eval_samples);
    // Small chunks stay in cache: 1k rows cost ~25 % less per row than 20k on Flex.
    let chunk = 1024;
    let mut left = config.eval_samples;
    while left > 0 {
        let n = left.min(chunk);
        let x = solver.sample(model, None, n, 1, &mut rng, device)?;
        points.extend(x.into_data().try_into_vec::<f32>().map_err(|e| AlignError::Invalid { what: format!("samples: {e:?}") })?);
        left -= n;
    }
    Ok(points)
}

/// TOY.md's metrics of `points` against the behavior (`None`) or an aligned target.
pub fn measure(reference: &ToyReference, target: Option<Reweighting>, points: &[f32], seed: u64) -> ToyMeasurement {
    let n = points.len() / 2;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    ToyMeasurement {
        tv: GridHistogram::from_points(points).total_variation(&reference.histogram(target)),
        noise_floor: reference.noise_floor(target, n, &mut rng),
        mean_energy: reference.mean_energy_of(points),
        target_mean_energy: reference.mean_energy(target),
    }
}

/// The toy table's row for one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToyResult {
    /// The task.
    pub task: ToyTask,
    /// The alignment's beta.
    pub beta: f64,
    /// The behavior model against the data distribution.
    pub behavior_vs_data: ToyMeasurement,
    /// The behavior model against the aligned target.
    pub behavior_vs_target: ToyMeasurement,
    /// The aligned policy against the aligned target.
    pub aligned_vs_target: ToyMeasurement,
    /// The aligned policy's score-field move from the behavior model against the tilt's own,
    /// per diffusion-time bin ([`crate::score_move`]); empty where it was not measured.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub score_move: Vec<crate::ScoreMoveBin>,
}

impl ToyResult {
    /// Measures both models; `behavior_points` and `aligned_points` are their samples.
    pub fn measure(config: &ToyConfig, reference: &ToyReference, behavior_points: &[f32], aligned_points: &[f32]) -> Self {
        let target = Some(config.reweighting());
        let seed = stage_seed(config.seed, "noise_floor");
        let behavior_vs_target = measure(reference, target, behavior_points, seed);
        Self {
            task: config.task,
            beta: config.align.beta,
            behavior_vs_data: measure(reference, None, behavior_points, seed),
            aligned_vs_target: ToyMeasurement { mean_energy: reference.mean_energy_of(aligned_points), ..measure(reference, target, aligned_points, seed) },
            behavior_vs_target,
            score_move: Vec::new(),
        }
    }

    /// The share of the mean-energy gap between behavior model and target that alignment closed.
    pub fn gap_closed(&self) -> f64 {
        let behavior = self.behavior_vs_target.mean_energy;
        (self.aligned_vs_target.mean_energy - behavior) / (self.aligned_vs_target.target_mean_energy - behavior)
    }
}

/// The reference draw of a run's task (the same for every run of that task and seed).
pub fn toy_reference(config: &ToyConfig) -> Result<ToyReference, AlignError> {
    Ok(ToyReference::new(config.task, config.reference_size, stage_seed(config.seed, "reference"))?)
}

/// Samples of both models and the run's result, the output of [`run_toy`].
pub struct ToyOutcome {
    /// The metrics.
    pub result: ToyResult,
    /// The behavior model's samples, `[eval_samples, 2]`.
    pub behavior_points: Vec<f32>,
    /// The aligned policy's samples.
    pub aligned_points: Vec<f32>,
}

/// Runs every stage of one toy experiment on `device` (autodiff is added for training).
pub fn run_toy(config: &ToyConfig, device: &Device) -> Result<ToyOutcome, AlignError> {
    config.validate()?;
    let train_device = device.clone().autodiff();
    let data = toy_dataset(config)?;
    let behavior = pretrain_toy_behavior(config, &data, &train_device, None, |_, _| {})?;
    let set = toy_alignment_set(config)?;
    let aligned = align_toy(config, behavior.clone(), &set, &train_device, None, |_, _| {})?;
    let behavior_points = sample_toy_model(config, &behavior.valid(), "behavior_samples", device)?;
    let aligned_points = sample_toy_model(config, &aligned.valid(), "aligned_samples", device)?;
    let reference = toy_reference(config)?;
    let result = ToyResult::measure(config, &reference, &behavior_points, &aligned_points);
    Ok(ToyOutcome { result, behavior_points, aligned_points })
}
