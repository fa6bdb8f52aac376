//! The errors of eda-align.

use eda_data::DataError;
use eda_models::ModelError;
use thiserror::Error;

/// Everything that can go wrong while building an alignment set, aligning or evaluating.
#[derive(Debug, Error)]
pub enum AlignError {
    /// An impossible setting or malformed input.
    #[error("{what}")]
    Invalid {
        /// What is wrong.
        what: String,
    },
    /// A config field with an unusable value.
    #[error("invalid alignment config: field `{field}`: {why}")]
    Config {
        /// The field, dotted below its section.
        field: String,
        /// Why the value cannot be used.
        why: String,
    },
    /// From the models.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// From the critic.
    #[error(transparent)]
    Critic(#[from] eda_critic::CriticError),
    /// From the data.
    #[error(transparent)]
    Data(#[from] DataError),
}
