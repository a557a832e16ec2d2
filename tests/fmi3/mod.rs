//! A minimal FMI 3.0 co-simulation importer for the tests: the shipped cdylibs loaded with
//! libloading, each `fmi3*` function resolved by name as an importer does, and an
//! instance whose log messages are kept. Written from `fmi3FunctionTypes.h` (v3.0.2),
//! independent of the export crate's own declarations.
#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::{Arc, Mutex};

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;

type Inst = *mut c_void;
type LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
type Instantiate = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    Option<LogFn>,
    *const c_void,
) -> Inst;
type Plain = unsafe extern "C" fn(Inst) -> c_int;
type GetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *mut f64, usize) -> c_int;
type SetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *const f64, usize) -> c_int;
type GetI32 = unsafe extern "C" fn(Inst, *const u32, usize, *mut i32, usize) -> c_int;
type SetI32 = unsafe extern "C" fn(Inst, *const u32, usize, *const i32, usize) -> c_int;
type GetBool = unsafe extern "C" fn(Inst, *const u32, usize, *mut bool, usize) -> c_int;
type GetStr = unsafe extern "C" fn(Inst, *const u32, usize, *mut *const c_char, usize) -> c_int;
type SetStr = unsafe extern "C" fn(Inst, *const u32, usize, *const *const c_char, usize) -> c_int;
type EnterInit = unsafe extern "C" fn(Inst, bool, f64, f64, bool, f64) -> c_int;
type DoStep =
    unsafe extern "C" fn(Inst, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int;
type StateFn = unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int;
type SetState = unsafe extern "C" fn(Inst, *mut c_void) -> c_int;
type StateSize = unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> c_int;
type Serialize = unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> c_int;
type Deserialize = unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> c_int;
type DebugLogging = unsafe extern "C" fn(Inst, bool, usize, *const *const c_char) -> c_int;

/// The resolved functions of one binary.
pub struct Binary {
    _lib: libloading::Library,
    pub instantiate: Instantiate,
    pub instantiate_me: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        *mut c_void,
        Option<LogFn>,
    ) -> Inst,
    pub free: unsafe extern "C" fn(Inst),
    pub version: unsafe extern "C" fn() -> *const c_char,
    pub enter_init: EnterInit,
    pub exit_init: Plain,
    pub terminate: Plain,
    pub reset: Plain,
    pub enter_event_mode: Plain,
    pub get_f64: GetF64,
    pub set_f64: SetF64,
    pub get_i32: GetI32,
    pub set_i32: SetI32,
    pub get_bool: GetBool,
    pub get_str: GetStr,
    pub set_str: SetStr,
    pub get_f32: unsafe extern "C" fn(Inst, *const u32, usize, *mut f32, usize) -> c_int,
    pub do_step: DoStep,
    pub get_state: StateFn,
    pub set_state: SetState,
    pub free_state: StateFn,
    pub state_size: StateSize,
    pub serialize: Serialize,
    pub deserialize: Deserialize,
    pub debug_logging: DebugLogging,
}

macro_rules! sym {
    ($lib:expr, $name:literal) => {
        // SAFETY: the symbol is an FMI 3.0 function of the type the field declares
        // (fmi3FunctionTypes.h); the library outlives the pointer (kept in Binary).
        *unsafe { $lib.get(concat!($name, "\0").as_bytes()) }
            .unwrap_or_else(|e| panic!("{}: {e}", $name))
    };
}

