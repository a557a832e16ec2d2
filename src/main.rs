//! `tunnel-cosim`: a thin CLI over the library: the SSP master (`simulate`, `info`,
//! `validate`) and the paper's closed loop on the workspace's own binaries (`keypoints`,
//! `closed-loop`).
//!
//! Exit codes: 0 success; 1 `validate` found problems; 2 command-line usage; 3 an input
//! (FMU, SSP, SSD, parameter, connection, a value an FMU refuses while it is set up) is
//! broken; 4 the simulation failed (an FMU returned an error while stepping, or fatal);
//! 5 reading or writing a file failed; 6 the run was stopped (`--timeout`, SIGINT,
//! SIGTERM, SIGHUP) before its end. One classification: `cosim_master::ErrorClass`.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use tunnel_cosim::fmu;
use tunnel_cosim::master::{self, Algorithm};
use tunnel_cosim::paper_system::{self, Binaries, Sample, Scenario};
use tunnel_cosim::ssp::SystemSpec;
use tunnel_cosim::terminal::escape_controls;

/// `println!` that returns the write error instead of panicking on it, so `info | head`
/// ends quietly when the reader goes away (see [`main`]).
macro_rules! outln {
    ($($arg:tt)*) => { writeln!(std::io::stdout(), $($arg)*)? };
}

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

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    Jacobi,
    GaussSeidel,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate an SSP system (.ssp, or .ssd beside its FMUs) or a single FMU; writes CSV.
    Simulate {
        /// The .ssp, .ssd or .fmu to simulate.
        system: PathBuf,
        /// Stop time [s]; default: the system's DefaultExperiment.
        #[arg(long, allow_negative_numbers = true)]
        stop_time: Option<f64>,
        /// Start time [s]; default: the system's DefaultExperiment, else 0.
        #[arg(long, allow_negative_numbers = true)]
        start_time: Option<f64>,
        /// Communication step [s]; default: the system's master annotation, else the FMUs' smallest DefaultExperiment stepSize.
        #[arg(long, allow_negative_numbers = true)]
        step: Option<f64>,
        /// Co-simulation algorithm; default: the system's master annotation, else Jacobi.
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Set a parameter or start value: component.variable=value (repeatable; wins over the system's bindings).
        #[arg(long = "param", value_name = "COMPONENT.VARIABLE=VALUE")]
        params: Vec<String>,
        /// Result file; default: <system name>_out.csv in the current folder.
        #[arg(long)]
        output: Option<PathBuf>,
        /// Record every this many seconds (a multiple of the step); default: every step.
        #[arg(long, allow_negative_numbers = true)]
        output_interval: Option<f64>,
        /// Record only these columns (component.variable, comma-separated); default: every output.
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// Start every connection at 0 instead of the initial outputs, as fmpy's simulate_ssp does (Jacobi only).
        #[arg(long)]
        fmpy_compatible: bool,
        /// Switch on the FMUs' debug logging and print every message.
        #[arg(long)]
        log: bool,
        /// Stop the run (exit 6, no result) after this many seconds of wall-clock time, checked between steps.
        #[arg(long, value_name = "SECONDS")]
        timeout: Option<f64>,
        /// Refuse a run of more communication steps than this (a stop time of 1e300 s is a broken input).
        #[arg(long, default_value_t = master::MAX_STEPS)]
        max_steps: u64,
        /// Run each FMU instance in a child process: a crash, exit or hang of an FMU's code ends the run with exit 4 instead of taking the master down.
        #[arg(long)]
        isolate: bool,
        /// With --isolate: kill an FMU's process when one call takes longer than this (the run ends with exit 4).
        #[arg(long, value_name = "SECONDS", requires = "isolate")]
        call_timeout: Option<f64>,
        /// Refuse a run whose archives (the .ssp and its FMUs) unpack to more than this many MiB in all.
        #[arg(long, default_value_t = master::MAX_UNPACKED_BYTES >> 20)]
        max_unpacked_mib: u64,
    },
    /// Run the paper's experiments E1-E5 through the master on the shipped scenarios; writes CSVs, plots and REPORT.md.
    Experiments {
        /// Where the CSVs, plots and REPORT.md go.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Folder with straight.ssp, curve.ssp and keypoints.ssp (tools/fmu-pack writes them).
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
        /// Worker threads for the independent runs; 0 uses every core.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Communication step [s].
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        /// Terrain and sensor seed of every run (E2, E3 and E6 derive theirs from it).
        #[arg(long, default_value_t = 1)]
        seed: i32,
        /// Sampled plants of E6, the robustness Monte Carlo.
        #[arg(long, default_value_t = tunnel_cosim::experiments::e6::E6_PLANTS)]
        plants: usize,
    },
    /// Serve one isolated FMU instance over stdin/stdout (started by `simulate --isolate`).
    #[command(hide = true)]
    FmuHost {
        /// Only load the library and resolve its functions.
        #[arg(long)]
        check: bool,
        library: PathBuf,
    },
    /// Show an FMU's model information, capabilities and variables (like `fmpy dump`).
    Info { fmu: PathBuf },
    /// Check an FMU (model description and binary) or a system (.ssp/.ssd: every FMU, then a dry initialization); exit code 1 when it has problems.
    Validate {
        /// The .fmu, .ssp or .ssd to check.
        fmu: PathBuf,
    },
    /// The shipped keypoints scenario through the master, FNN-PID and fixed PID: key-position misses and tracking figures.
    Keypoints,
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

const CSV_HEADER: &str =
    "t,x,y,theta,v,u_left,u_right,heading_error,cross_track_error,kp,ki,kd,progress,finished";

fn csv_line(s: &Sample) -> String {
    // `{:e}` prints the shortest representation that round-trips: bit-exact comparisons.
    format!(
        "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}",
        s.t,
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
        s.finished as u8
    )
}

/// The main job's figures: the shipped keypoints scenario through the SSP master, with
/// FNN-PID and with the fixed-gain PID.
fn keypoints() -> Result<()> {
    use tunnel_cosim::experiments::{run_one, RunSpec};
    let scenario = PathBuf::from("scenarios/keypoints.ssp");
    if !scenario.is_file() {
        bail!("{} is missing: build the FMUs and scenarios first with `cargo run --release -p fmu-pack` (tools/run does)", scenario.display());
    }
    let text = std::fs::read_to_string(
        tunnel_cosim::workspace_root()
            .join("fmu-model/models/resources/FnnPidController/keypoints.csv"),
    )?;
    let keys = robot_models::guidance::Route::parse_csv(&text)
        .map_err(anyhow::Error::msg)?
        .points;
    for fnn_enabled in [true, false] {
        let spec = RunSpec {
            label: "keypoints".into(),
            scenario: scenario.clone(),
            params: vec![format!("controller.fnn_enabled={fnn_enabled}")],
            stop_time: 900.0,
            step: 0.01,
        };
        let trace = run_one(&spec)?;
        let end = trace.end();
        outln!(
            "\n{} through the master, complex scene, continuous interference, {}: {} after {:.1} s",
            scenario.display(),
            if fnn_enabled { "FNN-PID" } else { "fixed PID" },
            if trace.finished() {
                "finished"
            } else {
                "NOT finished"
            },
            trace.time[end]
        );
        outln!(
            "{:>3} {:>16} {:>22} {:>10}",
            "#",
            "key position [m]",
            "closest approach [m]",
            "miss [cm]"
        );
        let (x, y) = (trace.column("robot.x"), trace.column("robot.y"));
        for (k, &key) in keys.iter().enumerate() {
            let d = tunnel_cosim::metrics::key_position_deviation(&trace.time, x, y, key)
                .context("no samples")?;
            outln!(
                "{:>3} {:>16} {:>22} {:>10.3}",
                k + 1,
                format!("({:.1}, {:.1})", key.0, key.1),
                format!("({:.4}, {:.4})", d.closest.0, d.closest.1),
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
    }
    Ok(())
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
    match cli.command.unwrap_or(Command::Keypoints) {
        Command::Simulate {
            system,
            stop_time,
            start_time,
            step,
            algorithm,
            params,
            output,
            output_interval,
            columns,
            fmpy_compatible,
            log,
            timeout,
            max_steps,
            isolate,
            call_timeout,
            max_unpacked_mib,
        } => {
            let seconds = |flag: &str, value: Option<f64>| {
                value
                    .map(|s| {
                        std::time::Duration::try_from_secs_f64(s).map_err(|_| {
                            anyhow::anyhow!("{flag} {s}: expected a number of seconds >= 0")
                        })
                    })
                    .transpose()
            };
            let timeout = seconds("--timeout", timeout)?;
            let isolation = if isolate {
                Some(tunnel_cosim::fmi2::isolated::Isolation::new(seconds(
                    "--call-timeout",
                    call_timeout,
                )?)?)
            } else {
                None
            };
            // SIGINT, SIGTERM and SIGHUP stop the run at the next step, so the partial
            // result and the unpacked FMUs are removed as after any failed run.
            let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = cancel.clone();
            if let Err(e) =
                ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst))
            {
                eprintln!("warning: no signal handler ({e}): an interrupted run leaves its temporary files behind");
            }
            let mut spec = SystemSpec::load(&system)?;
            for p in &params {
                spec.override_parameter(p)?;
            }
            let options = master::Options {
                start_time,
                stop_time,
                step_size: step,
                algorithm: algorithm.map(|a| match a {
                    AlgorithmArg::Jacobi => Algorithm::Jacobi,
                    AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
                }),
                output_interval,
                columns,
                zero_initial_connectors: fmpy_compatible,
                logging_on: log,
                max_steps: Some(max_steps),
                max_unpacked_bytes: Some(max_unpacked_mib.saturating_mul(1 << 20)),
                isolation,
                timeout,
                cancel: Some(cancel),
                end_after: None,
            };
            // The system's name comes from its file: keep only a plain file name of it.
            let stem: String = spec
                .name
                .chars()
                .map(|c| {
                    if c.is_alphanumeric() || "-_.".contains(c) {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let output = output.unwrap_or_else(|| {
                PathBuf::from(format!("{}_out.csv", stem.trim_start_matches('.')))
            });
            let outcome = master::simulate_to_csv(&spec, &options, &output)?;
            eprintln!(
                "{}: {} steps to t = {} s, {} rows written to {}{}",
                spec.name,
                outcome.steps,
                outcome.end_time,
                outcome.rows,
                output.display(),
                outcome
                    .terminated_by
                    .map(|t| format!(" (ended early by {t})"))
                    .unwrap_or_default()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Experiments {
            results,
            scenarios,
            threads,
            step,
            seed,
            plants,
        } => {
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
            };
            let r = tunnel_cosim::experiments::run(&config)?;
            eprintln!(
                "experiments E1-E6 done in {:.1} s; wrote:",
                started.elapsed().as_secs_f64()
            );
            for f in &r.files {
                eprintln!("  {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::FmuHost { check, library } => Ok(ExitCode::from(
            tunnel_cosim::fmi2::isolated::serve(&library, check) as u8,
        )),
        Command::Info { fmu } => {
            let fmu = fmu::Fmu::open(&fmu)?;
            write!(
                std::io::stdout(),
                "{}",
                escape_controls(&fmu::describe(&fmu), true)
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate { fmu: path } => {
            let is_system = matches!(
                path.extension().and_then(|e| e.to_str()),
                Some("ssp" | "ssd")
            );
            let problems = if is_system {
                master::check_system(&SystemSpec::load(&path)?)
            } else {
                fmu::validate(&fmu::Fmu::open(&path)?)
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
        Command::Keypoints => keypoints().map(|_| ExitCode::SUCCESS),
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
            let mut text = String::from(CSV_HEADER);
            text.push('\n');
            for s in &samples {
                text.push_str(&csv_line(s));
                text.push('\n');
            }
            match output {
                Some(path) => {
                    let partial = path.with_extension("csv.partial");
                    std::fs::write(&partial, text)?;
                    std::fs::rename(&partial, &path)?;
                }
                None => std::io::stdout().write_all(text.as_bytes())?,
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
