//! Sequences of FMI 2.0 and 3.0 calls with the fuzzer's arguments into one of our
//! models, through the C functions its FMU exports: each `fmi_*` target invokes
//! `fmi2_export::export_fmu!` for its model, so the `fmi2*` and `fmi3*` symbols declared
//! below are that model's, linked into the target as they are into the FMU's binary.
//!
//! Calls are made in any order (the state machines must refuse what is out of turn),
//! with known and unknown value references, NULL arrays, NaN and huge values, bad GUIDs,
//! random serialized states. What must hold: every call answers a status of its
//! standard (0-4), an instance's error or fatal status comes with a logged message, no
//! panic escapes (it would abort) and AddressSanitizer sees no bad access. Every
//! instance and FMU state is freed at the end of the input, so a leak is a finding too.

mod ffi;
mod fmi2;
mod fmi3;

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmi2_export::{vr3, Model, Store, Variable};
use fmi2_types::{CallbackFunctions, FmuState};

pub use ffi::fmi2_functions;
use ffi::*;

use crate::Bytes;

/// Messages logged since the counter was last read (either version's logger).
static LOGGED: AtomicUsize = AtomicUsize::new(0);

/// The FMI 2.0 logger, called with exactly the arguments our layer passes ("%s" and
/// one string). On x86-64 System V (the only platform the targets build for) a variadic
/// call with pointer arguments reaches a non-variadic callee unchanged, as in
/// fmi2-export's tests; stable and nightly Rust alike can define this one.
unsafe extern "C" fn log2(
    _env: *mut c_void,
    name: *const c_char,
    _status: c_int,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes C strings, and "%s" is followed by one.
    unsafe {
        let _ = (CStr::from_ptr(name), CStr::from_ptr(category));
        assert_eq!(
            CStr::from_ptr(format),
            c"%s",
            "a format our layer does not pass"
        );
        assert!(!CStr::from_ptr(message).is_empty(), "an empty log message");
    }
    LOGGED.fetch_add(1, Ordering::Relaxed);
}

/// [`log2`] as the variadic `fmi2CallbackLogger`.
fn logger2() -> fmi2_types::LoggerFn {
    // SAFETY: see log2: same leading arguments, called with "%s" and one pointer only.
    unsafe { std::mem::transmute::<*const (), fmi2_types::LoggerFn>(log2 as *const ()) }
}

unsafe extern "C" fn log3(
    _env: *mut c_void,
    _status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes C strings.
    unsafe {
        let _ = CStr::from_ptr(category);
        assert!(!CStr::from_ptr(message).is_empty(), "an empty log message");
    }
    LOGGED.fetch_add(1, Ordering::Relaxed);
}

/// Checks one call's status; `logs` when the call was on a live instance with a logger,
/// so an error must have been logged.
fn answered(call: &str, status: c_int, logs: bool) -> c_int {
    assert!(
        (0..=4).contains(&status),
        "{call} answered {status}, no status"
    );
    let logged = LOGGED.swap(0, Ordering::Relaxed);
    if logs && status >= 3 {
        assert!(logged > 0, "{call} answered {status} without a message");
    }
    status
}

/// One instance of the model under test.
#[derive(Clone, Copy, PartialEq)]
enum Version {
    Fmi2,
    Fmi3,
}

struct Live {
    version: Version,
    handle: *mut c_void,
    /// Whether it was given a logger (an FMI 3.0 instance may have none).
    logs: bool,
    /// The time the model is at, so steps often continue where the last one ended.
    time: f64,
    states: Vec<FmuState>,
}

/// Value references: mostly the model's own (of every store), some unknown ones.
fn references<M: Model>(input: &mut Bytes, version: Version, store: Store) -> Vec<u32> {
    let n = (input.u8() % 6) as usize;
    let ours: Vec<&Variable> = M::VARIABLES.iter().collect();
    (0..n)
        .map(|_| {
            let pick = input.u8();
            let vr = match (pick % 8, ours.is_empty()) {
                (0, _) | (_, true) => input.u32(),
                (1, _) => u32::from(pick),
                _ => {
                    let v = ours[input.u8() as usize % ours.len()];
                    // Mostly of the store asked for: then the reference is right.
                    if v.kind.store() == store || pick.is_multiple_of(3) {
                        match version {
                            Version::Fmi2 => v.vr,
                            Version::Fmi3 => vr3::encode(v.kind.store(), v.vr),
                        }
                    } else {
                        v.vr
                    }
                }
            };
            if version == Version::Fmi3 && pick == 255 {
                vr3::TIME
            } else {
                vr
            }
        })
        .collect()
}

/// A pointer to `values`, or NULL (a misuse the FMU must refuse) once in 16.
fn array<T>(input: &mut Bytes, values: &[T]) -> *const T {
    if input.u8().is_multiple_of(16) {
        std::ptr::null()
    } else {
        values.as_ptr()
    }
}

fn array_mut<T>(input: &mut Bytes, values: &mut [T]) -> *mut T {
    if input.u8().is_multiple_of(16) {
        std::ptr::null_mut()
    } else {
        values.as_mut_ptr()
    }
}

