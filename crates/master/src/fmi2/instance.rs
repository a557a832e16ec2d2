//! A safe handle on one FMU instance: owns the component pointer and the logger
//! environment, frees the instance on drop, and records every message the FMU logs so an
//! error can carry the FMU's own explanation.

use std::ffi::{c_char, c_int, CString};
use std::sync::Arc;

use super::binding::StatusKind;
use super::binding::{self, Binary, CallbackFunctions, Component, FmuState, Functions, Status};
use crate::calls::{lossy, CallLog, Standard};
use crate::Error;

pub use crate::calls::{remove_folders_of_fatal_fmus, LogRecord};

/// Options for [`Instance::instantiate`].
#[derive(Clone, Debug, Default)]
pub struct InstantiateOptions {
    pub resource_uri: Option<String>,
    /// Passed as `loggingOn`; debug messages then reach the log too.
    pub logging_on: bool,
    /// Print every message to stderr, not only warnings and errors.
    pub echo: bool,
    /// Ask for Model Exchange instead of co-simulation (only to probe an FMU's refusal).
    pub model_exchange: bool,
    /// Print nothing, not even warnings and errors (an isolated FMU's host process, whose
    /// messages its master prints).
    pub silent: bool,
}

/// Boolean arrays up to this length are converted without a heap allocation.
const SMALL: usize = 32;

/// The unsafe calls below rest on one invariant: `component` is the non-NULL pointer that
/// `binary`'s fmi2Instantiate returned, live until [`Instance::release`] frees it and
/// sets it to NULL, which only `free` and `Drop` do, so every call through
/// [`Instance::guarded`] gets a live component of the binary whose functions it calls;
/// `&mut self` makes those calls one at a time. What each call's other arguments need
/// (arrays of the length passed, C strings) is said where it is made.
pub struct Instance {
    binary: Arc<Binary>,
    component: Component,
    log: CallLog,
    _callbacks: Box<CallbackFunctions>,
    /// Whatever must outlive the instance (the unpacked FMU folder with its resources).
    _keep_alive: Option<Arc<dyn std::any::Any + Send + Sync>>,
    /// The status of a step [`Instance::start_step`] did at once, or `None` while an
    /// isolated step is in flight.
    started: Option<Status>,
    pub name: String,
}

// SAFETY: the raw pointers (the component, the logger environment inside `log`) are what
// keeps Instance from being Send. FMI 2.0 lets an importer call an instance from any
// thread as long as calls to it do not overlap, which `&mut self` ensures; the FMU's
// logger may run on whatever thread calls it, and the environment it writes to is Sync.
// An FMU that keeps thread-local state across calls breaks FMI 2.0, not this impl.
unsafe impl Send for Instance {}

