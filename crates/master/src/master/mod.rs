//! The master algorithm: instantiates the components of a [`SystemSpec`], checks and
//! resolves its connections, sets its parameters, and steps the system with fixed-step
//! Jacobi or Gauss-Seidel.
//!
//! Choices a user should know:
//! - **Initial values propagate in initialization mode.** Between
//!   `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode` the connected inputs
//!   receive the components' initial outputs (in Gauss-Seidel order, repeated until
//!   nothing changes), so each FMU initializes from its neighbours' start values, as
//!   libcosim and Ecos do; the first step then starts from the outputs read after
//!   initialization. `zero_initial_connectors` instead starts every connection at 0, as
//!   fmpy's `simulate_ssp` does, for cross-checks against it.
//! - **Time** is `start + k·h`, never accumulated; the last step is shortened when the
//!   stop time is not a multiple of `h` (only for FMUs that can vary their step).
//! - **Direct feedthrough** (from each FMU's ModelStructure; an output without
//!   `dependencies` depends on every input) is honoured at every communication point
//!   after the step, upstream first, and **algebraic loops** are solved there by
//!   iteration ([`loops`], [`LoopOptions`]; `LoopSolver::Refuse` refuses them with the
//!   cycle spelled out, as before), for both algorithms.
//! - **Discard**: when an FMU discards a step and reports `fmi2Terminated`, the run stops
//!   there cleanly and says so, its last row at the FMU's `fmi2LastSuccessfulTime`; a
//!   discard without termination is an error, because a fixed-step master cannot retry a
//!   smaller step. FMI 3.0's `terminateSimulation` ends the run the same way, its last
//!   row at `lastSuccessfulTime` when that lies inside the step.
//! - **FMI 3.0 and 2.0 components mix** in one system: the master steps both through
//!   [`crate::instance::Instance`]; Float32 and Float64 travel as Real, the sized
//!   integers and Enumeration as a 32-bit Integer (SSP 1.0's; a value outside it is an
//!   error naming the variable, one a narrower input cannot hold is refused).
//! - **FMI 3.0 events**: an FMU declaring `hasEventMode` is instantiated with
//!   `eventModeUsed` and `earlyReturnAllowed`; on `eventHandlingNeeded` the master enters
//!   event mode, calls `fmi3UpdateDiscreteStates` until no `discreteStatesNeedUpdate` and
//!   returns to step mode; after an early return at `lastSuccessfulTime` it handles the
//!   event there and completes the communication step from that time, so the result
//!   keeps the master's grid (no row is recorded at the event itself).

mod cache;
mod csv_run;
mod loops;
mod parameters;
mod result_file;
mod results;
pub mod scenario;
pub mod scenario_file;
pub mod schedule;
mod settings;
mod setup;
mod signals;
mod step_control;
mod stepping;
mod table;

use std::sync::Arc;

pub use cache::SystemCache;
pub use csv_run::{simulate_to_csv, simulate_to_csv_reporting, Progress};
pub use loops::{LoopOptions, LoopSolver};
pub use result_file::{summarize, ColumnSummary, ResultFile};
pub use results::{stopped_name, CsvResults, STDOUT};
pub use scenario::Scenario;
pub use settings::{Settings, Spelling, StepControlSettings};
pub use step_control::{Estimator, StepControl};
pub use table::{simulate_to_table, ColumnType, Table};

use crate::fmu::{Fmu, FmuCache};
use crate::instance::Instance;
use crate::ssp::SystemSpec;
use crate::Error;
use setup::instances::{self, SetWhen};
use setup::timing::Span;
use signals::{Bank, Link, RealLink, SignalValues, Signals};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    Jacobi,
    GaussSeidel,
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace(['-', '_'], "").as_str() {
            "jacobi" => Ok(Algorithm::Jacobi),
            "gaussseidel" | "gs" => Ok(Algorithm::GaussSeidel),
            _ => Err(format!(
                "unknown algorithm {s:?}: jacobi or gauss-seidel{}",
                crate::suggest::did_you_mean(s, ["jacobi", "gauss-seidel"])
            )),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Options {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub algorithm: Option<Algorithm>,
    /// Record every this many seconds (a multiple of the step); default every step.
    pub output_interval: Option<f64>,
    /// `component.variable` columns; default every output of every component.
    pub columns: Option<Vec<String>>,
    /// Start every connection at 0 instead of the initial outputs (fmpy's behaviour).
    pub zero_initial_connectors: bool,
    /// `loggingOn` for every instance; FMU debug messages are then printed.
    pub logging_on: bool,
    /// Largest number of communication steps a run may take; `None` is [`MAX_STEPS`].
    /// A DefaultExperiment stopping at 1e300 s is a broken input, not a week of work.
    pub max_steps: Option<u64>,
    /// Wall-clock limit of the run, checked between steps (a call that hangs inside an
    /// FMU is only cut by running it isolated).
    pub timeout: Option<std::time::Duration>,
    /// Set from elsewhere (a signal handler) to stop the run at the next step.
    pub cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
    /// Largest total a run may unpack (the `.ssp` and every FMU); `None` is
    /// [`MAX_UNPACKED_BYTES`].
    pub max_unpacked_bytes: Option<u64>,
    /// Run every instance in a host process of its own (`--isolate`).
    pub isolation: Option<crate::fmi2::isolated::Isolation>,
    /// End the run early, as a complete run, once a recorded column has read non-zero
    /// for [`EndAfter::seconds`] (the experiments end each run a second after the
    /// controller's `finished`: nothing later is measured).
    pub end_after: Option<EndAfter>,
    /// Timed changes of inputs and tunable parameters during the run
    /// ([`scenario`], `--scenario FILE`).
    pub scenario: Option<Arc<Scenario>>,
    /// How algebraic loops of direct feedthrough are solved ([`LoopOptions`]).
    pub loops: LoopOptions,
    /// A variable communication step ([`StepControl`]); `step_size` is then the first
    /// step and, with `output_interval`, sets the output points. `None`: fixed step.
    pub step_control: Option<StepControl>,
}

/// [`Options::end_after`]: the run ends at the first recorded row, at or more than
/// `seconds` after the row where `column` (one of the recorded columns, a Boolean such as
/// `controller.finished` or any number) first read non-zero, in which it still reads
/// non-zero. The rows up to there are those of the full run; `fmi2Terminate` follows as
/// at the stop time, and [`Outcome::end_time`] says where the run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct EndAfter {
    pub column: String,
    pub seconds: f64,
}

