//! The FMI layer through the C ABI, loaded with libloading as an importer would: every
//! misuse returns its status and logs a message naming the problem; FMU state and reset
//! continue bit for bit; instances on two threads are independent.

mod common;

use std::ffi::CString;

use common::*;
use robot_models::tracked_robot::vr;
use tunnel_cosim::fmi2::binding::{self, CallbackFunctions, StatusKind, ERROR, OK};
use tunnel_cosim::fmi2::{Instance, InstantiateOptions};

const H: f64 = 0.01;

/// A call that misuses an instance, and the status it gets.
type Misuse = Box<dyn Fn(&mut Instance) -> i32>;
fn initialized(inst: &mut Instance) {
    assert_eq!(inst.setup_experiment(0.0, Some(10.0)), OK);
    assert_eq!(inst.enter_initialization_mode(), OK);
    assert_eq!(inst.exit_initialization_mode(), OK);
}

fn last_error(inst: &Instance) -> String {
    let records = inst.messages();
    let r = records
        .iter()
        .rev()
        .find(|r| r.status == ERROR)
        .unwrap_or_else(|| panic!("no error logged; log: {records:?}"));
    assert_eq!(r.category, "logStatusError");
    assert_eq!(r.instance, inst.name);
    r.message.clone()
}

/// Runs `steps` steps with a left/right command, returning x, y, theta after each.
fn run(inst: &mut Instance, t0: f64, steps: usize) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for k in 0..steps {
        let t = t0 + k as f64 * H;
        let u = [0.3 + 0.2 * (t * 0.7).sin(), 0.5];
        assert_eq!(inst.set_real(&[vr::U_LEFT, vr::U_RIGHT], &u), OK);
        assert_eq!(inst.do_step(t, H), OK, "{:?}", inst.messages());
        let mut pose = [0.0; 3];
        assert_eq!(inst.get_real(&[vr::X, vr::Y, vr::THETA], &mut pose), OK);
        out.push(pose);
    }
    out
}

