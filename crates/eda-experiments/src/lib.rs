#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod artifact_cache;
mod artifact_lock;
pub mod committed_records;
pub mod config;
pub mod critic_job;
pub mod critic_lean;
#[cfg(feature = "mujoco")]
pub mod critic_ranking;
mod error;
pub mod figures;
pub mod heap_retention;
pub mod report;
pub mod results_store;
pub mod run_scope;
#[cfg(feature = "mujoco")]
pub mod locomotion_config;
#[cfg(feature = "mujoco")]
pub mod locomotion_report;
#[cfg(feature = "mujoco")]
mod locomotion_evaluation;
#[cfg(feature = "mujoco")]
mod locomotion_keys;
#[cfg(feature = "mujoco")]
mod locomotion_plan;
#[cfg(feature = "mujoco")]
mod locomotion_record;
#[cfg(feature = "mujoco")]
pub mod locomotion_runner;
#[cfg(feature = "mujoco")]
mod locomotion_training;
#[cfg(feature = "mujoco")]
pub mod sac_job;
#[cfg(feature = "mujoco")]
pub mod stage_benchmark;
pub mod progress_log;
pub mod slurm;
pub mod sweep;
pub mod termination;
pub mod torch_comparison;
pub mod toy_image;
pub mod toy_runner;
pub mod training_stage;
mod worker_pool;

pub use artifact_cache::{stage_key, ArtifactCache};
pub use error::ExperimentError;
pub use progress_log::Log;
pub use training_stage::Curve;
