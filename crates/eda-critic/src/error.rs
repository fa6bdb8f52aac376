//! The errors of eda-critic.

use eda_data::DataError;
use eda_models::ModelError;
use thiserror::Error;

/// Everything that can go wrong while building, training or querying a critic.
#[derive(Debug, Error)]
pub enum CriticError {
    /// A config field with an unusable value.
    #[error("invalid critic config: field `{field}`: {why}")]
    Config {
        /// The offending field.
        field: String,
        /// What was expected.
        why: String,
    },
    /// Inputs that do not fit the critic (shapes, widths).
    #[error("{what}")]
    Invalid {
        /// What is wrong, in words.
        what: String,
    },
    /// From the models (non-finite losses, checkpoints).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// From the data.
    #[error(transparent)]
    Data(#[from] DataError),
}
