//! The FMI 3.0 C boundary: one generic function per entry point of `fmi3Functions.h`
//! that a co-simulation FMU of ours serves, over the same [`Instance`] as FMI 2.0 (state
//! machine table [`crate::rules::FMI3`]). [`crate::export_fmi3!`] turns them into the
//! `#[no_mangle]` `fmi3*` symbols beside the `fmi2*` ones of the same binary.
//!
//! Every function is total, as the FMI 2.0 ones: NULL pointers, `nValues` that does not
//! match, unknown value references, NaN/Inf, a wrong state and panics end in `fmi3Error`
//! (or `fmi3Fatal` for a panic) with the reason logged, never in a crash.
//!
//! FMI 3.0 booleans are C `bool`; they are taken as `u8` (same size and passing) and read
//! as `!= 0`, so a caller's stray byte is no undefined behaviour here.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::{self, out_arg, slice, slice_mut, string_arg, with_instance, Status};
use crate::fmi3_description::instantiation_token;
use crate::instance::{CallResult, Instance};
use crate::logger::{Callback, Category, LogMessageFn, Logger};
use crate::model::Model;
use crate::rules::{Call, FMI3};
use crate::variable::Store;
use crate::vr3::{self, Vr3};

/// `fmi3Instance`.
pub type Fmi3Instance = *mut c_void;
/// `fmi3IntermediateUpdateCallback`: accepted, never called (no intermediate updates).
pub type IntermediateUpdateFn =
    unsafe extern "C" fn(*mut c_void, f64, bool, bool, bool, bool, *mut bool, *mut f64);

/// What `fmi3GetVersion` answers.
pub static VERSION: &CStr = c"3.0";

/// A logger for the reason an instantiation is refused (before any instance exists).
///
/// # Safety
/// `name` is NULL or a NUL-terminated string valid for the call.
unsafe fn early_logger(
    name: *const c_char,
    environment: *mut c_void,
    log: Option<LogMessageFn>,
    logging_on: bool,
) -> Logger {
    // SAFETY: `name` is NULL or a C string, by this function's contract, which is
    // string_arg's.
    let name = unsafe { string_arg(name) }.unwrap_or_default();
    Logger::new(log.map(Callback::Fmi3), environment, &name, logging_on)
}

/// `fmi3InstantiateCoSimulation`: NULL, with the reason logged (when there is a logger),
/// for a wrong instantiationToken, an empty instance name, `eventModeUsed` (the FMU
/// declares `hasEventMode="false"`) or required intermediate variables (it has none).
/// The intermediate-update callback and `earlyReturnAllowed` are accepted: our steps
/// never return early and have no intermediate points. A NULL logger is allowed in FMI
/// 3.0; such an instance logs nothing.
///
/// # Safety
/// Pointer arguments must be NULL or valid as FMI 3.0 specifies.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: u8,
    logging_on: u8,
    event_mode_used: u8,
    _early_return_allowed: u8,
    _required: *const u32,
    n_required: usize,
    environment: *mut c_void,
    log: Option<LogMessageFn>,
    _intermediate_update: Option<IntermediateUpdateFn>,
) -> Fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: each string argument is NULL or a NUL-terminated string valid for the
        // call (this function's contract, FMI 3.0's for fmi3InstantiateCoSimulation);
        // string_arg copies it and reads nothing else.
        let (name, given, resources) = unsafe {
            (
                string_arg(instance_name).unwrap_or_default(),
                string_arg(token),
                string_arg(resource_path),
            )
        };
        let logger = Logger::new(
            log.map(Callback::Fmi3),
            environment,
            if name.is_empty() {
                M::INFO.identifier
            } else {
                &name
            },
            logging_on != 0,
        );
        let refuse = |why: String| {
            let message = format!("fmi3InstantiateCoSimulation: {why}");
            logger.log(Category::StatusError, &message);
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("instanceName is NULL or empty".into());
        }
        if event_mode_used != 0 {
            return refuse(format!("eventModeUsed is true, but {} has no event mode (hasEventMode=\"false\"): its steps never need event handling", M::INFO.identifier));
        }
        if n_required != 0 {
            return refuse(format!("{n_required} required intermediate variables requested; {} has no intermediate updates (providesIntermediateUpdate=\"false\")", M::INFO.identifier));
        }
        let expected = instantiation_token::<M>();
        if given.as_deref() != Some(expected.as_str()) {
            return refuse(format!(
                "instantiationToken {:?} does not match this binary's {expected}; the modelDescription.xml belongs to another build",
                given.unwrap_or_default()
            ));
        }
        let resources = resources.and_then(|l| resource_dir(&l));
        let instance: Instance<M> = Instance::new(&FMI3, expected, logger, resources);
        Box::into_raw(Box::new(instance)) as Fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// FMI 3.0's `resourcePath` is a plain path of the platform (with a trailing separator),
