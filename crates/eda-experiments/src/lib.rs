//! # eda-experiments
//!
//! The `eda` command line: YAML experiment files with includes and sweeps, the toy stage
//! pipeline with its content-addressed artifact cache, the results store (Parquet metrics,
//! summary CSV, Markdown tables), the plotters figures, and the IQL critic job.
//!
//! It owns no algorithm: models, data, alignment and metrics come from the other crates.
//! Nothing depends on it.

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
