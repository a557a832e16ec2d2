//! When the run starts and stops, its step and algorithm, how often it records, and
//! whether its FMUs can take that: from the options, else the system, else the FMUs'
//! DefaultExperiment.

use std::sync::Arc;

use super::Components;
use crate::fmu::model_description::{CoSimulation, DefaultExperiment};
use crate::fmu::Fmu;
use crate::master::parameters::system_error;
use crate::master::{Algorithm, Options, MAX_STEPS};
use crate::ssp::SystemSpec;
use crate::Error;

/// The run's span [s]: `start + k·step` up to `stop`.
#[derive(Clone, Copy, Debug)]
pub(in crate::master) struct Span {
    pub(in crate::master) start: f64,
    pub(in crate::master) stop: f64,
    pub(in crate::master) step: f64,
}

/// The run's clock and algorithm, checked against its FMUs.
#[derive(Clone, Copy, Debug)]
pub(in crate::master) struct Timing {
    pub(in crate::master) span: Span,
    pub(in crate::master) algorithm: Algorithm,
    /// A row every this many steps ([`Options::output_interval`]).
    pub(in crate::master) record_every: usize,
}

/// The [`Timing`] of the run, or why the options, the system and its FMUs allow none.
pub(in crate::master) fn choose(
    spec: &SystemSpec,
    options: &Options,
    components: &Components,
) -> Result<Timing, Error> {
    let fmus = &components.fmus;
    let span = choose_span(spec, options, fmus)?;
    let algorithm = match (options.algorithm, &spec.algorithm) {
        (Some(a), _) => a,
        (None, Some(a)) => a.parse().map_err(|e: String| system_error(spec, e))?,
        (None, None) => Algorithm::Jacobi,
    };
    if options.zero_initial_connectors && algorithm != Algorithm::Jacobi {
        return Err(system_error(spec, "zero initial connectors mimic fmpy's simulate_ssp, which is Jacobi; use the jacobi algorithm"));
    }
    check_step_count(spec, options, fmus, span)?;
    check_once_per_process(spec, fmus)?;
    let record_every = record_every(spec, options, span.step)?;
    Ok(Timing {
        span,
        algorithm,
        record_every,
    })
}

/// Start, stop and step: an option, else the system's, else the DefaultExperiment (of
/// the one FMU for start and stop, the smallest step of any).
fn choose_span(spec: &SystemSpec, options: &Options, fmus: &[Arc<Fmu>]) -> Result<Span, Error> {
    let default_experiment = |f: fn(&DefaultExperiment) -> Option<f64>| {
        fmus.iter()
            .filter_map(|m| m.description.default_experiment.as_ref().and_then(f))
            .reduce(f64::min)
    };
    let only_fmus = |f: fn(&DefaultExperiment) -> Option<f64>| {
        if fmus.len() == 1 {
            fmus[0].description.default_experiment.and_then(|d| f(&d))
        } else {
            None
        }
    };
    let missing = |what: &str| system_error(spec, what);
    let start = options
        .start_time
        .or(spec.start_time)
        .or_else(|| only_fmus(|d| d.start_time))
        .unwrap_or(0.0);
    let stop = options
        .stop_time
        .or(spec.stop_time)
        .or_else(|| only_fmus(|d| d.stop_time))
        .ok_or_else(|| missing("no stop time: give --stop-time or a DefaultExperiment"))?;
    let step = options
        .step_size
        .or(spec.step_size)
        .or_else(|| default_experiment(|d| d.step_size))
        .ok_or_else(|| missing("no step size: give --step or a DefaultExperiment stepSize"))?;
    let span_ok = step.is_finite() && step > 0.0 && start.is_finite() && stop.is_finite();
    if !span_ok || stop < start {
        return Err(system_error(
            spec,
            format!("need 0 < step and start <= stop, got step {step}, start {start}, stop {stop}"),
        ));
    }
    Ok(Span { start, stop, step })
}

/// The number of steps within [`Options::max_steps`], and a span that is not a whole
/// number of steps only with FMUs that can shorten the last one.
fn check_step_count(
    spec: &SystemSpec,
    options: &Options,
    fmus: &[Arc<Fmu>],
    Span { start, stop, step }: Span,
) -> Result<(), Error> {
    let ratio = (stop - start) / step;
    let max_steps = options.max_steps.unwrap_or(MAX_STEPS);
    if !(ratio.ceil() <= max_steps as f64) {
        return Err(system_error(spec, format!("the run from {start:?} to {stop:?} s takes {:.3e} steps of {step} s, more than the limit of {max_steps} (raise it with --max-steps)", ratio.ceil())));
    }
    if (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) {
        if let Some(f) = fmus
            .iter()
            .find(|f| !capable(f, |cs| cs.can_handle_variable_communication_step_size))
        {
            return Err(system_error(
                spec,
                format!("the span {start}…{stop} s is not a whole number of {step} s steps, and {} cannot shorten its last step (canHandleVariableCommunicationStepSize=false)", f.label.display()),
            ));
        }
    }
    Ok(())
}

/// Does the FMU declare the co-simulation capability `flag`?
fn capable(f: &Fmu, flag: fn(&CoSimulation) -> bool) -> bool {
    f.description.co_simulation.as_ref().is_some_and(flag)
}

/// An FMU that can be instantiated only once per process used twice from one folder.
/// Archives unpack per component, so each loads its own copy of the library; an unpacked
/// folder named twice would share one.
fn check_once_per_process(spec: &SystemSpec, fmus: &[Arc<Fmu>]) -> Result<(), Error> {
    if let Some(f) = fmus
        .iter()
        .find(|f| capable(f, |cs| cs.can_be_instantiated_only_once_per_process))
    {
        let uses = spec
            .components
            .iter()
            .filter(|c| c.source == f.source)
            .count();
        if f.source.is_dir() && uses > 1 {
            return Err(system_error(spec, format!("{} can be instantiated only once per process, and the system uses it twice from one folder", f.label.display())));
        }
    }
    Ok(())
}

/// [`Options::output_interval`] as a whole number of steps.
fn record_every(spec: &SystemSpec, options: &Options, step: f64) -> Result<usize, Error> {
    let Some(interval) = options.output_interval else {
        return Ok(1);
    };
    let m = (interval / step).round();
    if !(m >= 1.0) || ((m * step - interval).abs() > 1e-9 * interval) {
        return Err(system_error(
            spec,
            format!("output interval {interval} s is not a multiple of the step {step} s"),
        ));
    }
    Ok(m as usize)
}
