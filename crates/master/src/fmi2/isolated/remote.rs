//! The master's side of an isolated FMU: the proxies of an isolated [`Binary`]'s
//! function table, each a request to the instance's host process.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::io::{self, BufReader, BufWriter, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Duration;

use super::{describe, read_frame, Isolated, Reply, Request};
use crate::fmi2::binding::{
    Binary, CallbackFunctions, Component, FmuState, Functions, LoggerFn, Status, ERROR, FATAL, OK,
};

/// A reply the master has not read yet, in the order the host will send them.
enum Pending {
    /// A set call, answered later: sets need no value back, so they travel with the
    /// next call that does, and a failure is reported by that call.
    Set(&'static str),
    /// A get sent right behind fmi2DoStep because the same get followed the previous
    /// step: the master's output fetch costs no round trip of its own.
    Predicted(Request),
}

/// One isolated instance, behind the `Component` pointer the proxies receive.
struct Remote {
    name: CString,
    logger: Option<LoggerFn>,
    environment: *mut c_void,
    child: Child,
    to_host: BufWriter<ChildStdin>,
    from_host: BufReader<ChildStdout>,
    call_timeout: Option<Duration>,
    pending: VecDeque<Pending>,
    /// The gets seen since the last fmi2DoStep, before any other call: the next step's
    /// predictions.
    recorded: Vec<Request>,
    recording: bool,
    /// A deferred set that failed, reported by the next call.
    failed: Option<(&'static str, Status)>,
    /// The predictions sent behind a step whose reply is not read yet.
    in_flight: Option<Vec<Request>>,
    /// What the last fmi2GetString returned, valid until the next call.
    strings: Vec<CString>,
    dead: bool,
}

impl Remote {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', "")).unwrap_or_default();
        // SAFETY: the logger and environment are the instance's own, alive while it is.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        };
    }

    fn fatal() -> Reply {
        Reply {
            status: FATAL,
            ..Reply::default()
        }
    }

    /// Queues a request without waiting for its answer.
    fn send(&mut self, request: &Request) -> bool {
        let bytes = match postcard::to_allocvec(request) {
            Ok(b) => b,
            Err(_) => return false,
        };
        self.to_host
            .write_all(&(bytes.len() as u32).to_le_bytes())
            .and_then(|_| self.to_host.write_all(&bytes))
            .is_ok()
    }

    /// The next reply, after flushing what is queued; `None` when the host died or timed
    /// out (then logged as fmi2Fatal and the instance is dead).
    fn receive(&mut self, call: &str) -> Option<Reply> {
        if self.to_host.flush().is_err() {
            self.died(call);
            return None;
        }
        if self.from_host.buffer().is_empty() && !self.wait_readable() {
            self.kill();
            let limit = self.call_timeout.unwrap_or_default().as_secs_f64();
            self.log(FATAL, "logStatusFatal", &format!("{call} did not return within the call timeout of {limit} s; the FMU's host process was killed"));
            return None;
        }
        let frame = match read_frame(&mut self.from_host) {
            Ok(f) => f,
            Err(_) => {
                self.died(call);
                return None;
            }
        };
        match postcard::from_bytes::<Reply>(&frame) {
            Ok(reply) => {
                for (status, category, message) in &reply.logs {
                    self.log(*status, category, message);
                }
                Some(reply)
            }
            Err(e) => {
                self.kill();
                self.log(FATAL, "logStatusFatal", &format!("{call}: the FMU's host process answered what is no reply ({e}); it was killed"));
                None
            }
        }
    }

    /// Waits for the host's next bytes up to the call timeout.
    #[cfg(unix)]
    fn wait_readable(&self) -> bool {
        use std::os::fd::AsRawFd;
        let Some(limit) = self.call_timeout else {
            return true;
        };
        let mut fd = libc::pollfd {
            fd: self.from_host.get_ref().as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let deadline = std::time::Instant::now() + limit;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            let ms = left.as_millis().min(i32::MAX as u128) as i32;
            // SAFETY: one pollfd, ours.
            match unsafe { libc::poll(&mut fd, 1, ms) } {
                n if n > 0 => return true,
                0 => return false,
                _ if io::Error::last_os_error().kind() == io::ErrorKind::Interrupted => continue,
                _ => return true, // the read reports the problem
            }
        }
    }

