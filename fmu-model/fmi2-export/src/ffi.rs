//! The C boundary: FMI 2.0 types and one generic function per entry point.
//!
//! Every function here is total: NULL pointers, bad lengths, invalid UTF-8 and panics all
//! end in a status code and a logged message. [`crate::export_fmu!`] turns these generics
//! into the `#[no_mangle]` symbols of one FMU's shared library.
//!
//! What cannot be checked is the importer's side of the FMI contract, which every
//! `# Safety` section here names: an instance pointer is NULL or one this library handed
//! out and has not freed, used by one call at a time; an array argument holds as many
//! elements as its count says; a string argument is NUL-terminated. NULL (with a non-zero
//! count) and misaligned arrays are refused with an error; a dangling or foreign pointer
//! looks like any other and is undefined behaviour, as in every C FMU.

use std::ffi::{c_char, c_int, c_uint, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::description::guid;
use crate::instance::{CallResult, Instance, Phase};
use crate::logger::{Callback, Category, Logger};
use crate::model::Model;
use crate::rules::{Call, FMI2};
use crate::variable::Store;

// The C types are `fmi2-types`', shared with the master.
use fmi2_types::panic_text;
pub use fmi2_types::{
    CallbackFunctions, Component, FmuState, LoggerFn, Status, StatusKind, CO_SIMULATION,
    MODEL_EXCHANGE, TYPES_PLATFORM, VERSION,
};

/// Runs `body` on the instance behind `c`, with the state's bookkeeping: errors are logged
/// and enter the Error state, a panic is logged and enters the Fatal state.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] (or
/// [`crate::fmi3_ffi::instantiate_co_simulation`]) of this library, so for the same `M`,
/// and not freed yet, and no other call may be using it meanwhile (FMI 2.0 §2.1.5 and
/// FMI 3.0 §2.2.1 ask the importer not to call one instance from two threads at once).
/// Only NULL is recognised: a freed, foreign or garbage pointer cannot be told apart from
/// a live instance without reading through it, which is already undefined behaviour.
pub unsafe fn with_instance<M: Model>(
    c: Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> c_int {
    if c.is_null() {
        return Status::Error as c_int;
    }
    // SAFETY: by this function's contract a non-NULL `c` is the `Box<Instance<M>>` that
    // instantiate leaked with Box::into_raw, still alive, so it is aligned, initialised and
    // of this type; and nothing else uses it during this call, so this is the only
    // reference to it until the function returns.
    let instance = unsafe { &mut *(c as *mut Instance<M>) };
    let call = instance.name(call);
    if instance.phase() == Phase::Fatal {
        let free = instance.name(Call::FreeInstance);
        instance.error(&format!("{call}: the instance is in state fatal after an internal error; only {free} is allowed"));
        return Status::Fatal as c_int;
    }
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(result) => instance.finish(result) as c_int,
        Err(payload) => {
            // The instance may be half-updated by the panicking body; it is only logged
            // through and marked fatal, after which every call but FreeInstance is refused.
            instance.fatal(&format!(
                "{call}: internal error: {}",
                panic_text(&*payload)
            ));
            Status::Fatal as c_int
        }
    }
}

/// Why a C array cannot be read as a slice: NULL with a length, misaligned for `T`, or
/// longer than any allocation can be.
fn array_problem<T>(call: &str, what: &str, ptr: *const T, n: usize) -> Option<String> {
    if ptr.is_null() {
        Some(format!(
            "{call}: argument {what} is NULL but its length is {n}"
        ))
    } else if !ptr.is_aligned() {
        Some(format!(
            "{call}: argument {what} ({ptr:p}) is not aligned for its element type"
        ))
    } else if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        Some(format!(
            "{call}: argument {what} has an impossible length {n}"
        ))
    } else {
        None
    }
}

/// A C array as a slice, or an error naming the argument when it is NULL with n > 0,
/// misaligned, or longer than memory.
///
/// # Safety
/// When `n > 0` and `ptr` is not NULL, `ptr` must point to `n` initialised elements that
/// stay valid and unchanged for `'a` (the FMI contract on the importer's arrays, for the
/// duration of the call the slice is used in).
pub(crate) unsafe fn slice<'a, T>(
    call: &str,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if let Some(problem) = array_problem(call, what, ptr, n) {
        return Err(problem);
    }
    // SAFETY: non-NULL, aligned and at most isize::MAX bytes (checked just above); `n`
    // valid elements for `'a` by this function's contract.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// [`slice`] for an array the call writes into.
