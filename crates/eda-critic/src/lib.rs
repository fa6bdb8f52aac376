//! # eda-critic
//!
//! Implicit Q-learning critics for offline RL (METHOD.md, M5 and M6): twin Q networks, a value
//! network fitted by expectile regression against the target Q, target networks that follow
//! the online ones by an exponential moving average, optionally CQL's conservative penalty in
//! the Q step ([`ConservativePenalty`]), and the [`Critic`] trait the alignment set and
//! best-of-N selection use. Also the IQL policy-extraction baseline, advantage-weighted
//! regression (AWR) of a deterministic policy, and IDQL's: N diffusion candidates resampled
//! with the expectile weights the critic implies; and Diffusion-QL's: a 5-step diffusion
//! policy trained with its denoising loss plus the critic's Q through the chain.
//!
//! Training is a plain loop over minibatches of a [`eda_data::Transitions`] set, resumable
//! from an in-stage checkpoint with the same trajectory as an uninterrupted run.
//!
//! ## The crate's README (its example runs as a doc test)
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod awr;
pub mod benchmark;
mod critic;
mod deterministic_policy;
mod diffusion_ql;
mod error;
mod host_critic;
mod idql;
mod iql;
mod iql_loss;
mod iql_training;
mod transition_batch;

pub use awr::{advantage_weights, awr_loss, train_awr, AwrConfig};
pub use critic::Critic;
pub use deterministic_policy::{DeterministicPolicy, DeterministicPolicyConfig};
pub use diffusion_ql::{diffusion_ql_loss, diffusion_ql_loss_and_gradients, train_diffusion_ql, DiffusionQlConfig};
pub use error::CriticError;
pub use host_critic::HostCritic;
pub use idql::{draw_weighted, expectile_weights, idql_actions, IdqlSelection};
pub use iql::{Iql, IqlNetConfig};
pub use iql_loss::{conservative_penalty, expectile_loss, td_loss};
pub use iql_training::{train_iql, ConservativePenalty, IqlConfig, IqlLosses};
pub use eda_models::{soft_update, TwinQ};
