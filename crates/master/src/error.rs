use std::path::PathBuf;

fn offered_platforms(offered: &[String]) -> String {
    if offered.is_empty() {
        "the FMU has no binary for any platform".into()
    } else {
        format!("the FMU offers binaries for {} only", offered.join(", "))
    }
}

/// Everything that can go wrong loading, coupling or running FMUs; each message names the
/// file, instance, variable or call at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `binary` is the path inside the FMU (`binaries/linux64/M.so`), `fmu` the file the
    /// user named: the folder it was unpacked into is gone by the time anyone reads this.
    #[error("{} inside {} does not exist; {}", binary.display(), fmu.display(), offered_platforms(offered))]
    MissingBinary {
        binary: PathBuf,
        fmu: PathBuf,
        offered: Vec<String>,
    },
    #[error("cannot load binary {binary}: {reason}")]
    LoadBinary { binary: PathBuf, reason: String },
    #[error("binary {binary} does not export {symbol}")]
    MissingSymbol {
        binary: PathBuf,
        symbol: &'static str,
    },
    #[error("fmi2Instantiate of {instance} returned NULL: {}", messages.join("; "))]
    Instantiate {
        instance: String,
        messages: Vec<String>,
    },
    #[error("{instance}: {call} returned {status}: {}", messages.join("; "))]
    Call {
        instance: String,
        call: &'static str,
        status: &'static str,
        messages: Vec<String>,
    },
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
    File {
        path: PathBuf,
        reason: std::io::Error,
    },
}

/// What kind of failure an [`Error`] is, as the CLI's exit code and the Python package's
/// exception class both tell it. One classification, so the two can never disagree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorClass {
    /// An input is broken: archive, XML, binary, system file, parameter, connection.
    BrokenInput,
    /// An FMU refused to instantiate or returned fmi2Error/fmi2Fatal (or an unhandled
    /// fmi2Discard) during the run.
    SimulationFailed,
    /// A file could not be read or written.
    FileError,
    /// The run was stopped from outside: a timeout, the step limit, a signal.
    Stopped,
}

impl ErrorClass {
    /// The CLI's exit code for this class (3, 4, 5, 6; see `tunnel-cosim --help`).
    pub fn exit_code(self) -> u8 {
        match self {
            ErrorClass::BrokenInput => 3,
            ErrorClass::SimulationFailed => 4,
            ErrorClass::FileError => 5,
            ErrorClass::Stopped => 6,
        }
    }

    /// The class's name, which is also the Python exception's name.
    pub fn name(self) -> &'static str {
        match self {
            ErrorClass::BrokenInput => "BrokenInput",
            ErrorClass::SimulationFailed => "SimulationFailed",
            ErrorClass::FileError => "FileError",
            ErrorClass::Stopped => "Stopped",
        }
    }
}

impl Error {
    pub fn class(&self) -> ErrorClass {
        match self {
            Error::Call { .. } | Error::Instantiate { .. } => ErrorClass::SimulationFailed,
            Error::Io(_) | Error::File { .. } => ErrorClass::FileError,
            Error::Stopped(_) => ErrorClass::Stopped,
            _ => ErrorClass::BrokenInput,
        }
    }
}

/// The class of any error the CLI meets: ours by [`Error::class`], a bare I/O error is a
/// file error, anything else (a usage check of the CLI's own) a broken input.
pub fn classify(e: &anyhow::Error) -> ErrorClass {
    match e.downcast_ref::<Error>() {
        Some(e) => e.class(),
        None if e.downcast_ref::<std::io::Error>().is_some() => ErrorClass::FileError,
        None => ErrorClass::BrokenInput,
    }
}
