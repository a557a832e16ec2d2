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
mod signals;
mod step_control;
mod stepping;
mod table;

use std::path::Path;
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

use crate::fmu::{Causality, Fmu, FmuCache, VariableType};
use crate::instance::Instance;
use crate::ssp::SystemSpec;
use crate::Error;
use parameters::{kind_of, no_component, system_error};
use schedule::{Edge, Feedthrough};
use signals::{bank, Bank, Link, RealLink, Signals};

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

    /// [`Simulation::new`] with FMUs taken from (and kept in) `cache`.
    pub fn with_cache(
        spec: &SystemSpec,
        options: &Options,
        cache: &FmuCache,
    ) -> Result<Simulation, Error> {
        // What the run unpacks, before anything is: every archive is capped on its own,
        // and a system of several must not write several times that cap.
        let limit = options.max_unpacked_bytes.unwrap_or(MAX_UNPACKED_BYTES);
        let mut sources: Vec<&Path> = spec
            .components
            .iter()
            .map(|c| c.source.as_path())
            .filter(|s| !s.is_dir())
            .collect();
        sources.sort();
        let mut unpacked = spec.unpacked_bytes;
        for (source, uses) in sources.chunk_by(|a, b| a == b).map(|c| (c[0], c.len())) {
            // A shareable FMU is unpacked once for all its components; one that can be
            // instantiated only once per process, once per component.
            let copies = if uses > 1 && crate::fmu::only_once_per_process(source)? {
                uses as u64
            } else {
                1
            };
            let size = crate::fmu::unpacked_size(source)?;
            unpacked = unpacked.saturating_add(size.saturating_mul(copies));
        }
        if unpacked > limit {
            return Err(system_error(spec, format!("the run would unpack {} MiB of archives, more than the limit of {} MiB (raise it with --max-unpacked-mib)", unpacked >> 20, limit >> 20)));
        }

        // Load and check everything before the first instance exists.
        let mut fmus: Vec<Arc<Fmu>> = Vec::new();
        for c in &spec.components {
            let fmu = cache.open_as(&c.source, &c.label)?;
            for (connector, kind, declared) in &c.connectors {
                let v = fmu.variable(connector).ok_or_else(|| {
                    system_error(
                        spec,
                        format!(
                            "connector {}.{connector}: {}",
                            c.name,
                            fmu.no_variable(connector)
                        ),
                    )
                })?;
                let expected = match v.causality {
                    Causality::Input => "input",
                    Causality::Output => "output",
                    Causality::Parameter => "parameter",
                    Causality::CalculatedParameter => "calculatedParameter",
                    _ => "",
                };
                if kind != expected
                    && !(kind == "inout"
                        && matches!(v.causality, Causality::Input | Causality::Output))
                {
                    return Err(system_error(spec, format!("connector {}.{connector} is declared {kind} but the variable's causality is {:?}", c.name, v.causality)));
                }
                let actual = v.variable_type().map(VariableType::name);
                if let (Some(declared), Some(actual)) = (declared, actual) {
                    if *declared != actual {
                        return Err(system_error(spec, format!("connector {}.{connector} is declared {declared} but the variable is {actual}", c.name)));
                    }
                }
            }
            fmus.push(fmu);
        }
        let names: Vec<String> = spec.components.iter().map(|c| c.name.clone()).collect();
        let find = |name: &str| names.iter().position(|n| n == name);

        // Connections: known variables, output → input, same type, one source per input.
        let mut edges = Vec::new();
        let mut resolved: Vec<(usize, usize, String, &crate::ssp::ConnectionSpec, f64, f64)> =
            Vec::new();
        let mut connections = spec.connections.clone();
        for c in &mut connections {
            let what = format!(
                "connection {}.{} → {}.{}",
                c.from.0, c.from.1, c.to.0, c.to.1
            );
            let component = |name: &str| {
                find(name).ok_or_else(|| {
                    system_error(spec, format!("{what}: {}", no_component(spec, name)))
                })
            };
            let (from, to) = (component(&c.from.0)?, component(&c.to.0)?);
            let variable = |u: usize, name: &str| {
                fmus[u].variable(name).ok_or_else(|| {
                    system_error(spec, format!("{what}: {}", fmus[u].no_variable(name)))
                })
            };
            let (vf, vt) = (variable(from, &c.from.1)?, variable(to, &c.to.1)?);
            // SSP: start and end do not give the direction, the causalities do.
            if vf.causality == Causality::Input && vt.causality == Causality::Output {
                std::mem::swap(&mut c.from, &mut c.to);
            }
        }
        for c in &connections {
            let what = format!(
                "connection {}.{} → {}.{}",
                c.from.0, c.from.1, c.to.0, c.to.1
            );
            let (from, to) = (
                find(&c.from.0).expect("checked"),
                find(&c.to.0).expect("checked"),
            );
            let vf = fmus[from].variable(&c.from.1).expect("checked");
            let vt = fmus[to].variable(&c.to.1).expect("checked");
            if vf.causality != Causality::Output {
                return Err(system_error(
                    spec,
                    format!(
                        "{what}: the start {}.{} is {:?}, not an output",
                        c.from.0, c.from.1, vf.causality
                    ),
                ));
            }
            if vt.causality != Causality::Input {
                return Err(system_error(
                    spec,
                    format!(
                        "{what}: the end {}.{} is {:?}, not an input",
                        c.to.0, c.to.1, vt.causality
                    ),
                ));
            }
            let (kf, kt) = (kind_of(spec, &c.from.0, vf)?, kind_of(spec, &c.to.0, vt)?);
            // FMI 3.0's types meet 2.0's as SSP 1.0 types them: Float32/Float64 are Real,
            // the sized integers Integer (values narrowed with a check, never wrapped).
            let compatible = kf == kt || (kf.is_integer_like() && kt.is_integer_like());
            let exact = |v: &crate::fmu::ScalarVariable, k: VariableType| match v.fmi3_type {
                Some(t) if t.name() != k.name() => format!("{} (FMI 3.0 {})", k.name(), t.name()),
                _ => k.name().to_owned(),
            };
            if !compatible {
                return Err(system_error(
                    spec,
                    format!(
                        "{what}: type mismatch, {} → {}: a connection joins Real to Real (FMI 3.0 Float64, Float32), Integer or Enumeration to Integer or Enumeration (FMI 3.0 Int8 to UInt64), Boolean to Boolean",
                        exact(vf, kf),
                        exact(vt, kt)
                    ),
                ));
            }
            if bank(kf).is_none() {
                return Err(system_error(
                    spec,
                    format!("{what}: {} connections are not supported", kf.name()),
                ));
            }
            let (factor, offset) = match (vf.unit(), vt.unit()) {
                (Some(uf), Some(ut)) if uf != ut && !c.suppress_unit_conversion => {
                    let (a, b) = parameters::unit_conversion(&fmus[from], uf, &fmus[to], ut)
                        .map_err(|e| system_error(spec, format!("{what}: {e}")))?;
                    // The connection's LinearTransformation first, then the unit conversion.
                    (a * c.factor, a * c.offset + b)
                }
                _ => (c.factor, c.offset),
            };
            if (c.factor != 1.0 || c.offset != 0.0) && kf != VariableType::Real {
                return Err(system_error(
                    spec,
                    format!("{what}: a LinearTransformation needs Real variables"),
                ));
            }
            if resolved
                .iter()
                .any(|(_, t, vt2, ..)| *t == to && *vt2 == c.to.1)
            {
                return Err(system_error(
                    spec,
                    format!("{what}: input {}.{} is already connected", c.to.0, c.to.1),
                ));
            }
            edges.push(Edge {
                from,
                from_output: c.from.1.clone(),
                to,
                to_input: c.to.1.clone(),
            });
            resolved.push((from, to, c.to.1.clone(), c, factor, offset));
        }
        let feedthrough: Feedthrough = fmus
            .iter()
            .map(|f| schedule::feedthrough_by_input(f.description.direct_feedthrough()))
            .collect();
        options.loops.check().map_err(|e| system_error(spec, e))?;
        let refuse_loops = options.loops.solver == LoopSolver::Refuse;
        if let Some(cycle) =
            schedule::algebraic_loop(&names, &edges, &feedthrough).filter(|_| refuse_loops)
        {
            return Err(system_error(
                spec,
                format!("algebraic loop (direct feedthrough all the way round): {cycle}; the loop solver is off (--loop-solver refuse)"),
            ));
        }
        let order = schedule::gauss_seidel_order(names.len(), &edges, &feedthrough);

        // Timing.
        let default_experiment =
            |f: fn(&crate::fmu::model_description::DefaultExperiment) -> Option<f64>| {
                fmus.iter()
                    .filter_map(|m| m.description.default_experiment.as_ref().and_then(f))
                    .reduce(f64::min)
            };
        let start = options
            .start_time
            .or(spec.start_time)
            .or_else(|| {
                if fmus.len() == 1 {
                    fmus[0]
                        .description
                        .default_experiment
                        .and_then(|d| d.start_time)
                } else {
                    None
                }
            })
            .unwrap_or(0.0);
        let stop = options
            .stop_time
            .or(spec.stop_time)
            .or_else(|| {
                if fmus.len() == 1 {
                    fmus[0]
                        .description
                        .default_experiment
                        .and_then(|d| d.stop_time)
                } else {
                    None
                }
            })
            .ok_or_else(|| {
                system_error(
                    spec,
                    "no stop time: give --stop-time or a DefaultExperiment",
                )
            })?;
        let step = options
            .step_size
            .or(spec.step_size)
            .or_else(|| default_experiment(|d| d.step_size))
            .ok_or_else(|| {
                system_error(
                    spec,
                    "no step size: give --step or a DefaultExperiment stepSize",
                )
            })?;
        let span_ok = step.is_finite() && step > 0.0 && start.is_finite() && stop.is_finite();
        if !span_ok || stop < start {
            return Err(system_error(
                spec,
                format!(
                    "need 0 < step and start <= stop, got step {step}, start {start}, stop {stop}"
                ),
            ));
        }
        let algorithm = match (options.algorithm, &spec.algorithm) {
            (Some(a), _) => a,
            (None, Some(a)) => a.parse().map_err(|e: String| system_error(spec, e))?,
            (None, None) => Algorithm::Jacobi,
        };
        if options.zero_initial_connectors && algorithm != Algorithm::Jacobi {
            return Err(system_error(spec, "zero initial connectors mimic fmpy's simulate_ssp, which is Jacobi; use the jacobi algorithm"));
        }
        let ratio = (stop - start) / step;
        let max_steps = options.max_steps.unwrap_or(MAX_STEPS);
        if !(ratio.ceil() <= max_steps as f64) {
            return Err(system_error(spec, format!("the run from {start:?} to {stop:?} s takes {:.3e} steps of {step} s, more than the limit of {max_steps} (raise it with --max-steps)", ratio.ceil())));
        }
        if (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) {
            if let Some(f) = fmus.iter().find(|f| {
                !f.description
                    .co_simulation
                    .as_ref()
                    .is_some_and(|cs| cs.can_handle_variable_communication_step_size)
            }) {
                return Err(system_error(
                    spec,
                    format!("the span {start}…{stop} s is not a whole number of {step} s steps, and {} cannot shorten its last step (canHandleVariableCommunicationStepSize=false)", f.label.display()),
                ));
            }
        }
        if let Some(f) = fmus.iter().find(|f| {
            f.description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process)
        }) {
            // Archives unpack per component, so each loads its own copy of the library; an
            // unpacked folder named twice would share one.
            if f.source.is_dir()
                && spec
                    .components
                    .iter()
                    .filter(|c| c.source == f.source)
                    .count()
                    > 1
            {
                return Err(system_error(spec, format!("{} can be instantiated only once per process, and the system uses it twice from one folder", f.label.display())));
            }
        }
        let record_every = match options.output_interval {
            None => 1,
            Some(interval) => {
                let m = (interval / step).round();
                if !(m >= 1.0) || ((m * step - interval).abs() > 1e-9 * interval) {
                    return Err(system_error(
                        spec,
                        format!(
                            "output interval {interval} s is not a multiple of the step {step} s"
                        ),
                    ));
                }
                m as usize
            }
        };

        // Instances, parameters, initialization.
        let mut units = Vec::with_capacity(fmus.len());
        for (name, fmu) in names.iter().zip(&fmus) {
            let mut instance = match &options.isolation {
                Some(isolation) => fmu.instantiate_isolated(name, options.logging_on, isolation)?,
                None => fmu.instantiate(name, options.logging_on)?,
            };
            // The FMU's own DefaultExperiment tolerance, for FMUs with an internal solver.
            let tolerance = fmu.description.default_experiment.and_then(|d| d.tolerance);
            instance
                .setup(tolerance, start, stop)
                .map_err(Error::refused_input)?;
            units.push(Unit {
                name: name.clone(),
                fmu: fmu.clone(),
                instance,
                outputs: Signals::default(),
                inputs: Signals::default(),
                real_links: Vec::new(),
                feeds_through: Vec::new(),
                links: Vec::new(),
            });
        }
        // FMI 2.0 §4.2.4: variables with initial exact/approx (parameters, start values) are
        // set when instantiated; inputs only from initialization mode on.
        let targets: Vec<(usize, &crate::ssp::Parameter, bool)> = spec
            .parameters
            .iter()
            .map(|p| {
                let what = format!("parameter {}.{}", p.component, p.variable);
                let u = find(&p.component).ok_or_else(|| {
                    system_error(
                        spec,
                        format!("{what}: {}", no_component(spec, &p.component)),
                    )
                })?;
                let v = units[u].fmu.variable(&p.variable).ok_or_else(|| {
                    system_error(
                        spec,
                        format!("{what}: {}", units[u].fmu.no_variable(&p.variable)),
                    )
                })?;
                Ok((u, p, v.causality == Causality::Input))
            })
            .collect::<Result<_, Error>>()?;
        for &(u, p, _) in targets.iter().filter(|t| !t.2) {
            parameters::apply(spec, &mut units[u], p)?;
        }
        // Signals: what is connected, and what is recorded: every output by default,
        // else the selected columns (added below). An output nobody reads is not fetched:
        // each get is a call into the FMU every step.
        if options.columns.is_none() {
            for unit in &mut units {
                for v in unit
                    .fmu
                    .description
                    .variables()
                    .iter()
                    .filter(|v| v.causality == Causality::Output)
                {
                    if let Some(b) = v.variable_type().and_then(bank) {
                        unit.outputs.slot(&v.name, v.value_reference, b);
                    }
                }
            }
        }
        for (from, to, input, c, factor, offset) in &resolved {
            let (factor, offset) = (*factor, *offset);
            let vf = fmus[*from].variable(&c.from.1).expect("checked");
            let vt = fmus[*to].variable(input).expect("checked");
            let from_slot = units[*from].outputs.slot(
                &vf.name,
                vf.value_reference,
                bank(vf.variable_type().unwrap()).unwrap(),
            );
            let to_slot = units[*to].inputs.slot(
                &vt.name,
                vt.value_reference,
                bank(vt.variable_type().unwrap()).unwrap(),
            );
            match (from_slot, to_slot) {
                ((Bank::Real, from_index), (Bank::Real, to_index)) => {
                    let through = feedthrough[*to].get(input).is_some_and(|o| !o.is_empty());
                    units[*to].feeds_through.push(through);
                    units[*to].real_links.push(RealLink {
                        from: *from,
                        from_index,
                        to_index,
                        factor,
                        offset,
                    })
                }
                _ => units[*to].links.push(Link {
                    from: *from,
                    from_slot,
                    to_slot,
                    factor,
                    offset,
                }),
            }
        }
        let mut columns = Vec::new();
        let mut column_names = Vec::new();
        match &options.columns {
            None => {
                for (u, unit) in units.iter().enumerate() {
                    for v in unit.fmu.description.variables() {
                        if let Some(&slot) = unit.outputs.slots.get(&v.name) {
                            columns.push((u, slot));
                            column_names.push(format!("{}.{}", unit.name, v.name));
                        }
                    }
                }
            }
            Some(selected) => {
                for column in selected {
                    let (c, var) = spec.component_and_variable(column).ok_or_else(|| {
                        system_error(
                            spec,
                            format!("column {column:?}: expected component.variable"),
                        )
                    })?;
                    let u = find(c).ok_or_else(|| {
                        system_error(
                            spec,
                            format!("column {column:?}: {}", no_component(spec, c)),
                        )
                    })?;
                    let v = units[u]
                        .fmu
                        .variable(var)
                        .ok_or_else(|| {
                            system_error(
                                spec,
                                format!("column {column:?}: {}", units[u].fmu.no_variable(var)),
                            )
                        })?
                        .clone();
                    let b = kind_of(spec, c, &v).ok().and_then(bank).ok_or_else(|| {
                        system_error(
                            spec,
                            format!(
                                "column {column:?}: String and Binary variables cannot be recorded"
                            ),
                        )
                    })?;
                    let slot = units[u].outputs.slot(&v.name, v.value_reference, b);
                    columns.push((u, slot));
                    column_names.push(format!("{c}.{var}"));
                }
            }
        }
        let end_after = match &options.end_after {
            None => None,
            Some(EndAfter { column, seconds }) => {
                let index = column_names
                    .iter()
                    .position(|n| n == column)
                    .ok_or_else(|| {
                        system_error(spec, format!("end after {column:?}: not a recorded column"))
                    })?;
                if !(seconds.is_finite() && *seconds >= 0.0) {
                    return Err(system_error(
                        spec,
                        format!(
                            "end after {column:?}: {seconds} s, expected a number of seconds >= 0"
                        ),
                    ));
                }
                Some((index, *seconds))
            }
        };

        for unit in &mut units {
            unit.instance
                .enter_initialization_mode()
                .map_err(Error::refused_input)?;
        }
        for &(u, p, _) in targets.iter().filter(|t| t.2) {
            parameters::apply(spec, &mut units[u], p)?;
        }
        let scenario = match &options.scenario {
            Some(s) => Some(scenario::Runtime::resolve(
                s,
                spec,
                &units,
                (start, stop, step),
            )?),
            None => None,
        };
        let mut sim = Simulation {
            name: spec.name.clone(),
            units,
            order,
            algorithm,
            start,
            stop,
            step,
            record_every,
            columns,
            column_names,
            zero_first_step: options.zero_initial_connectors,
            timeout: options.timeout,
            cancel: options.cancel.clone(),
            end_after,
            ended_at: None,
            scenario,
            settle: Vec::new(),
            loop_options: options.loops,
            controlled: step_control::Controlled::plan(spec, options, algorithm, step, &fmus)?,
            _system_files: spec.files(),
        };
        // Direct feedthrough after each step; not with zero initial connectors, which
        // mimic fmpy's simulate_ssp (it passes every value on one step later).
        if !sim.zero_first_step {
            let groups = schedule::settle_groups(&names, &edges, &feedthrough);
            sim.settle = loops::plan(&sim, groups).map_err(|e| system_error(spec, e))?;
        }
        if !sim.zero_first_step {
            sim.propagate_initial_values()?;
        }
        for unit in &mut sim.units {
            let goes_on = unit
                .instance
                .exit_initialization_mode()
                .map_err(Error::refused_input)?;
            if !goes_on {
                return Err(Error::Call {
                    instance: unit.name.clone(),
                    call: "fmi3UpdateDiscreteStates",
                    status: "fmi3OK",
                    messages: vec!["the FMU asked to terminate the simulation (terminateSimulation) in the event mode after initialization, before the first step".into()],
                });
            }
        }
        // The outputs as initialization left them: the first step's inputs (an FMU may
        // still change an output when it leaves initialization mode).
        for unit in &mut sim.units {
            unit.outputs.fetch(&mut unit.instance)?;
        }
        Ok(sim)
    }

    /// Initial values, in initialization mode (FMI 2.0 §3.2.3: there the master sets the
    /// connected inputs and reads the outputs that depend on them, so every FMU leaves
    /// initialization consistent with its neighbours). Along the Gauss-Seidel order each
    /// unit gets its inputs from the outputs read so far and its outputs are read again.
    /// Components can feed each other without an algebraic loop (a.y → b.u and b.z → a.v,
    /// where z does not depend on u): one pass would then hand `a` the start values of
    /// outputs not read yet, so every output is read first and the pass repeats until
    /// nothing changes; without a loop that takes at most one pass per connection (each
    /// pass settles at least one more link of the longest chain), plus one to see it.
    /// libcosim and Ecos do the same with sweeps of Jacobi transfers and reach the same
    /// values: a sensor between the robot and the controller then hands the controller
    /// the robot's start pose at t0, not the sensor's start inputs.
    fn propagate_initial_values(&mut self) -> Result<(), Error> {
        for unit in &mut self.units {
            unit.outputs.fetch(&mut unit.instance)?;
        }
        let links: usize = self
            .units
            .iter()
            .map(|u| u.real_links.len() + u.links.len())
            .sum();
        for _ in 0..=links {
            let mut changed = false;
            let before = self.outputs_snapshot();
            // A loop that cannot be solved at the start is the system's fault.
            self.solve_loops(self.start).map_err(|e| match e {
                Error::Loop(m) => Error::Invalid(format!("{m} (at initialization)")),
                e => e,
            })?;
            changed |= before != self.outputs_snapshot();
            for k in 0..self.order.len() {
                let u = self.order[k];
                if self.in_loop(u) {
                    continue;
                }
                self.gather(u);
                let unit = &mut self.units[u];
                unit.inputs.push(&mut unit.instance)?;
                let before = (
                    unit.outputs.real.clone(),
                    unit.outputs.integer.clone(),
                    unit.outputs.boolean.clone(),
                );
                unit.outputs.fetch(&mut unit.instance)?;
                changed |= before
                    != (
                        unit.outputs.real.clone(),
                        unit.outputs.integer.clone(),
                        unit.outputs.boolean.clone(),
                    );
            }
            if !changed {
                return Ok(());
            }
        }
        Ok(())
    }

    /// Every unit's outputs, to see whether a pass changed any.
    fn outputs_snapshot(&self) -> Vec<(Vec<f64>, Vec<i32>, Vec<bool>)> {
        self.units
            .iter()
            .map(|u| {
                (
                    u.outputs.real.clone(),
                    u.outputs.integer.clone(),
                    u.outputs.boolean.clone(),
                )
            })
            .collect()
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
