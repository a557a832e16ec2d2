//! `tunnel-cosim simulate`: a system (.ssp, .ssd, .fmu) into CSV, with a progress bar on
//! a terminal and the rows of a stopped run kept under a name no complete run has.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Result;
use clap::{Args, ValueEnum};
use tunnel_cosim::master::{self, Algorithm};
use tunnel_cosim::ssp::SystemSpec;

use crate::progress::RunProgress;

#[derive(Clone, Copy, ValueEnum)]
pub enum AlgorithmArg {
    Jacobi,
    GaussSeidel,
}

/// How `--isolate` runs the FMUs.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IsolateArg {
    /// One host process per instance.
    Each,
    /// One host process for the system's instances.
    Together,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// The .ssp, .ssd or .fmu to simulate.
    pub system: PathBuf,
    /// Stop time [s]; default: the system's DefaultExperiment.
    #[arg(long, allow_negative_numbers = true)]
    pub stop_time: Option<f64>,
    /// Start time [s]; default: the system's DefaultExperiment, else 0.
    #[arg(long, allow_negative_numbers = true)]
    pub start_time: Option<f64>,
    /// Communication step [s]; default: the system's master annotation, else the FMUs' smallest DefaultExperiment stepSize.
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Co-simulation algorithm; default: the system's master annotation, else Jacobi.
    #[arg(long, value_enum)]
    pub algorithm: Option<AlgorithmArg>,
    /// Vary the communication step by an error estimate (Jacobi; the change of every connected value over a step is held below --tolerance); rejected steps are rolled back through the FMUs' states when every FMU can. --step is the first step, rows at --output-interval (default --step).
    #[arg(long)]
    pub step_control: bool,
    /// With --step-control: bound of each connected value's change over a step, relative to 1 + |value|.
    #[arg(
        long,
        value_name = "TOLERANCE",
        default_value_t = master::StepControlSettings::DEFAULT_TOLERANCE,
        requires = "step_control"
    )]
    pub tolerance: f64,
    /// With --step-control: how a step's error is estimated: input-change (every connected value's change over the step; no rollback needed) or step-doubling (the step against two half steps, every Real output; needs FMUs that roll back).
    #[arg(long, value_name = "ESTIMATE", default_value = "input-change", value_parser = parse_estimator, requires = "step_control")]
    pub step_error: master::Estimator,
    /// With --step-control: a row at every accepted step as well as at the output points.
    #[arg(long, requires = "step_control")]
    pub record_steps: bool,
    /// With --step-control: smallest step [s] (default a thousandth of --step); a step this small is accepted whatever its error.
    #[arg(long, value_name = "SECONDS", requires = "step_control")]
    pub min_step: Option<f64>,
    /// With --step-control: largest step [s] (default: no bound but the output points).
    #[arg(long, value_name = "SECONDS", requires = "step_control")]
    pub max_step: Option<f64>,
    /// With --step-control: COMPONENT=SECONDS steps that component only at its own instants start + k*SECONDS, by exactly SECONDS, its inputs held from one instant to the next (a sampled controller); the others land on its instants (repeatable). An FMU with canHandleVariableCommunicationStepSize=false is sampled at --step without it.
    #[arg(long, value_name = "COMPONENT=SECONDS", value_parser = parse_sample_period, requires = "step_control")]
    pub sample_period: Vec<(String, f64)>,
    /// How an algebraic loop (components whose outputs feed through to each other) is solved at each communication point: newton (finite-difference Jacobian), fixed-point (with --loop-relaxation), or refuse (a system with a loop is refused).
    #[arg(long, value_name = "SOLVER", default_value = "newton", value_parser = parse_loop_solver)]
    pub loop_solver: master::LoopSolver,
    /// A loop is solved when |G(u) - u| <= tolerance * (1 + |u|), max norms over its inputs.
    #[arg(long, value_name = "TOLERANCE", default_value_t = master::LoopOptions::default().tolerance)]
    pub loop_tolerance: f64,
    /// Most iterations a loop may take at one communication point; more ends the run (exit 4) naming the loop.
    #[arg(long, value_name = "N", default_value_t = master::LoopOptions::default().max_iterations)]
    pub loop_iterations: usize,
    /// The fixed-point iteration's relaxation ω in (0, 1]: u <- u + ω (G(u) - u).
    #[arg(long, value_name = "OMEGA", default_value_t = master::LoopOptions::default().relaxation)]
    pub loop_relaxation: f64,
    /// Set a parameter or start value: component.variable=value (repeatable; wins over the system's bindings).
    #[arg(long = "param", value_name = "COMPONENT.VARIABLE=VALUE")]
    pub params: Vec<String>,
    /// Timed events during the run (YAML or JSON, libcosim's scenario format with ramps and durations added): override, bias, ramp or reset inputs and tunable parameters of any component at given times. Each applies at the first communication point at or after its time; the result file's `#` header lines list them.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Result file, `-` for standard output; default: <system name>_out.csv in the current folder. A run stopped by --timeout or a signal keeps the rows it computed in <name>.stopped.csv (run.csv -> run.stopped.csv), never under the result's name.
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Record every this many seconds (a multiple of the step); default: every step.
    #[arg(long, allow_negative_numbers = true)]
    pub output_interval: Option<f64>,
    /// Record only these columns (component.variable, comma-separated); default: every output.
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Start every connection at 0 instead of the initial outputs, as fmpy's simulate_ssp does (Jacobi only).
    #[arg(long)]
    pub fmpy_compatible: bool,
    /// Switch on the FMUs' debug logging and print every message.
    #[arg(long)]
    pub log: bool,
    /// Stop the run (exit 6) after this many seconds of wall-clock time, checked between steps; the rows computed are kept in <output stem>.stopped.<ext>.
    #[arg(long, value_name = "SECONDS")]
    pub timeout: Option<f64>,
    /// No progress bar and no summary line (a progress bar shows on a terminal for runs longer than a second).
    #[arg(long, short)]
    pub quiet: bool,
    /// A folder where an .ssd's FMUs are looked for by file name when they are not where its source attribute says (nor beside the .ssd); repeatable.
    #[arg(long = "fmu", value_name = "DIR")]
    pub fmu_folders: Vec<PathBuf>,
    /// Refuse a run of more communication steps than this (a stop time of 1e300 s is a broken input).
    #[arg(long, default_value_t = master::MAX_STEPS)]
    pub max_steps: u64,
    /// Run the FMUs in child processes: a crash, exit or hang of an FMU's code ends the run with exit 4 instead of taking the master down. `each` (the default): one process per FMU instance, apart from each other too; `together`: one process for all of them, apart from the master only, with far fewer process hand-overs a step.
    #[arg(long, value_name = "HOW", num_args = 0..=1, require_equals = true, default_missing_value = "each")]
    pub isolate: Option<IsolateArg>,
    /// With --isolate: kill an FMU's process when one call takes longer than this (the run ends with exit 4).
    #[arg(long, value_name = "SECONDS", requires = "isolate")]
    pub call_timeout: Option<f64>,
    /// Refuse a run whose archives (the .ssp and its FMUs) unpack to more than this many MiB in all.
    #[arg(long, default_value_t = master::MAX_UNPACKED_BYTES >> 20)]
    pub max_unpacked_mib: u64,
}

