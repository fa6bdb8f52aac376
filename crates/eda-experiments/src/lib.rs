#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod artifact_cache;
pub mod config;
pub mod critic_job;
mod error;
pub mod figures;
pub mod report;
pub mod results_store;
#[cfg(feature = "mujoco")]
pub mod locomotion_config;
#[cfg(feature = "mujoco")]
pub mod locomotion_report;
#[cfg(feature = "mujoco")]
pub mod locomotion_runner;
#[cfg(feature = "mujoco")]
pub mod sac_job;
pub mod sweep;
pub mod toy_runner;

pub use artifact_cache::{stage_key, ArtifactCache};
pub use error::ExperimentError;
