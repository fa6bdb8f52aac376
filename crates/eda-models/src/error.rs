//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong when building, running or loading a model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A configuration value is unusable.
    #[error("invalid model config: field `{field}`: {why}")]
    Config {
        /// The offending field.
        field: String,
        /// What was expected.
        why: String,
    },
    /// An input tensor has the wrong shape.
    #[error("shape mismatch in `{what}`: expected {expected}, got {got:?}")]
    Shape {
        /// Which input.
        what: String,
        /// The expected shape, in words.
        expected: String,
        /// The shape that was passed.
        got: Vec<usize>,
    },
    /// A checkpoint cannot be read or does not fit the model.
    #[error("checkpoint {path}: {why}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// A device name is unknown or its backend was not compiled in.
    #[error("device `{name}`: {why}")]
    Device {
        /// The requested device name.
        name: String,
        /// Why it cannot be used.
        why: String,
    },
    /// A training loop stopped on request, its state saved.
    #[error("stopped on request after step {step}; the state is saved in {path}, and a rerun continues from it")]
    Stopped {
        /// The steps done.
        step: usize,
        /// The saved state.
        path: PathBuf,
    },
    /// A loss or output became NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where the value appeared.
        what: String,
    },
    /// An I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