impl Binary {
    pub fn load(path: &Path) -> Arc<Binary> {
        // SAFETY: our own cdylib; its initializers do nothing unusual.
        let lib = unsafe { libloading::Library::new(path) }
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Arc::new(Binary {
            instantiate: sym!(lib, "fmi3InstantiateCoSimulation"),
            instantiate_me: sym!(lib, "fmi3InstantiateModelExchange"),
            free: sym!(lib, "fmi3FreeInstance"),
            version: sym!(lib, "fmi3GetVersion"),
            enter_init: sym!(lib, "fmi3EnterInitializationMode"),
            exit_init: sym!(lib, "fmi3ExitInitializationMode"),
            terminate: sym!(lib, "fmi3Terminate"),
            reset: sym!(lib, "fmi3Reset"),
            enter_event_mode: sym!(lib, "fmi3EnterEventMode"),
            get_f64: sym!(lib, "fmi3GetFloat64"),
            set_f64: sym!(lib, "fmi3SetFloat64"),
            get_i32: sym!(lib, "fmi3GetInt32"),
            set_i32: sym!(lib, "fmi3SetInt32"),
            get_bool: sym!(lib, "fmi3GetBoolean"),
            get_str: sym!(lib, "fmi3GetString"),
            set_str: sym!(lib, "fmi3SetString"),
            get_f32: sym!(lib, "fmi3GetFloat32"),
            do_step: sym!(lib, "fmi3DoStep"),
            get_state: sym!(lib, "fmi3GetFMUState"),
            set_state: sym!(lib, "fmi3SetFMUState"),
            free_state: sym!(lib, "fmi3FreeFMUState"),
            state_size: sym!(lib, "fmi3SerializedFMUStateSize"),
            serialize: sym!(lib, "fmi3SerializeFMUState"),
            deserialize: sym!(lib, "fmi3DeserializeFMUState"),
            debug_logging: sym!(lib, "fmi3SetDebugLogging"),
            _lib: lib,
        })
    }
}

/// One logged message.
#[derive(Clone, Debug)]
pub struct Record {
    pub status: c_int,
    pub category: String,
    pub message: String,
}