///
/// # Safety
/// As [`slice`], and the elements must be writable and not reachable through any other
/// reference for `'a` (the importer's output array, or a one-element out-argument).
pub(crate) unsafe fn slice_mut<'a, T>(
    call: &str,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if let Some(problem) = array_problem(call, what, ptr, n) {
        return Err(problem);
    }
    // SAFETY: non-NULL, aligned and at most isize::MAX bytes (checked just above); `n`
    // writable elements, borrowed by nothing else for `'a`, by this function's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A one-element out-argument, or an error naming it when it is NULL or misaligned.
///
/// # Safety
/// As [`slice_mut`] with one element.
pub(crate) unsafe fn out_arg<'a, T>(
    call: &str,
    what: &str,
    ptr: *mut T,
) -> Result<&'a mut T, String> {
    if ptr.is_null() {
        return Err(format!("{call}: argument {what} is NULL"));
    }
    // SAFETY: one writable, unaliased element for `'a` by this function's contract, which
    // is slice_mut's for n = 1.
    unsafe { slice_mut(call, what, ptr, 1) }.map(|one| &mut one[0])
}

/// A C string argument as text; `None` for NULL or invalid UTF-8.
///
/// # Safety
/// `ptr` must be NULL or point to a NUL-terminated string valid for the call.
pub(crate) unsafe fn string_arg(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        None
    } else {
        // SAFETY: non-NULL, so by this function's contract a NUL-terminated string that
        // stays valid while it is copied here.
        unsafe { CStr::from_ptr(ptr) }
            .to_str()
            .ok()
            .map(str::to_owned)
    }
}

/// Turns `fmuResourceLocation` into a folder. Tools send `file:///p`, `file:////p`,
/// `file:/p` or `file://localhost/p`, percent-encoded; a plain path is accepted too.
pub fn resource_path(location: &str) -> Option<PathBuf> {
    resource_path_on(location, cfg!(windows))
}

/// [`resource_path`] for either kind of path, so both are tested on any host: on Windows
/// `file:///C:/p` names `C:/p`, not the rootless `/C:/p`.
fn resource_path_on(location: &str, windows: bool) -> Option<PathBuf> {
    let rest = match location.strip_prefix("file:") {
        Some(rest) => rest.strip_prefix("//localhost").unwrap_or(rest),
        None => location,
    };
    if rest.is_empty() {
        return None;
    }
    let trimmed = rest.trim_start_matches('/');
    let path = if rest.starts_with('/') {
        format!("/{trimmed}")
    } else {
        trimmed.to_owned()
    };
    let decoded = percent_encoding::percent_decode_str(&path)
        .decode_utf8()
        .ok()?;
    let bytes = decoded.as_bytes();
    if windows
        && bytes.len() >= 3
        && bytes[0] == b'/'
        && bytes[1].is_ascii_alphabetic()
        && bytes[2] == b':'
    {
        return Some(PathBuf::from(&decoded[1..]));
    }
    Some(PathBuf::from(decoded.as_ref()))
}

/// `fmi2Instantiate`: NULL, with the reason logged when a logger exists, for a wrong
/// GUID, an empty instance name, Model Exchange or missing callbacks.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 2.0 specifies.
pub unsafe fn instantiate<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `functions` is NULL or points to the importer's fmi2CallbackFunctions,
        // which FMI 2.0 requires to stay valid for the instance's life (we copy the two
        // fields we use); `instance_name` is NULL or a C string (this function's contract).
        let (callbacks, name) = unsafe { (functions.as_ref(), string_arg(instance_name)) };
        let callback = callbacks.and_then(|f| f.logger);
        let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment);
        let name = name.unwrap_or_default();
        let logger = Logger::new(
            callback.map(Callback::Fmi2),
            environment,
            if name.is_empty() {
                M::INFO.identifier
            } else {
                &name
            },
            logging_on != 0,
        );
        let refuse = |why: String| {
            logger.log(Category::StatusError, &format!("fmi2Instantiate: {why}"));
            std::ptr::null_mut()
        };
        if callback.is_none() {
            return refuse("the callback functions or their logger are missing".into());
        }
        if name.is_empty() {
            return refuse("instanceName is NULL or empty".into());
        }
        if fmu_type != CO_SIMULATION {
            return refuse(format!(
                "{} supports co-simulation only (fmuType {fmu_type} requested)",
                M::INFO.identifier
            ));
        }
        let expected = guid::<M>();
        // SAFETY: NULL or C strings, by this function's contract.
        let (fmu_guid, resource_location) =
            unsafe { (string_arg(fmu_guid), string_arg(resource_location)) };
        match fmu_guid {
            Some(g) if g == expected => {}
            other => {
                return refuse(format!(
                    "fmuGUID {:?} does not match this binary's GUID {expected}; the modelDescription.xml belongs to another build",
                    other.unwrap_or_default()
                ))
            }
        }
        let resources = resource_location.and_then(|l| resource_path(&l));
        let instance: Instance<M> = Instance::new(&FMI2, expected, logger, resources);
        Box::into_raw(Box::new(instance)) as Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// As [`with_instance`]; `c` is invalid afterwards (the importer's contract: it is freed