/// A count: mostly the array's length, sometimes another.
fn count(input: &mut Bytes, n: usize) -> usize {
    match input.u8() % 8 {
        0 => 0,
        1 => n + 1,
        2 => n.saturating_sub(1),
        _ => n,
    }
}

/// Plays the fuzzer's bytes as FMI calls into model `M`.
pub fn run<M: Model>(data: &[u8]) {
    let mut input = Bytes::new(data);
    let mut live: Vec<Live> = Vec::new();
    LOGGED.store(0, Ordering::Relaxed);
    let mut calls = 0;
    while !input.is_empty() && calls < 200 {
        calls += 1;
        let op = input.u8();
        if op.is_multiple_of(16) || live.is_empty() {
            if live.len() < 2 {
                if let Some(l) = instantiate::<M>(&mut input, op) {
                    live.push(l);
                }
            }
            continue;
        }
        let i = (op as usize >> 4) % live.len();
        if op % 16 == 1 {
            let l = live.swap_remove(i);
            free(l);
            continue;
        }
        match live[i].version {
            // SAFETY: the handle is a live instance of this version.
            Version::Fmi2 => unsafe { fmi2::call2::<M>(&mut input, &mut live[i], op % 16) },
            // SAFETY: as above, an FMI 3.0 one.
            Version::Fmi3 => unsafe { fmi3::call3::<M>(&mut input, &mut live[i], op % 16) },
        }
    }
    for l in live {
        free(l);
    }
}

fn instantiate<M: Model>(input: &mut Bytes, op: u8) -> Option<Live> {
    let version = if op & 0x10 == 0 {
        Version::Fmi2
    } else {
        Version::Fmi3
    };
    let flags = input.u8();
    let right = match version {
        Version::Fmi2 => fmi2_export::guid::<M>(),
        Version::Fmi3 => fmi2_export::instantiation_token::<M>(),
    };
    let token = if flags & 0x7 == 0 {
        input.text(40)
    } else {
        right
    };
    let token = CString::new(token.replace('\0', "")).expect("no NUL");
    let name = CString::new(if flags & 0x8 == 0 { "fuzzed" } else { "" }).expect("no NUL");
    let resources = match (flags >> 4) % 4 {
        0 => None,
        1 => Some(c"file:///tmp/".to_owned()),
        2 => Some(CString::new(input.text(30).replace('\0', "")).expect("no NUL")),
        _ => Some(c"/tmp".to_owned()),
    };
    let resources_ptr = resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr());
    let logging_on = input.bool();
    let handle = match version {
        Version::Fmi2 => {
            let callbacks = CallbackFunctions {
                logger: if flags & 0x40 == 0 {
                    Some(logger2())
                } else {
                    None
                },
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            };
            let kind = if flags & 0x80 == 0 { 1 } else { 0 };
            // SAFETY: valid C strings or NULL, callbacks on the stack (the FMU copies them).
            unsafe {
                fmi2Instantiate(
                    name.as_ptr(),
                    kind,
                    token.as_ptr(),
                    resources_ptr,
                    &callbacks,
                    0,
                    logging_on as c_int,
                )
            }
        }
        Version::Fmi3 => {
            let required = [input.u32()];
            let n_required = usize::from(input.u8().is_multiple_of(8));
            // SAFETY: valid C strings or NULL, a one-element array.
            unsafe {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources_ptr,
                    0,
                    logging_on as u8,
                    u8::from(input.u8().is_multiple_of(8)),
                    input.u8() & 1,
                    required.as_ptr(),
                    n_required,
                    std::ptr::null_mut(),
                    if flags & 0x40 == 0 { Some(log3) } else { None },
                    None,
                )
            }
        }
    };
    LOGGED.store(0, Ordering::Relaxed);
    (!handle.is_null()).then_some(Live {
        version,
        handle,
        logs: flags & 0x40 == 0,
        time: 0.0,
        states: Vec::new(),
    })
}

fn free(l: Live) {
    for mut s in l.states {
        // SAFETY: the instance's own states, freed once.
        let status = unsafe {
            match l.version {
                Version::Fmi2 => fmi2FreeFMUstate(l.handle, &mut s),
                Version::Fmi3 => fmi3FreeFMUState(l.handle, &mut s),
            }
        };
        answered("FreeFMUstate", status, l.logs);
    }
    // SAFETY: a live instance, freed once.
    unsafe {
        match l.version {
            Version::Fmi2 => fmi2FreeInstance(l.handle),
            Version::Fmi3 => fmi3FreeInstance(l.handle),
        }
    }
    LOGGED.store(0, Ordering::Relaxed);
}

/// A time: where the model is, mostly.
fn time(input: &mut Bytes, l: &Live) -> f64 {
    if input.bool() {
        l.time
    } else {
        input.f64()
    }
}

/// One of the instance's states, or NULL.
fn pick_state(input: &mut Bytes, l: &Live) -> FmuState {
    let i = input.u8() as usize;
    if l.states.is_empty() || i.is_multiple_of(8) {
        std::ptr::null_mut()
    } else {
        l.states[i % l.states.len()]
    }
}