/// SIGINT, SIGTERM and SIGHUP stop the run at the next step: the rows computed are kept
/// as after --timeout, and the unpacked FMUs are removed.
fn stop_on_signals() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)) {
        eprintln!("warning: no signal handler ({e}): an interrupted run leaves its temporary files behind");
    }
    cancel
}

/// The master's options from the flags: [`master::Settings`], the conversion the Python
/// binding shares, then the scenario file.
fn options(a: &SimulateArgs) -> Result<master::Options> {
    let settings = master::Settings {
        start_time: a.start_time,
        stop_time: a.stop_time,
        step: a.step,
        algorithm: a.algorithm.map(|a| match a {
            AlgorithmArg::Jacobi => Algorithm::Jacobi,
            AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
        }),
        output_interval: a.output_interval,
        columns: a.columns.clone(),
        fmpy_compatible: a.fmpy_compatible,
        log: a.log,
        timeout: a.timeout,
        max_steps: Some(a.max_steps),
        max_unpacked_mib: Some(a.max_unpacked_mib),
        // The host of an isolated FMU is this executable (`tunnel-cosim fmu-host`).
        isolate: a
            .isolate
            .is_some()
            .then(std::env::current_exe)
            .transpose()?,
        isolate_together: a.isolate == Some(IsolateArg::Together),
        call_timeout: a.call_timeout,
        end_after: None,
        step_control: a.step_control.then_some(master::StepControlSettings {
            tolerance: a.tolerance,
            min_step: a.min_step,
            max_step: a.max_step,
            record_steps: a.record_steps,
            estimator: a.step_error,
            sample_periods: a.sample_period.clone(),
        }),
        loops: master::LoopOptions {
            solver: a.loop_solver,
            tolerance: a.loop_tolerance,
            max_iterations: a.loop_iterations,
            relaxation: a.loop_relaxation,
        },
        cancel: Some(stop_on_signals()),
    };
    let mut options = settings
        .options(master::Spelling::Cli)
        .map_err(anyhow::Error::msg)?;
    options.scenario = a
        .scenario
        .as_deref()
        .map(master::Scenario::load)
        .transpose()?
        .map(Arc::new);
    Ok(options)
}

