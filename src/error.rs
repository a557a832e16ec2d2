use std::path::PathBuf;

/// Everything that can go wrong loading, coupling or running FMUs; each message names the
/// file, instance, variable or call at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("binary {0} does not exist")]
    MissingBinary(PathBuf),
    #[error("cannot load binary {binary}: {reason}")]
    LoadBinary { binary: PathBuf, reason: String },
    #[error("binary {binary} does not export {symbol}")]
    MissingSymbol { binary: PathBuf, symbol: &'static str },
    #[error("fmi2Instantiate of {instance} returned NULL: {}", messages.join("; "))]
    Instantiate { instance: String, messages: Vec<String> },
    #[error("{instance}: {call} returned {status}: {}", messages.join("; "))]
    Call { instance: String, call: &'static str, status: &'static str, messages: Vec<String> },
    #[error("{0}")]
    Invalid(String),
    #[error("{0} does not exist")]
    Missing(PathBuf),
    #[error("archive {archive}: {reason}")]
    Archive { archive: PathBuf, reason: String },
    #[error("{file}: {reason}")]
    Xml { file: PathBuf, reason: String },
    #[error("{0}")]
    Unsupported(String),
    /// The run was stopped from outside: a timeout or a signal.
    #[error("{0}")]
    Stopped(String),
    #[error("system {system}: {reason}")]
    System { system: String, reason: String },
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// Not a `#[source]`: the reason is part of the message, and a chain printer (anyhow's
    /// `{:#}`) would print it twice.
    #[error("{path}: {reason}")]
    File { path: PathBuf, reason: std::io::Error },
}
