//! `tunnel-cosim route`: your own tunnel. A route file (`x,y[,key]` per waypoint, key
//! positions marked with 1) driven by the FNN-PID (or the fixed PID) on a system, the
//! shipped keypoints one by default, from any folder: the robot starts on the route's
//! first point facing along its first segment unless the command line says otherwise,
//! and the table shows how close it came to each key position.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use robot_models::guidance::Route;
use tunnel_cosim::experiments::{run_one_recording, RunSpec, Trace};

#[derive(Args)]
pub struct RouteArgs {
    /// The route: a CSV file, a line `x,y[,key]` per waypoint in metres (key 1 marks a key
    /// position, an inspection stop); without key marks every waypoint is one.
    route: PathBuf,
    /// The system to drive it in (its controller gets `route_file`, its robot the start
    /// pose); default: the shipped scenarios/keypoints.ssp.
    #[arg(long)]
    system: Option<PathBuf>,
    /// The fixed-gain PID (fnn_enabled = false) instead of the FNN-PID.
    #[arg(long)]
    fixed_pid: bool,
    /// component.variable=value over the system's bindings and the route's start pose
    /// (repeatable), e.g. robot.x0=1.5 to start elsewhere.
    #[arg(long = "param", value_name = "COMPONENT.VARIABLE=VALUE")]
    params: Vec<String>,
    /// Seconds to run at most (the run ends earlier when the route is finished).
    #[arg(long, default_value_t = 900.0)]
    stop_time: f64,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.01)]
    step: f64,
}

fn default_system() -> Result<PathBuf> {
    Ok(crate::keypoints::shipped_scenarios()?.join("keypoints.ssp"))
}

/// The parameters of the run: the route file, the start pose from its first segment and,
/// when the file marks key positions, the controller's own corner threshold (the shipped
/// keypoints system stops at every waypoint; marked keys say where to stop instead).
fn route_parameters(file: &Path, route: &Route, args: &RouteArgs) -> Result<Vec<String>> {
    let given = |name: &str| {
        args.params
            .iter()
            .any(|p| p.starts_with(&format!("{name}=")))
    };
    let mut params = vec![format!("controller.route_file={}", file.display())];
    let (x0, y0) = route.points[0];
    for (name, value) in [
        ("robot.x0", x0),
        ("robot.y0", y0),
        ("robot.theta0", route.heading(0)),
    ] {
        if !given(name) {
            params.push(format!("{name}={value:?}"));
        }
    }
    if route.key.iter().any(|&k| k) && !given("controller.corner_threshold") {
        let threshold = tunnel_cosim::paper_system::controller_default("corner_threshold")?;
        params.push(format!("controller.corner_threshold={threshold:?}"));
    }
    params.push(format!("controller.fnn_enabled={}", !args.fixed_pid));
    params.extend(args.params.iter().cloned());
    Ok(params)
}