/// not a URI: it is taken as it is, so a `%` in a folder name stays a `%`. A `file:` URI,
/// which an FMI 2.0 habit might send, is read as FMI 2.0's `fmuResourceLocation` is.
pub fn resource_dir(location: &str) -> Option<std::path::PathBuf> {
    if location.is_empty() {
        None
    } else if location.starts_with("file:") {
        ffi::resource_path(location)
    } else {
        Some(std::path::PathBuf::from(location))
    }
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateScheduledExecution`: NULL, with the
/// reason logged.
///
/// # Safety
/// As [`instantiate_co_simulation`].
pub unsafe fn instantiate_other<M: Model>(
    call: &str,
    instance_name: *const c_char,
    environment: *mut c_void,
    log: Option<LogMessageFn>,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `instance_name` is NULL or a C string (this function's contract, which is
        // early_logger's).
        let logger = unsafe { early_logger(instance_name, environment, log, true) };
        let message = format!(
            "{call}: {} is a co-simulation FMU only (the modelDescription has no <ModelExchange> or <ScheduledExecution>)",
            M::INFO.identifier
        );
        logger.log(Category::StatusError, &message);
    }));
    std::ptr::null_mut()
}

/// `fmi3EnterInitializationMode`: the experiment (start, stop; the tolerance is checked
/// and unused: our models integrate to their own tolerances) and the state change.
///
/// # Safety
/// As [`with_instance`].
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Fmi3Instance,
    tolerance_defined: u8,
    tolerance: f64,
    start: f64,
    stop_defined: u8,
    stop: f64,
) -> c_int {
    // SAFETY: `c` as with_instance requires (this function's contract); no other pointer.
    unsafe {
        with_instance::<M>(c, Call::EnterInitializationMode, |inst| {
            inst.require(Call::EnterInitializationMode)?;
            if tolerance_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
                return Err(format!(
                    "fmi3EnterInitializationMode: tolerance {tolerance} is not a finite number > 0"
                ));
            }
            inst.setup_experiment(start, (stop_defined != 0).then_some(stop))?;
            inst.enter_initialization_mode()
        })
    }
}

/// Checks `nValues` (every variable of ours is a scalar) and decodes each FMI 3.0 value
/// reference to its FMI 2.0-style reference in `store`; None is `time`, which only
/// Float64 getters may name.
fn decode_refs<M: Model>(
    inst: &Instance<M>,
    call: Call,
    vrs: &[u32],
    n_values: usize,
) -> Result<Vec<Option<u32>>, String> {
    let name = inst.name(call);
    if n_values != vrs.len() {
        return Err(format!("{name}: nValues is {n_values}, but {} value references of scalar variables need exactly {} values", vrs.len(), vrs.len()));
    }
    let store = match call {
        Call::Get(s) | Call::Set(s) => s,
        _ => unreachable!("decode_refs is for getters and setters"),
    };
    let mut refs = Vec::with_capacity(vrs.len());
    for &vr in vrs {
        match vr3::decode(vr) {
            Some(Vr3::Time) if call == Call::Get(Store::Real) => refs.push(None),
            Some(Vr3::Time) => {
                return Err(format!(
                    "{name}: value reference {vr} is the independent variable time, which {}",
                    if matches!(call, Call::Set(_)) {
                        "cannot be set"
                    } else {
                        "is a Float64"
                    }
                ))
            }
            Some(Vr3::Variable(s, vr2)) if inst.lookup(name, s, vr2).is_ok() => {
                if s != store {
                    let v = inst.lookup(name, s, vr2)?;
                    return Err(format!(
                        "{name}: value reference {vr} is {}, a{} {} variable, not {}",
                        v.name,
                        if s == Store::Integer { "n" } else { "" },
                        vr3::type_name(s),
                        vr3::type_name(store)
                    ));
                }
                refs.push(Some(vr2));
            }
            _ => return Err(format!("{name}: unknown value reference {vr}")),
        }
    }
    Ok(refs)
}

/// The per-store references of `refs` without `time`.
fn variables(refs: &[Option<u32>]) -> Vec<u32> {
    refs.iter().flatten().copied().collect()
}

/// What every typed getter shares: the call checked through [`with_instance`], the
/// value references decoded (`None` for `time`), the output array; `body` fills it.
///
/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
unsafe fn get_values<M: Model, T>(
    c: Fmi3Instance,
    store: Store,
    (vr, n_vr): (*const u32, usize),
    (values, n_values): (*mut T, usize),
    body: impl FnOnce(&mut Instance<M>, &[Option<u32>], &mut [T]) -> CallResult,
) -> c_int {
    let call = Call::Get(store);
    // SAFETY: `c` as with_instance requires; `vr` holds `n_vr` value references and `values`
    // room for `n_values` results, two separate arrays: this function's contract (FMI
    // 3.0's for fmi3Get*), passed on; slice and slice_mut refuse NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, call, |inst| {
            let name = inst.name(call);
            let vrs = slice(name, "valueReferences", vr, n_vr)?;
            let out = slice_mut(name, "values", values, n_values)?;
            let refs = decode_refs(inst, call, vrs, n_values)?;
            body(inst, &refs, out)
        })
    }
}

/// What every typed setter shares: the call checked through [`with_instance`], the value
/// references decoded to the store's own and as given, the values; `body` sets them.
///
/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
unsafe fn set_values<M: Model, T>(
    c: Fmi3Instance,
    store: Store,
    (vr, n_vr): (*const u32, usize),
    (values, n_values): (*const T, usize),
    body: impl FnOnce(&mut Instance<M>, &[u32], &[u32], &[T]) -> CallResult,
) -> c_int {
    let call = Call::Set(store);
    // SAFETY: `c` as with_instance requires; `vr` holds `n_vr` and `values` `n_values`
    // elements, only read: this function's contract (FMI 3.0's for fmi3Set*), passed on;
    // slice refuses NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, call, |inst| {
            let name = inst.name(call);
            let vrs = slice(name, "valueReferences", vr, n_vr)?;
            let given = slice(name, "values", values, n_values)?;
            let vr2 = variables(&decode_refs(inst, call, vrs, n_values)?);
            body(inst, &vr2, vrs, given)
        })
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn get_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> c_int {
    // SAFETY: get_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        get_values::<M, _>(
            c,
            Store::Real,
            (vr, n_vr),
            (values, n_values),
            |inst, refs, out| {
                let vr2 = variables(refs);
                let mut got = vec![0.0; vr2.len()];
                let status = inst.get_real(&vr2, &mut got)?;
                let mut got = got.into_iter();
                for (o, r) in out.iter_mut().zip(refs) {
                    *o = match r {
                        None => inst.data.time,
                        Some(_) => got.next().unwrap_or_default(),
                    };
                }
                Ok(status)
            },
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn get_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *mut i32,
    n_values: usize,
) -> c_int {
    // SAFETY: get_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        get_values::<M, _>(
            c,
            Store::Integer,
            (vr, n_vr),
            (values, n_values),
            |inst, refs, out| inst.get_integer(&variables(refs), out),
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn get_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *mut u8,
    n_values: usize,
) -> c_int {
    // SAFETY: get_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        get_values::<M, _>(
            c,
            Store::Boolean,
            (vr, n_vr),
            (values, n_values),
            |inst, refs, out| {
                let vr2 = variables(refs);
                let mut got = vec![false; vr2.len()];
                let status = inst.get_boolean(&vr2, &mut got)?;
                for (o, b) in out.iter_mut().zip(got) {
                    *o = b as u8;
                }
                Ok(status)
            },
        )
    }
}

/// # Safety
/// As [`with_instance`]; arrays as [`get_float64`]. The strings stay valid until the next
/// `fmi3GetString` on this instance.
pub unsafe fn get_string<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> c_int {
    // SAFETY: get_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged. The pointers written out point into
    // `inst.string_out`, which keeps them until the next fmi3GetString of this instance.
    unsafe {
        get_values::<M, _>(
            c,
            Store::String,
            (vr, n_vr),
            (values, n_values),
            |inst, refs, out| {
                let strings = inst.get_string(&variables(refs))?;
                inst.string_out = strings
                    .into_iter()
                    .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
                    .collect();
                for (o, s) in out.iter_mut().zip(&inst.string_out) {
                    *o = s.as_ptr();
                }
                Ok(Status::Ok)
            },
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn set_float64<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *const f64,
    n_values: usize,
) -> c_int {
    // SAFETY: set_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        set_values::<M, _>(
            c,
            Store::Real,
            (vr, n_vr),
            (values, n_values),
            |inst, vr2, _, given| inst.set_real(vr2, given),
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn set_int32<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *const i32,
    n_values: usize,
) -> c_int {
    // SAFETY: set_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        set_values::<M, _>(
            c,
            Store::Integer,
            (vr, n_vr),
            (values, n_values),
            |inst, vr2, _, given| inst.set_integer(vr2, given),
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` elements.
pub unsafe fn set_boolean<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *const u8,
    n_values: usize,
) -> c_int {
    // SAFETY: set_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged.
    unsafe {
        set_values::<M, _>(
            c,
            Store::Boolean,
            (vr, n_vr),
            (values, n_values),
            |inst, vr2, _, given| {
                let bools: Vec<bool> = given.iter().map(|&b| b != 0).collect();
                inst.set_boolean(vr2, &bools)
            },
        )
    }
}

