//! `tunnel-cosim`: for now, runs the TrackedRobot FMU binary on a constant-curvature
//! command through the C ABI and prints its pose; the SSP master comes next.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use tunnel_cosim::fmi2::{Binary, Instance, InstantiateOptions};

fn main() -> Result<()> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let library = root.join("target/release/libtracked_robot_fmu.so");
    let binary = Arc::new(Binary::load(&library).context("build the FMUs first: cargo run --release -p fmu-pack")?);
    let xml = std::fs::read_to_string(root.join("modelDescription/TrackedRobot.xml"))?;
    let guid = xml.split("guid=\"").nth(1).and_then(|s| s.split('"').next()).context("no guid in modelDescription")?;
    let mut robot = Instance::instantiate(binary, "robot", guid, &InstantiateOptions::default())?;
    robot.call("fmi2SetupExperiment", |r| r.setup_experiment(0.0, Some(20.0)))?;
    robot.call("fmi2EnterInitializationMode", |r| r.enter_initialization_mode())?;
    robot.call("fmi2ExitInitializationMode", |r| r.exit_initialization_mode())?;
    let (u_left, u_right, h) = (0.3, 0.5, 0.01);
    println!("TrackedRobot, u_left = {u_left}, u_right = {u_right}, h = {h} s");
    println!("{:>6} {:>9} {:>9} {:>9} {:>8}", "t [s]", "x [m]", "y [m]", "theta", "v [m/s]");
    for k in 0..2000 {
        robot.call("fmi2SetReal", |r| r.set_real(&[0, 1], &[u_left, u_right]))?;
        robot.call("fmi2DoStep", |r| r.do_step(k as f64 * h, h))?;
        if (k + 1) % 200 == 0 {
            let mut out = [0.0; 4];
            robot.call("fmi2GetReal", |r| r.get_real(&[9, 10, 11, 14], &mut out))?;
            println!("{:>6.2} {:>9.4} {:>9.4} {:>9.4} {:>8.4}", (k + 1) as f64 * h, out[0], out[1], out[2], out[3]);
        }
    }
    robot.call("fmi2Terminate", |r| r.terminate())?;
    Ok(())
}
