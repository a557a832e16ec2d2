//! `tunnel-cosim`: a thin CLI over the library: the SSP master (`simulate`, `info`,
//! `validate`) and the paper's closed loop on the workspace's own binaries (`keypoints`,
//! `closed-loop`).
//!
//! Exit codes: 0 success; 1 `validate` found problems; 2 command-line usage; 3 an input
//! (FMU, SSP, SSD, parameter, connection, a value an FMU refuses while it is set up) is
//! broken; 4 the simulation failed (an FMU returned an error while stepping, or fatal);
//! 5 reading or writing a file failed; 6 the run was stopped (`--timeout`, SIGINT,
//! SIGTERM, SIGHUP) before its end. One classification: `cosim_master::ErrorClass`.

/// `println!` that returns the write error instead of panicking on it, so `info | head`
/// ends quietly when the reader goes away (see [`main`]).
macro_rules! outln {
    ($($arg:tt)*) => { writeln!(std::io::stdout(), $($arg)*)? };
}

mod keypoints;
mod progress;
mod results_view;
mod route;
mod simulate;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use tunnel_cosim::fmu;
use tunnel_cosim::master;
use tunnel_cosim::paper_system::{self, Binaries, Sample, Scenario};
use tunnel_cosim::ssp::SystemSpec;
use tunnel_cosim::terminal::escape_controls;

#[derive(Parser)]
#[command(
    version,
    about = "Co-simulation of the FNN-PID tunnel inspection robot through FMI 2.0",
    after_help = "Exit codes: 0 success, 1 validate found problems, 2 usage, 3 a broken input (FMU, SSP, parameter, connection, a value an FMU refuses while it is set up), 4 the simulation failed (an FMU error while stepping, a fatal error or crash), 5 a file could not be read or written, 6 the run was stopped (--timeout, SIGINT/SIGTERM)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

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

