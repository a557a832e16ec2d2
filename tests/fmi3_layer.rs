//! The FMI 3.0 layer through the C ABI, loaded with libloading as an importer would: the
//! counterparts of `tests/fmi_layer.rs` for FMI 3.0. Every misuse returns fmi3Error and
//! logs a message naming the problem; FMU state and reset continue bit for bit; the FMI
//! 3.0 interface of a binary steps bit-identically to its FMI 2.0 interface.

mod common;
mod fmi3;

use std::sync::Arc;

use common::*;
use fmi2_export::vr3;
use fmi3::{Binary, Instance, Options, ERROR, OK};
use robot_models::tracked_robot::vr;
use tunnel_cosim::fmi2::binding::OK as OK2;

const H: f64 = 0.01;

/// FMI 3.0 value references of the robot's Float64 variables (FMI 2.0 Real `vr`).
const fn f(vr: u32) -> u32 {
    vr3::encode(fmi2_export::Store::Real, vr)
}

fn binary() -> Arc<Binary> {
    Binary::load(&library(&library_file::<robot_models::TrackedRobot>()))
}

fn token() -> String {
    fmi2_export::instantiation_token::<robot_models::TrackedRobot>()
}

fn robot(b: &Arc<Binary>, name: &str) -> Instance {
    Instance::new(b, name, &token(), &Options::default()).expect("instantiate")
}

/// Runs `steps` steps with a left/right command, returning x, y, theta after each.
fn run(inst: &mut Instance, t0: f64, steps: usize) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for k in 0..steps {
        let t = t0 + k as f64 * H;
        let u = [0.3 + 0.2 * (t * 0.7).sin(), 0.5];
        assert_eq!(inst.set_f64(&[f(vr::U_LEFT), f(vr::U_RIGHT)], &u), OK);
        inst.step_ok(t, H);
        let mut pose = [0.0; 3];
        assert_eq!(
            inst.get_f64(&[f(vr::X), f(vr::Y), f(vr::THETA)], &mut pose),
            OK
        );
        out.push(pose);
    }
    out
}

