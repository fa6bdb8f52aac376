//! The errors of eda-data.

use thiserror::Error;

/// Everything that can go wrong when making, loading or measuring data.
#[derive(Debug, Error)]
pub enum DataError {
    /// A toy task name that is not one of the six.
    #[error("unknown toy task `{name}` (known: {known})")]
    UnknownTask { name: String, known: String },
    /// Data that cannot be used: `origin` is the file or importer, `column` the field.
    #[error("{origin}: {column}: {why}")]
    Malformed { origin: String, column: String, why: String },
    /// Reading or writing a file failed.
    #[error("{}: {why}", path.display())]
    Io { path: std::path::PathBuf, why: String },
    /// An impossible argument or value.
    #[error("{what}")]
    Invalid { what: String },
}