pub fn run(args: &RouteArgs) -> Result<()> {
    let file = std::fs::canonicalize(&args.route)
        .with_context(|| format!("route file {}", args.route.display()))?;
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("reading route file {}", file.display()))?;
    let route = Route::parse_csv(&text)
        .map_err(|e| anyhow::anyhow!("route file {}: {e}", args.route.display()))?;
    let system = match &args.system {
        Some(s) => s.clone(),
        None => default_system()?,
    };
    if !system.exists() {
        // Before "the same run" line, which would suggest a run that cannot start.
        return Err(cosim_master::Error::Missing(system).into());
    }
    let params = route_parameters(&file, &route, args)?;
    outln!(
        "the same run: tunnel-cosim simulate {} --stop-time {} --step {} {}",
        system.display(),
        args.stop_time,
        args.step,
        params
            .iter()
            .map(|p| format!("--param '{p}'"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let spec = RunSpec {
        label: "route".into(),
        scenario: system.clone(),
        params,
        stop_time: args.stop_time,
        step: args.step,
        events: None,
    };
    let trace = run_one_recording(&spec, &DRIVE)?;
    let controller = if args.fixed_pid {
        "fixed PID"
    } else {
        "FNN-PID"
    };
    let title = format!(
        "{} on {}, {controller}",
        args.route.display(),
        system.display()
    );
    print_key_positions(&title, &trace, &route.key_positions())
}

/// Within this distance of a key position [m] the robot is "at" it (homing, turning).
const NEAR: f64 = 0.25;
/// A drive command at least this large (of full speed) is saturated.
const SATURATED: f64 = 0.999;
/// Time near one key past this [s] is named as why the run took long.
const LONG_AT_A_KEY: f64 = 60.0;
/// The columns [`print_key_positions`] needs beside the runner's: a run for it is
/// recorded with `run_one_recording(spec, &DRIVE)`.
pub const DRIVE: [&str; 2] = ["controller.u_left", "controller.u_right"];

/// Per key: seconds within [`NEAR`] of it and, of those, with a saturated drive.
fn time_near(trace: &Trace, key: (f64, f64)) -> (f64, f64) {
    let (x, y) = (trace.column("robot.x"), trace.column("robot.y"));
    let (l, r) = (trace.column(DRIVE[0]), trace.column(DRIVE[1]));
    let (mut near, mut saturated) = (0.0, 0.0);
    for k in 0..trace.end() {
        if (x[k] - key.0).hypot(y[k] - key.1) < NEAR {
            let dt = trace.time[k + 1] - trace.time[k];
            near += dt;
            if l[k].abs().max(r[k].abs()) >= SATURATED {
                saturated += dt;
            }
        }
    }
    (near, saturated)
}

/// The miss at each key position, when the robot came closest, how long it stayed near
/// and how much of that with a saturated drive, the cross-track figures of one run, and
/// why it took long when one key held the robot over a minute (`keypoints` and `route`;
/// the trace recorded with [`DRIVE`]).
pub fn print_key_positions(title: &str, trace: &Trace, keys: &[(f64, f64)]) -> Result<()> {
    let end = trace.end();
    let state = if trace.finished() {
        "finished"
    } else {
        "NOT finished"
    };
    outln!("\n{title}: {state} after {:.1} s", trace.time[end]);
    outln!(
        "{:>3} {:>16} {:>22} {:>8} {:>9} {:>14} {:>10}",
        "#",
        "key position [m]",
        "closest approach [m]",
        "at [s]",
        "near [s]",
        "saturated [s]",
        "miss [cm]"
    );
    let (x, y) = (trace.column("robot.x"), trace.column("robot.y"));
    let mut longest = (0, 0.0, 0.0);
    for (k, &key) in keys.iter().enumerate() {
        let d = tunnel_cosim::metrics::key_position_deviation(&trace.time, x, y, key)
            .context("no samples")?;
        let (near, saturated) = time_near(trace, key);
        if near > longest.1 {
            longest = (k + 1, near, saturated);
        }
        outln!(
            "{:>3} {:>16} {:>22} {:>8.1} {:>9.1} {:>14.1} {:>10.3}",
            k + 1,
            format!("({:.1}, {:.1})", key.0, key.1),
            format!("({:.4}, {:.4})", d.closest.0, d.closest.1),
            d.time,
            near,
            saturated,
            100.0 * d.distance
        );
    }
    let ct = trace.column("controller.cross_track_error");
    let (max_ct, rms_ct) =
        tunnel_cosim::metrics::peak_and_rms(trace.driving_after(0.0).iter().map(|&k| ct[k]));
    outln!(
        "while driving (v > 0.2 m/s): cross-track error RMS {:.2} cm, max {:.2} cm",
        100.0 * rms_ct,
        100.0 * max_ct
    );
    let (key, near, saturated) = longest;
    if near > LONG_AT_A_KEY {
        outln!(
            "why it took {:.0} s: {near:.0} s within {:.0} cm of key {key} (homing on it, turning in place), {saturated:.0} s of them with a saturated drive (|u| >= {SATURATED})",
            trace.time[end],
            100.0 * NEAR
        );
    }
    Ok(())
}
