//! The FMI 3.0 calls of a sequence.

use std::ffi::{c_char, CStr, CString};

use fmi2_export::{Model, Store};
use fmi2_types::FmuState;

use super::ffi::*;
use super::{answered, array, array_mut, count, pick_state, references, time, Live, Version};
use crate::Bytes;

/// One FMI 3.0 call (`op` in 2..16) on `l`.
///
/// # Safety
/// `l` is a live FMI 3.0 instance of `M`.
pub(super) unsafe fn call3<M: Model>(input: &mut Bytes, l: &mut Live, op: u8) {
    let c = l.handle;
    let logs = l.logs;
    // SAFETY: every pointer passed is NULL or points at an array at least as long as
    // the count passed with it.
    unsafe {
        match op {
            2 | 3 => {
                let (td, tol, t0, sd, stop) = (
                    input.bool(),
                    input.f64(),
                    time(input, l),
                    input.bool(),
                    input.f64(),
                );
                let s = fmi3EnterInitializationMode(c, td as u8, tol, t0, sd as u8, stop);
                if answered("fmi3EnterInitializationMode", s, logs) < 3 {
                    l.time = t0;
                }
            }
            4 => {
                answered(
                    "fmi3ExitInitializationMode",
                    fmi3ExitInitializationMode(c),
                    logs,
                );
            }
            5 => {
                answered("fmi3Terminate", fmi3Terminate(c), logs);
            }
            6 => {
                if answered("fmi3Reset", fmi3Reset(c), logs) < 3 {
                    l.time = 0.0;
                }
            }
            7 | 8 => get3::<M>(input, l),
            9 | 10 => set3::<M>(input, l),
            11 => {
                let (t, h) = (
                    time(input, l),
                    if input.bool() { 0.01 } else { input.f64() },
                );
                let (mut e, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
                let s = fmi3DoStep(
                    c,
                    t,
                    h,
                    input.u8(),
                    &mut e,
                    &mut term,
                    &mut early,
                    &mut last,
                );
                if answered("fmi3DoStep", s, logs) < 2 {
                    assert!(
                        e <= 1 && term <= 1 && early <= 1,
                        "fmi3DoStep's flags {e} {term} {early}"
                    );
                    l.time = t + h;
                }
            }
            12 => state3(input, l),
            13 => {
                let mut n = 7usize;
                answered(
                    "fmi3GetNumberOfContinuousStates",
                    fmi3GetNumberOfContinuousStates(c, &mut n),
                    logs,
                );
            }
            14 => {
                let texts: Vec<CString> = (0..input.u8() % 4)
                    .map(|_| CString::new(input.text(20).replace('\0', "")).expect("no NUL"))
                    .collect();
                let ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                let n = ptrs.len();
                let on = input.u8();
                let s = fmi3SetDebugLogging(c, on, n, array(input, &ptrs));
                if answered("fmi3SetDebugLogging", s, logs) < 3 && on == 0 {
                    l.logs = false;
                }
            }
            _ => {
                let s = match input.u8() % 3 {
                    0 => fmi3EnterEventMode(c),
                    1 => {
                        let (vr, mut v) = ([input.u32()], [0u8]);
                        fmi3GetUInt8(c, vr.as_ptr(), 1, v.as_mut_ptr(), 1)
                    }
                    _ => fmi3ExitInitializationMode(std::ptr::null_mut()),
                };
                answered("fmi3 unsupported or NULL", s, false);
            }
        }
    }
}

/// The number of values for `vrs`: each of ours has one, whatever the count says.
unsafe fn get3<M: Model>(input: &mut Bytes, l: &Live) {
    let store = match input.u8() % 4 {
        0 => Store::Real,
        1 => Store::Integer,
        2 => Store::Boolean,
        _ => Store::String,
    };
    let vrs = references::<M>(input, Version::Fmi3, store);
    let n_vr = count(input, vrs.len()).min(vrs.len());
    let vr = array(input, &vrs);
    // One extra slot: a count one over the references must be refused, not overrun.
    let slots = vrs.len() + 1;
    let n = count(input, vrs.len()).min(slots);
    let c = l.handle;
    // SAFETY: reference arrays of >= n_vr elements, value arrays of >= n, or NULL.
    let s = unsafe {
        match store {
            Store::Real => {
                let mut v = vec![0.0; slots];
                fmi3GetFloat64(c, vr, n_vr, array_mut(input, &mut v), n)
            }
            Store::Integer => {
                let mut v = vec![0; slots];
                fmi3GetInt32(c, vr, n_vr, array_mut(input, &mut v), n)
            }
            Store::Boolean => {
                let mut v = vec![0; slots];
                fmi3GetBoolean(c, vr, n_vr, array_mut(input, &mut v), n)
            }
            Store::String => {
                let mut v = vec![std::ptr::null(); slots];
                let s = fmi3GetString(c, vr, n_vr, array_mut(input, &mut v), n);
                if s < 2 {
                    for p in v.iter().take(n) {
                        assert!(!p.is_null(), "fmi3GetString answered OK with a NULL string");
                        let _ = CStr::from_ptr(*p);
                    }
                }
                s
            }
        }
    };
    answered("fmi3Get*", s, l.logs);
}

unsafe fn set3<M: Model>(input: &mut Bytes, l: &Live) {
    let store = match input.u8() % 4 {
        0 => Store::Real,
        1 => Store::Integer,
        2 => Store::Boolean,
        _ => Store::String,
    };
    let vrs = references::<M>(input, Version::Fmi3, store);
    let n_vr = count(input, vrs.len()).min(vrs.len());
    let vr = array(input, &vrs);
    let slots = vrs.len() + 1;
    let n = count(input, vrs.len()).min(slots);
    let c = l.handle;
    // SAFETY: reference arrays of >= n_vr elements, value arrays of >= n, or NULL.
    let s = unsafe {
        match store {
            Store::Real => {
                let v: Vec<f64> = (0..slots).map(|_| input.f64()).collect();
                fmi3SetFloat64(c, vr, n_vr, array(input, &v), n)
            }
            Store::Integer => {
                let v: Vec<i32> = (0..slots).map(|_| input.u32() as i32).collect();
                fmi3SetInt32(c, vr, n_vr, array(input, &v), n)
            }
            Store::Boolean => {
                let v: Vec<u8> = (0..slots).map(|_| input.u8() % 3).collect();
                fmi3SetBoolean(c, vr, n_vr, array(input, &v), n)
            }
            Store::String => {
                let texts: Vec<CString> = (0..slots)
                    .map(|_| CString::new(input.text(20).replace('\0', "")).expect("no NUL"))
                    .collect();
                let mut ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
                if input.u8().is_multiple_of(8) {
                    ptrs[0] = std::ptr::null();
                }
                fmi3SetString(c, vr, n_vr, array(input, &ptrs), n)
            }
        }
    };
    answered("fmi3Set*", s, l.logs);
}

unsafe fn state3(input: &mut Bytes, l: &mut Live) {
    let c = l.handle;
    let logs = l.logs;
    // SAFETY: states are this instance's own; byte buffers are as long as passed.
    unsafe {
        match input.u8() % 5 {
            0 => {
                let mut s: FmuState = std::ptr::null_mut();
                if answered("fmi3GetFMUState", fmi3GetFMUState(c, &mut s), logs) < 2 {
                    assert!(!s.is_null(), "fmi3GetFMUState answered OK with NULL");
                    l.states.push(s);
                }
            }
            1 => {
                let s = pick_state(input, l);
                answered("fmi3SetFMUState", fmi3SetFMUState(c, s), logs);
            }
            2 => {
                let i = input.u8() as usize;
                if !l.states.is_empty() {
                    let mut s = l.states.swap_remove(i % l.states.len());
                    answered("fmi3FreeFMUState", fmi3FreeFMUState(c, &mut s), logs);
                }
            }
            3 => {
                let s = pick_state(input, l);
                let mut size = 0;
                if answered(
                    "fmi3SerializedFMUStateSize",
                    fmi3SerializedFMUStateSize(c, s, &mut size),
                    logs,
                ) < 2
                {
                    let mut bytes = vec![0u8; size];
                    let n = count(input, size).min(size);
                    let p = array_mut(input, &mut bytes);
                    if answered(
                        "fmi3SerializeFMUState",
                        fmi3SerializeFMUState(c, s, p, n),
                        logs,
                    ) < 2
                    {
                        let at = input.u8() as usize;
                        if let Some(b) = bytes.get_mut(at) {
                            *b ^= input.u8();
                        }
                        deserialize3(c, logs, l, &bytes);
                    }
                }
            }
            _ => {
                let bytes = input.text(64).into_bytes();
                deserialize3(c, logs, l, &bytes);
            }
        }
    }
}

unsafe fn deserialize3(c: Instance3, logs: bool, l: &mut Live, bytes: &[u8]) {
    let mut s: FmuState = std::ptr::null_mut();
    // SAFETY: `bytes` is as long as passed.
    let status = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut s) };
    if answered("fmi3DeserializeFMUState", status, logs) < 2 {
        assert!(
            !s.is_null(),
            "fmi3DeserializeFMUState answered OK with NULL"
        );
        l.states.push(s);
    }
}
