#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod aligner;
mod alignment_loss;
mod alignment_progress;
mod alignment_set;
mod alignment_set_file;
mod best_of_n;
pub mod benchmark;
mod error;
mod label_statistics;
mod qgpo;
mod score_move;
pub mod toy_pipeline;

pub use aligner::{align, align_with, score_anchor, AlignConfig, Aligner, CandidateBatch};
pub use alignment_loss::{dpo_loss, implicit_logits, ipo_loss, plackett_luce_loss, preference_loss, value_loss, LossKind};
pub use alignment_set::AlignmentSet;
pub use best_of_n::{sample_best_of_n, select_best};
pub use error::AlignError;
pub use label_statistics::LabelStatistics;
pub use qgpo::{cep_loss, train_energy, Guided, QgpoConfig};
pub use score_move::{score_move, ScoreMoveBin};
