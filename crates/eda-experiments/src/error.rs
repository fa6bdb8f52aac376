//! The errors of the `eda` CLI, each with its exit code.

use std::path::PathBuf;

use thiserror::Error;

/// Everything that stops an experiment.
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// A config file that cannot be used (exit code 2).
    #[error("{}: {key}: {why}", file.display())]
    Config {
        /// The config file (or the command-line flag).
        file: PathBuf,
        /// The dotted key.
        key: String,
        /// Why its value cannot be used.
        why: String,
    },
    /// Reading or writing an artifact failed.
    #[error("{}: {why}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The failure.
        why: String,
    },
    /// A stage failed.
    #[error("{stage}: {why}")]
    Stage {
        /// The stage (and run).
        stage: String,
        /// The failure.
        why: String,
    },
}

impl ExperimentError {
    /// The process exit code: 2 for configuration errors, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            ExperimentError::Config { .. } => 2,
            _ => 1,
        }
    }

    /// An I/O failure at `path`.
    pub fn io(path: &std::path::Path, error: impl std::fmt::Display) -> Self {
        ExperimentError::Io { path: path.to_path_buf(), why: error.to_string() }
    }
}
