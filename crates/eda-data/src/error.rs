//! The errors of eda-data.

use thiserror::Error;

/// Everything that can go wrong when making, loading or measuring data.
#[derive(Debug, Error)]
pub enum DataError {
    /// A toy task name that is not one of the six.
    #[error("unknown toy task `{name}` (known: {known})")]
    UnknownTask {
        /// The name given.
        name: String,
        /// The known names.
        known: String,
    },
    /// Data that cannot be used: `origin` is the file or importer, `column` the field.
    #[error("{origin}: {column}: {why}")]
    Malformed {
        /// The file or importer.
        origin: String,
        /// The column or field.
        column: String,
        /// What is wrong with it.
        why: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {why}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The failure.
        why: String,
    },
    /// An impossible argument or value.
    #[error("{what}")]
    Invalid {
        /// What is wrong.
        what: String,
    },
}