/// Default of [`Options::max_unpacked_bytes`]: what one archive may unpack, for the whole
/// run (the paper's system unpacks about 6 MiB).
pub const MAX_UNPACKED_BYTES: u64 = crate::fmu::archive::MAX_UNCOMPRESSED_BYTES;

/// Default of [`Options::max_steps`]: 900 s at 10 µs, well past any run of the paper's
/// system (900 s at 1 ms is 900,000 steps).
pub const MAX_STEPS: u64 = 100_000_000;

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub steps: usize,
    pub rows: usize,
    pub end_time: f64,
    /// `component at t` when an FMU ended the run with fmi2Discard + fmi2Terminated.
    pub terminated_by: Option<String>,
    /// Steps rejected and rolled back under [`Options::step_control`].
    pub rejected: usize,
    /// Communication steps tried under step control, every FMU stepping in each
    /// (rejected ones and step doubling's whole steps included); 0 with a fixed step.
    pub tried: usize,
}

/// A component at run time.
pub(super) struct Unit {
    name: String,
    fmu: Arc<Fmu>,
    instance: Instance,
    outputs: Signals,
    inputs: Signals,
    /// Links that end at this unit: Real to Real ones apart, because they are nearly all
    /// and copying them needs no conversion (the gather was 45 instructions a link).
    real_links: Vec<RealLink>,
    /// Per Real link: does an output of this unit follow the link's input directly?
    feeds_through: Vec<bool>,
    links: Vec<Link>,
}

/// A system instantiated and initialized, ready to step.
pub struct Simulation {
    pub name: String,
    units: Vec<Unit>,
    order: Vec<usize>,
    algorithm: Algorithm,
    start: f64,
    stop: f64,
    step: f64,
    record_every: usize,
    columns: Vec<(usize, (Bank, usize))>,
    column_names: Vec<String>,
    zero_first_step: bool,
    timeout: Option<std::time::Duration>,
    cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
    /// [`Options::end_after`]: the index of its column in `columns`, and its seconds.
    end_after: Option<(usize, f64)>,
    /// Where the component that ended the run got to, when it said.
    ended_at: Option<f64>,
    /// [`Options::scenario`], resolved against the components.
    scenario: Option<scenario::Runtime>,
    /// Direct feedthrough at each communication point ([`loops`]).
    settle: Vec<loops::Settle>,
    loop_options: LoopOptions,
    /// Under [`Options::step_control`].
    controlled: Option<step_control::Controlled>,
    /// The unpacked system archive: an FMU given as a folder inside it must outlive the
    /// spec the simulation was built from.
    _system_files: Option<Arc<tempfile::TempDir>>,
}

impl Simulation {
    /// Loads every FMU, checks the connections, instantiates, sets parameters and
    /// initializes. Nothing is written anywhere.
    pub fn new(spec: &SystemSpec, options: &Options) -> Result<Simulation, Error> {
        Simulation::with_cache(spec, options, &FmuCache::default())
    }

