use std::path::{Path, PathBuf};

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
    #[error("cannot load binary {}: {reason}", binary.display())]
    LoadBinary { binary: PathBuf, reason: String },
    #[error("binary {} does not export {symbol}", binary.display())]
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
    /// An FMU refused what it was given to set up (fmi2Error from setting a parameter
    /// or from initialization, such as a route file that does not exist): the input is
    /// at fault, not the run. The FMU's own error, unchanged.
    #[error(transparent)]
    Refused(Box<Error>),
    #[error("{0}")]
    Invalid(String),
    #[error("{0} does not exist")]
    Missing(PathBuf),
    #[error("archive {archive}: {reason}")]
    Archive { archive: PathBuf, reason: String },
    /// `file` is the name the user knows (`scenarios/a.ssp: SystemStructure.ssd` for a
    /// file inside an archive), `at` the line and column of the element at fault.
    #[error("{}{}: {reason}", file.display(), at.map(|p| p.to_string()).unwrap_or_default())]
    Xml {
        file: PathBuf,
        at: Option<crate::xml::Position>,
        reason: String,
    },
    #[error("{0}")]
    Unsupported(String),
    /// The run was stopped from outside: a timeout or a signal.
    #[error("{0}")]
    Stopped(String),
    #[error("system {system}: {reason}")]
    System { system: String, reason: String },
    /// An algebraic loop that did not converge at a communication point of the run.
    #[error("{0}")]
    Loop(String),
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
    /// An input is broken: archive, XML, binary, system file, parameter, connection, or
    /// a value an FMU refuses while the system is set up ([`Error::Refused`]).
    BrokenInput,
    /// An FMU refused to instantiate, returned fmi2Error (or an unhandled fmi2Discard)
    /// while the run stepped, or fmi2Fatal anywhere.
    SimulationFailed,
    /// A file could not be read or written.
    FileError,
    /// The run was stopped from outside: its timeout, a signal or a cancel. (A run of more
    /// steps than `Options::max_steps` is refused before it starts: a broken input.)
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

/// How messages name a file inside an archive the user gave: the archive and the path
/// inside it, `scenarios/a.ssp: resources/x.fmu`, never the temporary folder it was
/// unpacked into.
pub fn inside(archive: &Path, entry: &Path) -> PathBuf {
    PathBuf::from(format!("{}: {}", archive.display(), entry.display()))
}

/// `path` with its prefix `real` replaced by `shown` (`path` itself when it is not under
/// `real`).
pub fn shown_as(path: &Path, real: &Path, shown: &Path) -> PathBuf {
    match path.strip_prefix(real) {
        Ok(rest) if rest.as_os_str().is_empty() => shown.to_owned(),
        Ok(rest) => shown.join(rest),
        Err(_) => path.to_owned(),
    }
}

impl Error {
    /// The same error with every path it names passed through `name`: how the files of
    /// an unpacked archive are named as the user knows them ([`inside`], [`shown_as`]).
    pub fn with_paths(self, name: impl Fn(&Path) -> PathBuf) -> Error {
        match self {
            Error::MissingBinary {
                binary,
                fmu,
                offered,
            } => Error::MissingBinary {
                binary,
                fmu: name(&fmu),
                offered,
            },
            Error::LoadBinary { binary, reason } => Error::LoadBinary {
                binary: name(&binary),
                reason,
            },
            Error::MissingSymbol { binary, symbol } => Error::MissingSymbol {
                binary: name(&binary),
                symbol,
            },
            Error::Missing(path) => Error::Missing(name(&path)),
            Error::Archive { archive, reason } => Error::Archive {
                archive: name(&archive),
                reason,
            },
            Error::Xml { file, at, reason } => Error::Xml {
                file: name(&file),
                at,
                reason,
            },
            Error::File { path, reason } => Error::File {
                path: name(&path),
                reason,
            },
            other => other,
        }
    }

    /// An FMU's fmi2Error (or fmi2Discard) answer to setting up: [`Error::Refused`].
    /// A fatal status, a crash or a hang stays the run's failure.
    /// The error with one more message after the FMU's own (a `Call` or `Instantiate`
    /// error) or after a stop's reason; any other error unchanged (its class, and so the
    /// exit code, is never changed).
    pub fn noting(self, note: String) -> Error {
        match self {
            Error::Call {
                instance,
                call,
                status,
                mut messages,
            } => {
                messages.push(note);
                Error::Call {
                    instance,
                    call,
                    status,
                    messages,
                }
            }
            Error::Instantiate {
                instance,
                mut messages,
            } => {
                messages.push(note);
                Error::Instantiate { instance, messages }
            }
            Error::Refused(e) => Error::Refused(Box::new(e.noting(note))),
            Error::Stopped(why) => Error::Stopped(format!("{why}; {note}")),
            other => other,
        }
    }

    pub fn refused_input(self) -> Error {
        match &self {
            Error::Call { status, .. }
                if matches!(
                    *status,
                    "fmi2Error" | "fmi2Discard" | "fmi3Error" | "fmi3Discard"
                ) =>
            {
                Error::Refused(Box::new(self))
            }
            _ => self,
        }
    }

    pub fn class(&self) -> ErrorClass {
        match self {
            Error::Call { .. } | Error::Instantiate { .. } | Error::Loop(_) => {
                ErrorClass::SimulationFailed
            }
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
