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

mod closed_loop;
mod experiments;
mod inspect;
mod keypoints;
mod progress;
mod results_view;
mod route;
mod simulate;

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};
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

#[derive(Subcommand)]
enum Command {
    /// Simulate an SSP system (.ssp, or .ssd beside its FMUs) or a single FMU; writes CSV.
    Simulate(Box<simulate::SimulateArgs>),
    /// Run the paper's experiments E1-E5, our E6 (robustness over sampled plants) and E7 (the plant changed during the run) through the master on the shipped scenarios; writes CSVs, plots and REPORT.md.
    Experiments(experiments::ExperimentsArgs),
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
    /// Serve one isolated FMU instance over stdin/stdout (started by `simulate --isolate`),
    /// or with --together a whole system's (`simulate --isolate=together`).
    #[command(hide = true)]
    FmuHost {
        /// Only load the library and resolve its functions.
        #[arg(long)]
        check: bool,
        /// The frames go through the shared memory of this inherited descriptor (Linux).
        #[arg(long, value_name = "FD")]
        shared_memory: Option<i32>,
        /// Serve any number of instances, each loading the library its first frame names.
        #[arg(long, conflicts_with = "library", required_unless_present = "library")]
        together: bool,
        library: Option<PathBuf>,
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
    ClosedLoop(closed_loop::ClosedLoopArgs),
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
        Command::Experiments(args) => experiments::run(args).map(|_| ExitCode::SUCCESS),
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
        Command::FmuHost {
            check,
            shared_memory,
            together: _,
            library,
        } => Ok(ExitCode::from(tunnel_cosim::fmi2::isolated::serve(
            library.as_deref(),
            check,
            shared_memory,
        ) as u8)),
        Command::Info { fmu, fmu_folders } => inspect::info(&fmu, &fmu_folders),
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
            fmu,
            fmu_folders,
            isolate,
        } => inspect::validate(&fmu, &fmu_folders, isolate),
        Command::Keypoints { system } => {
            keypoints::keypoints(system.as_deref()).map(|_| ExitCode::SUCCESS)
        }
        Command::Route(args) => route::run(&args).map(|_| ExitCode::SUCCESS),
        Command::ClosedLoop(args) => closed_loop::run(&args).map(|_| ExitCode::SUCCESS),
    }
}
