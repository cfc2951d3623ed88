//! Errors of the world crate: bad configuration values, bad layouts, impossible set-ups.

/// Everything that can go wrong when building or driving a [`crate::World`].
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value out of range; Display: `config field 'step' = -1: expected ...`.
    #[error("config field '{field}' = {message}")]
    Config { field: String, message: String },
    /// An invalid layout; `item` names the offending entry, e.g. `obstacles[2] (rect)`.
    #[error("layout: {item}: {message}")]
    Layout { item: String, message: String },
    /// A layout file that is not valid TOML or has unknown / mistyped keys.
    #[error("layout: {0}")]
    Parse(String),
    /// A layout file that cannot be read.
    #[error("layout file '{path}': {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A phase set-up that the layout cannot provide (e.g. a blocked avoid trial without
    /// obstacles).
    #[error("world: cannot set up {what}: {message}")]
    Unsatisfiable { what: &'static str, message: String },
}

impl Error {
    /// `Error::Config` whose message reads `<value>: expected <expected>`.
    pub fn config(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::Config {
            field: field.to_owned(),
            message: format!("{value}: expected {expected}"),
        }
    }

    /// `Error::Layout` for `item`.
    pub fn layout(item: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Layout {
            item: item.into(),
            message: message.into(),
        }
    }
}
