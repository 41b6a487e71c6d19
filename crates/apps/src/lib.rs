//! The `tcm` program's library: each study of the five papers end to end on
//! the nonlinear mill, and the figure / metrics / report plumbing they share.
#![deny(missing_docs)]

pub mod metrics;
pub mod plot;
pub mod report;

/// Errors of the `tcm` program.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AppError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Drawing a figure failed.
    #[error("figure {path}: {detail}")]
    Plot {
        /// The figure file.
        path: String,
        /// What went wrong.
        detail: String,
    },
    /// A metrics key was used both as a value and as a group.
    #[error("metrics key {key}: {detail}")]
    Metrics {
        /// The dotted key.
        key: String,
        /// The conflict.
        detail: String,
    },
    /// A numerical routine failed.
    #[error(transparent)]
    StateSpace(#[from] statespace::Error),
}

/// Shorthand result type of the program.
pub type Result<T> = core::result::Result<T, AppError>;

/// Wraps an I/O error with the path it concerns.
pub fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> AppError + '_ {
    move |source| AppError::Io {
        path: path.display().to_string(),
        source,
    }
}
