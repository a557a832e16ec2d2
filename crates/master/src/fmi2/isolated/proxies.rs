//! The proxies of an isolated [`Binary`]'s function table: C functions of the FMI 2.0
//! signatures whose component is a [`Remote`], each call a request to the instance's
//! host process.
//!
//! Their contract is that of the FMI 2.0 function each stands for: `c` NULL or a live
//! component of [`proxy_instantiate`], used by one call at a time (the master's Instance
//! guarantees both: see its invariant); every array holds the `n` elements passed; every
//! string is NULL or NUL-terminated. NULL components and NULL arrays with a length are
//! refused with fmi2Error. Each SAFETY note says which part of the contract it relies on.

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_uint, CString};

use super::process::{HostProcess, Shared};
use super::remote::Remote;
use super::{Isolated, Reply, Request};
use crate::calls::lossy;
use crate::fmi2::binding::{
    Binary, CallbackFunctions, Component, FmuState, Functions, Status, CO_SIMULATION, ERROR, OK,
};

/// The instantiate function of an isolated binary: spawns the host process and asks it
/// to instantiate. `fmi2Instantiate` carries no handle on its library, so it is taken
/// from the binary here rather than through the function table.
pub fn instantiate_with(
    binary: &Binary,
) -> unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component {
    let isolated = binary.isolation.clone().expect("an isolated binary");
    PENDING.with(|p| *p.borrow_mut() = Some(isolated));
    proxy_instantiate
}

thread_local! {
    /// The library the next [`proxy_instantiate`] on this thread hosts.
    static PENDING: RefCell<Option<Isolated>> = const { RefCell::new(None) };
    /// Inside [`together`]: the host process the instances made there share, once the
    /// first has started it.
    static TOGETHER: RefCell<Option<Option<Shared>>> = const { RefCell::new(None) };
}

/// Runs `make`, inside which the isolated instances this thread makes share one host
/// process (`--isolate=together`: the system's FMUs apart from the master, not from
/// each other), started by the first of them and ended once the last is freed.
pub fn together<T>(make: impl FnOnce() -> T) -> T {
    struct Scope(Option<Option<Shared>>);
    impl Drop for Scope {
        fn drop(&mut self) {
            let outer = self.0.take();
            TOGETHER.with(|t| *t.borrow_mut() = outer);
        }
    }
    let _scope = Scope(TOGETHER.with(|t| t.borrow_mut().replace(None)));
    make()
}

/// The shared host the next instance joins inside [`together`] (started now for the
/// first); `None` outside, where each instance has a host of its own.
fn shared_host(isolated: &Isolated) -> Result<Option<Shared>, String> {
    let current = TOGETHER.with(|t| t.borrow().clone());
    match current {
        None => Ok(None),
        Some(Some(host)) if host.lock().ended().is_none() => Ok(Some(host)),
        Some(_) => {
            let host = HostProcess::start(&isolated.isolation, None)?;
            TOGETHER.with(|t| *t.borrow_mut() = Some(Some(host.clone())));
            Ok(Some(host))
        }
    }
}

/// Proxy of fmi2Instantiate (through [`instantiate_with`]): spawns the host process and
/// has it instantiate the FMU.
///
/// # Safety
/// fmi2Instantiate's contract: the strings NULL or NUL-terminated, `callbacks` NULL or
/// valid for the instance's life (Instance::instantiate boxes them beside the instance).
unsafe extern "C" fn proxy_instantiate(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    resources: *const c_char,
    callbacks: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    let Some(isolated) = PENDING.with(|p| p.borrow_mut().take()) else {
        return std::ptr::null_mut();
    };
    // SAFETY: `callbacks` is NULL or the importer's fmi2CallbackFunctions, valid for the
    // instance's life (this function's contract): the logger and environment copied out of
    // it into the Remote are used no longer than that.
    let Some(callbacks) = (unsafe { callbacks.as_ref() }) else {
        return std::ptr::null_mut();
    };
    if kind != CO_SIMULATION {
        return std::ptr::null_mut();
    }
    // SAFETY: NULL or C strings valid for the call (this function's contract), copied here.
    let (name, guid, resources) = unsafe {
        (
            lossy(name),
            lossy(guid),
            (!resources.is_null()).then(|| lossy(resources)),
        )
    };
    let started = shared_host(&isolated).and_then(|host| {
        Remote::start(
            &isolated,
            host,
            &name,
            callbacks.logger,
            callbacks.component_environment,
        )
    });
    let mut remote = match started {
        Ok(remote) => remote,
        Err(message) => {
            if let Some(logger) = callbacks.logger {
                let (n, m) = (
                    CString::new(name).unwrap_or_default(),
                    CString::new(message).unwrap_or_default(),
                );
                // SAFETY: the importer's logger with its own environment (valid, by this
                // function's contract); the strings are CStrings alive across the call,
                // and "%s" consumes the one vararg, a C string.
                unsafe {
                    logger(
                        callbacks.component_environment,
                        n.as_ptr(),
                        ERROR,
                        c"logStatusError".as_ptr(),
                        c"%s".as_ptr(),
                        m.as_ptr(),
                    )
                };
            }
            return std::ptr::null_mut();
        }
    };
    let request = Request::Instantiate {
        name,
        guid,
        resources,
        logging_on: logging_on != 0,
    };
    let reply = remote.call("fmi2Instantiate", request);
    if reply.status != OK {
        remote.discard();
        return std::ptr::null_mut();
    }
    Box::into_raw(Box::new(remote)) as Component
}

