//! # eda-models
//!
//! The generative models of the EDA toolkit: the VP noise schedule (M2), the Bottleneck
//! Diffusion Model whose scalar energy's action-gradient is the score (M3, M4), the plain
//! noise-prediction network of the diffusion-BC baseline, the DPM-Solver sampler they share,
//! Gaussian and mixture behavior-cloning policies, and versioned checkpoints.
//!
//! It does not own datasets (eda-data), critics (eda-critic) or alignment (eda-align).
//! Model code is backend-free: tensors carry their device, chosen at run time with
//! [`device_from_name`].

mod action_box;
mod activation;
mod adam;
mod bdm;
pub mod benchmark;
pub mod checkpoint;
mod dense;
mod device;
mod dpm_solver;
mod dropout;
mod eps_net;
mod error;
mod gaussian_policy;
mod gmm;
mod inputs;
mod layer_norm;
mod mlp;
mod net_config;
mod noise_predictor;
mod noising;
mod param_ids;
mod policy_input;
mod pretrain;
mod schedule;
mod target_ema;
mod time_embedding;
mod training_state;
mod trunk;
mod twin_q;

pub use action_box::{clip_to_box, is_action_box, squash_to_box};
pub use adam::Adam;
pub use bdm::{Bdm, BdmConfig};
pub use dense::Dense;
pub use device::{device_from_name, device_names};
pub use dpm_solver::{DpmSolver, DpmSolverConfig, StepSpacing};
pub use eps_net::{EpsNet, EpsNetConfig};
pub use error::ModelError;
pub use gaussian_policy::{GaussianPolicy, GaussianPolicyConfig};
pub use gmm::{Gmm, GmmConfig, MixtureParams};
pub use mlp::Mlp;
pub use net_config::NetConfig;
pub use noise_predictor::NoisePredictor;
pub use param_ids::with_seeded_ids;
pub use noising::{standard_normal, NoisedBatch, T_MIN};
pub use pretrain::{pretrain, BehaviorData, BehaviorModel, LearningRateDecay, PretrainConfig};
pub use schedule::VpSchedule;
pub use target_ema::soft_update;
pub use twin_q::TwinQ;
pub use training_state::{load_training_state, save_training_state, TrainingCheckpoint, TrainingState};
