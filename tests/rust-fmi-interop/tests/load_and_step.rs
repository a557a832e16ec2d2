//! rust-fmi (the `fmi` crate, 0.8) unzips dist/TrackedRobot.fmu, parses our
//! modelDescription.xml with its own schema, instantiates through our C ABI and steps.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiInstance};

#[test]
fn rust_fmi_loads_and_steps_the_tracked_robot() {
    let fmu = concat!(env!("CARGO_MANIFEST_DIR"), "/../../dist/TrackedRobot.fmu");
    assert!(
        std::path::Path::new(fmu).is_file(),
        "{fmu} missing: run `cargo run --release -p fmu-pack` (tools/test does)"
    );
    let import: Fmi2Import = fmi::import::from_path(fmu).expect("rust-fmi imports the FMU");
    let md = import.model_description();
    assert_eq!(md.model_name, "TrackedRobot");
    let vr = |name: &str| md.model_variable_by_name(name).expect(name).value_reference;
    let (u_l, u_r, v, x) = (vr("u_left"), vr("u_right"), vr("v"), vr("x"));
    let mut inst = import
        .instantiate_cs("rust-fmi", false, true)
        .expect("instantiate");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(3.0)).expect("init");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    let h = 0.01;
    for k in 0..300 {
        inst.set_real(&[u_l, u_r], &[0.4, 0.4]).expect("set");
        inst.do_step(k as f64 * h, h, true).expect("step");
    }
    let mut out = [0.0; 2];
    inst.get_real(&[v, x], &mut out).expect("get");
    assert!((out[0] - 0.6).abs() < 1e-9, "v = {}", out[0]);
    assert!(out[1] > 1.7 && out[1] < 1.8, "x = {}", out[1]);
    assert!(inst.last_successful_time().expect("status") > 2.99);
    FmiInstance::terminate(&mut inst).expect("terminate");
}

#[test]
fn rust_fmi_loads_the_sensors_and_without_noise_they_pass_the_truth_through() {
    let fmu = concat!(env!("CARGO_MANIFEST_DIR"), "/../../dist/Sensors.fmu");
    assert!(
        std::path::Path::new(fmu).is_file(),
        "{fmu} missing: run `cargo run --release -p fmu-pack` (tools/test does)"
    );
    let import: Fmi2Import = fmi::import::from_path(fmu).expect("rust-fmi imports the FMU");
    let md = import.model_description();
    assert_eq!(md.model_name, "Sensors");
    let vr = |name: &str| md.model_variable_by_name(name).expect(name).value_reference;
    let inputs = ["x", "y", "theta", "v_left", "v_right"].map(vr);
    let outputs = [
        "x_measured",
        "y_measured",
        "theta_measured",
        "v_left_measured",
        "v_right_measured",
    ]
    .map(vr);
    let exact = ["position_noise", "heading_noise", "speed_noise", "latency"].map(vr);
    let mut inst = import
        .instantiate_cs("rust-fmi", false, true)
        .expect("instantiate");
    inst.set_real(&exact, &[0.0; 4]).expect("parameters");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(1.0)).expect("init");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    let h = 0.01;
    for k in 0..100 {
        let t = k as f64 * h;
        let truth = [0.5 * t, 0.1 * t.sin(), 0.3 - t, 0.4, 0.6 + 0.1 * t];
        inst.set_real(&inputs, &truth).expect("set");
        inst.do_step(t, h, true).expect("step");
        let mut measured = [0.0; 5];
        inst.get_real(&outputs, &mut measured).expect("get");
        assert_eq!(measured, truth, "step {k}");
    }
    FmiInstance::terminate(&mut inst).expect("terminate");
}