/// The Remote behind a proxy's component; `None` for NULL, which every proxy answers
/// with fmi2Error.
///
/// # Safety
/// `c` is NULL or a component [`proxy_instantiate`] returned and [`proxy_free_instance`]
/// has not freed, not in use by another call for `'a` (the proxies' contract, FMI 2.0's
/// for the function each stands for).
unsafe fn remote<'a>(c: Component) -> Option<&'a mut Remote> {
    // SAFETY: a non-NULL `c` is the Box<Remote> of proxy_instantiate, alive and aligned,
    // and nothing else references it for `'a` (this function's contract).
    unsafe { (c as *mut Remote).as_mut() }
}

/// A C array argument of the master's as a slice; `None` when it is NULL with `n > 0`.
///
/// # Safety
/// A non-NULL `p` points to `n` initialised, aligned elements valid for `'a`.
unsafe fn values<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match (n, p.is_null()) {
        (0, _) => Some(&[]),
        (_, true) => None,
        // SAFETY: not NULL, so `n` valid, aligned elements by this function's contract.
        _ => Some(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// An output array of the master's as a slice; `None` when it is NULL with `n > 0`.
///
/// # Safety
/// A non-NULL `p` points to `n` aligned, writable elements that nothing else references
/// for `'a`.
unsafe fn values_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    match (n, p.is_null()) {
        (0, _) => Some(&mut []),
        (_, true) => None,
        // SAFETY: not NULL, so `n` writable, unaliased elements by this function's contract.
        _ => Some(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

/// fmi2Error for a NULL array with a length, said through the instance's logger.
fn null_array(r: &Remote, call: &str) -> Status {
    r.log(
        ERROR,
        "logStatusError",
        &format!("{call}: an array argument is NULL but its length is not 0"),
    );
    ERROR
}

/// Copies a reply's values into the caller's array when the host answered one per
/// reference (it does unless the call failed).
fn fill<T: Copy>(out: &mut [T], got: &[T]) {
    if got.len() == out.len() {
        out.copy_from_slice(got);
    }
}

/// Proxy of fmi2FreeInstance: the host frees its instance and exits.
///
/// # Safety
/// `c` is NULL or a live component of [`proxy_instantiate`], not used again afterwards.
unsafe extern "C" fn proxy_free_instance(c: Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL `c` is the Box<Remote> of proxy_instantiate, not freed yet and
    // not used again (this function's contract), so the box may be taken back.
    unsafe { Box::from_raw(c as *mut Remote) }.free();
}

unsafe extern "C" fn proxy_set_debug_logging(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    // SAFETY: `c` as remote requires; `categories` holds `n` pointers, each NULL or a C
    // string: the proxies' contract.
    let (Some(r), Some(categories)) = (unsafe { (remote(c), values(categories, n)) }) else {
        return ERROR;
    };
    // SAFETY: each pointer is NULL or a C string valid for the call (the same contract).
    let categories = categories.iter().map(|&p| unsafe { lossy(p) }).collect();
    let request = Request::SetDebugLogging {
        on: on != 0,
        categories,
    };
    r.call("fmi2SetDebugLogging", request).status
}

unsafe extern "C" fn proxy_setup_experiment(
    c: Component,
    tolerance_defined: c_int,
    tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> Status {
    // SAFETY: `c` as remote requires (the proxies' contract).
    let Some(r) = (unsafe { remote(c) }) else {
        return ERROR;
    };
    let request = Request::SetupExperiment {
        tolerance: (tolerance_defined != 0).then_some(tolerance),
        start,
        stop: (stop_defined != 0).then_some(stop),
    };
    r.call("fmi2SetupExperiment", request).status
}

macro_rules! simple {
    ($($name:ident => $call:literal, $request:ident;)*) => {
        $(unsafe extern "C" fn $name(c: Component) -> Status {
            // SAFETY: `c` as remote requires (the proxies' contract).
            match unsafe { remote(c) } {
                Some(r) => r.call($call, Request::$request).status,
                None => ERROR,
            }
        })*
    };
}

simple! {
    proxy_enter_initialization_mode => "fmi2EnterInitializationMode", EnterInitializationMode;
    proxy_exit_initialization_mode => "fmi2ExitInitializationMode", ExitInitializationMode;
    proxy_terminate => "fmi2Terminate", Terminate;
    proxy_reset => "fmi2Reset", Reset;
}

/// A get proxy: the `n` references at `vr` asked of the host with `request`, the answer
/// (`pick` of the reply, converted by `convert`) written to `out`.
///
/// # Safety
/// The proxies' contract: `c` as [`remote`] requires, `vr` and `out` hold `n` elements.
unsafe fn get<T, G: Copy>(
    (c, call): (Component, &'static str),
    (vr, n, out): (*const c_uint, usize, *mut T),
    request: fn(Vec<u32>) -> Request,
    pick: fn(&Reply) -> &[G],
    convert: fn(G) -> T,
) -> Status {
    // SAFETY: `c` as remote requires, `vr` and `out` two arrays of `n` elements (this
    // function's contract); values(_mut) refuse NULL with a length.
    let (r, vrs, out) = match unsafe { (remote(c), values(vr, n), values_mut(out, n)) } {
        (Some(r), Some(vrs), Some(out)) => (r, vrs, out),
        (Some(r), _, _) => return null_array(r, call),
        (None, _, _) => return ERROR,
    };
    let reply = r.call(call, request(vrs.to_vec()));
    let got = pick(&reply);
    if got.len() == out.len() {
        out.iter_mut().zip(got).for_each(|(o, &g)| *o = convert(g));
    }
    reply.status
}

unsafe extern "C" fn proxy_get_real(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut f64,
) -> Status {
    // SAFETY: the proxies' contract, which is get's, passed on unchanged.
    unsafe {
        get(
            (c, "fmi2GetReal"),
            (vr, n, out),
            Request::GetReal,
            |r| &r.reals,
            |x| x,
        )
    }
}

unsafe extern "C" fn proxy_get_integer(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> Status {
    // SAFETY: the proxies' contract, which is get's, passed on unchanged.
    unsafe {
        get(
            (c, "fmi2GetInteger"),
            (vr, n, out),
            Request::GetInteger,
            |r| &r.integers,
            |x| x,
        )
    }
}

unsafe extern "C" fn proxy_get_boolean(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> Status {
    // SAFETY: the proxies' contract, which is get's, passed on unchanged.
    unsafe {
        get(
            (c, "fmi2GetBoolean"),
            (vr, n, out),
            Request::GetBoolean,
            |r| &r.booleans,
            |b| b as c_int,
        )
    }
}

unsafe extern "C" fn proxy_get_string(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut *const c_char,
) -> Status {
    // SAFETY: `c` as remote requires, `vr` and `out` two arrays of `n` elements (the
    // proxies' contract); values(_mut) refuse NULL with a length.
    let (r, vrs, out) = match unsafe { (remote(c), values(vr, n), values_mut(out, n)) } {
        (Some(r), Some(vrs), Some(out)) => (r, vrs, out),
        (Some(r), _, _) => return null_array(r, "fmi2GetString"),
        (None, _, _) => return ERROR,
    };
    let reply = r.call("fmi2GetString", Request::GetString(vrs.to_vec()));
    fill(out, &r.keep_strings(&reply.strings));
    reply.status
}

/// A set proxy: the `n` references at `vr` and values at `v`, sent with `request`.
///
/// # Safety
/// The proxies' contract: `c` as [`remote`] requires, `vr` and `v` hold `n` elements.
unsafe fn set<T, S>(
    (c, call): (Component, &'static str),
    (vr, n, v): (*const c_uint, usize, *const T),
    request: fn(Vec<u32>, Vec<S>) -> Request,
    convert: impl Fn(&T) -> S,
) -> Status {
    // SAFETY: `c` as remote requires, `vr` and `v` two arrays of `n` elements (this
    // function's contract); values refuses NULL with a length.
    let (r, vrs, given) = match unsafe { (remote(c), values(vr, n), values(v, n)) } {
        (Some(r), Some(vrs), Some(given)) => (r, vrs, given),
        (Some(r), _, _) => return null_array(r, call),
        (None, _, _) => return ERROR,
    };
    let request = request(vrs.to_vec(), given.iter().map(convert).collect());
    r.set(call, request)
}

unsafe extern "C" fn proxy_set_real(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const f64,
) -> Status {
    // SAFETY: the proxies' contract, which is set's, passed on unchanged.
    unsafe { set((c, "fmi2SetReal"), (vr, n, v), Request::SetReal, |&x| x) }
}

unsafe extern "C" fn proxy_set_integer(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const c_int,
) -> Status {
    // SAFETY: the proxies' contract, which is set's, passed on unchanged.
    unsafe {
        set(
            (c, "fmi2SetInteger"),
            (vr, n, v),
            Request::SetInteger,
            |&x| x,
        )
    }
}

unsafe extern "C" fn proxy_set_boolean(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const c_int,
) -> Status {
    // SAFETY: the proxies' contract, which is set's, passed on unchanged.
    unsafe {
        set(
            (c, "fmi2SetBoolean"),
            (vr, n, v),
            Request::SetBoolean,
            |&b| b != 0,
        )
    }
}

unsafe extern "C" fn proxy_set_string(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const *const c_char,
) -> Status {
    // SAFETY: the proxies' contract, which is set's, passed on unchanged; each of the `n`
    // value pointers is NULL or a C string valid for the call (the same contract), which
    // lossy copies.
    unsafe {
        set((c, "fmi2SetString"), (vr, n, v), Request::SetString, |&p| {
            lossy(p)
        })
    }
}

unsafe extern "C" fn proxy_do_step(c: Component, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    // SAFETY: `c` as remote requires (the proxies' contract).
    match unsafe { remote(c) } {
        Some(r) => r.step(t, h),
        None => ERROR,
    }
}

/// Starts `fmi2DoStep` of an isolated instance without waiting for it
/// ([`Instance::start_step`]); `false` when its host is gone (or `c` is NULL).
///
/// # Safety
/// `c` is NULL or a live component of an isolated binary, not in use by another call.
pub unsafe fn begin_step(c: Component, t: f64, h: f64) -> bool {
    // SAFETY: `c` as remote requires (this function's contract).
    unsafe { remote(c) }.is_some_and(|r| r.begin_step(t, h))
}

/// The status of the step [`begin_step`] started.
///
/// # Safety
/// As [`begin_step`].
pub unsafe fn finish_step(c: Component) -> Status {
    // SAFETY: `c` as remote requires (this function's contract).
    unsafe { remote(c) }.map_or(ERROR, Remote::finish_step)
}

unsafe extern "C" fn proxy_get_real_status(c: Component, kind: c_int, out: *mut f64) -> Status {
    // SAFETY: `c` as remote requires, `out` NULL or one writable f64 (the proxies'
    // contract).
    let (r, out) = match unsafe { (remote(c), values_mut(out, 1)) } {
        (Some(r), Some(out)) => (r, out),
        (Some(r), None) => return null_array(r, "fmi2GetRealStatus"),
        (None, _) => return ERROR,
    };
    let reply = r.call("fmi2GetRealStatus", Request::GetRealStatus(kind));
    fill(out, &reply.reals);
    reply.status
}

unsafe extern "C" fn proxy_get_boolean_status(
    c: Component,
    kind: c_int,
    out: *mut c_int,
) -> Status {
    // SAFETY: `c` as remote requires, `out` NULL or one writable int (the proxies'
    // contract).
    let (r, out) = match unsafe { (remote(c), values_mut(out, 1)) } {
        (Some(r), Some(out)) => (r, out),
        (Some(r), None) => return null_array(r, "fmi2GetBooleanStatus"),
        (None, _) => return ERROR,
    };
    let reply = r.call("fmi2GetBooleanStatus", Request::GetBooleanStatus(kind));
    let raw: Vec<c_int> = reply.booleans.iter().map(|&b| b as c_int).collect();
    fill(out, &raw);
    reply.status
}

/// What isolation does not carry: FMU states (pointers into the host's memory),
/// derivatives, asynchronous steps. Answered fmi2Error with the reason.
///
/// # Safety
/// `c` as [`remote`] requires.
unsafe fn unsupported(c: Component, call: &str) -> Status {
    // SAFETY: `c` as remote requires (this function's contract).
    if let Some(r) = unsafe { remote(c) } {
        r.log(
            ERROR,
            "logStatusError",
            &format!("{call} is not available for an isolated FMU"),
        );
    }
    ERROR
}

/// The proxies of what isolation does not carry: each reads only `c`.
macro_rules! unsupported {
    ($($name:ident ( $($arg:ty),* ) => $call:literal;)*) => {
        $(unsafe extern "C" fn $name(c: Component, $(_: $arg),*) -> Status {
            // SAFETY: `c` as remote requires (the proxies' contract); the other arguments
            // are not touched.
            unsafe { unsupported(c, $call) }
        })*
    };
}

unsupported! {
    proxy_get_fmu_state(*mut FmuState) => "fmi2GetFMUstate";
    proxy_set_fmu_state(FmuState) => "fmi2SetFMUstate";
    proxy_free_fmu_state(*mut FmuState) => "fmi2FreeFMUstate";
    proxy_serialized_fmu_state_size(FmuState, *mut usize) => "fmi2SerializedFMUstateSize";
    proxy_serialize_fmu_state(FmuState, *mut c_char, usize) => "fmi2SerializeFMUstate";
    proxy_deserialize_fmu_state(*const c_char, usize, *mut FmuState) => "fmi2DeSerializeFMUstate";
    proxy_get_directional_derivative(*const c_uint, usize, *const c_uint, usize, *const f64, *mut f64)
        => "fmi2GetDirectionalDerivative";
    proxy_set_real_input_derivatives(*const c_uint, usize, *const c_int, *const f64)
        => "fmi2SetRealInputDerivatives";
    proxy_get_real_output_derivatives(*const c_uint, usize, *const c_int, *mut f64)
        => "fmi2GetRealOutputDerivatives";
    proxy_cancel_step() => "fmi2CancelStep";
    proxy_get_status(c_int, *mut Status) => "fmi2GetStatus";
    proxy_get_integer_status(c_int, *mut c_int) => "fmi2GetIntegerStatus";
    proxy_get_string_status(c_int, *mut *const c_char) => "fmi2GetStringStatus";
}

unsafe extern "C" fn proxy_get_types_platform() -> *const c_char {
    c"default".as_ptr()
}
unsafe extern "C" fn proxy_get_version() -> *const c_char {
    c"2.0".as_ptr()
}
unsafe extern "C" fn refuse_instantiate(
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    _: *const CallbackFunctions,
    _: c_int,
    _: c_int,
) -> Component {
    std::ptr::null_mut()
}

/// The function table of an isolated binary. `instantiate` refuses: an isolated
/// instance is created through [`instantiate_with`], which knows the library.
pub fn proxy_functions() -> Functions {
    Functions {
        get_types_platform: proxy_get_types_platform,
        get_version: proxy_get_version,
        set_debug_logging: proxy_set_debug_logging,
        instantiate: refuse_instantiate,
        free_instance: proxy_free_instance,
        setup_experiment: proxy_setup_experiment,
        enter_initialization_mode: proxy_enter_initialization_mode,
        exit_initialization_mode: proxy_exit_initialization_mode,
        terminate: proxy_terminate,
        reset: proxy_reset,
        get_real: proxy_get_real,
        get_integer: proxy_get_integer,
        get_boolean: proxy_get_boolean,
        get_string: proxy_get_string,
        set_real: proxy_set_real,
        set_integer: proxy_set_integer,
        set_boolean: proxy_set_boolean,
        set_string: proxy_set_string,
        get_fmu_state: proxy_get_fmu_state,
        set_fmu_state: proxy_set_fmu_state,
        free_fmu_state: proxy_free_fmu_state,
        serialized_fmu_state_size: proxy_serialized_fmu_state_size,
        serialize_fmu_state: proxy_serialize_fmu_state,
        deserialize_fmu_state: proxy_deserialize_fmu_state,
        get_directional_derivative: proxy_get_directional_derivative,
        set_real_input_derivatives: proxy_set_real_input_derivatives,
        get_real_output_derivatives: proxy_get_real_output_derivatives,
        do_step: proxy_do_step,
        cancel_step: proxy_cancel_step,
        get_status: proxy_get_status,
        get_real_status: proxy_get_real_status,
        get_integer_status: proxy_get_integer_status,
        get_boolean_status: proxy_get_boolean_status,
        get_string_status: proxy_get_string_status,
    }
}
