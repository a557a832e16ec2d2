//! `tunnel-cosim closed-loop`: one run of the paper's closed loop on the workspace's own
//! binaries ([`tunnel_cosim::paper_system`]), written as CSV at full precision.

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use tunnel_cosim::master;
use tunnel_cosim::paper_system::{self, Binaries, Sample, Scenario};

#[derive(Clone, Copy, ValueEnum)]
enum Interference {
    None,
    Intermittent,
    Continuous,
}

#[derive(Clone, Copy, ValueEnum)]
enum Scene {
    Single,
    Complex,
}

#[derive(Args)]
pub struct ClosedLoopArgs {
    #[arg(long, default_value = "straight")]
    route: String,
    #[arg(long, value_enum, default_value = "none")]
    interference: Interference,
    #[arg(long, value_enum, default_value = "single")]
    scene: Scene,
    #[arg(long, default_value_t = 1)]
    seed: i32,
    #[arg(long, default_value_t = 60.0)]
    stop_time: f64,
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Start pose x,y,theta [m, m, rad]; default: on the route's first point, facing along it.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    start: Option<Vec<f64>>,
    /// The fixed-gain PID baseline (fnn_enabled = false).
    #[arg(long)]
    fixed_pid: bool,
    /// A Real parameter of the controller, name=value (repeatable), e.g. --set learning_rate=0.1.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    #[arg(long)]
    output: Option<std::path::PathBuf>,
}

/// The run `args` describe, into `--output` or stdout.
pub fn run(args: &ClosedLoopArgs) -> Result<()> {
    let mut controller_parameters = Vec::new();
    for item in &args.set {
        let (name, value) = item
            .split_once('=')
            .with_context(|| format!("--set {item}: expected name=value"))?;
        let value: f64 = value
            .parse()
            .with_context(|| format!("--set {item}: {value:?} is not a number"))?;
        controller_parameters.push((name.to_string(), value));
    }
    let start = match args.start.as_deref() {
        None => None,
        Some([x, y, theta]) => Some((*x, *y, *theta)),
        Some(_) => bail!("--start takes x,y,theta"),
    };
    let scenario = Scenario {
        route: args.route.clone(),
        interference: args.interference as i32 + 1,
        scene: args.scene as i32 + 1,
        seed: args.seed,
        stop_time: args.stop_time,
        step: args.step,
        start,
        fnn_enabled: !args.fixed_pid,
        controller_parameters,
        ..Scenario::default()
    };
    let samples = paper_system::run(&binaries()?, &scenario)?;
    write_closed_loop(&samples, args.output.as_deref())?;
    Ok(())
}

fn binaries() -> Result<Binaries> {
    let root = tunnel_cosim::workspace_root();
    Binaries::from_target(&root.join("target/release"), &root)
        .context("build the FMUs first: cargo run --release -p fmu-pack")
}

/// The columns of `closed-loop`, after `time`.
const CLOSED_LOOP_COLUMNS: [&str; 13] = [
    "x",
    "y",
    "theta",
    "v",
    "u_left",
    "u_right",
    "heading_error",
    "cross_track_error",
    "kp",
    "ki",
    "kd",
    "progress",
    "finished",
];

/// `closed-loop`'s samples as CSV through the master's writer: `time` first and the
/// numbers as `simulate` writes them (shortest round trip), into `output` or stdout.
fn write_closed_loop(samples: &[Sample], output: Option<&std::path::Path>) -> Result<()> {
    let columns: Vec<String> = CLOSED_LOOP_COLUMNS.iter().map(|c| c.to_string()).collect();
    let target = output.unwrap_or(std::path::Path::new(master::STDOUT));
    let mut csv = master::CsvResults::create(target, &columns)?;
    for s in samples {
        let row = [
            s.x,
            s.y,
            s.theta,
            s.v,
            s.u_left,
            s.u_right,
            s.heading_error,
            s.cross_track_error,
            s.kp,
            s.ki,
            s.kd,
            s.progress,
            f64::from(u8::from(s.finished)),
        ];
        csv.row(s.t, &row)?;
    }
    csv.finish()?;
    Ok(())
}
