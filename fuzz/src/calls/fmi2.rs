//! The FMI 2.0 calls of a sequence.

use std::ffi::{c_char, c_int, CStr, CString};

use fmi2_export::{Model, Store};
use fmi2_types::{Component, FmuState};

use super::ffi::*;
use super::{answered, array, array_mut, count, pick_state, references, time, Live, Version};
use crate::Bytes;

/// One FMI 2.0 call (`op` in 2..16) on `l`.
///
/// # Safety
/// `l` is a live FMI 2.0 instance of `M`.
pub(super) unsafe fn call2<M: Model>(input: &mut Bytes, l: &mut Live, op: u8) {
    let c = l.handle;
    let logs = l.logs;
    // SAFETY: every pointer passed is NULL or points at an array at least as long as
    // the count passed with it (FMI 2.0 has no count to get wrong beyond that).
    unsafe {
        match op {
            2 => {
                let (td, tol, t0, sd, stop) = (
                    input.bool(),
                    input.f64(),
                    time(input, l),
                    input.bool(),
                    input.f64(),
                );
                let s = fmi2SetupExperiment(c, td as c_int, tol, t0, sd as c_int, stop);
                if answered("fmi2SetupExperiment", s, logs) < 3 {
                    l.time = t0;
                }
            }
            3 => {
                answered(
                    "fmi2EnterInitializationMode",
                    fmi2EnterInitializationMode(c),
                    logs,
                );
            }
            4 => {
                answered(
                    "fmi2ExitInitializationMode",
                    fmi2ExitInitializationMode(c),
                    logs,
                );
            }
            5 => {
                answered("fmi2Terminate", fmi2Terminate(c), logs);
            }
            6 => {
                if answered("fmi2Reset", fmi2Reset(c), logs) < 3 {
                    l.time = 0.0;
                }
            }
            7 | 8 => get2::<M>(input, l, op == 8),
            9 | 10 => set2::<M>(input, l),
            11 => {
                let (t, h) = (
                    time(input, l),
                    if input.bool() { 0.01 } else { input.f64() },
                );
                let s = fmi2DoStep(c, t, h, input.bool() as c_int);
                if answered("fmi2DoStep", s, logs) < 2 {
                    l.time = t + h;
                }
            }
            12 => state2(input, l),
            13 => {
                let kind = (input.u8() % 6) as c_int - 1;
                let (mut i, mut r, mut s) = (0, 0.0, std::ptr::null());
                let status = match input.u8() % 5 {
                    0 => fmi2GetStatus(c, kind, &mut i),
                    1 => fmi2GetRealStatus(c, kind, &mut r),
                    2 => fmi2GetIntegerStatus(c, kind, &mut i),
                    3 => fmi2GetBooleanStatus(c, kind, &mut i),
                    _ => fmi2GetStringStatus(c, kind, &mut s),
                };
                answered("fmi2Get*Status", status, logs);
            }
            14 => {
                let texts: Vec<CString> = (0..input.u8() % 4)
                    .map(|_| CString::new(input.text(20).replace('\0', "")).expect("no NUL"))
                    .collect();
                let ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                let n = ptrs.len();
                let on = input.bool();
                let s = fmi2SetDebugLogging(c, on as c_int, n, array(input, &ptrs));
                // Logging turned off may turn off the error categories too (FMI 2.0
                // §2.1.5): the instance's errors need no message from then on.
                if answered("fmi2SetDebugLogging", s, logs) < 3 && !on {
                    l.logs = false;
                }
            }
            _ => {
                let s = match input.u8() % 3 {
                    0 => fmi2CancelStep(c),
                    1 => {
                        let (u, k, dk, mut du) = ([0u32], [1u32], [1.0], [0.0]);
                        let p = du.as_mut_ptr();
                        fmi2GetDirectionalDerivative(
                            c,
                            u.as_ptr(),
                            1,
                            k.as_ptr(),
                            1,
                            dk.as_ptr(),
                            p,
                        )
                    }
                    // A NULL instance: refused, never dereferenced.
                    _ => fmi2DoStep(std::ptr::null_mut(), 0.0, 0.01, 0),
                };
                answered("fmi2 unsupported or NULL", s, false);
            }
        }
    }
}