/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` and `values` `n_values` C strings.
pub unsafe fn set_string<M: Model>(
    c: Fmi3Instance,
    vr: *const u32,
    n_vr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> c_int {
    let name = Call::Set(Store::String);
    // SAFETY: set_values asks what this function's contract promises (`c` NULL or a live
    // instance of this library, `vr` holding `n_vr` and `values` `n_values` elements), and
    // the arguments are passed on unchanged; each of the `n_values` pointers is NULL
    // (refused) or a C string (the same contract), which string_arg copies.
    unsafe {
        set_values::<M, _>(
            c,
            Store::String,
            (vr, n_vr),
            (values, n_values),
            |inst, vr2, vrs, ptrs| {
                let name = inst.name(name);
                let mut strings = Vec::with_capacity(ptrs.len());
                for (&p, &r) in ptrs.iter().zip(vrs) {
                    strings.push(string_arg(p).ok_or_else(|| {
                        format!("{name}: value for value reference {r} is NULL or not UTF-8")
                    })?);
                }
                inst.set_string(vr2, strings)
            },
        )
    }
}

/// `fmi3DoStep`: the 2.0 step (same clock and checks), then the out-arguments: never an
/// event, never a request to terminate, never an early return; `lastSuccessfulTime` is
/// the instance's time after the step (before it, when the step failed).
///
/// # Safety
/// As [`with_instance`]; the four out-pointers point to one element each.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Fmi3Instance,
    current: f64,
    step: f64,
    no_set_prior: u8,
    event_handling_needed: *mut u8,
    terminate_simulation: *mut u8,
    early_return: *mut u8,
    last_successful_time: *mut f64,
) -> c_int {
    // SAFETY: `c` as with_instance requires; each out-pointer is NULL or one writable
    // element (this function's contract, FMI 3.0's for fmi3DoStep); out_arg refuses NULL
    // and misalignment. Each reference it makes lives for one write, so out-arguments
    // that share memory alias nothing.
    unsafe {
        with_instance::<M>(c, Call::DoStep, |inst| {
            let name = inst.name(Call::DoStep);
            let flags = [
                (event_handling_needed, "eventHandlingNeeded"),
                (terminate_simulation, "terminateSimulation"),
                (early_return, "earlyReturn"),
            ];
            for (flag, what) in flags {
                *out_arg(name, what, flag)? = 0;
            }
            // Checked before the step, written after it.
            out_arg(name, "lastSuccessfulTime", last_successful_time)?;
            let result = inst.do_step(current, step, no_set_prior != 0);
            *out_arg(name, "lastSuccessfulTime", last_successful_time)? = inst.data.time;
            result
        })
    }
}

/// A getter or setter of a type none of our variables has (Float32, the 8- to 64-bit
/// integers but Int32, Binary, Clock): no value reference can name one, so any is
/// refused by number; none at all is a successful call.
///
/// # Safety
/// As [`with_instance`]; `vr` holds `n_vr` elements.
pub unsafe fn no_such_type<M: Model>(
    c: Fmi3Instance,
    call: &'static str,
    type_name: &str,
    vr: *const u32,
    n_vr: usize,
) -> c_int {
    // SAFETY: `c` as with_instance requires, `vr` holds `n_vr` value references (this
    // function's contract); slice refuses NULL and misaligned arrays.
    unsafe {
        with_instance::<M>(c, Call::Named(call), |_| {
            let vrs = slice(call, "valueReferences", vr, n_vr)?;
            match vrs.first() {
                None => Ok(Status::Ok),
                Some(first) => Err(format!(
                    "{call}: value reference {first} is no {type_name} variable: {} has none",
                    M::INFO.identifier
                )),
            }
        })
    }
}

/// fmi3GetNumberOfContinuousStates / fmi3GetNumberOfEventIndicators: a co-simulation
/// FMU of ours exposes neither, so the answer is 0.
///
/// # Safety
/// As [`with_instance`]; `count` points to one element.
pub unsafe fn zero_count<M: Model>(
    c: Fmi3Instance,
    call: &'static str,
    count: *mut usize,
) -> c_int {
    // SAFETY: `c` as with_instance requires, `count` NULL or one writable element (this
    // function's contract); out_arg refuses NULL and misalignment.
    unsafe {
        with_instance::<M>(c, Call::Named(call), |_| {
            *out_arg(call, "count", count)? = 0;
            Ok(Status::Ok)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::resource_dir;
    use std::path::PathBuf;

    #[test]
    fn resource_paths_are_plain_paths_and_uris_still_work() {
        assert_eq!(
            resource_dir("/tmp/100%25 done/resources/"),
            Some(PathBuf::from("/tmp/100%25 done/resources/"))
        );
        assert_eq!(
            resource_dir("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(resource_dir(""), None);
    }
}