#[test]
fn version_is_3_0() {
    let b = binary();
    // SAFETY: fmi3GetVersion returns a static C string.
    let v = unsafe { std::ffi::CStr::from_ptr((b.version)()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_reason() {
    let b = binary();
    let refused = |name: &str, token: &str, options: &Options| {
        let log = Instance::new(&b, name, token, options)
            .err()
            .expect("refused");
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!(log[0].status, ERROR);
        log[0].message.clone()
    };
    let o = Options::default();
    assert!(refused("r", "{wrong}", &o).contains("does not match"));
    // The FMI 2.0 GUID is not the FMI 3.0 token.
    let guid = robot_guid();
    assert!(refused("r", &guid, &o).contains("instantiationToken"));
    assert!(refused("", &token(), &o).contains("instanceName"));
    let events = Options {
        event_mode_used: true,
        ..Options::default()
    };
    assert!(refused("r", &token(), &events).contains("hasEventMode"));
    let intermediate = Options {
        required_intermediate: vec![f(vr::X)],
        ..Options::default()
    };
    assert!(refused("r", &token(), &intermediate).contains("intermediate"));
    // Without a logger (allowed in FMI 3.0) the instance works and logs nothing.
    let quiet = Options {
        no_logger: true,
        ..Options::default()
    };
    let mut inst = Instance::new(&b, "quiet", &token(), &quiet).expect("no logger is fine");
    inst.initialized();
    assert_eq!(inst.do_step(0.5, H).0, ERROR);
    assert!(inst.messages().is_empty());
    // Model exchange: NULL and a reason.
    // SAFETY: valid strings; NULL logger.
    let me = unsafe {
        (b.instantiate_me)(
            c"me".as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            false,
            false,
            std::ptr::null_mut(),
            None,
        )
    };
    assert!(me.is_null());
}

#[test]
fn null_instance_and_null_arrays_are_errors_not_crashes() {
    let b = binary();
    // SAFETY: the robot FMU's entry points (fmi2-export) take NULL for every pointer (their
    // contract: NULL or valid) and must refuse it, which is under test.
    unsafe {
        let null = std::ptr::null_mut();
        assert_eq!((b.exit_init)(null), ERROR);
        assert_eq!(
            (b.get_f64)(null, std::ptr::null(), 1, std::ptr::null_mut(), 1),
            ERROR
        );
        (b.free)(null);
    }
    let mut inst = robot(&b, "nulls");
    inst.initialized();
    let vrs = [f(vr::X)];
    // SAFETY: as above.
    let s = unsafe { (b.get_f64)(inst.c, vrs.as_ptr(), 1, std::ptr::null_mut(), 1) };
    assert_eq!(s, ERROR);
    assert!(
        inst.last_error().contains("values"),
        "{}",
        inst.last_error()
    );
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    // nValues must match: every variable is a scalar.
    let mut out = [0.0; 2];
    // SAFETY: `out` holds 2 values.
    let s = unsafe { (b.get_f64)(inst.c, vrs.as_ptr(), 1, out.as_mut_ptr(), 2) };
    assert_eq!(s, ERROR);
    assert!(inst.last_error().contains("nValues"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    // fmi3DoStep's out-arguments may not be NULL.
    // SAFETY: `inst.c` is live; the layer takes NULL out-pointers (NULL or valid) and must
    // refuse them, which is under test; `last` is a local.
    let s = unsafe {
        let mut last = 0.0;
        (b.do_step)(
            inst.c,
            0.0,
            H,
            false,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            &mut last,
        )
    };
    assert_eq!(s, ERROR);
    assert!(inst.last_error().contains("eventHandlingNeeded"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    // nValueReferences = 0 with NULL pointers is a valid no-op.
    // SAFETY: zero lengths.
    let s = unsafe { (b.get_f64)(inst.c, std::ptr::null(), 0, std::ptr::null_mut(), 0) };
    assert_eq!(s, OK);
}

#[test]
fn calls_in_the_wrong_state_name_the_call_and_the_state() {
    let b = binary();
    let mut inst = robot(&b, "order");
    assert_eq!(inst.do_step(0.0, H).0, ERROR);
    let msg = inst.last_error();
    assert!(
        msg.contains("fmi3DoStep") && msg.contains("Instantiated"),
        "{msg}"
    );
    // After an error the instance refuses work until reset.
    assert_eq!(inst.enter_init(0.0, None), ERROR);
    assert!(inst.last_error().contains("state error"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    assert_eq!(inst.enter_init(0.0, None), ERROR);
    assert!(inst.last_error().contains("fmi3EnterInitializationMode"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    assert_eq!(inst.call(b.terminate), OK);
    assert_eq!(inst.do_step(0.0, H).0, ERROR);
    assert!(inst.last_error().contains("Terminated"));
    // Start values are readable before initialization, calculated ones are not.
    assert_eq!(inst.reset(), OK);
    let mut out = [0.0];
    assert_eq!(inst.get_f64(&[f(vr::TRACK_GAUGE)], &mut out), OK);
    assert!(out[0] > 0.0);
    assert_eq!(inst.get_f64(&[f(vr::X)], &mut out), ERROR);
    assert!(inst.last_error().contains("before initialization"));
}

#[test]
fn bad_values_and_references_are_rejected_by_name() {
    let b = binary();
    let mut inst = robot(&b, "values");
    type Case = (Box<dyn Fn(&mut Instance) -> i32>, &'static str);
    let cases: Vec<Case> = vec![
        (
            Box::new(|i| i.set_f64(&[f(vr::U_LEFT)], &[f64::NAN])),
            "u_left",
        ),
        (
            Box::new(|i| i.set_f64(&[f(vr::TRACK_GAUGE)], &[f64::INFINITY])),
            "track_gauge",
        ),
        (
            Box::new(|i| i.set_f64(&[f(vr::TRACK_GAUGE)], &[-1.0])),
            "outside its range",
        ),
        (
            Box::new(|i| i.set_f64(&[1999], &[1.0])),
            "unknown value reference 1999",
        ),
        (
            Box::new(|i| i.set_f64(&[77], &[1.0])),
            "unknown value reference 77",
        ),
        (
            Box::new(|i| i.set_f64(&[f(vr::X)], &[1.0])),
            "x has causality output",
        ),
        (
            Box::new(|i| i.set_f64(&[vr3::TIME], &[1.0])),
            "time, which cannot be set",
        ),
        // The FMI 2.0 Real 19 is Float64 1019; 2000 is an Int32.
        (
            Box::new(|i| i.set_f64(&[2000], &[1.0])),
            "an Int32 variable, not Float64",
        ),
        (
            Box::new(|i| i.set_i32(&[f(vr::X)], &[1])),
            "a Float64 variable, not Int32",
        ),
        (Box::new(|i| i.set_i32(&[2000], &[3])), "integrator"),
    ];
    for (call, needle) in &cases {
        assert_eq!(inst.reset(), OK);
        assert_eq!(call(&mut inst), ERROR, "{needle}");
        let msg = inst.last_error();
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    assert_eq!(inst.set_f64(&[f(vr::TRACK_GAUGE)], &[0.6]), ERROR);
    assert!(inst
        .last_error()
        .contains("track_gauge is a fixed parameter"));
}

#[test]
fn bad_steps_categories_and_tolerances_are_rejected_by_name() {
    let b = binary();
    let mut inst = robot(&b, "steps");
    for (t, h, needle) in [
        (0.0, 0.0, "communicationStepSize"),
        (0.0, -H, "communicationStepSize"),
        (0.5, H, "does not match"),
        (f64::NAN, H, "does not match"),
    ] {
        assert_eq!(inst.reset(), OK);
        inst.initialized();
        let (s, _, last) = inst.do_step(t, h);
        assert_eq!(s, ERROR);
        assert_eq!(last, 0.0, "lastSuccessfulTime stays at the instance's time");
        assert!(inst.last_error().contains(needle), "{needle}");
    }
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.debug_logging(true, &["noSuchCategory"]), ERROR);
    let msg = inst.last_error();
    assert!(
        msg.contains("noSuchCategory") && msg.contains("fmi3SetDebugLogging"),
        "{msg}"
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        inst.debug_logging(true, &["logEvents", "logStatusError"]),
        OK
    );
    // A tolerance that is defined must be a tolerance.
    assert_eq!(inst.reset(), OK);
    // SAFETY: a live instance.
    let s = unsafe { (b.enter_init)(inst.c, true, f64::NAN, 0.0, false, 0.0) };
    assert_eq!(s, ERROR);
    assert!(inst.last_error().contains("tolerance"));
}

#[test]
fn time_is_value_reference_0_and_follows_the_steps() {
    let b = binary();
    let mut inst = robot(&b, "time");
    inst.initialized();
    let mut t = 0.0;
    for _ in 0..3 {
        inst.step_ok(t, H);
        t += H;
    }
    let mut out = [0.0; 2];
    assert_eq!(inst.get_f64(&[vr3::TIME, f(vr::TRACK_GAUGE)], &mut out), OK);
    assert_eq!(out[0], 3.0 * H);
    let mut int = [0];
    assert_eq!(inst.get_i32(&[vr3::TIME], &mut int), ERROR);
    assert!(inst.last_error().contains("independent variable time"));
}

#[test]
fn fmu_state_get_set_and_serialize_continue_bit_for_bit() {
    let b = binary();
    let mut a = robot(&b, "a");
    a.initialized();
    run(&mut a, 0.0, 100);
    let mut state = std::ptr::null_mut();
    assert_eq!(a.get_state(&mut state), OK);
    let first = run(&mut a, 1.0, 100);
    assert_eq!(a.set_state(state), OK);
    assert_eq!(run(&mut a, 1.0, 100), first);

    let (s, bytes) = a.serialize(state);
    assert_eq!(s, OK);
    let mut other = robot(&b, "other");
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(run(&mut other, 1.0, 100), first);

    let mut junk = std::ptr::null_mut();
    assert_eq!(
        other.deserialize(&bytes[..bytes.len() / 2], &mut junk),
        ERROR
    );
    assert!(other.last_error().contains("fmi3DeserializeFMUState"));
    assert_eq!(other.reset(), OK);
    assert_eq!(other.deserialize(b"not a state", &mut junk), ERROR);
    assert_eq!(a.free_state(&mut state), OK);
    assert!(state.is_null());
    assert_eq!(other.reset(), OK);
    assert_eq!(other.free_state(&mut restored), OK);
}

#[test]
fn an_fmi2_state_is_refused_by_an_fmi3_instance() {
    let b = binary();
    let b2 = robot_binary();
    let mut two = common::robot(&b2, "two");
    assert_eq!(two.setup_experiment(0.0, None), OK2);
    let mut s2 = std::ptr::null_mut();
    // SAFETY: `s2` is NULL, for the FMU to fill with a new state.
    assert_eq!(unsafe { two.get_fmu_state(&mut s2) }, OK2);
    // SAFETY: `s2` is a live state of this FMI 2.0 instance.
    let (s, bytes) = unsafe { two.serialize_fmu_state(s2) };
    assert_eq!(s, OK2);
    let mut three = robot(&b, "three");
    let mut restored = std::ptr::null_mut();
    assert_eq!(three.deserialize(&bytes, &mut restored), ERROR);
    assert!(three.last_error().contains("belongs to"));
    assert_eq!(three.reset(), OK);
    assert_eq!(three.set_state(s2), ERROR);
    assert!(three.last_error().contains("FMI 3.0"));
    // SAFETY: `s2` is live (the FMI 3.0 instance refused it untouched) and freed once here.
    assert_eq!(unsafe { two.free_fmu_state(&mut s2) }, OK2);
}

#[test]
fn reset_returns_to_start_values() {
    let b = binary();
    let mut fresh = robot(&b, "fresh");
    fresh.initialized();
    let reference = run(&mut fresh, 0.0, 50);
    let mut reused = robot(&b, "reused");
    assert_eq!(
        reused.set_f64(&[f(vr::TRACK_GAUGE), f(vr::X0)], &[1.0, 5.0]),
        OK
    );
    reused.initialized();
    run(&mut reused, 0.0, 50);
    assert_eq!(reused.reset(), OK);
    reused.initialized();
    assert_eq!(run(&mut reused, 0.0, 50), reference);
}

#[test]
fn fmi3_steps_bit_identically_to_fmi2_in_the_same_binary() {
    let b = binary();
    let mut three = robot(&b, "three");
    three.initialized();
    let via3 = run(&mut three, 0.0, 500);
    let b2 = robot_binary();
    let mut two = common::robot(&b2, "two");
    assert_eq!(two.setup_experiment(0.0, Some(10.0)), OK2);
    assert_eq!(two.enter_initialization_mode(), OK2);
    assert_eq!(two.exit_initialization_mode(), OK2);
    let mut via2 = Vec::new();
    for k in 0..500 {
        let t = k as f64 * H;
        let u = [0.3 + 0.2 * (t * 0.7).sin(), 0.5];
        assert_eq!(two.set_real(&[vr::U_LEFT, vr::U_RIGHT], &u), OK2);
        assert_eq!(two.do_step(t, H), OK2);
        let mut pose = [0.0; 3];
        assert_eq!(two.get_real(&[vr::X, vr::Y, vr::THETA], &mut pose), OK2);
        via2.push(pose);
    }
    let bits =
        |v: &Vec<[f64; 3]>| -> Vec<[u64; 3]> { v.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(bits(&via3), bits(&via2));
}

#[test]
fn unsupported_capabilities_answer_error_with_the_reason() {
    let b = binary();
    let mut inst = robot(&b, "caps");
    inst.initialized();
    assert_eq!(inst.call(b.enter_event_mode), ERROR);
    assert!(inst.last_error().contains("hasEventMode"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    let vrs = [f(vr::X)];
    let mut out = [0.0f32];
    // SAFETY: arrays of length 1.
    let s = unsafe { (b.get_f32)(inst.c, vrs.as_ptr(), 1, out.as_mut_ptr(), 1) };
    assert_eq!(s, ERROR);
    assert!(inst.last_error().contains("no Float32 variable"));
    assert_eq!(inst.reset(), OK);
    inst.initialized();
    let mut strings = [std::ptr::null(); 1];
    // SAFETY: arrays of length 1.
    let s = unsafe { (b.get_str)(inst.c, [4000].as_ptr(), 1, strings.as_mut_ptr(), 1) };
    assert_eq!(s, ERROR);
    assert!(inst.last_error().contains("unknown value reference 4000"));
}

#[test]
fn every_shipped_fmu_instantiates_steps_and_refuses_misuse() {
    use fmi2_export::{Causality, Kind};
    for fmu in every_fmu() {
        let id = fmu.identifier;
        let b = Binary::load(&library(&fmu.library_file));
        let token = fmu.token3.clone();
        let resources = tunnel_cosim::workspace_root()
            .join("fmu-model/models/resources")
            .join(id);
        let options = Options {
            resources: resources
                .is_dir()
                .then(|| format!("{}/", resources.display())),
            ..Options::default()
        };
        let mut inst =
            Instance::new(&b, id, &token, &options).unwrap_or_else(|e| panic!("{id}: {e:?}"));
        let output = fmu
            .variables
            .iter()
            .find(|v| v.kind == Kind::Real && v.causality == Causality::Output)
            .expect("a Real output");
        assert_eq!(inst.set_f64(&[f(output.vr)], &[1.0]), ERROR, "{id}");
        assert!(inst.last_error().contains("has causality output"), "{id}");
        assert_eq!(inst.reset(), OK);
        inst.initialized();
        for k in 0..10 {
            inst.step_ok(k as f64 * H, H);
        }
        let mut out = [f64::NAN];
        assert_eq!(inst.get_f64(&[f(output.vr)], &mut out), OK);
        assert!(out[0].is_finite(), "{id}: {} = {}", output.name, out[0]);
        assert_eq!(inst.call(b.terminate), OK);
    }
}
