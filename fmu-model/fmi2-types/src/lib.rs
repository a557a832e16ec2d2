//! The FMI 2.0 C interface as types: what both sides of the boundary must agree on. The
//! export layer (`fmi2-export`) implements these functions for our models and the master
//! (`tunnel-cosim`) calls them in anyone's FMU; neither owns the layout, so it lives
//! here, once, with no other dependency. So do the modelDescription.xml attribute values
//! the layer writes and the master reads ([`Causality`], [`Variability`], [`Initial`]),
//! and [`panic_text`], which both use where a panic must not cross into C or Python.

use std::ffi::{c_char, c_int, c_void, CStr};

mod attributes;

pub use attributes::{Causality, Initial, Variability};

/// `fmi2Component`: an instance, opaque to the importer.
pub type Component = *mut c_void;
/// `fmi2FMUstate`: a saved state, opaque to the importer.
pub type FmuState = *mut c_void;
/// `fmi2CallbackLogger`: variadic in C (printf-style `message`).
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`, field for field.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// `fmi2Status`. On the wire it is a C int, and an FMU written by someone else may
/// return any int: an importer keeps the raw code and names it with [`Status::name_of`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    pub const fn code(self) -> c_int {
        self as c_int
    }

    pub const fn from_code(code: c_int) -> Option<Status> {
        Some(match code {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            _ => return None,
        })
    }

    pub const fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// The name of a raw status code, `invalid status` for a code the standard lacks.
    pub const fn name_of(code: c_int) -> &'static str {
        match Status::from_code(code) {
            Some(s) => s.name(),
            None => "invalid status",
        }
    }
}

/// `fmi2Type` of `fmi2Instantiate`.
pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind`, what an `fmi2Get*Status` call asks. A C int on the wire, like
/// [`Status`]: an FMU is asked any int and names it with [`StatusKind::from_code`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum StatusKind {
    /// fmi2GetStatus: the status of an asynchronous fmi2DoStep.
    DoStepStatus = 0,
    /// fmi2GetStringStatus: what a pending step is doing.
    PendingStatus = 1,
    /// fmi2GetRealStatus: the time the last step reached.
    LastSuccessfulTime = 2,
    /// fmi2GetBooleanStatus: whether the slave asks to end the simulation.
    Terminated = 3,
}

impl StatusKind {
    pub const fn code(self) -> c_int {
        self as c_int
    }

    pub const fn from_code(code: c_int) -> Option<StatusKind> {
        Some(match code {
            0 => StatusKind::DoStepStatus,
            1 => StatusKind::PendingStatus,
            2 => StatusKind::LastSuccessfulTime,
            3 => StatusKind::Terminated,
            _ => return None,
        })
    }

    pub const fn name(self) -> &'static str {
        match self {
            StatusKind::DoStepStatus => "fmi2DoStepStatus",
            StatusKind::PendingStatus => "fmi2PendingStatus",
            StatusKind::LastSuccessfulTime => "fmi2LastSuccessfulTime",
            StatusKind::Terminated => "fmi2Terminated",
        }
    }
}

/// A caught panic's message: the `&str` or `String` that `panic!` carries, else
/// "unknown panic". The export layer logs it when a model panics inside an FMI call, the
/// Python binding raises it when the master panics.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// What `fmi2GetTypesPlatform` and `fmi2GetVersion` answer.
pub static TYPES_PLATFORM: &CStr = c"default";
pub static VERSION: &CStr = c"2.0";

#[cfg(test)]
mod tests {
    use super::{Status, StatusKind};

    #[test]
    fn codes_round_trip_and_unknown_ones_are_named() {
        for code in 0..6 {
            assert_eq!(Status::from_code(code).unwrap().code(), code);
        }
        assert_eq!(Status::from_code(6), None);
        assert_eq!(Status::name_of(4), "fmi2Fatal");
        assert_eq!(Status::name_of(-1), "invalid status");
    }

    #[test]
    fn panic_texts_of_both_payloads() {
        let text = |f: fn()| super::panic_text(&*std::panic::catch_unwind(f).unwrap_err());
        assert_eq!(text(|| panic!("plain")), "plain");
        assert_eq!(text(|| panic!("formatted {}", 1)), "formatted 1");
        assert_eq!(text(|| std::panic::panic_any(7u8)), "unknown panic");
    }

    #[test]
    fn status_kinds_round_trip() {
        for code in 0..4 {
            assert_eq!(StatusKind::from_code(code).unwrap().code(), code);
        }
        assert_eq!(StatusKind::from_code(4), None);
        assert_eq!(StatusKind::Terminated.name(), "fmi2Terminated");
    }
}