    #[cfg(not(unix))]
    fn wait_readable(&self) -> bool {
        true // no call timeout here: reads block
    }

    /// Reads the queued replies up to (not including) the answer to `request`, and that
    /// answer when it was predicted.
    fn settle(&mut self, call: &str, request: Option<&Request>) -> Result<Option<Reply>, ()> {
        while let Some(front) = self.pending.pop_front() {
            let reply = self.receive(call).ok_or(())?;
            match front {
                Pending::Set(set) => {
                    if reply.status >= ERROR && self.failed.is_none() {
                        self.failed = Some((set, reply.status));
                    }
                }
                Pending::Predicted(predicted) => {
                    if request.is_some_and(|r| *r == predicted) {
                        return Ok(Some(reply));
                    }
                }
            }
        }
        Ok(None)
    }

    /// Reads the answer of a step still in flight (its status no longer wanted: the
    /// master moved on after another component failed), so replies stay in order.
    fn land(&mut self) {
        if self.in_flight.is_some() {
            self.finish_step();
        }
    }

    /// A deferred set that failed makes the call that carried it fail too.
    fn report_failed_set(&mut self, reply: &mut Reply) {
        if let Some((set, status)) = self.failed.take() {
            if status > reply.status {
                self.log(
                    status,
                    "logStatusError",
                    &format!(
                        "{set} returned {} (an isolated FMU answers a set with its next call)",
                        crate::fmi2::binding::status_name(status)
                    ),
                );
                reply.status = status;
            }
        }
    }

    /// A call whose answer the master needs now.
    fn call(&mut self, call: &'static str, request: Request) -> Reply {
        self.land();
        if self.dead {
            return Self::fatal();
        }
        if self.recording
            && matches!(
                request,
                Request::GetReal(_) | Request::GetInteger(_) | Request::GetBoolean(_)
            )
        {
            self.recorded.push(request.clone());
        } else {
            self.recording = false;
        }
        let mut reply = match self.settle(call, Some(&request)) {
            Err(()) => return Self::fatal(),
            Ok(Some(reply)) => reply,
            Ok(None) => {
                if !self.send(&request) {
                    self.died(call);
                    return Self::fatal();
                }
                match self.receive(call) {
                    Some(reply) => reply,
                    None => return Self::fatal(),
                }
            }
        };
        self.report_failed_set(&mut reply);
        reply
    }

    /// A set: sent now, answered with the next call.
    fn set(&mut self, call: &'static str, request: Request) -> Status {
        self.land();
        if self.dead {
            return FATAL;
        }
        self.recording = false;
        if !self.send(&request) {
            self.died(call);
            return FATAL;
        }
        self.pending.push_back(Pending::Set(call));
        OK
    }

    /// Sends fmi2DoStep, with the gets that followed the previous step behind it, and
    /// returns without waiting: the host steps while the master starts the others.
    fn begin_step(&mut self, t: f64, h: f64) -> bool {
        self.land();
        if self.dead {
            return false;
        }
        let predictions = std::mem::take(&mut self.recorded);
        self.recording = false;
        let sent = self.send(&Request::DoStep { t, h })
            && predictions.iter().all(|p| self.send(p))
            && self.to_host.flush().is_ok();
        if !sent {
            self.died("fmi2DoStep");
            return false;
        }
        self.in_flight = Some(predictions);
        true
    }

    /// The status of the step [`Remote::begin_step`] sent.
    fn finish_step(&mut self) -> Status {
        let Some(predictions) = self.in_flight.take() else {
            return FATAL;
        };
        let mut reply = match self.settle("fmi2DoStep", None) {
            Err(()) => return FATAL,
            Ok(_) => match self.receive("fmi2DoStep") {
                Some(reply) => reply,
                None => return FATAL,
            },
        };
        self.pending
            .extend(predictions.into_iter().map(Pending::Predicted));
        self.recording = true;
        self.report_failed_set(&mut reply);
        reply.status
    }