/// A get of any type; `strings` for fmi2GetString.
unsafe fn get2<M: Model>(input: &mut Bytes, l: &Live, strings: bool) {
    let store = match (strings, input.u8() % 3) {
        (true, _) => Store::String,
        (_, 0) => Store::Real,
        (_, 1) => Store::Integer,
        _ => Store::Boolean,
    };
    let vrs = references::<M>(input, Version::Fmi2, store);
    let n = count(input, vrs.len()).min(vrs.len());
    let vr = array(input, &vrs);
    let c = l.handle;
    // SAFETY: arrays of vrs.len() >= n elements, or NULL.
    let s = unsafe {
        match store {
            Store::Real => {
                let mut v = vec![0.0; vrs.len()];
                fmi2GetReal(c, vr, n, array_mut(input, &mut v))
            }
            Store::Integer => {
                let mut v = vec![0; vrs.len()];
                fmi2GetInteger(c, vr, n, array_mut(input, &mut v))
            }
            Store::Boolean => {
                let mut v = vec![0; vrs.len()];
                fmi2GetBoolean(c, vr, n, array_mut(input, &mut v))
            }
            Store::String => {
                let mut v = vec![std::ptr::null(); vrs.len()];
                let s = fmi2GetString(c, vr, n, array_mut(input, &mut v));
                if s < 2 {
                    for p in v.iter().take(n) {
                        assert!(!p.is_null(), "fmi2GetString answered OK with a NULL string");
                        let _ = CStr::from_ptr(*p);
                    }
                }
                s
            }
        }
    };
    answered("fmi2Get*", s, l.logs);
}

unsafe fn set2<M: Model>(input: &mut Bytes, l: &Live) {
    let store = match input.u8() % 4 {
        0 => Store::Real,
        1 => Store::Integer,
        2 => Store::Boolean,
        _ => Store::String,
    };
    let vrs = references::<M>(input, Version::Fmi2, store);
    let n = count(input, vrs.len()).min(vrs.len());
    let vr = array(input, &vrs);
    let c = l.handle;
    // SAFETY: arrays of vrs.len() >= n elements, or NULL.
    let s = unsafe {
        match store {
            Store::Real => {
                let v: Vec<f64> = vrs.iter().map(|_| input.f64()).collect();
                fmi2SetReal(c, vr, n, array(input, &v))
            }
            Store::Integer => {
                let v: Vec<c_int> = vrs.iter().map(|_| input.u32() as c_int).collect();
                fmi2SetInteger(c, vr, n, array(input, &v))
            }
            Store::Boolean => {
                let v: Vec<c_int> = vrs.iter().map(|_| c_int::from(input.u8()) - 1).collect();
                fmi2SetBoolean(c, vr, n, array(input, &v))
            }
            Store::String => {
                let texts: Vec<CString> = vrs
                    .iter()
                    .map(|_| CString::new(input.text(20).replace('\0', "")).expect("no NUL"))
                    .collect();
                let mut ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                if let (Some(p), 0) = (ptrs.first_mut(), input.u8() % 8) {
                    *p = std::ptr::null();
                }
                fmi2SetString(c, vr, n, array(input, &ptrs))
            }
        }
    };
    answered("fmi2Set*", s, l.logs);
}

/// FMU state: get, set, serialize, deserialize (the fuzzer's bytes or a real state's,
/// changed), free.
unsafe fn state2(input: &mut Bytes, l: &mut Live) {
    let c = l.handle;
    let logs = l.logs;
    // SAFETY: states are this instance's own; byte buffers are as long as passed.
    unsafe {
        match input.u8() % 5 {
            0 => {
                let mut s: FmuState = std::ptr::null_mut();
                if answered("fmi2GetFMUstate", fmi2GetFMUstate(c, &mut s), logs) < 2 {
                    assert!(!s.is_null(), "fmi2GetFMUstate answered OK with NULL");
                    l.states.push(s);
                }
            }
            1 => {
                let s = pick_state(input, l);
                answered("fmi2SetFMUstate", fmi2SetFMUstate(c, s), logs);
            }
            2 => {
                let i = input.u8() as usize;
                if !l.states.is_empty() {
                    let mut s = l.states.swap_remove(i % l.states.len());
                    answered("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &mut s), logs);
                }
            }
            3 => {
                let s = pick_state(input, l);
                let mut size = 0;
                if answered(
                    "fmi2SerializedFMUstateSize",
                    fmi2SerializedFMUstateSize(c, s, &mut size),
                    logs,
                ) < 2
                {
                    let mut bytes = vec![0u8; size];
                    let n = count(input, size).min(size);
                    let p = array_mut(input, &mut bytes) as *mut c_char;
                    if answered(
                        "fmi2SerializeFMUstate",
                        fmi2SerializeFMUstate(c, s, p, n),
                        logs,
                    ) < 2
                    {
                        // Changed a little, read back.
                        let at = input.u8() as usize;
                        if let Some(b) = bytes.get_mut(at) {
                            *b ^= input.u8();
                        }
                        deserialize2(c, logs, l, &bytes);
                    }
                }
            }
            _ => {
                let bytes = input.text(64).into_bytes();
                deserialize2(c, logs, l, &bytes);
            }
        }
    }
}

unsafe fn deserialize2(c: Component, logs: bool, l: &mut Live, bytes: &[u8]) {
    let mut s: FmuState = std::ptr::null_mut();
    // SAFETY: `bytes` is as long as passed.
    let status =
        unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const c_char, bytes.len(), &mut s) };
    if answered("fmi2DeSerializeFMUstate", status, logs) < 2 {
        assert!(
            !s.is_null(),
            "fmi2DeSerializeFMUstate answered OK with NULL"
        );
        l.states.push(s);
    }
}
