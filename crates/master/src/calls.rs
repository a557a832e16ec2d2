//! What FMI 2.0 and 3.0 instances share: the log the FMU's logger callback fills, the
//! mark where a call began (so an error carries what the FMU said during that call), the
//! check that turns a status into a result, and the fatal bookkeeping (FMI 2.0 §2.1.3,
//! FMI 3.0 §2.2.3: after Fatal no function of the FMU may be called again, for any of
//! its instances). [`crate::fmi2::Instance`] and [`crate::fmi3::Instance`] each own one
//! [`CallLog`] and differ only in the C functions they call.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::Error;

/// A status as the C function returned it: the same codes in FMI 2.0 and 3.0 (OK 0 ...
/// Fatal 4; 2.0 adds Pending 5). Kept raw, since a foreign FMU may answer any int.
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// Which standard an instance speaks: the names of its statuses in messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    pub fn status_name(self, s: Status) -> &'static str {
        match self {
            Standard::Fmi2 => fmi2_types::Status::name_of(s),
            Standard::Fmi3 => match s {
                OK => "fmi3OK",
                WARNING => "fmi3Warning",
                DISCARD => "fmi3Discard",
                ERROR => "fmi3Error",
                FATAL => "fmi3Fatal",
                _ => "invalid status",
            },
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        }
    }

    fn fatal_name(self) -> &'static str {
        self.status_name(FATAL)
    }
}

/// One message from an FMU's logger callback.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// What the FMU sees as its componentEnvironment / instanceEnvironment; `sink` must stay
/// the first field (the FMI 2.0 C shim reads it there).
#[repr(C)]
pub(crate) struct LogEnv {
    sink: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    records: Mutex<Log>,
    /// `Log::total`, readable without the lock: the master marks the log before every
    /// call (the lock alone was 4 % of a keypoints run).
    logged: AtomicUsize,
    /// Discard, Error and Fatal messages not printed yet: the error of the failing call
    /// carries them, so printing them as they came too said everything twice. Those of
    /// a call that did not fail are printed when the next call begins
    /// ([`CallLog::mark_log`]) or the instance goes.
    held: AtomicUsize,
    echo: bool,
    silent: bool,
    standard: Standard,
    /// The instance's name: FMI 3.0's logger is not told it.
    instance: String,
}

/// The most recent messages, and how many were ever logged (so a caller can ask for the
/// ones since a call began, even after old ones were dropped).
#[derive(Default)]
struct Log {
    records: Vec<LogRecord>,
    total: usize,
}

/// A C string as text; NULL is empty.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string that stays valid during the call.
pub(crate) unsafe fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: not NULL, so a live NUL-terminated string by this function's contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

impl LogEnv {
    fn new(name: &str, echo: bool, silent: bool, standard: Standard) -> LogEnv {
        LogEnv {
            sink: fmi2_sink,
            records: Mutex::new(Log::default()),
            logged: AtomicUsize::new(0),
            held: AtomicUsize::new(0),
            echo,
            silent,
            standard,
            instance: name.to_owned(),
        }
    }

    fn add(&self, record: LogRecord) {
        let hold = !self.silent && !self.echo && record.status >= DISCARD;
        if !self.silent && !hold && (self.echo || record.status >= WARNING) {
            log_line(self.standard, &record);
        }
        if let Ok(mut log) = self.records.lock() {
            // Keep the most recent messages; an FMU that logs every step must not grow
            // the master's memory without bound.
            if log.records.len() >= 1000 {
                log.records.drain(..500);
            }
            log.records.push(record);
            log.total += 1;
            if hold {
                self.held.fetch_add(1, Ordering::AcqRel);
            }
            self.logged.store(log.total, Ordering::Release);
        }
    }
}