    fn step(&mut self, t: f64, h: f64) -> Status {
        if self.begin_step(t, h) {
            self.finish_step()
        } else {
            FATAL
        }
    }

    fn kill(&mut self) {
        self.dead = true;
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    fn died(&mut self, call: &str) {
        self.dead = true;
        let how = match self.child.wait() {
            Ok(status) => describe(status),
            Err(e) => format!("it cannot be waited for: {e}"),
        };
        self.log(
            FATAL,
            "logStatusFatal",
            &format!("the FMU's host process ended during {call}: {how}"),
        );
    }
}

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
    static PENDING: std::cell::RefCell<Option<Isolated>> = const { std::cell::RefCell::new(None) };
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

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
    if callbacks.is_null() || kind != 1 {
        return std::ptr::null_mut();
    }
    let callbacks = unsafe { &*callbacks };
    let mut command = Command::new(&isolated.isolation.host);
    command
        .arg("fmu-host")
        .arg(&isolated.library)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    // Its own process group: Ctrl-C goes to the master, which stops the run and frees
    // the instance, instead of killing the host under it.
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut command, 0);
    let name = unsafe { text(name) };
    let mut child = match command.spawn() {
        Ok(c) => c,
        Err(e) => {
            if let Some(logger) = callbacks.logger {
                let message = format!(
                    "cannot start the FMU's host process {}: {e}",
                    isolated.isolation.host.display()
                );
                let (n, m) = (
                    CString::new(name).unwrap_or_default(),
                    CString::new(message).unwrap_or_default(),
                );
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
    let (stdin, stdout) = (
        child.stdin.take().expect("piped stdin"),
        child.stdout.take().expect("piped stdout"),
    );
    let mut remote = Remote {
        name: CString::new(name.clone()).unwrap_or_default(),
        logger: callbacks.logger,
        environment: callbacks.component_environment,
        child,
        to_host: BufWriter::with_capacity(1 << 16, stdin),
        from_host: BufReader::with_capacity(1 << 16, stdout),
        call_timeout: isolated.isolation.call_timeout,
        pending: VecDeque::new(),
        recorded: Vec::new(),
        recording: false,
        failed: None,
        in_flight: None,
        strings: Vec::new(),
        dead: false,
    };
    let request = Request::Instantiate {
        name,
        guid: unsafe { text(guid) },
        resources: (!resources.is_null()).then(|| unsafe { text(resources) }),
        logging_on: logging_on != 0,
    };
    let reply = remote.call("fmi2Instantiate", request);
    if reply.status != OK {
        remote.kill();
        return std::ptr::null_mut();
    }
    Box::into_raw(Box::new(remote)) as Component
}

unsafe fn remote<'a>(c: Component) -> &'a mut Remote {
    unsafe { &mut *(c as *mut Remote) }
}

unsafe fn values<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

unsafe fn fill<T: Copy>(out: *mut T, n: usize, got: &[T]) {
    if !out.is_null() && got.len() == n {
        unsafe { std::ptr::copy_nonoverlapping(got.as_ptr(), out, n) };
    }
}

unsafe extern "C" fn proxy_free_instance(c: Component) {
    if c.is_null() {
        return;
    }
    let mut r = unsafe { Box::from_raw(c as *mut Remote) };
    if !r.dead {
        r.call("fmi2FreeInstance", Request::FreeInstance);
        let _ = r.child.wait();
    }
}

unsafe extern "C" fn proxy_set_debug_logging(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    let categories = unsafe { values(categories, n) }
        .iter()
        .map(|&p| unsafe { text(p) })
        .collect();
    unsafe { remote(c) }
        .call(
            "fmi2SetDebugLogging",
            Request::SetDebugLogging {
                on: on != 0,
                categories,
            },
        )
        .status
}

unsafe extern "C" fn proxy_setup_experiment(
    c: Component,
    tolerance_defined: c_int,
    tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> Status {
    let request = Request::SetupExperiment {
        tolerance: (tolerance_defined != 0).then_some(tolerance),
        start,
        stop: (stop_defined != 0).then_some(stop),
    };
    unsafe { remote(c) }
        .call("fmi2SetupExperiment", request)
        .status
}

macro_rules! simple {
    ($($name:ident => $call:literal, $request:ident;)*) => {
        $(unsafe extern "C" fn $name(c: Component) -> Status {
            unsafe { remote(c) }.call($call, Request::$request).status
        })*
    };
}

simple! {
    proxy_enter_initialization_mode => "fmi2EnterInitializationMode", EnterInitializationMode;
    proxy_exit_initialization_mode => "fmi2ExitInitializationMode", ExitInitializationMode;
    proxy_terminate => "fmi2Terminate", Terminate;
    proxy_reset => "fmi2Reset", Reset;
}

unsafe extern "C" fn proxy_get_real(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut f64,
) -> Status {
    let reply = unsafe { remote(c) }.call(
        "fmi2GetReal",
        Request::GetReal(unsafe { values(vr, n) }.to_vec()),
    );
    unsafe { fill(out, n, &reply.reals) };
    reply.status
}

unsafe extern "C" fn proxy_get_integer(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> Status {
    let reply = unsafe { remote(c) }.call(
        "fmi2GetInteger",
        Request::GetInteger(unsafe { values(vr, n) }.to_vec()),
    );
    unsafe { fill(out, n, &reply.integers) };
    reply.status
}

unsafe extern "C" fn proxy_get_boolean(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut c_int,
) -> Status {
    let reply = unsafe { remote(c) }.call(
        "fmi2GetBoolean",
        Request::GetBoolean(unsafe { values(vr, n) }.to_vec()),
    );
    let raw: Vec<c_int> = reply.booleans.iter().map(|&b| b as c_int).collect();
    unsafe { fill(out, n, &raw) };
    reply.status
}

unsafe extern "C" fn proxy_get_string(
    c: Component,
    vr: *const c_uint,
    n: usize,
    out: *mut *const c_char,
) -> Status {
    let r = unsafe { remote(c) };
    let reply = r.call(
        "fmi2GetString",
        Request::GetString(unsafe { values(vr, n) }.to_vec()),
    );
    r.strings = reply
        .strings
        .iter()
        .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
        .collect();
    let pointers: Vec<*const c_char> = r.strings.iter().map(|s| s.as_ptr()).collect();
    unsafe { fill(out, n, &pointers) };
    reply.status
}

unsafe extern "C" fn proxy_set_real(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const f64,
) -> Status {
    let request = Request::SetReal(
        unsafe { values(vr, n) }.to_vec(),
        unsafe { values(v, n) }.to_vec(),
    );
    unsafe { remote(c) }.set("fmi2SetReal", request)
}

unsafe extern "C" fn proxy_set_integer(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const c_int,
) -> Status {
    let request = Request::SetInteger(
        unsafe { values(vr, n) }.to_vec(),
        unsafe { values(v, n) }.to_vec(),
    );
    unsafe { remote(c) }.set("fmi2SetInteger", request)
}

unsafe extern "C" fn proxy_set_boolean(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const c_int,
) -> Status {
    let request = Request::SetBoolean(
        unsafe { values(vr, n) }.to_vec(),
        unsafe { values(v, n) }.iter().map(|&b| b != 0).collect(),
    );
    unsafe { remote(c) }.set("fmi2SetBoolean", request)
}

unsafe extern "C" fn proxy_set_string(
    c: Component,
    vr: *const c_uint,
    n: usize,
    v: *const *const c_char,
) -> Status {
    let request = Request::SetString(
        unsafe { values(vr, n) }.to_vec(),
        unsafe { values(v, n) }
            .iter()
            .map(|&p| unsafe { text(p) })
            .collect(),
    );
    unsafe { remote(c) }.set("fmi2SetString", request)
}

unsafe extern "C" fn proxy_do_step(c: Component, t: f64, h: f64, _no_set_prior: c_int) -> Status {
    unsafe { remote(c) }.step(t, h)
}

/// Starts `fmi2DoStep` of an isolated instance without waiting for it
/// ([`Instance::start_step`]); `false` when its host is gone.
///
/// # Safety
/// `c` is a live component of an isolated binary.
pub unsafe fn begin_step(c: Component, t: f64, h: f64) -> bool {
    unsafe { remote(c) }.begin_step(t, h)
}

/// The status of the step [`begin_step`] started.
///
/// # Safety
/// As [`begin_step`].
pub unsafe fn finish_step(c: Component) -> Status {
    unsafe { remote(c) }.finish_step()
}

unsafe extern "C" fn proxy_get_real_status(c: Component, kind: c_int, out: *mut f64) -> Status {
    let reply = unsafe { remote(c) }.call("fmi2GetRealStatus", Request::GetRealStatus(kind));
    unsafe { fill(out, 1, &reply.reals) };
    reply.status
}

unsafe extern "C" fn proxy_get_boolean_status(
    c: Component,
    kind: c_int,
    out: *mut c_int,
) -> Status {
    let reply = unsafe { remote(c) }.call("fmi2GetBooleanStatus", Request::GetBooleanStatus(kind));
    let raw: Vec<c_int> = reply.booleans.iter().map(|&b| b as c_int).collect();
    unsafe { fill(out, 1, &raw) };
    reply.status
}

/// What isolation does not carry: FMU states (pointers into the host's memory),
/// derivatives, asynchronous steps. Answered fmi2Error with the reason.
unsafe fn unsupported(c: Component, call: &str) -> Status {
    if !c.is_null() {
        unsafe { remote(c) }.log(
            ERROR,
            "logStatusError",
            &format!("{call} is not available for an isolated FMU"),
        );
    }
    ERROR
}

unsafe extern "C" fn proxy_get_fmu_state(c: Component, _: *mut FmuState) -> Status {
    unsafe { unsupported(c, "fmi2GetFMUstate") }
}
unsafe extern "C" fn proxy_set_fmu_state(c: Component, _: FmuState) -> Status {
    unsafe { unsupported(c, "fmi2SetFMUstate") }
}
unsafe extern "C" fn proxy_free_fmu_state(c: Component, _: *mut FmuState) -> Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate") }
}
unsafe extern "C" fn proxy_serialized_fmu_state_size(
    c: Component,
    _: FmuState,
    _: *mut usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize") }
}
unsafe extern "C" fn proxy_serialize_fmu_state(
    c: Component,
    _: FmuState,
    _: *mut c_char,
    _: usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate") }
}
unsafe extern "C" fn proxy_deserialize_fmu_state(
    c: Component,
    _: *const c_char,
    _: usize,
    _: *mut FmuState,
) -> Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate") }
}
unsafe extern "C" fn proxy_get_directional_derivative(
    c: Component,
    _: *const c_uint,
    _: usize,
    _: *const c_uint,
    _: usize,
    _: *const f64,
    _: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetDirectionalDerivative") }
}
unsafe extern "C" fn proxy_set_real_input_derivatives(
    c: Component,
    _: *const c_uint,
    _: usize,
    _: *const c_int,
    _: *const f64,
) -> Status {
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives") }
}
unsafe extern "C" fn proxy_get_real_output_derivatives(
    c: Component,
    _: *const c_uint,
    _: usize,
    _: *const c_int,
    _: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives") }
}
unsafe extern "C" fn proxy_cancel_step(c: Component) -> Status {
    unsafe { unsupported(c, "fmi2CancelStep") }
}
unsafe extern "C" fn proxy_get_status(c: Component, _: c_int, _: *mut Status) -> Status {
    unsafe { unsupported(c, "fmi2GetStatus") }
}
unsafe extern "C" fn proxy_get_integer_status(c: Component, _: c_int, _: *mut c_int) -> Status {
    unsafe { unsupported(c, "fmi2GetIntegerStatus") }
}
unsafe extern "C" fn proxy_get_string_status(
    c: Component,
    _: c_int,
    _: *mut *const c_char,
) -> Status {
    unsafe { unsupported(c, "fmi2GetStringStatus") }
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
