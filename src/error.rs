//! The crate's error type. Config errors name the full field path (`lcs.l1.ga.p_mut`) and what
//! was expected; errors of lcs-core and sim2d are re-prefixed with the path of their sub-config.

/// Errors of the robot controller and its experiments.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config value is out of range or inconsistent. `message` starts with the offending value.
    #[error("config field '{field}' = {message}")]
    Config { field: String, message: String },
    /// The config text could not be parsed (syntax, unknown key, wrong type).
    #[error("could not parse the {format} config: {message}")]
    Parse {
        format: &'static str,
        message: String,
    },
    /// A checkpoint could not be written, read or decoded (truncated, corrupted, wrong magic,
    /// newer format). `path` is `None` for in-memory bytes.
    #[error("checkpoint {}: {message}", path_label(path))]
    Checkpoint {
        path: Option<std::path::PathBuf>,
        message: String,
    },
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

fn path_label(path: &Option<std::path::PathBuf>) -> std::path::Display<'_> {
    path.as_deref()
        .unwrap_or(std::path::Path::new("<bytes>"))
        .display()
}

impl Error {
    pub fn config(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Config {
            field: field.into(),
            message: message.into(),
        }
    }
}