#[derive(Subcommand)]
enum Command {
    /// Simulate an SSP system (.ssp, or .ssd beside its FMUs) or a single FMU; writes CSV.
    Simulate(Box<simulate::SimulateArgs>),
    /// Run the paper's experiments E1-E5, our E6 (robustness over sampled plants) and E7 (the plant changed during the run) through the master on the shipped scenarios; writes CSVs, plots and REPORT.md.
    Experiments {
        /// Where the CSVs, plots and REPORT.md go.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Folder with straight.ssp, curve.ssp and keypoints.ssp (tools/fmu-pack writes them); default the shipped scenarios/, found from any folder.
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Worker threads for the independent runs; 0 uses every core.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Communication step [s].
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        /// Terrain and sensor seed of every run (E2, E3, E6 and E7 derive theirs from it).
        #[arg(long, default_value_t = 1)]
        seed: i32,
        /// Sampled plants of E6, the robustness Monte Carlo.
        #[arg(long, default_value_t = tunnel_cosim::experiments::e6::E6_PLANTS)]
        plants: usize,
        /// Seeds per route and change of E7, the plant changed during the run.
        #[arg(long, default_value_t = tunnel_cosim::experiments::e7::E7_SEEDS)]
        e7_seeds: usize,
        /// Run the whole study a second time with COMPONENT.VARIABLE=VALUE set in every run (repeatable: one variant with each), into <results>/variant_<...>/; REPORT.md then compares the two (tools/run: sensors.latency=0, the sensors' direct feedthrough).
        #[arg(long = "variant", value_name = "COMPONENT.VARIABLE=VALUE")]
        variant: Vec<String>,
    },
    /// One screen about a result CSV: rows, time span, and each column's final value, minimum and maximum.
    Summary {
        /// The result file (simulate's CSV, or any CSV with a header row).
        result: PathBuf,
        /// Only these columns (comma-separated).
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
    },
    /// Plot columns of a result CSV over time (or over --x) as PNG or SVG.
    Plot {
        /// The result file (simulate's CSV, or any CSV with a header row).
        result: PathBuf,
        /// The columns to plot (comma-separated); needed when the file has more than six.
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// The column on the horizontal axis; default the first (time), e.g. --x robot.x --columns robot.y for the path.
        #[arg(long)]
        x: Option<String>,
        /// The picture: .png or .svg; default <result>.png beside the result.
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Serve one isolated FMU instance over stdin/stdout (started by `simulate --isolate`).
    #[command(hide = true)]
    FmuHost {
        /// Only load the library and resolve its functions.
        #[arg(long)]
        check: bool,
        library: PathBuf,
    },
    /// Show an FMU's model information, capabilities and variables (like `fmpy dump`), or a system's (.ssp/.ssd) components, connectors, connections and parameter bindings.
    Info {
        /// The .fmu, .ssp or .ssd.
        fmu: PathBuf,
        /// Folders where an .ssd's FMUs are looked for by file name (as simulate --fmu).
        #[arg(long = "fmu", value_name = "DIR")]
        fmu_folders: Vec<PathBuf>,
    },
    /// Check an FMU (model description and binary) or a system (.ssp/.ssd: every FMU, then a dry initialization); exit code 1 when it has problems.
    Validate {
        /// The .fmu, .ssp or .ssd to check.
        fmu: PathBuf,
        /// Folders where an .ssd's FMUs are looked for by file name (as simulate --fmu).
        #[arg(long = "fmu", value_name = "DIR")]
        fmu_folders: Vec<PathBuf>,
        /// Load each FMU binary (and, for a system, run the dry initialization) in a child
        /// process, as simulate --isolate: a binary that crashes when loaded is a problem
        /// reported, not a crash of validate.
        #[arg(long)]
        isolate: bool,
    },
    /// Pack an .ssd and the FMUs and .ssv files it names into an .ssp (each at the path its source attribute gives).
    Pack {
        /// The .ssd.
        system: PathBuf,
        /// Folders where its FMUs are looked for by file name when they are not where their source attribute says (nor beside the .ssd); repeatable.
        #[arg(long = "fmu", value_name = "DIR")]
        fmu_folders: Vec<PathBuf>,
        /// The .ssp to write.
        #[arg(long, short)]
        output: PathBuf,
    },
    /// The keypoints scenario through the master, FNN-PID and fixed PID: each key position's miss, when the robot got there, how long it stayed near it and with a saturated drive (why a run took long), and tracking figures. Works from any folder.
    Keypoints {
        /// The system to run (its controller on the keypoints route); default the shipped scenarios/keypoints.ssp, found from any folder.
        #[arg(long)]
        system: Option<PathBuf>,
    },
    /// Your own tunnel: a route file (x,y[,key] per waypoint) driven from its first point on the keypoints system (or --system); prints the miss at each key position.
    Route(route::RouteArgs),
    /// One closed-loop run, written as CSV (full precision) to --output or stdout.
    ClosedLoop {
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
    },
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

/// Whether `path` names a system file (.ssp, .ssd) rather than an FMU.
fn is_system(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

fn main() -> ExitCode {
    let code = match run(Cli::parse()) {
        Ok(code) => code,
        // The reader of our output went away (`info big.fmu | head`): nothing to say.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}", escape_controls(&format!("{e:#}"), true));
            ExitCode::from(tunnel_cosim::error::classify(&e).exit_code())
        }
    };
    tunnel_cosim::fmi2::instance::remove_folders_of_fatal_fmus();
    code
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command.unwrap_or(Command::Keypoints { system: None }) {
        Command::Simulate(args) => simulate::simulate(*args),
        Command::Experiments {
            results,
            scenarios,
            threads,
            step,
            seed,
            plants,
            e7_seeds,
            variant,
        } => {
            let scenarios = match scenarios {
                Some(s) => s,
                None => keypoints::shipped_scenarios()?,
            };
            for name in ["straight", "curve", "keypoints"] {
                let p = scenarios.join(format!("{name}.ssp"));
                if !p.is_file() {
                    bail!("{} is missing: build the FMUs and scenarios first with `cargo run --release -p fmu-pack` (tools/run does)", p.display());
                }
            }
            let started = std::time::Instant::now();
            let config = tunnel_cosim::experiments::Config {
                scenarios,
                results,
                threads,
                step,
                seed,
                e6_plants: plants,
                e7_seeds,
                overrides: Vec::new(),
            };
            let r = if variant.is_empty() {
                tunnel_cosim::experiments::run(&config)?
            } else {
                let (shipped, variant) =
                    tunnel_cosim::experiments::run_with_variant(&config, &variant)?;
                eprintln!("the variant wrote:");
                for f in &variant.files {
                    eprintln!("  {}", f.display());
                }
                shipped
            };
            eprintln!(
                "experiments E1-E7 done in {:.1} s; wrote:",
                started.elapsed().as_secs_f64()
            );
            for f in &r.files {
                eprintln!("  {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Summary { result, columns } => {
            write!(
                std::io::stdout(),
                "{}",
                results_view::summary(&result, columns.as_deref())?
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot {
            result,
            columns,
            x,
            output,
        } => {
            let written = results_view::plot(&result, columns.as_deref(), x.as_deref(), output)?;
            eprintln!("wrote {}", written.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::FmuHost { check, library } => Ok(ExitCode::from(
            tunnel_cosim::fmi2::isolated::serve(&library, check) as u8,
        )),
        Command::Info { fmu, fmu_folders } => {
            let text = if is_system(&fmu) {
                tunnel_cosim::ssp::describe(&SystemSpec::load_with_fmu_folders(&fmu, &fmu_folders)?)
            } else {
                fmu::describe(&fmu::Fmu::open(&fmu)?)
            };
            write!(std::io::stdout(), "{}", escape_controls(&text, true))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Pack {
            system,
            fmu_folders,
            output,
        } => {
            let packed = tunnel_cosim::ssp::pack(&system, &fmu_folders, &output)?;
            eprintln!(
                "wrote {}: SystemStructure.ssd, {}",
                packed.archive.display(),
                packed.entries.join(", ")
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate {
            fmu: path,
            fmu_folders,
            isolate,
        } => {
            let isolation = match isolate {
                true => Some(tunnel_cosim::fmi2::isolated::Isolation::new(None)?),
                false => None,
            };
            let problems = if is_system(&path) {
                let spec = SystemSpec::load_with_fmu_folders(&path, &fmu_folders)?;
                for w in master::portability_warnings(&spec) {
                    outln!("{}: warning: {w}", path.display());
                }
                master::check_system_with(&spec, isolation.as_ref())
            } else {
                fmu::validate_with(&fmu::Fmu::open(&path)?, isolation.as_ref())
            };
            if problems.is_empty() {
                outln!("{}: no problems found", path.display());
                Ok(ExitCode::SUCCESS)
            } else {
                for p in &problems {
                    outln!("{}: {p}", path.display());
                }
                Ok(ExitCode::from(1))
            }
        }
        Command::Keypoints { system } => {
            keypoints::keypoints(system.as_deref()).map(|_| ExitCode::SUCCESS)
        }
        Command::Route(args) => route::run(&args).map(|_| ExitCode::SUCCESS),
        Command::ClosedLoop {
            route,
            interference,
            scene,
            seed,
            stop_time,
            step,
            start,
            fixed_pid,
            set,
            output,
        } => {
            let mut controller_parameters = Vec::new();
            for item in &set {
                let (name, value) = item
                    .split_once('=')
                    .with_context(|| format!("--set {item}: expected name=value"))?;
                let value: f64 = value
                    .parse()
                    .with_context(|| format!("--set {item}: {value:?} is not a number"))?;
                controller_parameters.push((name.to_string(), value));
            }
            let start = match start.as_deref() {
                None => None,
                Some([x, y, theta]) => Some((*x, *y, *theta)),
                Some(_) => bail!("--start takes x,y,theta"),
            };
            let scenario = Scenario {
                route,
                interference: interference as i32 + 1,
                scene: scene as i32 + 1,
                seed,
                stop_time,
                step,
                start,
                fnn_enabled: !fixed_pid,
                controller_parameters,
                ..Scenario::default()
            };
            let samples = paper_system::run(&binaries()?, &scenario)?;
            write_closed_loop(&samples, output.as_deref())?;
            Ok(ExitCode::SUCCESS)
        }
    }
}