fn parse_estimator(s: &str) -> Result<master::Estimator, String> {
    s.parse()
}

fn parse_sample_period(s: &str) -> Result<(String, f64), String> {
    let (component, seconds) = s
        .split_once('=')
        .ok_or_else(|| format!("{s:?}: expected COMPONENT=SECONDS"))?;
    let seconds = seconds
        .trim()
        .parse()
        .map_err(|_| format!("{s:?}: {seconds:?} is not a number of seconds"))?;
    Ok((component.trim().to_owned(), seconds))
}

fn parse_loop_solver(s: &str) -> Result<master::LoopSolver, String> {
    s.parse()
}

/// `<system name>_out.csv`, the name kept to a plain file name.
fn default_output(spec: &SystemSpec) -> PathBuf {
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
    PathBuf::from(format!("{}_out.csv", stem.trim_start_matches('.')))
}

pub fn simulate(a: SimulateArgs) -> Result<ExitCode> {
    let is_ssd = a
        .system
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd"));
    if !a.fmu_folders.is_empty() && !is_ssd {
        // A usage error, exit 2 like clap's own.
        clap::Error::raw(
            clap::error::ErrorKind::ArgumentConflict,
            format!(
                "--fmu names folders of an .ssd's FMUs; {} is no .ssd\n",
                a.system.display()
            ),
        )
        .exit();
    }
    let options = options(&a)?;
    let mut spec = SystemSpec::load_with_fmu_folders(&a.system, &a.fmu_folders)?;
    for p in &a.params {
        spec.override_parameter(p)?;
    }
    let output = a.output.clone().unwrap_or_else(|| default_output(&spec));
    let mut progress = RunProgress::new(a.quiet);
    let outcome =
        master::simulate_to_csv_reporting(&spec, &options, &output, |p| progress.update(p));
    drop(progress);
    let outcome = outcome?;
    if !a.quiet {
        eprintln!(
            "{}: {} steps{} to t = {} s, {} rows written to {}{}",
            spec.name,
            outcome.steps,
            if a.step_control {
                format!(
                    " ({} rejected and rolled back, {} tried)",
                    outcome.rejected, outcome.tried
                )
            } else {
                String::new()
            },
            outcome.end_time,
            outcome.rows,
            if output == std::path::Path::new(master::STDOUT) {
                "standard output".to_string()
            } else {
                output.display().to_string()
            },
            outcome
                .terminated_by
                .map(|t| format!(" (ended early by {t})"))
                .unwrap_or_default()
        );
    }
    Ok(ExitCode::SUCCESS)
}
