//! The crate's error type: every bad input names the field (or rule) and what was expected.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Error {
    /// A configuration value out of range; Display: `config field 'ga.p_mut' = 1.5: expected ...`.
    #[error("config field '{field}' = {message}")]
    Config { field: String, message: String },
    /// A rule string that does not parse (`cond:action [strength]`); `position` is 1-based
    /// within the whole rule string.
    #[error("rule {index} '{rule}' at position {position}: {message}")]
    Rule {
        index: usize,
        rule: String,
        position: usize,
        message: String,
    },
    /// A JSON configuration that does not deserialize (unknown key, wrong type, ...).
    #[error("config JSON: {0}")]
    Json(String),
    /// A checkpoint that does not decode.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
}

impl Error {
    /// `Error::Config` whose message reads `<value>: expected <expected>`.
    pub fn config(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::Config {
            field: field.to_owned(),
            message: format!("{value}: expected {expected}"),
        }
    }
}