    /// [`Simulation::new`] with FMUs taken from (and kept in) `cache`. The phases
    /// ([`setup`]): every check that needs no instance first, then the instances, their
    /// parameters and signals, and initialization.
    pub fn with_cache(
        spec: &SystemSpec,
        options: &Options,
        cache: &FmuCache,
    ) -> Result<Simulation, Error> {
        setup::check_unpacked_size(spec, options)?;
        let components = setup::open_components(spec, cache)?;
        let wiring = setup::connections::resolve(spec, &components)?;
        let schedule = setup::plan_schedule(spec, options, &components, &wiring)?;
        let timing = setup::timing::choose(spec, options, &components)?;
        let Span { start, stop, step } = timing.span;

        let mut units = instances::instantiate(options, &components, timing.span)?;
        let parameters = instances::ParameterTargets::resolve(spec, &components, &units)?;
        parameters.apply(spec, &mut units, SetWhen::Instantiated)?;
        let record_every_output = options.columns.is_none();
        instances::attach_signals(
            &components,
            &mut units,
            &wiring,
            &schedule.feedthrough,
            record_every_output,
        );
        let recording = instances::choose_columns(spec, options, &components, &mut units)?;

        setup::initialization::enter(&mut units)?;
        parameters.apply(spec, &mut units, SetWhen::InInitializationMode)?;
        let scenario = match &options.scenario {
            Some(s) => Some(scenario::Runtime::resolve(
                s,
                spec,
                &units,
                (start, stop, step),
            )?),
            None => None,
        };
        let controlled = step_control::Controlled::plan(
            spec,
            options,
            timing.algorithm,
            step,
            &components.fmus,
        )?;
        let mut sim = Simulation {
            name: spec.name.clone(),
            units,
            order: schedule.order,
            algorithm: timing.algorithm,
            start,
            stop,
            step,
            record_every: timing.record_every,
            columns: recording.columns,
            column_names: recording.column_names,
            zero_first_step: options.zero_initial_connectors,
            timeout: options.timeout,
            cancel: options.cancel.clone(),
            end_after: recording.end_after,
            ended_at: None,
            scenario,
            settle: Vec::new(),
            loop_options: options.loops,
            controlled,
            _system_files: spec.files(),
        };
        // Direct feedthrough after each step, and initial values through the
        // connections; not with zero initial connectors, which mimic fmpy's
        // simulate_ssp (it passes every value on one step later).
        if !sim.zero_first_step {
            sim.plan_settling(spec, &components, &wiring, &schedule.feedthrough)?;
            sim.propagate_initial_values()?;
        }
        sim.exit_initialization()?;
        Ok(sim)
    }

    /// Every unit's outputs, to see whether a pass changed any.
    fn outputs_snapshot(&self) -> Vec<SignalValues> {
        self.units.iter().map(|u| u.outputs.values()).collect()
    }

    pub fn column_names(&self) -> &[String] {
        &self.column_names
    }

    pub fn step_size(&self) -> f64 {
        self.step
    }

    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// The run's start and stop time [s].
    pub fn span(&self) -> (f64, f64) {
        (self.start, self.stop)
    }
}

/// Every problem of a system without running it: each component's FMU (model description
/// and binary, as `validate` checks one FMU), then a dry instantiation and initialization
/// (connections, types, units, parameters, algebraic loops), which stops at the first
/// problem it meets.
pub fn check_system(spec: &SystemSpec) -> Vec<String> {
    check_system_with(spec, None)
}

/// [`check_system`], every binary loaded and the dry initialization run in isolated host
/// processes when `isolation` is given (`validate --isolate`).
pub fn check_system_with(
    spec: &SystemSpec,
    isolation: Option<&crate::fmi2::isolated::Isolation>,
) -> Vec<String> {
    let mut problems = Vec::new();
    for c in &spec.components {
        match Fmu::open_as(&c.source, &c.label) {
            Ok(fmu) => problems.extend(
                crate::fmu::validate_with(&fmu, isolation)
                    .into_iter()
                    .map(|p| format!("component {}: {p}", c.name)),
            ),
            Err(e) => problems.push(format!("component {}: {e}", c.name)),
        }
    }
    if problems.is_empty() {
        // A stop time and step only so that a system without a DefaultExperiment can be
        // initialized; nothing is stepped.
        let options = Options {
            stop_time: spec.stop_time.or(Some(1.0)),
            step_size: spec.step_size.or(Some(0.01)),
            isolation: isolation.cloned(),
            ..Options::default()
        };
        if let Err(e) = Simulation::new(spec, &options) {
            problems.push(e.to_string());
        }
    }
    problems
}

/// What other SSP masters would make of a system: bindings that libcosim, Ecos,
/// OMSimulator or fmpy ignore or refuse (see [`crate::ssp::portability`]). Advice for
/// `validate`, not problems: our master runs every one of them.
pub fn portability_warnings(spec: &SystemSpec) -> Vec<String> {
    // The descriptions only, read from each archive: nothing is unpacked for advice
    // (check_system opens every FMU afterwards anyway).
    let mut warnings = crate::ssp::portability::warnings(spec);
    for c in &spec.components {
        if let Ok(Some(description)) = crate::fmu::peek_description(&c.source) {
            warnings.extend(crate::ssp::portability::variable_warnings(
                spec,
                &c.name,
                &description,
            ));
        }
    }
    warnings
}

impl Simulation {
    /// Frees every instance and reports a failure of fmi2FreeInstance (an isolated FMU
    /// whose host crashes there), which dropping the simulation cannot.
    pub fn finish(self) -> Result<(), Error> {
        let mut first = None;
        for unit in self.units {
            if let Err(e) = unit.instance.free() {
                first = first.or(Some(e));
            }
        }
        first.map_or(Ok(()), Err)
    }
}