impl Instance {
    pub fn instantiate(
        binary: Arc<Binary>,
        name: &str,
        guid: &str,
        options: &InstantiateOptions,
    ) -> Result<Instance, Error> {
        let log = CallLog::new(
            name,
            options.echo,
            options.silent,
            Standard::Fmi2,
            binary.fatal.clone(),
        );
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(binding::tunnel_cosim_fmi2_logger),
            allocate_memory: Some(binding::calloc_callback),
            free_memory: Some(binding::free_callback),
            step_finished: None,
            component_environment: log.env_ptr(),
        });
        let c_name = CString::new(name)
            .map_err(|_| Error::Invalid(format!("instance name {name:?} contains NUL")))?;
        let c_guid = CString::new(guid).map_err(|_| Error::Invalid("GUID contains NUL".into()))?;
        let c_resources = options
            .resource_uri
            .as_deref()
            .map(CString::new)
            .transpose()
            .map_err(|_| Error::Invalid("resource URI contains NUL".into()))?;
        // SAFETY: `instantiate` has fmi2Instantiate's signature (resolved by name, or the
        // isolated proxy). The three strings are CStrings alive across the call; the
        // callbacks are boxed and moved into the instance, and with the log environment
        // they point to they live as long as the instance (or for ever after a Fatal, see
        // Drop), which is what FMI 2.0 asks of fmi2CallbackFunctions.
        let component = unsafe {
            let instantiate = match &binary.isolation {
                Some(_) => super::isolated::instantiate_with(&binary),
                None => binary.functions.instantiate,
            };
            instantiate(
                c_name.as_ptr(),
                if options.model_exchange {
                    binding::MODEL_EXCHANGE
                } else {
                    binding::CO_SIMULATION
                },
                c_guid.as_ptr(),
                c_resources
                    .as_ref()
                    .map_or(std::ptr::null(), |c| c.as_ptr()),
                &*callbacks,
                0,
                options.logging_on as c_int,
            )
        };
        if component.is_null() {
            return Err(Error::Instantiate {
                instance: name.to_owned(),
                messages: log.texts(),
            });
        }
        Ok(Instance {
            binary,
            component,
            log,
            _callbacks: callbacks,
            _keep_alive: None,
            started: None,
            name: name.to_owned(),
        })
    }

    /// Makes one call into the FMU, unless this instance or any other instance of its
    /// binary returned fmi2Fatal before (FMI 2.0 §2.1.3: then no function of the FMU may
    /// be called again): such a call is not made and answers fmi2Fatal. A fatal status is
    /// recorded here, whichever function returned it and whether or not its caller
    /// checks it, so nothing reaches the FMU after it.
    fn guarded(&mut self, call: impl FnOnce(&Functions, Component) -> Status) -> Status {
        if !self.log.begin() {
            return binding::FATAL;
        }
        let status = call(&self.binary.functions, self.component);
        self.log.record(status)
    }

    /// Keeps `guard` alive until the instance is freed.
    pub fn keep_alive(&mut self, guard: Arc<dyn std::any::Any + Send + Sync>) {
        self._keep_alive = Some(guard);
    }

    pub fn functions(&self) -> &Functions {
        &self.binary.functions
    }

    /// Whether a call of this instance, or of another instance of its FMU, returned
    /// fmi2Fatal (no further calls are allowed).
    pub fn is_fatal(&self) -> bool {
        self.log.is_fatal()
    }

    /// The raw component, for tests that probe the C interface directly.
    pub fn component(&self) -> Component {
        self.component
    }

    pub fn messages(&self) -> Vec<LogRecord> {
        self.log.messages()
    }

    pub fn clear_messages(&self) {
        self.log.clear_messages()
    }

    /// Remembers where the log stands, so an error reports only what the FMU logged from
    /// here on ([`Instance::call`] does this itself).
    pub fn mark_log(&mut self) {
        self.log.mark_log()
    }

    /// The messages logged after the first `seen` the instance ever logged, and how many
    /// it has logged in all (those older than the last thousand are gone).
    pub fn messages_after(&self, seen: usize) -> (Vec<LogRecord>, usize) {
        self.log.messages_after(seen)
    }

    /// Frees the instance and reports what the FMU said while it freed it: an isolated
    /// FMU whose host process crashes in fmi2FreeInstance logs an fmi2Fatal there. A
    /// fatal instance is not freed (see [`Drop`]).
    pub fn free(mut self) -> Result<(), Error> {
        if self.is_fatal() {
            return Ok(());
        }
        self.mark_log();
        let seen = self.log.mark();
        self.release();
        let (records, _) = self.messages_after(seen);
        if records.iter().any(|r| r.status == binding::FATAL) {
            let messages = records.into_iter().map(|r| r.message).collect();
            return Err(Error::Call {
                instance: self.name.clone(),
                call: "fmi2FreeInstance",
                status: "fmi2Fatal",
                messages,
            });
        }
        Ok(())
    }

    /// Frees the component once (fmi2FreeInstance), unless a call returned fmi2Fatal.
    fn release(&mut self) {
        if self.component.is_null() || self.is_fatal() {
            return;
        }
        // SAFETY: the component is live and not NULL (checked above; the struct's
        // invariant), and is set to NULL right after, so it is freed once and no call
        // reaches it afterwards.
        unsafe { (self.binary.functions.free_instance)(self.component) };
        self.component = std::ptr::null_mut();
    }

    /// Turns a status into a result: Warning passes (it is logged), Discard, Error and
    /// Fatal become errors that carry what the FMU logged during the call (its last five
    /// messages since [`Instance::mark_log`]).
    pub fn check(&mut self, call: &'static str, status: Status) -> Result<Status, Error> {
        self.log.check(call, status)
    }

    /// Runs one raw call and checks its status: `inst.call("fmi2DoStep", |i| i.do_step(t, h))?`.
    pub fn call(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&mut Self) -> Status,
    ) -> Result<Status, Error> {
        self.mark_log();
        let status = f(self);
        self.check(name, status)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        self.setup_experiment_with_tolerance(None, start, stop)
    }

    /// `fmi2SetupExperiment` with `toleranceDefined` when a tolerance is given.
    pub fn setup_experiment_with_tolerance(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe {
            (f.setup_experiment)(
                c,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe { (f.enter_initialization_mode)(c) })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe { (f.exit_initialization_mode)(c) })
    }

    /// Starts fmi2DoStep: an isolated FMU's host steps while the master goes on (the
    /// Jacobi master starts every component's step before it waits for any), and
    /// [`Instance::finish_step`] collects the status; in-process the step is done here and
    /// its status kept. A refused call (after fmi2Fatal) starts nothing.
    pub fn start_step(&mut self, t: f64, h: f64) {
        self.mark_log();
        if !self.log.begin() {
            self.started = Some(binding::FATAL);
            return;
        }
        self.started = match &self.binary.isolation {
            // SAFETY: an isolated binary's component is the Remote of its proxy_instantiate,
            // live (the struct's invariant), which is what begin_step asks.
            Some(_) if unsafe { super::isolated::begin_step(self.component, t, h) } => None,
            Some(_) => Some(binding::FATAL),
            None => Some(self.do_step(t, h)),
        };
        // Marked now, not at finish_step: the other components' steps start in between.
        if let Some(status) = self.started {
            self.log.record(status);
        }
    }

    /// The status of the step [`Instance::start_step`] started.
    pub fn finish_step(&mut self) -> Status {
        let status = match self.started.take() {
            Some(done) => done,
            // SAFETY: `started` is None only after begin_step succeeded on this isolated
            // instance, whose component is its live Remote (the struct's invariant).
            None => unsafe { super::isolated::finish_step(self.component) },
        };
        self.log.record(status)
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe { (f.do_step)(c, t, h, 1) })
    }

    pub fn terminate(&mut self) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe { (f.terminate)(c) })
    }

    pub fn reset(&mut self) -> Status {
        // SAFETY: `c` is live (the struct's invariant); no other pointer.
        self.guarded(|f, c| unsafe { (f.reset)(c) })
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: `c` is live (the struct's invariant); `vrs` and the values are slices of
        // the length passed (asserted equal above).
        self.guarded(|f, c| unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) })
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: `c` is live (the struct's invariant); `vrs` and the values are slices of
        // the length passed (asserted equal above).
        self.guarded(|f, c| unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: `c` is live (the struct's invariant); `vrs` and the values are slices of
        // the length passed (asserted equal above).
        self.guarded(|f, c| unsafe {
            (f.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: `c` is live (the struct's invariant); `vrs` and the values are slices of
        // the length passed (asserted equal above).
        self.guarded(|f, c| unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    /// FMI Booleans are C ints; up to [`SMALL`] of them convert on the stack, so the
    /// master's every-step `fmi2GetBoolean` of a few outputs allocates nothing.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        assert_eq!(vrs.len(), out.len());
        let mut small = [0 as c_int; SMALL];
        let mut large = Vec::new();
        let raw: &mut [c_int] = if vrs.len() <= SMALL {
            &mut small[..vrs.len()]
        } else {
            large.resize(vrs.len(), 0);
            &mut large
        };
        // SAFETY: `c` is live (the struct's invariant); `vrs` and `raw` are slices of the
        // length passed (`raw` is cut to vrs.len(), asserted equal to out.len()).
        let s = self.guarded(|f, c| unsafe {
            (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        });
        for (o, r) in out.iter_mut().zip(raw.iter()) {
            *o = *r != 0;
        }
        s
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        assert_eq!(vrs.len(), values.len());
        let mut small = [0 as c_int; SMALL];
        let large: Vec<c_int>;
        let raw: &[c_int] = if values.len() <= SMALL {
            for (r, &b) in small.iter_mut().zip(values) {
                *r = b as c_int;
            }
            &small[..values.len()]
        } else {
            large = values.iter().map(|&b| b as c_int).collect();
            &large
        };
        // SAFETY: `c` is live (the struct's invariant); `vrs` and `raw` are slices of the
        // length passed (`raw` is cut to values.len(), asserted equal to vrs.len()).
        self.guarded(|f, c| unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) })
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> (Status, Vec<String>) {
        let mut raw = vec![std::ptr::null::<c_char>(); vrs.len()];
        // SAFETY: `c` is live (the struct's invariant); `vrs` and `raw` hold vrs.len()
        // elements, the length passed.
        let s = self.guarded(|f, c| unsafe {
            (f.get_string)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        });
        // SAFETY: each pointer is NULL (after a failed call) or a string of the FMU, which
        // FMI 2.0 keeps valid until the next call to the instance: none is made before all
        // are copied here.
        let strings = raw.iter().map(|&p| unsafe { lossy(p) }).collect();
        (s, strings)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        assert_eq!(vrs.len(), values.len());
        let owned: Vec<CString> = values
            .iter()
            .map(|v| CString::new(v.replace('\0', "")).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `c` is live (the struct's invariant); `vrs` and `ptrs` hold the length
        // passed (asserted equal above), and `ptrs` points into `owned`, C strings alive
        // across the call.
        self.guarded(|f, c| unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) })
    }

    /// `fmi2GetFMUstate`: a new state into `*state` when it is NULL, else the current one
    /// copied into the state it holds.
    ///
    /// # Safety
    /// `*state` is NULL or a live state of this FMU (see [`Instance::set_fmu_state`]): the
    /// FMU writes into a state it is given.
    pub unsafe fn get_fmu_state(&mut self, state: &mut FmuState) -> Status {
        // SAFETY: `c` is live (the struct's invariant); `state` is a writable FMUstate
        // variable holding NULL or a live state of this FMU (this function's contract).
        self.guarded(|f, c| unsafe { (f.get_fmu_state)(c, state) })
    }

    /// # Safety
    /// `state` must come from [`Instance::get_fmu_state`] or
    /// [`Instance::deserialize_fmu_state`] of an instance of this FMU and not be freed: the
    /// FMU dereferences it.
    pub unsafe fn set_fmu_state(&mut self, state: FmuState) -> Status {
        // SAFETY: `c` is live (the struct's invariant); `state` is a live state of this FMU
        // (this function's contract).
        self.guarded(|f, c| unsafe { (f.set_fmu_state)(c, state) })
    }

    /// `fmi2FreeFMUstate`: frees the state in `*state` and sets it to NULL.
    ///
    /// # Safety
    /// `*state` is NULL or a live state of this FMU (see [`Instance::set_fmu_state`]).
    pub unsafe fn free_fmu_state(&mut self, state: &mut FmuState) -> Status {
        // SAFETY: `c` is live (the struct's invariant); `state` is a writable FMUstate
        // variable holding NULL or a live state of this FMU (this function's contract).
        self.guarded(|f, c| unsafe { (f.free_fmu_state)(c, state) })
    }

    /// Serializes `state` into bytes (size query, then the copy).
    ///
    /// # Safety
    /// As for [`Instance::set_fmu_state`]: `state` is a live state of this FMU.
    pub unsafe fn serialize_fmu_state(&mut self, state: FmuState) -> (Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: `c` is live (the struct's invariant); `state` a live state of this FMU
        // (this function's contract); `size` a local.
        let s = self.guarded(|f, c| unsafe { (f.serialized_fmu_state_size)(c, state, &mut size) });
        if s != binding::OK {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: as above; `bytes` has room for the `size` bytes passed.
        let s = self.guarded(|f, c| unsafe {
            (f.serialize_fmu_state)(c, state, bytes.as_mut_ptr() as *mut c_char, size)
        });
        (s, bytes)
    }

    pub fn deserialize_fmu_state(&mut self, bytes: &[u8], state: &mut FmuState) -> Status {
        // SAFETY: `c` is live (the struct's invariant); `bytes` holds bytes.len() bytes, the
        // size passed; `state` is a writable FMUstate variable.
        self.guarded(|f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr() as *const c_char, bytes.len(), state)
        })
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `c` is live (the struct's invariant); `ptrs` holds ptrs.len() pointers, the
        // count passed, into `owned`, C strings alive across the call.
        self.guarded(|f, c| unsafe {
            (f.set_debug_logging)(c, on as c_int, ptrs.len(), ptrs.as_ptr())
        })
    }

    pub fn get_real_status(&mut self, kind: StatusKind, value: &mut f64) -> Status {
        let kind = kind.code();
        // SAFETY: `c` is live (the struct's invariant); `value` is one writable f64.
        self.guarded(|f, c| unsafe { (f.get_real_status)(c, kind, value) })
    }

    pub fn get_boolean_status(&mut self, kind: StatusKind, value: &mut bool) -> Status {
        let kind = kind.code();
        let mut raw: c_int = 0;
        // SAFETY: `c` is live (the struct's invariant); `raw` is one writable int.
        let s = self.guarded(|f, c| unsafe { (f.get_boolean_status)(c, kind, &mut raw) });
        *value = raw != 0;
        s
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.is_fatal() {
            // No call may reach any instance of this FMU, and whatever it may still hold
            // (its library, our logger environment and callbacks, its resources) must stay
            // valid: leak them rather than free them under it.
            std::mem::forget(self.binary.clone());
            std::mem::forget(std::mem::replace(
                &mut self._callbacks,
                Box::new(CallbackFunctions {
                    logger: None,
                    allocate_memory: None,
                    free_memory: None,
                    step_finished: None,
                    component_environment: std::ptr::null_mut(),
                }),
            ));
            self.log.leak(self._keep_alive.take());
            return;
        }
        self.log.print_held();
        self.release();
    }
}
