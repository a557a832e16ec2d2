//! Behaviour that needs a purpose-built model: a panic inside a step becomes fmi2Fatal
//! with its message logged, and the instance then refuses everything but freeing.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use fmi2_export::ffi::{self, CallbackFunctions, Status};
use fmi2_export::{Host, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

#[derive(Clone, Default, Serialize, Deserialize)]
struct Exploding;

impl Model for Exploding {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Exploding",
        description: "panics in its step",
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.1,
    };
    const VARIABLES: &'static [Variable] =
        &[Variable::output_real("y", 0, "output").initial_dependencies(&[])];
    fn initialize(&mut self, _: &mut Values, _: &mut dyn Host) -> Result<(), ModelError> {
        Ok(())
    }
    fn step(&mut self, _: &mut Values, _: f64, _: f64, _: &mut dyn Host) -> Result<(), ModelError> {
        panic!("deliberate test panic")
    }
}

static LOG: Mutex<Vec<(c_int, String, String)>> = Mutex::new(Vec::new());

/// Called with exactly the arguments our layer passes ("%s" and one string). On x86-64
/// System V a variadic call with pointer arguments reaches a non-variadic callee
/// unchanged; stable Rust cannot define a variadic function.
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the layer's Logger passes the category, "%s" and the message as CStrings it
    // owns for the call (logger.rs), so each is a live NUL-terminated string here.
    let (format, text, cat) = unsafe {
        (
            CStr::from_ptr(format).to_str().unwrap(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
        )
    };
    assert_eq!(format, "%s");
    LOG.lock().unwrap().push((status, cat, text));
}

#[test]
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
fn a_panic_becomes_fatal_with_its_message() {
    let callbacks = CallbackFunctions {
        // SAFETY: a fn pointer and a data pointer have the same size on this target. Rust
        // does not define calling a non-variadic function through a variadic pointer; this
        // test is built for x86-64 System V only, where a variadic call passes the fixed
        // and the pointer-sized variadic arguments in the same registers as a plain call
        // (plus %al, which a non-variadic callee ignores), and the layer always passes
        // exactly one vararg, a pointer. A C variadic logger would need a C compiler here.
        logger: Some(unsafe {
            std::mem::transmute::<*const (), ffi::LoggerFn>(logger as *const ())
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let guid = std::ffi::CString::new(fmi2_export::guid::<Exploding>()).unwrap();
    // SAFETY: the strings and `callbacks` are locals that outlive the instance; `c` is
    // used only between its instantiation and its single free, on this thread.
    unsafe {
        let c = ffi::instantiate::<Exploding>(
            c"boom".as_ptr(),
            ffi::CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            ffi::enter_initialization_mode::<Exploding>(c),
            Status::Ok as c_int
        );
        assert_eq!(
            ffi::exit_initialization_mode::<Exploding>(c),
            Status::Ok as c_int
        );
        assert_eq!(
            ffi::do_step::<Exploding>(c, 0.0, 0.1, 1),
            Status::Fatal as c_int
        );
        {
            let log = LOG.lock().unwrap();
            let (status, cat, text) = log.last().unwrap();
            assert_eq!(*status, Status::Fatal as c_int);
            assert_eq!(cat, "logStatusFatal");
            assert!(
                text.contains("deliberate test panic") && text.contains("fmi2DoStep"),
                "{text}"
            );
        }
        assert_eq!(ffi::reset::<Exploding>(c), Status::Fatal as c_int);
        ffi::free_instance::<Exploding>(c);
    }
}

static LOG3: Mutex<Vec<(c_int, String, String)>> = Mutex::new(Vec::new());

/// fmi3LogMessageCallback: not variadic, so this is exactly its type.
unsafe extern "C" fn log_message(
    _env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the layer's Logger passes the category and message as CStrings it owns for
    // the call (logger.rs), so both are live NUL-terminated strings here.
    let (text, cat) = unsafe {
        (
            CStr::from_ptr(message).to_string_lossy().into_owned(),
            CStr::from_ptr(category).to_string_lossy().into_owned(),
        )
    };
    LOG3.lock().unwrap().push((status, cat, text));
}

#[test]
fn an_fmi3_panic_becomes_fatal_with_its_message() {
    use fmi2_export::fmi3_ffi;
    let token = std::ffi::CString::new(fmi2_export::instantiation_token::<Exploding>()).unwrap();
    // SAFETY: the strings are live locals and `log_message` has fmi3LogMessageCallback's
    // exact type; `c` is used only between its instantiation and its single free, on this
    // thread, and the out-arguments of fmi3_ffi::do_step are locals.
    unsafe {
        let c = fmi3_ffi::instantiate_co_simulation::<Exploding>(
            c"boom3".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log_message),
            None,
        );
        assert!(!c.is_null());
        let ok = Status::Ok as c_int;
        assert_eq!(
            fmi3_ffi::enter_initialization_mode::<Exploding>(c, 0, 0.0, 0.0, 0, 0.0),
            ok
        );
        assert_eq!(ffi::exit_initialization_mode::<Exploding>(c), ok);
        let (mut event, mut stop, mut early, mut last) = (1u8, 1u8, 1u8, f64::NAN);
        let status = fmi3_ffi::do_step::<Exploding>(
            c, 0.0, 0.1, 1, &mut event, &mut stop, &mut early, &mut last,
        );
        assert_eq!(status, Status::Fatal as c_int);
        {
            let log = LOG3.lock().unwrap();
            let (status, cat, text) = log.last().unwrap();
            assert_eq!(*status, Status::Fatal as c_int);
            assert_eq!(cat, "logStatusFatal");
            assert!(
                text.contains("deliberate test panic") && text.contains("fmi3DoStep"),
                "{text}"
            );
        }
        assert_eq!(ffi::reset::<Exploding>(c), Status::Fatal as c_int);
        let log = LOG3.lock().unwrap();
        let (_, _, text) = log.last().unwrap();
        assert!(
            text.contains("fmi3Reset") && text.contains("only fmi3FreeInstance"),
            "{text}"
        );
        drop(log);
        ffi::free_instance::<Exploding>(c);
    }
}