/// The FMI 2.0 logger's formatted message (from `logger_shim.c`).
unsafe extern "C" fn fmi2_sink(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the C shim calls this sink only with a non-NULL `env` whose first field
        // is this sink, which is the LogEnv of CallLog::env_ptr that the instance gave
        // fmi2Instantiate as componentEnvironment: the FMU must pass it back unchanged, and
        // it lives as long as the instance (for ever after a Fatal: CallLog::leak). It is
        // Sync and only read through `&`, so a call from any FMU thread is fine. The three
        // strings are NUL-terminated, valid during the callback (the FMU's or the shim's).
        unsafe {
            let env = &*(env as *const LogEnv);
            env.add(LogRecord {
                instance: lossy(instance),
                status,
                category: lossy(category),
                message: lossy(message),
            })
        }
    });
}

/// FMI 3.0's `fmi3LogMessageCallback` (not variadic: the message comes formatted).
pub(crate) unsafe extern "C" fn fmi3_log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: as in `fmi2_sink`: a non-NULL `env` is the LogEnv of CallLog::env_ptr
        // given to fmi3InstantiateCoSimulation as instanceEnvironment, which the FMU passes
        // back unchanged and which lives as long as the instance (for ever after a Fatal);
        // only read through `&`. Both strings are NUL-terminated and valid for the callback
        // (FMI 3.0's rule for fmi3LogMessageCallback).
        unsafe {
            let env = &*(env as *const LogEnv);
            env.add(LogRecord {
                instance: env.instance.clone(),
                status,
                category: lossy(category),
                message: lossy(message),
            })
        }
    });
}

fn log_line(standard: Standard, r: &LogRecord) {
    use crate::terminal::escape_controls as esc;
    crate::diagnostics::report(format!(
        "[{}] {} {}: {}",
        esc(&r.instance, false),
        standard.status_name(r.status),
        esc(&r.category, false),
        esc(&r.message, false)
    ));
}

/// What fatal instances kept alive (their unpacked FMU folders), until
/// [`remove_folders_of_fatal_fmus`].
static KEPT_AFTER_FATAL: Mutex<Vec<Arc<dyn std::any::Any + Send + Sync>>> = Mutex::new(Vec::new());

/// Removes the unpacked folders of FMUs that returned Fatal. Their libraries stay
/// loaded (the FMU may have threads or handlers that still run its code), so this is for
/// the end of the process: the CLI calls it before it exits.
pub fn remove_folders_of_fatal_fmus() {
    let kept = KEPT_AFTER_FATAL
        .lock()
        .map(|mut k| std::mem::take(&mut *k))
        .unwrap_or_default();
    drop(kept);
}

/// One instance's log and call bookkeeping.
pub struct CallLog {
    /// Shared with the FMU, which holds a raw pointer to it ([`CallLog::env_ptr`]) and
    /// may log from any of its threads: only ever read through `&LogEnv` (its state is
    /// behind a Mutex and atomics), so the FMU's references and ours never conflict.
    env: Arc<LogEnv>,
    /// Set by any instance of the same FMU that got Fatal.
    shared_fatal: Arc<AtomicBool>,
    /// This instance got Fatal.
    fatal: bool,
    /// The last call was not made: an instance of the FMU had returned Fatal before.
    refused: bool,
    /// `Log::total` when the current call began.
    mark: usize,
    pub name: String,
}

impl CallLog {
    pub(crate) fn new(
        name: &str,
        echo: bool,
        silent: bool,
        standard: Standard,
        shared_fatal: Arc<AtomicBool>,
    ) -> CallLog {
        CallLog {
            env: Arc::new(LogEnv::new(name, echo, silent, standard)),
            shared_fatal,
            fatal: false,
            refused: false,
            mark: 0,
            name: name.to_owned(),
        }
    }

    pub fn standard(&self) -> Standard {
        self.env.standard
    }

    /// The pointer the FMU gets as its environment: valid as long as this log, or for
    /// ever after [`CallLog::leak`]; the callbacks only read through it.
    pub(crate) fn env_ptr(&self) -> *mut c_void {
        Arc::as_ptr(&self.env) as *mut c_void
    }

    /// Whether a call may be made: `false` (and the call refused) once any instance of
    /// the FMU returned Fatal.
    pub(crate) fn begin(&mut self) -> bool {
        self.refused = self.is_fatal();
        !self.refused
    }

    /// Notes a fatal status for this instance and every other of its FMU.
    pub(crate) fn record(&mut self, status: Status) -> Status {
        if status == FATAL {
            self.fatal = true;
            self.shared_fatal.store(true, Ordering::SeqCst);
        }
        status
    }

