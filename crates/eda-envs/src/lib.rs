//! # eda-envs
//!
//! MuJoCo locomotion for offline RL: Hopper-v5, HalfCheetah-v5 and Walker2d-v5 with exactly
//! Gymnasium's semantics (model files, frame skip, observation, reward terms, health checks,
//! reset noise, the 1000-step time limit as truncation), a vectorised evaluator that batches
//! every live episode into one policy call, and D4RL normalised scores; the data collector:
//! SAC trained online with policy snapshots and exact resume, and the D4RL dataset recipes
//! (random, medium, expert, medium-replay, medium-expert) rolled out from those snapshots.
//!
//! The task constants and scores build everywhere; the simulation needs the `mujoco` feature
//! and the libmujoco that `scripts/setup.sh` installs (from the PyPI wheel `mujoco==3.17.0`).
//!
//! ## The crate's README (with `mujoco`, its example runs as a doc test)
#![cfg_attr(feature = "mujoco", doc = include_str!("../README.md"))]

#![warn(missing_docs)]

#[cfg(feature = "mujoco")]
mod candidate_returns;
mod d4rl_score;
#[cfg(feature = "mujoco")]
mod dataset_recipes;
mod error;
mod locomotion_task;
#[cfg(feature = "mujoco")]
mod locomotion_env;
#[cfg(feature = "mujoco")]
mod model_files;
#[cfg(feature = "mujoco")]
mod replay_buffer;
#[cfg(feature = "mujoco")]
mod sac_agent;
#[cfg(feature = "mujoco")]
mod sac_training;
#[cfg(feature = "mujoco")]
mod vector_evaluator;

#[cfg(feature = "mujoco")]
pub use candidate_returns::candidate_returns;
pub use d4rl_score::{normalized_score, ReferenceReturns};
pub use error::EnvError;
pub use locomotion_task::{HealthyRanges, LocomotionTask, ResetNoise, EPISODE_LIMIT};
#[cfg(feature = "mujoco")]
pub use locomotion_env::{LocomotionEnv, RewardTerms, Step};
#[cfg(feature = "mujoco")]
pub use model_files::{assets_dir, model_path};
#[cfg(feature = "mujoco")]
pub use vector_evaluator::{evaluate, BatchPolicy, EpisodeOutcome, Evaluation};
#[cfg(feature = "mujoco")]
pub use replay_buffer::ReplayBuffer;
#[cfg(feature = "mujoco")]
pub use sac_agent::{timing as sac_timing, PolicySample, SacAgent, SacLosses, SacNetConfig, SacPolicy};
#[cfg(feature = "mujoco")]
pub use sac_training::{evaluate_policy, read_run_config, read_snapshots, train_sac, SacConfig, Snapshot};
#[cfg(feature = "mujoco")]
pub use dataset_recipes::{generate, medium_snapshot, publish_snapshots, recipe_snapshots, DatasetCard, Recipe};