/// once).
pub unsafe fn free_instance<M: Model>(c: Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL `c` is the Box::into_raw of instantiate, not freed before and not
    // in use by another call (this function's contract), so taking the box back owns it;
    // the importer never passes it again.
    let instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
    // A panic in a model's Drop must not unwind into C.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(instance)));
}

/// # Safety
/// As [`with_instance`]; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    // SAFETY: `c` as with_instance requires, `categories` an array of `n` pointers each NULL
    // or a C string: this function's contract, passed on unchanged; slice refuses NULL.
    unsafe {
        with_instance::<M>(c, Call::SetDebugLogging, |inst| {
            let call = inst.name(Call::SetDebugLogging);
            let ptrs = slice(call, "categories", categories, n)?;
            let mut names = Vec::with_capacity(n);
            for &p in ptrs {
                names.push(
                    string_arg(p)
                        .ok_or_else(|| format!("{call}: a category is NULL or not UTF-8"))?,
                );
            }
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// # Safety
/// As [`with_instance`].
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    _tol_defined: c_int,
    _tol: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> c_int {
    // SAFETY: `c` as with_instance requires (this function's contract); no other pointer.
    unsafe {
        with_instance::<M>(c, Call::SetupExperiment, |inst| {
            inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

macro_rules! simple_call {
    ($(#[$doc:meta])* $fn_name:ident, $call:expr, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// As [`with_instance`].
        pub unsafe fn $fn_name<M: Model>(c: Component) -> c_int {
            // SAFETY: `c` as with_instance requires (this function's contract); no other
            // pointer.
            unsafe { with_instance::<M>(c, $call, |inst| inst.$method()) }
        }
    };
}

simple_call!(
    enter_initialization_mode,
    Call::EnterInitializationMode,
    enter_initialization_mode
);
simple_call!(
    exit_initialization_mode,
    Call::ExitInitializationMode,
    exit_initialization_mode
);
simple_call!(terminate, Call::Terminate, terminate);
simple_call!(reset, Call::Reset, reset);

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn get_real<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *mut f64,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` holds `n` value references and `value`
    // room for `n` results, two separate arrays: this function's contract (FMI 2.0's for
    // fmi2Get*), passed on; slice and slice_mut refuse NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Get(Store::Real), |inst| {
            let vrs = slice("fmi2GetReal", "vr", vr, n)?;
            let out = slice_mut("fmi2GetReal", "value", value, n)?;
            inst.get_real(vrs, out)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn get_integer<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` holds `n` value references and `value`
    // room for `n` results, two separate arrays: this function's contract (FMI 2.0's for
    // fmi2Get*), passed on; slice and slice_mut refuse NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Get(Store::Integer), |inst| {
            let vrs = slice("fmi2GetInteger", "vr", vr, n)?;
            let out = slice_mut("fmi2GetInteger", "value", value, n)?;
            inst.get_integer(vrs, out)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` holds `n` value references and `value`
    // room for `n` results, two separate arrays: this function's contract (FMI 2.0's for
    // fmi2Get*), passed on; slice and slice_mut refuse NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Get(Store::Boolean), |inst| {
            let vrs = slice("fmi2GetBoolean", "vr", vr, n)?;
            let out = slice_mut("fmi2GetBoolean", "value", value, n)?;
            let mut bools = vec![false; n];
            let status = inst.get_boolean(vrs, &mut bools)?;
            for (o, b) in out.iter_mut().zip(bools) {
                *o = b as c_int;
            }
            Ok(status)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements. The returned strings stay valid until
/// the next `fmi2GetString` on this instance.
pub unsafe fn get_string<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *mut *const c_char,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` holds `n` value references and `value`
    // room for `n` results, two separate arrays: this function's contract (FMI 2.0's for
    // fmi2Get*), passed on; slice and slice_mut refuse NULL and misaligned arrays.
    // The pointers written out point into `inst.string_out`, which keeps them until the next
    // fmi2GetString of this instance, as FMI 2.0 lets the importer assume.
    unsafe {
        with_instance::<M>(c, Call::Get(Store::String), |inst| {
            let vrs = slice("fmi2GetString", "vr", vr, n)?;
            let out = slice_mut("fmi2GetString", "value", value, n)?;
            let strings = inst.get_string(vrs)?;
            inst.string_out = strings
                .into_iter()
                .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
                .collect();
            for (o, s) in out.iter_mut().zip(&inst.string_out) {
                *o = s.as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn set_real<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *const f64,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` and `value` hold `n` elements each, only
    // read: this function's contract (FMI 2.0's for fmi2Set*), passed on; slice refuses NULL
    // and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Set(Store::Real), |inst| {
            let vrs = slice("fmi2SetReal", "vr", vr, n)?;
            let values = slice("fmi2SetReal", "value", value, n)?;
            inst.set_real(vrs, values)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn set_integer<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` and `value` hold `n` elements each, only
    // read: this function's contract (FMI 2.0's for fmi2Set*), passed on; slice refuses NULL
    // and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Set(Store::Integer), |inst| {
            let vrs = slice("fmi2SetInteger", "vr", vr, n)?;
            let values = slice("fmi2SetInteger", "value", value, n)?;
            inst.set_integer(vrs, values)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` and `value` hold `n` elements each, only
    // read: this function's contract (FMI 2.0's for fmi2Set*), passed on; slice refuses NULL
    // and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Set(Store::Boolean), |inst| {
            let vrs = slice("fmi2SetBoolean", "vr", vr, n)?;
            let values = slice("fmi2SetBoolean", "value", value, n)?;
            let bools: Vec<bool> = values.iter().map(|&b| b != 0).collect();
            inst.set_boolean(vrs, &bools)
        })
    }
}

/// # Safety
/// As [`with_instance`]; arrays hold `n` elements.
pub unsafe fn set_string<M: Model>(
    c: Component,
    vr: *const c_uint,
    n: usize,
    value: *const *const c_char,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `vr` and `value` hold `n` elements each, only
    // read: this function's contract (FMI 2.0's for fmi2Set*), passed on; slice refuses NULL
    // and misaligned arrays.
    // Each value pointer is NULL (refused) or a C string, copied before the call returns.
    unsafe {
        with_instance::<M>(c, Call::Set(Store::String), |inst| {
            let vrs = slice("fmi2SetString", "vr", vr, n)?;
            let ptrs = slice("fmi2SetString", "value", value, n)?;
            let mut strings = Vec::with_capacity(n);
            for (&p, &r) in ptrs.iter().zip(vrs) {
                strings.push(string_arg(p).ok_or_else(|| {
                    format!("fmi2SetString: value for value reference {r} is NULL or not UTF-8")
                })?);
            }
            inst.set_string(vrs, strings)
        })
    }
}

/// # Safety
/// As [`with_instance`].
pub unsafe fn do_step<M: Model>(
    c: Component,
    current: f64,
    step: f64,
    no_set_prior: c_int,
) -> c_int {
    // SAFETY: `c` as with_instance requires (this function's contract); no other pointer.
    unsafe {
        with_instance::<M>(c, Call::DoStep, |inst| {
            inst.do_step(current, step, no_set_prior != 0)
        })
    }
}

/// Entry points for capabilities the modelDescription declares absent: they exist
/// because importers resolve every symbol, and answer fmi2Error with the reason.
///
/// # Safety
/// As [`with_instance`].
pub unsafe fn unsupported<M: Model>(c: Component, call: &'static str, reason: &str) -> c_int {
    // SAFETY: `c` as with_instance requires (this function's contract); the body touches no
    // other argument.
    unsafe { with_instance::<M>(c, Call::Named(call), |_| Err(format!("{call}: {reason}"))) }
}

/// The one status kind an `fmi2Get*Status` function answers, and how it reads its value.
type StatusAnswer<M, T> = (StatusKind, fn(&Instance<M>) -> T);

/// What the five `fmi2Get*Status` functions share: the state checked, and `kind` either
/// the one kind this function answers (`answered`, its value written by `read`) or
/// anything else, answered fmi2Discard with `note` (the instance stays usable).
///
/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one writable element.
unsafe fn status_query<M: Model, T>(
    c: Component,
    query: Call,
    (kind, value): (c_int, *mut T),
    answered: Option<StatusAnswer<M, T>>,
    note: &str,
) -> c_int {
    // SAFETY: `c` as with_instance requires; `value` is NULL (refused by out_arg) or points
    // to one writable element: this function's contract.
    unsafe {
        with_instance::<M>(c, query, |inst| {
            inst.require(query)?;
            let call = inst.name(query);
            let asked = StatusKind::from_code(kind);
            match answered {
                Some((answered, read)) if asked == Some(answered) => {
                    *out_arg(call, "value", value)? = read(inst);
                    Ok(Status::Ok)
                }
                _ => {
                    let kind =
                        asked.map_or(format!("{kind}"), |k| format!("{} ({kind})", k.name()));
                    let message = format!("{call}: status kind {kind} is not available; {note}");
                    inst.logger.log(Category::StatusDiscard, &message);
                    Ok(Status::Discard)
                }
            }
        })
    }
}

/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one element.
pub unsafe fn get_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    let answer: StatusAnswer<M, _> = (StatusKind::DoStepStatus, |_| Status::Ok as c_int);
    let note = "only fmi2DoStepStatus, always fmi2OK: fmi2DoStep never returns fmi2Pending";
    // SAFETY: this function's contract, which is status_query's, passed on.
    unsafe { status_query::<M, _>(c, Call::GetStatus(None), (kind, value), Some(answer), note) }
}

/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one element.
pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> c_int {
    let answer: StatusAnswer<M, _> = (StatusKind::LastSuccessfulTime, |i| i.data.time);
    let note = "only fmi2LastSuccessfulTime";
    // SAFETY: this function's contract, which is status_query's, passed on.
    unsafe {
        status_query::<M, _>(
            c,
            Call::GetStatus(Some(Store::Real)),
            (kind, value),
            Some(answer),
            note,
        )
    }
}

/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one element (never written).
pub unsafe fn get_integer_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    let note = "FMI 2.0 defines no integer status";
    // SAFETY: this function's contract, which is status_query's, passed on.
    unsafe {
        status_query::<M, _>(
            c,
            Call::GetStatus(Some(Store::Integer)),
            (kind, value),
            None,
            note,
        )
    }
}

/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one element.
pub unsafe fn get_boolean_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    // The slave never asks the master to end the simulation.
    let answer: StatusAnswer<M, _> = (StatusKind::Terminated, |_| 0);
    let note = "only fmi2Terminated";
    // SAFETY: this function's contract, which is status_query's, passed on.
    unsafe {
        status_query::<M, _>(
            c,
            Call::GetStatus(Some(Store::Boolean)),
            (kind, value),
            Some(answer),
            note,
        )
    }
}

/// # Safety
/// As [`with_instance`]; `value` is NULL or points to one element.
pub unsafe fn get_string_status<M: Model>(
    c: Component,
    kind: c_int,
    value: *mut *const c_char,
) -> c_int {
    // No step is ever pending: an empty, static description.
    let answer: StatusAnswer<M, _> = (StatusKind::PendingStatus, |_| c"".as_ptr());
    let note = "only fmi2PendingStatus";
    // SAFETY: this function's contract, which is status_query's, passed on.
    unsafe {
        status_query::<M, _>(
            c,
            Call::GetStatus(Some(Store::String)),
            (kind, value),
            Some(answer),
            note,
        )
    }
}

// The FMU state functions of both versions: `crate::state`.
pub use crate::state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};

#[cfg(test)]
mod tests {
    use super::{resource_path, resource_path_on};
    use std::path::PathBuf;

    #[test]
    fn windows_drive_letters_keep_their_root() {
        let want = Some(PathBuf::from("C:/fmu dir/resources"));
        assert_eq!(
            resource_path_on("file:///C:/fmu%20dir/resources", true),
            want
        );
        assert_eq!(resource_path_on("file:/C:/fmu%20dir/resources", true), want);
        assert_eq!(resource_path_on("C:/fmu dir/resources", true), want);
        // Elsewhere /C:/x is an ordinary absolute path.
        assert_eq!(
            resource_path_on("file:///C:/x", false),
            Some(PathBuf::from("/C:/x"))
        );
    }

    #[test]
    fn resource_locations_as_tools_send_them() {
        let want = Some(PathBuf::from("/tmp/fmu dir/resources"));
        assert_eq!(resource_path("file:///tmp/fmu%20dir/resources"), want);
        assert_eq!(resource_path("file:////tmp/fmu%20dir/resources"), want);
        assert_eq!(resource_path("file:/tmp/fmu%20dir/resources"), want);
        assert_eq!(
            resource_path("file://localhost/tmp/fmu%20dir/resources"),
            want
        );
        assert_eq!(resource_path("/tmp/fmu dir/resources"), want);
        assert_eq!(resource_path("file:"), None);
    }
}