    pub fn is_fatal(&self) -> bool {
        self.fatal || self.shared_fatal.load(Ordering::SeqCst)
    }

    pub fn messages(&self) -> Vec<LogRecord> {
        self.env
            .records
            .lock()
            .map(|r| r.records.clone())
            .unwrap_or_default()
    }

    pub fn clear_messages(&self) {
        if let Ok(mut r) = self.env.records.lock() {
            r.records.clear();
        }
    }

    /// The messages of a failed instantiation.
    pub(crate) fn texts(&self) -> Vec<String> {
        self.messages().into_iter().map(|r| r.message).collect()
    }

    /// Remembers where the log stands, so an error reports only what the FMU logged from
    /// here on.
    pub fn mark_log(&mut self) {
        self.print_held();
        self.mark = self.env.logged.load(Ordering::Acquire);
    }

    pub(crate) fn mark(&self) -> usize {
        self.mark
    }

    /// Prints the held messages ([`LogEnv::held`]) of calls that did not fail.
    pub(crate) fn print_held(&self) {
        // A plain load first: this runs before every call, and nearly always finds none
        // (a locked read-modify-write there cost what the log's mark had shed).
        if self.env.held.load(Ordering::Acquire) == 0 {
            return;
        }
        let held = self.env.held.swap(0, Ordering::AcqRel);
        let Ok(log) = self.env.records.lock() else {
            return;
        };
        let mut lines: Vec<&LogRecord> = log
            .records
            .iter()
            .rev()
            .filter(|r| r.status >= DISCARD)
            .take(held)
            .collect();
        lines.reverse();
        lines
            .into_iter()
            .for_each(|r| log_line(self.env.standard, r));
    }

    /// The messages logged after the first `seen` the instance ever logged, and how many
    /// it has logged in all (those older than the last thousand are gone).
    pub fn messages_after(&self, seen: usize) -> (Vec<LogRecord>, usize) {
        let Ok(log) = self.env.records.lock() else {
            return (Vec::new(), seen);
        };
        let first = log.total - log.records.len();
        (
            log.records[seen.saturating_sub(first).min(log.records.len())..].to_vec(),
            log.total,
        )
    }

    /// Turns a status into a result: Warning passes (it is logged), Discard, Error and
    /// Fatal become errors that carry what the FMU logged during the call (its last five
    /// messages since [`CallLog::mark_log`]).
    pub fn check(&mut self, call: &'static str, status: Status) -> Result<Status, Error> {
        if status == OK || status == WARNING {
            return Ok(status);
        }
        self.record(status);
        // What the FMU said is in the error now.
        self.env.held.store(0, Ordering::Release);
        let (since, _) = self.messages_after(self.mark);
        let mut messages: Vec<String> = since[since.len().saturating_sub(5)..]
            .iter()
            .map(|r| r.message.clone())
            .collect();
        let standard = self.env.standard;
        if self.refused {
            messages = vec![format!(
                "{call} was not called: an instance of this FMU returned {} before, and {} allows no further call",
                standard.fatal_name(),
                standard.label()
            )];
        } else if messages.is_empty() {
            messages.push(
                "the FMU logged no reason (some FMUs only log with loggingOn: rerun with --log)"
                    .into(),
            );
        }
        Err(Error::Call {
            instance: self.name.clone(),
            call,
            status: standard.status_name(status),
            messages,
        })
    }

    /// After Fatal: whatever the FMU may still hold (our logger environment, its
    /// resources in `keep`) must stay valid, so it is leaked, the folder kept until
    /// [`remove_folders_of_fatal_fmus`]. Called from the instances' `Drop`.
    pub(crate) fn leak(&mut self, keep: Option<Arc<dyn std::any::Any + Send + Sync>>) {
        self.print_held();
        // One reference never dropped: the environment outlives this log.
        std::mem::forget(Arc::clone(&self.env));
        if let Some(folder) = keep {
            if let Ok(mut kept) = KEPT_AFTER_FATAL.lock() {
                kept.push(folder);
            }
        }
    }
}
