//! Errors of the sizing field (the library returns them; the binary prints them with the case
//! file's line and key).

use thiserror::Error;

/// Why a sizing field cannot be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SizingError {
    /// A source's parameters are unusable (1-based source number).
    #[error("source {index}: {message}")]
    Source {
        /// 1-based position of the source.
        index: usize,
        /// What is wrong.
        message: String,
    },
    /// A global parameter is unusable.
    #[error("{0}")]
    Parameter(String),
    /// A surface source's surface or options are unusable.
    #[error("surface source: {0}")]
    Surface(String),
    /// A surface source names a face the model does not have (1-based).
    #[error("face {0} does not exist")]
    NoFace(usize),
}
