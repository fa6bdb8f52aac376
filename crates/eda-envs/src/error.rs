//! The errors of eda-envs.

use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong building, stepping or evaluating an environment.
#[derive(Debug, Error)]
pub enum EnvError {
    /// An unknown environment name.
    #[error("unknown environment `{name}`; known: hopper, halfcheetah, walker2d")]
    UnknownTask {
        /// The name given.
        name: String,
    },
    /// An action of the wrong length or with NaN/inf.
    #[error("{env}: invalid action: {why}")]
    Action {
        /// The environment.
        env: String,
        /// What is wrong with it.
        why: String,
    },
    /// A model file that is missing or that MuJoCo cannot load.
    #[error("{}: {why}", path.display())]
    Model {
        /// The file looked for.
        path: PathBuf,
        /// What went wrong, and how to fix it.
        why: String,
    },
    /// A config field with an unusable value.
    #[error("invalid config: field `{field}`: {why}")]
    Config {
        /// The offending field.
        field: String,
        /// What was expected.
        why: String,
    },
    /// A policy or evaluator input that does not fit.
    #[error("{what}")]
    Invalid {
        /// What is wrong, in words.
        what: String,
    },
}
