//! # eda-align
//!
//! Alignment of a diffusion behavior model: the alignment set (K candidates per state with
//! their values), EDA's value loss (M7) and the preference losses it is compared with (M8,
//! DPO, Plackett-Luce, IPO), the aligner that fine-tunes a copy of the behavior BDM against the
//! frozen original, best-of-N action selection, and the 2D bandit pipeline of TOY.md as stages.
//!
//! It does not own the models or sampler (eda-models), the toy tasks and metrics (eda-data) or
//! critics (eda-critic); the labels are whatever values the caller attaches to candidates.

mod aligner;
mod alignment_loss;
mod alignment_set;
mod alignment_set_file;
mod best_of_n;
pub mod benchmark;
mod error;
pub mod toy_pipeline;

pub use aligner::{align, AlignConfig, Aligner, CandidateBatch};
pub use alignment_loss::{dpo_loss, implicit_logits, ipo_loss, plackett_luce_loss, preference_loss, value_loss, LossKind};
pub use alignment_set::AlignmentSet;
pub use best_of_n::{sample_best_of_n, select_best};
pub use error::AlignError;