#[test]
fn versions_and_platform() {
    let b = robot_binary();
    // SAFETY: both functions take no argument and return a static C string (FMI 2.0's
    // fmi2GetVersion and fmi2GetTypesPlatform), which CStr reads while `b` keeps the
    // library loaded.
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr((b.functions.get_version)())
                .to_str()
                .unwrap(),
            "2.0"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr((b.functions.get_types_platform)())
                .to_str()
                .unwrap(),
            "default"
        );
    }
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_reason() {
    let b = robot_binary();
    let err = Instance::instantiate(b.clone(), "r", "{wrong}", &InstantiateOptions::default())
        .err()
        .expect("wrong GUID refused");
    assert!(err.to_string().contains("does not match"), "{err}");
    let err = Instance::instantiate(b.clone(), "", &robot_guid(), &InstantiateOptions::default())
        .err()
        .expect("empty name refused");
    assert!(err.to_string().contains("instanceName"), "{err}");
    let guid = CString::new(robot_guid()).unwrap();
    let name = c"r";
    // SAFETY: the functions are the robot FMU's, built from fmi2-export, whose entry points
    // take NULL for every pointer (their contract: NULL or valid), which is what this test
    // checks; the other pointers are live locals of the lengths passed.
    unsafe {
        // Model Exchange, NULL callbacks, NULL everything: NULL and no crash.
        let callbacks = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        assert!((b.functions.instantiate)(
            name.as_ptr(),
            binding::MODEL_EXCHANGE,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0
        )
        .is_null());
        assert!((b.functions.instantiate)(
            name.as_ptr(),
            binding::CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        assert!((b.functions.instantiate)(
            std::ptr::null(),
            binding::CO_SIMULATION,
            std::ptr::null(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
    }
}

#[test]
fn model_exchange_is_refused_with_a_logged_reason() {
    let b = robot_binary();
    let options = InstantiateOptions {
        model_exchange: true,
        ..InstantiateOptions::default()
    };
    let err = Instance::instantiate(b, "me", &robot_guid(), &options)
        .err()
        .expect("Model Exchange refused");
    assert!(err.to_string().contains("co-simulation only"), "{err}");
}

#[test]
fn null_component_and_null_arrays_are_errors_not_crashes() {
    let b = robot_binary();
    // SAFETY: the functions are the robot FMU's, built from fmi2-export, whose entry points
    // take NULL for every pointer (their contract: NULL or valid), which is what this test
    // checks; the other pointers are live locals of the lengths passed.
    unsafe {
        assert_eq!(
            (b.functions.do_step)(std::ptr::null_mut(), 0.0, H, 1),
            ERROR
        );
        assert_eq!(
            (b.functions.get_real)(
                std::ptr::null_mut(),
                std::ptr::null(),
                1,
                std::ptr::null_mut()
            ),
            ERROR
        );
        (b.functions.free_instance)(std::ptr::null_mut());
    }
    let mut inst = robot(&b, "nulls");
    initialized(&mut inst);
    let vrs = [vr::X];
    // SAFETY: `inst.component()` is the live instance `inst` owns and uses on this thread
    // only; the robot FMU (fmi2-export) takes NULL for every array, refused when its
    // length is not 0, which is what these calls check; the others are locals of that
    // length.
    unsafe {
        let s =
            (inst.functions().get_real)(inst.component(), vrs.as_ptr(), 1, std::ptr::null_mut());
        assert_eq!(s, ERROR);
    }
    assert!(last_error(&inst).contains("value"), "{}", last_error(&inst));
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    // SAFETY: as above.
    unsafe {
        let s =
            (inst.functions().set_real)(inst.component(), std::ptr::null(), 2, [1.0, 2.0].as_ptr());
        assert_eq!(s, ERROR);
        assert!(last_error(&inst).contains("vr"));
    }
    // nvr = 0 with NULL pointers is a valid no-op.
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            (inst.functions().get_real)(
                inst.component(),
                std::ptr::null(),
                0,
                std::ptr::null_mut()
            ),
            OK
        );
    }
}

#[test]
fn calls_in_the_wrong_state_name_the_call_and_the_state() {
    let b = robot_binary();
    let mut inst = robot(&b, "order");
    assert_eq!(inst.do_step(0.0, H), ERROR);
    let msg = last_error(&inst);
    assert!(
        msg.contains("fmi2DoStep") && msg.contains("instantiated"),
        "{msg}"
    );
    // After an error the instance refuses work until reset.
    assert_eq!(inst.setup_experiment(0.0, None), ERROR);
    assert!(last_error(&inst).contains("state error"));
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    assert_eq!(inst.setup_experiment(0.0, None), ERROR);
    assert!(last_error(&inst).contains("fmi2SetupExperiment"));
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.do_step(0.0, H), ERROR);
    assert!(last_error(&inst).contains("terminated"));
}

#[test]
fn bad_values_are_rejected_by_name() {
    let b = robot_binary();
    let mut inst = robot(&b, "values");
    let cases: Vec<(Misuse, &str)> = vec![
        (
            Box::new(|i| i.set_real(&[vr::U_LEFT], &[f64::NAN])),
            "u_left",
        ),
        (
            Box::new(|i| i.set_real(&[vr::TRACK_GAUGE], &[f64::INFINITY])),
            "track_gauge",
        ),
        (
            Box::new(|i| i.set_real(&[vr::TRACK_GAUGE], &[-1.0])),
            "outside its range",
        ),
        (Box::new(|i| i.set_real(&[999], &[1.0])), "999"),
        (
            Box::new(|i| i.set_real(&[vr::X], &[1.0])),
            "x has causality output",
        ),
        (
            Box::new(|i| i.set_integer(&[1], &[1])),
            "unknown value reference 1",
        ),
        (
            Box::new(|i| i.set_integer(&[vr::INTEGRATOR], &[3])),
            "integrator",
        ),
    ];
    for (call, needle) in &cases {
        assert_eq!(inst.reset(), OK);
        assert_eq!(call(&mut inst), ERROR, "{needle}");
        let msg = last_error(&inst);
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
    // Fixed parameter after initialization.
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    assert_eq!(inst.set_real(&[vr::TRACK_GAUGE], &[0.6]), ERROR);
    assert!(last_error(&inst).contains("track_gauge is a fixed parameter"));
    // Step size and communication point.
    for (t, h, needle) in [
        (0.0, 0.0, "communicationStepSize"),
        (0.0, -H, "communicationStepSize"),
        (0.5, H, "does not match"),
        (f64::NAN, H, "does not match"),
    ] {
        assert_eq!(inst.reset(), OK);
        initialized(&mut inst);
        assert_eq!(inst.do_step(t, h), ERROR);
        assert!(last_error(&inst).contains(needle), "{needle}");
    }
    // Unknown vr on get, and an unknown log category.
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    let mut out = [0.0];
    assert_eq!(inst.get_real(&[77], &mut out), ERROR);
    assert!(last_error(&inst).contains("77"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_debug_logging(true, &["noSuchCategory"]), ERROR);
    assert!(last_error(&inst).contains("noSuchCategory"));
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        inst.set_debug_logging(true, &["logEvents", "logStatusError"]),
        OK
    );
}

#[test]
fn master_style_accumulated_time_is_accepted() {
    let b = robot_binary();
    let mut inst = robot(&b, "drift");
    initialized(&mut inst);
    let h = 0.009999999999999998;
    let mut t = 0.0;
    for _ in 0..15000 {
        assert_eq!(inst.do_step(t, h), OK, "t = {t}");
        t += h;
    }
    let mut last = 0.0;
    assert_eq!(
        inst.get_real_status(StatusKind::LastSuccessfulTime, &mut last),
        OK
    );
    assert!((last - 150.0).abs() < 1e-9, "instance time {last}");
}

#[test]
fn clamped_inputs_warn_once() {
    let b = robot_binary();
    let mut inst = robot(&b, "clamp");
    initialized(&mut inst);
    for k in 0..5 {
        assert_eq!(
            inst.set_real(&[vr::U_LEFT, vr::ICR_EXPANSION], &[3.0, 0.0]),
            OK
        );
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let warnings: Vec<_> = inst
        .messages()
        .into_iter()
        .filter(|r| r.status == binding::WARNING)
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings.iter().all(|w| w.category == "logStatusWarning"));
    assert!(warnings.iter().any(|w| w.message.contains("u_left")));
    assert!(warnings.iter().any(|w| w.message.contains("icr_expansion")));
}

#[test]
fn fmu_state_get_set_and_serialize_continue_bit_for_bit() {
    let b = robot_binary();
    let mut a = robot(&b, "a");
    initialized(&mut a);
    run(&mut a, 0.0, 100);
    let mut state = std::ptr::null_mut();
    // SAFETY: `state` is NULL, for the FMU to fill with a new state of `a`'s FMU.
    assert_eq!(unsafe { a.get_fmu_state(&mut state) }, OK);
    let first = run(&mut a, 1.0, 100);
    // SAFETY: `state` is the live state get_fmu_state made, freed only at the end.
    assert_eq!(unsafe { a.set_fmu_state(state) }, OK);
    let again = run(&mut a, 1.0, 100);
    assert_eq!(first, again);

    // SAFETY: as above.
    let (s, bytes) = unsafe { a.serialize_fmu_state(state) };
    assert_eq!(s, OK);
    let mut other = robot(&b, "other");
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize_fmu_state(&bytes, &mut restored), OK);
    // SAFETY: `restored` is the live state deserialize_fmu_state made for `other`'s FMU.
    assert_eq!(unsafe { other.set_fmu_state(restored) }, OK);
    let elsewhere = run(&mut other, 1.0, 100);
    assert_eq!(first, elsewhere);

    // Corrupt bytes are an error, not a crash.
    let mut junk = std::ptr::null_mut();
    assert_eq!(
        other.deserialize_fmu_state(&bytes[..bytes.len() / 2], &mut junk),
        ERROR
    );
    assert!(last_error(&other).contains("fmi2DeSerializeFMUstate"));
    assert_eq!(
        other.deserialize_fmu_state(b"not a state", &mut junk),
        ERROR
    );
    // SAFETY: `state` is live and freed once here (the FMU sets it to NULL).
    assert_eq!(unsafe { a.free_fmu_state(&mut state) }, OK);
    assert!(state.is_null());
    assert_eq!(other.reset(), OK);
    // SAFETY: `restored` is live (set_fmu_state copies from it) and freed once here.
    assert_eq!(unsafe { other.free_fmu_state(&mut restored) }, OK);
}

#[test]
fn reset_returns_to_start_values() {
    let b = robot_binary();
    let mut fresh = robot(&b, "fresh");
    initialized(&mut fresh);
    let reference = run(&mut fresh, 0.0, 50);

    let mut reused = robot(&b, "reused");
    assert_eq!(reused.set_real(&[vr::TRACK_GAUGE, vr::X0], &[1.0, 5.0]), OK);
    initialized(&mut reused);
    run(&mut reused, 0.0, 50);
    assert_eq!(reused.reset(), OK);
    initialized(&mut reused);
    assert_eq!(run(&mut reused, 0.0, 50), reference);
}

#[test]
fn instances_on_two_threads_match_the_sequential_run() {
    let b = robot_binary();
    let job = |name: &str| {
        let mut inst = robot(&b, name);
        initialized(&mut inst);
        run(&mut inst, 0.0, 2000)
    };
    let sequential = job("seq");
    let (x, y) = std::thread::scope(|s| {
        let x = s.spawn(|| job("t1"));
        let y = s.spawn(|| job("t2"));
        (x.join().unwrap(), y.join().unwrap())
    });
    assert_eq!(x, sequential);
    assert_eq!(y, sequential);
}

#[test]
fn unsupported_capabilities_answer_error_with_the_reason() {
    let b = robot_binary();
    let mut inst = robot(&b, "caps");
    initialized(&mut inst);
    // SAFETY: `inst.component()` is the live instance `inst` owns, used on this thread.
    let s = unsafe { (inst.functions().cancel_step)(inst.component()) };
    assert_eq!(s, ERROR);
    assert!(last_error(&inst).contains("synchronously"));
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    // SAFETY: a live instance as above; NULL arrays of length 0, which the robot FMU
    // (fmi2-export) does not read.
    let s = unsafe {
        (inst.functions().get_directional_derivative)(
            inst.component(),
            std::ptr::null(),
            0,
            std::ptr::null(),
            0,
            std::ptr::null(),
            std::ptr::null_mut(),
        )
    };
    assert_eq!(s, ERROR);
    assert!(last_error(&inst).contains("providesDirectionalDerivative"));
}

#[test]
fn get_string_on_a_model_without_strings_is_an_unknown_reference() {
    let b = robot_binary();
    let mut inst = robot(&b, "strings");
    initialized(&mut inst);
    let (s, _) = inst.get_string(&[0]);
    assert_eq!(s, ERROR);
    assert!(last_error(&inst).contains("no String variable"));
}

#[test]
fn every_shipped_fmu_refuses_misuse_by_name_and_steps_after_reset() {
    use fmi2_export::{Causality, Kind, Variability};
    for fmu in every_fmu() {
        let id = fmu.identifier;
        let resources = tunnel_cosim::workspace_root()
            .join("fmu-model/models/resources")
            .join(id);
        let options = InstantiateOptions {
            resource_uri: resources
                .is_dir()
                .then(|| format!("file://{}", resources.display())),
            ..InstantiateOptions::default()
        };
        let mut inst = Instance::instantiate(fmu.binary.clone(), id, &fmu.guid, &options)
            .unwrap_or_else(|e| panic!("{id}: {e}"));
        let real = |causality: Causality| {
            fmu.variables
                .iter()
                .find(|v| v.kind == Kind::Real && v.causality == causality)
                .unwrap_or_else(|| panic!("{id}: no Real {causality:?}"))
        };
        let (input, output) = (real(Causality::Input), real(Causality::Output));
        let fixed = fmu
            .variables
            .iter()
            .find(|v| {
                v.kind == Kind::Real
                    && v.causality == Causality::Parameter
                    && v.variability == Variability::Fixed
            })
            .expect("a fixed Real parameter");
        let unknown = fmu
            .variables
            .iter()
            .filter(|v| v.kind == Kind::Real)
            .map(|v| v.vr)
            .max()
            .unwrap()
            + 1;

        assert_eq!(inst.do_step(0.0, H), ERROR, "{id}");
        assert!(last_error(&inst).contains("fmi2DoStep"), "{id}");
        let cases: Vec<(Misuse, String)> = vec![
            (
                Box::new(|i| i.set_real(&[input.vr], &[f64::NAN])),
                input.name.to_string(),
            ),
            (
                Box::new(|i| i.set_real(&[output.vr], &[1.0])),
                format!("{} has causality output", output.name),
            ),
            (
                Box::new(move |i| i.set_real(&[unknown], &[1.0])),
                unknown.to_string(),
            ),
        ];
        for (call, needle) in &cases {
            assert_eq!(inst.reset(), OK);
            assert_eq!(call(&mut inst), ERROR, "{id}: {needle}");
            assert!(
                last_error(&inst).contains(needle.as_str()),
                "{id}: {needle}: {}",
                last_error(&inst)
            );
        }
        assert_eq!(inst.reset(), OK);
        initialized(&mut inst);
        assert_eq!(inst.set_real(&[fixed.vr], &[0.5]), ERROR, "{id}");
        assert!(
            last_error(&inst).contains(&format!("{} is a fixed parameter", fixed.name)),
            "{id}"
        );
        for (t, h, needle) in [
            (0.0, 0.0, "communicationStepSize"),
            (0.5, H, "does not match"),
        ] {
            assert_eq!(inst.reset(), OK);
            initialized(&mut inst);
            assert_eq!(inst.do_step(t, h), ERROR, "{id}");
            assert!(last_error(&inst).contains(needle), "{id}: {needle}");
        }
        // After all that, a reset instance runs normally.
        assert_eq!(inst.reset(), OK);
        initialized(&mut inst);
        for k in 0..10 {
            assert_eq!(
                inst.do_step(k as f64 * H, H),
                OK,
                "{id}: {:?}",
                inst.messages()
            );
        }
        let mut out = [f64::NAN];
        assert_eq!(inst.get_real(&[output.vr], &mut out), OK);
        assert!(out[0].is_finite(), "{id}: {} = {}", output.name, out[0]);
        assert_eq!(inst.terminate(), OK);
    }
}

#[test]
fn status_queries_answer_their_one_kind_and_discard_the_others() {
    use std::ffi::{c_char, c_int};
    let b = robot_binary();
    let mut inst = robot(&b, "status");
    let (terminated, last_time) = (StatusKind::Terminated, StatusKind::LastSuccessfulTime);
    let mut flag = true;
    // Before the first step no status exists yet: a state error, not a crash.
    assert_eq!(inst.get_boolean_status(terminated, &mut flag), ERROR);
    assert!(
        last_error(&inst).contains("fmi2GetBooleanStatus"),
        "{}",
        last_error(&inst)
    );
    assert_eq!(inst.reset(), OK);
    initialized(&mut inst);
    assert_eq!(inst.do_step(0.0, H), OK);
    let mut time = f64::NAN;
    assert_eq!(inst.get_real_status(last_time, &mut time), OK);
    assert_eq!(time, H);
    assert_eq!(inst.get_boolean_status(terminated, &mut flag), OK);
    assert!(!flag, "the robot never asks to end the run");
    let discarded = |inst: &Instance| {
        let records = inst.messages();
        let r = records.last().expect("a message").clone();
        assert_eq!(
            (r.status, r.category.as_str()),
            (binding::DISCARD, "logStatusDiscard")
        );
        r.message
    };
    // A kind another function answers, and one FMI 2.0 lacks.
    assert_eq!(
        inst.get_real_status(terminated, &mut time),
        binding::DISCARD
    );
    let text = discarded(&inst);
    assert!(
        text.contains("fmi2Terminated (3) is not available; only fmi2LastSuccessfulTime"),
        "{text}"
    );
    let (mut int, mut text_out) = (-1 as c_int, std::ptr::null::<c_char>());
    // SAFETY: `inst.component()` is the live instance `inst` owns, used on this thread; each
    // value pointer is one writable local, or NULL, which the robot FMU (fmi2-export)
    // refuses with a length of one.
    unsafe {
        let f = inst.functions();
        assert_eq!(
            (f.get_boolean_status)(inst.component(), 7, &mut int),
            binding::DISCARD
        );
        assert!(discarded(&inst).contains("status kind 7 is not available"));
        assert_eq!(
            (f.get_integer_status)(inst.component(), 0, &mut int),
            binding::DISCARD
        );
        assert!(discarded(&inst).contains("FMI 2.0 defines no integer status"));
        assert_eq!(int, -1, "a discarded query writes nothing");
        let kind = StatusKind::DoStepStatus.code();
        assert_eq!((f.get_status)(inst.component(), kind, &mut int), OK);
        assert_eq!(int, OK);
        let kind = StatusKind::PendingStatus.code();
        assert_eq!(
            (f.get_string_status)(inst.component(), kind, &mut text_out),
            OK
        );
        assert_eq!(std::ffi::CStr::from_ptr(text_out).to_bytes(), b"");
        let kind = terminated.code();
        let null = std::ptr::null_mut();
        assert_eq!((f.get_boolean_status)(inst.component(), kind, null), ERROR);
    }
    assert!(
        last_error(&inst).contains("argument value is NULL"),
        "{}",
        last_error(&inst)
    );
}
