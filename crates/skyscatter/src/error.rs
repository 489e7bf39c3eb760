//! The user-facing error type: bad input names the field, the value and the valid range.

use thiserror::Error as ThisError;

#[derive(Debug, ThisError)]
pub enum Error {
    /// A scene field, flag or ray value outside its domain.
    #[error("invalid {field} = {value}: expected {expected}")]
    Invalid { field: String, value: String, expected: String },
    /// A scene file that is not valid TOML or does not match the schema.
    #[error("{0}")]
    Parse(String),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{0}")]
    Output(String),
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, expected: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), value: value.to_string(), expected: expected.into() }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