pub type Log = Mutex<Vec<Record>>;

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is the Log the Instance below passed at instantiation, alive as long
    // as the instance; both strings are NUL-terminated for the call.
    let (log, category, message) = unsafe {
        (
            &*(env as *const Log),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    log.lock().unwrap().push(Record {
        status,
        category,
        message,
    });
}

/// Options of fmi3InstantiateCoSimulation beyond name and token.
#[derive(Default)]
pub struct Options {
    pub resources: Option<String>,
    pub event_mode_used: bool,
    pub required_intermediate: Vec<u32>,
    pub no_logger: bool,
}

pub struct Instance {
    pub b: Arc<Binary>,
    pub c: Inst,
    log: Box<Log>,
}

impl Instance {
    /// The instance, or the messages logged while refusing it.
    pub fn new(
        b: &Arc<Binary>,
        name: &str,
        token: &str,
        options: &Options,
    ) -> Result<Instance, Vec<Record>> {
        let log: Box<Log> = Box::default();
        let name = CString::new(name).unwrap();
        let token = CString::new(token).unwrap();
        let resources = options
            .resources
            .as_ref()
            .map(|r| CString::new(r.as_str()).unwrap());
        let logger: Option<LogFn> = (!options.no_logger).then_some(log_message as LogFn);
        // SAFETY: valid C strings, a logger that matches fmi3LogMessageCallback and an
        // environment (the boxed log) that outlives the instance.
        let c = unsafe {
            (b.instantiate)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                false,
                false,
                options.event_mode_used,
                false,
                options.required_intermediate.as_ptr(),
                options.required_intermediate.len(),
                &*log as *const Log as *mut c_void,
                logger,
                std::ptr::null(),
            )
        };
        if c.is_null() {
            return Err(log.lock().unwrap().clone());
        }
        Ok(Instance {
            b: b.clone(),
            c,
            log,
        })
    }

    pub fn messages(&self) -> Vec<Record> {
        self.log.lock().unwrap().clone()
    }

    pub fn last_error(&self) -> String {
        let records = self.messages();
        let r = records
            .iter()
            .rev()
            .find(|r| r.status == ERROR)
            .unwrap_or_else(|| panic!("no error logged; log: {records:?}"));
        assert_eq!(r.category, "logStatusError");
        r.message.clone()
    }

    pub fn enter_init(&mut self, start: f64, stop: Option<f64>) -> c_int {
        // SAFETY: a live instance of this binary.
        unsafe {
            (self.b.enter_init)(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn call(&mut self, f: Plain) -> c_int {
        // SAFETY: a live instance of this binary.
        unsafe { f(self.c) }
    }

    pub fn initialized(&mut self) {
        assert_eq!(
            self.enter_init(0.0, Some(10.0)),
            OK,
            "{:?}",
            self.messages()
        );
        assert_eq!(self.call(self.b.exit_init), OK, "{:?}", self.messages());
    }

    pub fn reset(&mut self) -> c_int {
        self.call(self.b.reset)
    }

    pub fn get_f64(&mut self, vrs: &[u32], out: &mut [f64]) -> c_int {
        // SAFETY: both arrays hold what their lengths say.
        unsafe { (self.b.get_f64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }

    pub fn set_f64(&mut self, vrs: &[u32], values: &[f64]) -> c_int {
        // SAFETY: both arrays hold what their lengths say.
        unsafe {
            (self.b.set_f64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn set_i32(&mut self, vrs: &[u32], values: &[i32]) -> c_int {
        // SAFETY: both arrays hold what their lengths say.
        unsafe {
            (self.b.set_i32)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn get_i32(&mut self, vrs: &[u32], out: &mut [i32]) -> c_int {
        // SAFETY: both arrays hold what their lengths say.
        unsafe { (self.b.get_i32)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }

    /// fmi3DoStep; the status and (eventHandlingNeeded, terminateSimulation,
    /// earlyReturn, lastSuccessfulTime).
    pub fn do_step(&mut self, t: f64, h: f64) -> (c_int, [bool; 3], f64) {
        let mut flags = [true; 3];
        let mut last = f64::NAN;
        // SAFETY: every out-pointer points to a live local.
        let s = unsafe {
            let [a, b, c] = &mut flags;
            (self.b.do_step)(self.c, t, h, false, a, b, c, &mut last)
        };
        (s, flags, last)
    }

    pub fn step_ok(&mut self, t: f64, h: f64) {
        let (s, flags, last) = self.do_step(t, h);
        assert_eq!(s, OK, "t = {t}: {:?}", self.messages());
        assert_eq!(flags, [false; 3]);
        assert!(
            (last - (t + h)).abs() < 1e-9,
            "lastSuccessfulTime {last} after t = {t}"
        );
    }

    pub fn get_state(&mut self, state: &mut *mut c_void) -> c_int {
        // SAFETY: `state` is a live slot.
        unsafe { (self.b.get_state)(self.c, state) }
    }

    pub fn set_state(&mut self, state: *mut c_void) -> c_int {
        // SAFETY: a state of this binary, or a pointer the FMU must refuse.
        unsafe { (self.b.set_state)(self.c, state) }
    }

    pub fn free_state(&mut self, state: &mut *mut c_void) -> c_int {
        // SAFETY: `state` is a live slot.
        unsafe { (self.b.free_state)(self.c, state) }
    }

    pub fn serialize(&mut self, state: *mut c_void) -> (c_int, Vec<u8>) {
        let mut size = 0;
        // SAFETY: `size` is a live local; the buffer holds `size` bytes.
        unsafe {
            let s = (self.b.state_size)(self.c, state, &mut size);
            if s != OK {
                return (s, Vec::new());
            }
            let mut bytes = vec![0u8; size];
            let s = (self.b.serialize)(self.c, state, bytes.as_mut_ptr(), size);
            (s, bytes)
        }
    }

    pub fn deserialize(&mut self, bytes: &[u8], state: &mut *mut c_void) -> c_int {
        // SAFETY: `bytes` holds its length; `state` is a live slot.
        unsafe { (self.b.deserialize)(self.c, bytes.as_ptr(), bytes.len(), state) }
    }

    pub fn debug_logging(&mut self, on: bool, categories: &[&str]) -> c_int {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds its length of live C strings.
        unsafe { (self.b.debug_logging)(self.c, on, ptrs.len(), ptrs.as_ptr()) }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: freed once, here; the log box is dropped after.
        unsafe { (self.b.free)(self.c) }
    }
}

// SAFETY: an FMU instance may move between threads when used by one at a time (FMI 3.0
// §2.2.1); the tests never share one.
unsafe impl Send for Instance {}
