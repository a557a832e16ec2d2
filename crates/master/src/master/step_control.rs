//! Communication step-size control (issue 21): Jacobi steps whose size follows an error
//! estimate, rejected steps rolled back through the FMUs' saved states, rows at fixed
//! output points.
//!
//! The estimate is the input extrapolation error: over a step every input is held at its
//! value at the step's start (zero-order hold), so the coupling's local error grows with
//! how far each connected value moved meanwhile. After the step (and the feedthrough at
//! its end) the master compares every Real connection's new value `u(t + H)` with the
//! value held, `u(t)`, scaled by the tolerance: `err = max |u(t + H) − u(t)| / (tol·(1 +
//! |u(t)|))`. `err ≤ 1` accepts the step; otherwise every FMU is set back to its state
//! before the step (`fmi2SetFMUstate` / `fmi3SetFMUState`, so the repeated step starts
//! from bit-identical states) and the step is retried with `H·max(0.2, 0.9/err)`, never
//! below the minimum step (a step at the minimum is accepted whatever its error). The
//! next step is `H·min(2, 0.9/err)` (the estimate is first order in `H`), within the
//! bounds and cut to land on each output point.
//!
//! Without rollback (some FMU cannot get and set its state) every step is accepted and
//! only the next one adapts: the same estimate, no retry.
//!
//! Sampled components (a controller with its own sample period) keep their period: an
//! FMU that declares `canHandleVariableCommunicationStepSize="false"` is sampled at the
//! system's step, and [`StepControl::sample_periods`] makes any component sampled at a
//! period of its own. A sampled component steps only from one of its instants
//! `start + k·T` to the next, always by exactly `T`, with the inputs it was given at the
//! first: its inputs are gathered at each instant and held, its outputs change only at
//! its instants (a zero-order hold, as a sampled controller's are). The other components'
//! steps land on every instant (as on an output point); once the step that lands there
//! is accepted, each sampled component due then takes its step `(t − T, T)` and the
//! point settles again. So a sampled component is never rolled back (it needs no FMU
//! state and no retried step), its inputs do not count in the step's error, and it may
//! not feed its inputs through to its outputs (such a component is refused). With every
//! period equal to a fixed step the result is that of fixed-step Jacobi. A stop time off
//! the sampled grid ends a sampled component at its last instant before it.
//!
//! A scenario's events keep the points of the fixed grid `start + k·step` they are
//! scheduled on; the variable step lands on each (as on an output point), and the
//! events of a point apply once the step that reaches it is accepted, before the next
//! step (a ramp moves at every accepted step).

use std::sync::Arc;

use super::parameters::{no_component, system_error};
use super::signals::SignalValues;
use super::{Algorithm, Options, Outcome, Simulation};
use crate::fmu::model_description::CoSimulation;
use crate::fmu::Fmu;
use crate::instance::SavedState;
use crate::ssp::SystemSpec;
use crate::Error;

/// [`super::Options::step_control`]: the bounds and tolerance of the variable step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepControl {
    /// Bound of every connection's change over a step, relative to `1 + |u|`.
    pub tolerance: f64,
    /// Smallest step [s]: a step this small is accepted whatever its error.
    pub min_step: f64,
    /// Largest step [s].
    pub max_step: f64,
    /// A row at every accepted step too, not only at the output points.
    pub record_steps: bool,
    pub estimator: Estimator,
    /// `(component, period [s])`: components stepped only at their own instants
    /// `start + k·period` (the module's doc).
    pub sample_periods: Vec<(String, f64)>,
}

/// How a step's error is estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Estimator {
    /// The change of every connected value over the step (one FMU step per try; works
    /// without rollback).
    #[default]
    InputChange,
    /// The step against two half steps (Richardson): the difference of every Real output,
    /// the local error of the coupling itself; three FMU steps per try, the half steps'
    /// result kept. Needs rollback.
    StepDoubling,
}

impl std::str::FromStr for Estimator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace(['-', '_'], "").as_str() {
            "inputchange" => Ok(Estimator::InputChange),
            "stepdoubling" => Ok(Estimator::StepDoubling),
            _ => Err(format!(
                "unknown step error estimate {s:?}: input-change or step-doubling{}",
                crate::suggest::did_you_mean(s, ["input-change", "step-doubling"])
            )),
        }
    }
}

impl StepControl {
    pub(super) fn check(&self) -> Result<(), String> {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(format!("tolerance {} must be a number > 0", self.tolerance));
        }
        if !(self.min_step > 0.0 && self.min_step <= self.max_step && self.max_step.is_finite()) {
            return Err(format!(
                "need 0 < min step <= max step, got {} and {}",
                self.min_step, self.max_step
            ));
        }
        Ok(())
    }
}

/// What [`Simulation::run`] does under step control, kept by the simulation.
pub(super) struct Controlled {
    pub(super) control: StepControl,
    /// Can every component that is not sampled roll back?
    pub(super) rollback: bool,
    states: Vec<SavedState>,
    /// Per unit (component): its sample period [s] when it is sampled.
    sampled: Vec<Option<f64>>,
}

/// A sampled component's next instant `start + k·period`.
struct Instant {
    unit: usize,
    period: f64,
    k: u64,
}

impl Instant {
    fn time(&self, start: f64) -> f64 {
        start + self.k as f64 * self.period
    }
}

impl Controlled {
    /// [`Options::step_control`] checked against the system: Jacobi only; the sampled
    /// components (those that cannot vary their step, at `step`, and those the options
    /// name); rollback when every other component can get and set its state (and none
    /// runs isolated, whose host does not carry states).
    pub(super) fn plan(
        spec: &SystemSpec,
        options: &Options,
        algorithm: Algorithm,
        step: f64,
        fmus: &[Arc<Fmu>],
    ) -> Result<Option<Controlled>, Error> {
        let Some(control) = options.step_control.clone() else {
            return Ok(None);
        };
        control.check().map_err(|e| system_error(spec, e))?;
        if algorithm != Algorithm::Jacobi {
            return Err(system_error(
                spec,
                "step-size control steps every component at once: use the jacobi algorithm",
            ));
        }
        if options.zero_initial_connectors {
            return Err(system_error(
                spec,
                "step-size control and --fmpy-compatible do not mix",
            ));
        }
        let can = |f: &Fmu, flag: fn(&CoSimulation) -> bool| {
            f.description.co_simulation.as_ref().is_some_and(flag)
        };
        let mut sampled: Vec<Option<f64>> = fmus
            .iter()
            .map(|f| (!can(f, |cs| cs.can_handle_variable_communication_step_size)).then_some(step))
            .collect();
        for (component, period) in &control.sample_periods {
            let u = spec
                .components
                .iter()
                .position(|c| &c.name == component)
                .ok_or_else(|| {
                    system_error(
                        spec,
                        format!("sample period: {}", no_component(spec, component)),
                    )
                })?;
            if !(*period > 0.0 && period.is_finite()) {
                return Err(system_error(
                    spec,
                    format!(
                        "sample period of {component}: {period} must be a number of seconds > 0"
                    ),
                ));
            }
            sampled[u] = Some(*period);
        }
        let stepped = || {
            fmus.iter()
                .zip(&sampled)
                .filter(|(_, s)| s.is_none())
                .map(|(f, _)| f)
        };
        let rollback = options.isolation.is_none()
            && stepped().all(|f| can(f, |cs| cs.can_get_and_set_fmu_state));
        if !rollback && control.estimator == Estimator::StepDoubling {
            let why = match stepped().find(|f| !can(f, |cs| cs.can_get_and_set_fmu_state)) {
                Some(f) => format!("{} cannot get and set its state", f.label.display()),
                None => "isolated FMUs do not carry their states across".into(),
            };
            return Err(system_error(
                spec,
                format!(
                    "step doubling rolls every FMU back, and {why}: use --step-error input-change"
                ),
            ));
        }
        Ok(Some(Controlled {
            control,
            rollback,
            states: Vec::new(),
            sampled,
        }))
    }

    fn is_sampled(&self, u: usize) -> bool {
        self.sampled[u].is_some()
    }
}

impl Simulation {
    /// [`Simulation::run`] under step control: rows at `start + k·interval` (the step
    /// times the output interval's multiple) and at the stop time.
    pub(super) fn run_controlled(
        &mut self,
        mut record: impl FnMut(f64, &[f64]) -> Result<(), Error>,
    ) -> Result<Outcome, Error> {
        let mut controlled = self.controlled.take().expect("run under step control");
        let result = self.controlled_steps(&mut controlled, &mut record);
        for (unit, state) in self.units.iter_mut().zip(&mut controlled.states) {
            unit.instance.free_state(state)?;
        }
        self.controlled = Some(controlled);
        let outcome = result?;
        self.terminate_all()?;
        Ok(outcome)
    }

    /// The sampled components' first instants after the start, their inputs taken at the
    /// start; an error for one whose inputs feed through to its outputs.
    fn first_instants(&mut self, controlled: &Controlled) -> Result<Vec<Instant>, Error> {
        let mut instants = Vec::new();
        for (unit, period) in controlled.sampled.iter().enumerate() {
            let Some(period) = *period else { continue };
            if self.units[unit].feeds_through.iter().any(|&f| f) {
                return Err(Error::System {
                    system: self.name.clone(),
                    reason: format!("{} is sampled (every {period} s) and feeds its inputs through to its outputs: a sampled component with direct feedthrough cannot run under step-size control", self.units[unit].name),
                });
            }
            self.gather(unit);
            instants.push(Instant { unit, period, k: 1 });
        }
        Ok(instants)
    }

    /// The sampled components whose instant is `t` (the point just reached): each steps
    /// from its last instant by its period with the inputs it held. `Ok(Err(u))` when
    /// unit `u` ended the simulation, else the units that stepped.
    fn step_sampled(
        &mut self,
        instants: &mut [Instant],
        t: f64,
    ) -> Result<Result<Vec<usize>, usize>, Error> {
        let mut stepped = Vec::new();
        for instant in instants.iter_mut() {
            let due = instant.time(self.start);
            if due > t + 1e-9 * instant.period {
                continue;
            }
            let (from, period) = (due - instant.period, instant.period);
            let unit = &mut self.units[instant.unit];
            unit.inputs.push(&mut unit.instance)?;
            if !self.step_unit(instant.unit, from, period, false)? {
                return Ok(Err(instant.unit));
            }
            let unit = &mut self.units[instant.unit];
            unit.outputs.fetch(&mut unit.instance)?;
            instant.k += 1;
            stepped.push(instant.unit);
        }
        Ok(Ok(stepped))
    }

    /// The point `t` reached by an accepted step: the sampled components due step, the
    /// scenario's events of the point apply (as before a fixed step), the point settles
    /// again where a sampled component stepped, and those take their inputs at `t`.
    /// `Some(u)` when unit `u` ended the simulation.
    fn reach_point(&mut self, instants: &mut [Instant], t: f64) -> Result<Option<usize>, Error> {
        let stepped = match self.step_sampled(instants, t)? {
            Ok(stepped) => stepped,
            Err(u) => return Ok(Some(u)),
        };
        self.scenario_point(self.grid_point(t), t)?;
        if !stepped.is_empty() {
            self.settle(t)?;
            for u in stepped {
                self.gather(u);
            }
        }
        Ok(None)
    }

    /// The last point of the fixed grid `start + k·step` at or before `t` (the scenario
    /// schedules its events on it).
    fn grid_point(&self, t: f64) -> usize {
        ((t - self.start) / self.step + 1e-9).floor().max(0.0) as usize
    }

    fn controlled_steps(
        &mut self,
        controlled: &mut Controlled,
        record: &mut impl FnMut(f64, &[f64]) -> Result<(), Error>,
    ) -> Result<Outcome, Error> {
        let StepControl {
            min_step,
            max_step,
            record_steps,
            estimator,
            ..
        } = controlled.control;
        if controlled.rollback {
            controlled.states = (0..self.units.len())
                .map(|_| SavedState::default())
                .collect();
        }
        let mut instants = self.first_instants(controlled)?;
        self.scenario_point(0, self.start)?;
        let interval = self.step * self.record_every as f64;
        let points = ((self.stop - self.start) / interval - 1e-9).ceil().max(0.0) as usize;
        let (start, stop) = (self.start, self.stop);
        let point = |k: usize| {
            if k >= points {
                stop
            } else {
                start + k as f64 * interval
            }
        };
        let mut values = Vec::with_capacity(self.columns.len());
        self.row(&mut values);
        record(self.start, &values)?;
        let mut outcome = Outcome {
            steps: 0,
            rows: 1,
            end_time: self.start,
            terminated_by: None,
            rejected: 0,
            tried: 0,
        };
        let started = std::time::Instant::now();
        let (mut t, mut next, mut h) = (self.start, 1, self.step.clamp(min_step, max_step));
        let mut attempts = 0usize;
        while next <= points {
            self.check_stop(attempts, t, started)?;
            attempts += 1;
            let output_point = point(next);
            let target = self.next_target(&instants, output_point, t);
            let lands = t + h >= target - 1e-9 * h;
            let step = if lands { target - t } else { h };
            self.save_stepped(controlled)?;
            let saved_outputs = controlled.rollback.then(|| self.outputs_snapshot());
            let (ended, err) = self.try_step(controlled, t, step, &mut outcome)?;
            if let Some(u) = ended {
                outcome.end_time = t;
                self.report_end(u, &mut outcome, &mut values, record)?;
                return Ok(outcome);
            }
            if err > 1.0 && controlled.rollback && step > min_step * (1.0 + 1e-9) {
                self.restore_stepped(controlled)?;
                self.restore_outputs(saved_outputs.expect("saved with rollback"));
                outcome.rejected += 1;
                h = (step * shrink(err, estimator)).max(min_step);
                continue;
            }
            outcome.steps += 1;
            t = if lands { target } else { t + step };
            outcome.end_time = t;
            if let Some(u) = self.reach_point(&mut instants, t)? {
                self.report_end(u, &mut outcome, &mut values, record)?;
                return Ok(outcome);
            }
            let at_point = lands && target >= output_point;
            if at_point || record_steps {
                self.row(&mut values);
                record(t, &values)?;
                outcome.rows += 1;
            }
            next += at_point as usize;
            let grow = if err > 0.0 {
                factor(err, estimator).min(2.0)
            } else {
                2.0
            };
            // A step cut to land on a point says nothing about the size that fits.
            h = (if lands { h.max(step) } else { step } * grow.max(0.2)).clamp(min_step, max_step);
        }
        Ok(outcome)
    }

    /// The next point a step must land on: an output point, a sampled component's
    /// instant or a scenario's event, whichever comes first after `t`.
    fn next_target(&self, instants: &[Instant], output_point: f64, t: f64) -> f64 {
        let event = self.next_event_point(self.grid_point(t));
        instants
            .iter()
            .map(|i| i.time(self.start))
            .chain(event.map(|p| self.start + p as f64 * self.step))
            .fold(output_point, f64::min)
    }

    /// With rollback: every stepped (not sampled) unit's state, before a try.
    fn save_stepped(&mut self, controlled: &mut Controlled) -> Result<(), Error> {
        if !controlled.rollback {
            return Ok(());
        }
        let units = self.units.iter_mut().zip(&mut controlled.states);
        for ((unit, state), sampled) in units.zip(&controlled.sampled) {
            if sampled.is_none() {
                unit.instance.save_state(state)?;
            }
        }
        Ok(())
    }

    /// Every stepped unit back to the state [`Self::save_stepped`] saved.
    fn restore_stepped(&mut self, controlled: &Controlled) -> Result<(), Error> {
        let units = self.units.iter_mut().zip(&controlled.states);
        for ((unit, state), sampled) in units.zip(&controlled.sampled) {
            if sampled.is_none() {
                unit.instance.restore_state(state)?;
            }
        }
        Ok(())
    }

    /// One try of the step from `t` of `step` under the chosen estimate: the unit that
    /// ended the simulation, if one did, and the error (1 on the tolerance).
    fn try_step(
        &mut self,
        controlled: &Controlled,
        t: f64,
        step: f64,
        outcome: &mut Outcome,
    ) -> Result<(Option<usize>, f64), Error> {
        let tolerance = controlled.control.tolerance;
        match controlled.control.estimator {
            Estimator::InputChange => {
                let held = self.held_inputs(controlled);
                outcome.tried += 1;
                let ended = self.jacobi_step(t, step, Some(controlled))?;
                if ended.is_none() {
                    self.settle(t + step)?;
                }
                let err = self.extrapolation_error(controlled, &held, tolerance);
                Ok((ended, err))
            }
            Estimator::StepDoubling => self.doubling_step(controlled, t, step, tolerance, outcome),
        }
    }

    /// [`Estimator::StepDoubling`]: the step of `h` from `t` (the FMUs saved before it),
    /// rolled back, then two of `h/2`; the half steps' result is kept. The unit that ended
    /// the simulation, if one did, and the error.
    fn doubling_step(
        &mut self,
        controlled: &Controlled,
        t: f64,
        h: f64,
        tolerance: f64,
        outcome: &mut Outcome,
    ) -> Result<(Option<usize>, f64), Error> {
        let before = self.outputs_snapshot();
        self.held_inputs(controlled);
        outcome.tried += 1;
        if let Some(u) = self.jacobi_step(t, h, Some(controlled))? {
            return Ok((Some(u), 0.0));
        }
        self.settle(t + h)?;
        let whole: Vec<Vec<f64>> = self.units.iter().map(|u| u.outputs.real.clone()).collect();
        self.restore_stepped(controlled)?;
        self.restore_outputs(before);
        for k in 0..2 {
            let from = t + k as f64 * h / 2.0;
            let size = if k == 0 { h / 2.0 } else { t + h - from };
            self.held_inputs(controlled);
            outcome.tried += 1;
            if let Some(u) = self.jacobi_step(from, size, Some(controlled))? {
                return Ok((Some(u), 0.0));
            }
            self.settle(from + size)?;
        }
        let mut err: f64 = 0.0;
        for (unit, whole) in self.units.iter().zip(&whole) {
            for (half, one) in unit.outputs.real.iter().zip(whole) {
                err = err.max((half - one).abs() / (tolerance * (1.0 + half.abs())));
            }
        }
        Ok((None, err))
    }

    /// Every stepped unit's Real inputs from the current outputs, as they are held over a
    /// step (a sampled unit keeps those of its last instant).
    fn held_inputs(&mut self, controlled: &Controlled) -> Vec<Vec<f64>> {
        (0..self.units.len())
            .map(|u| {
                if !controlled.is_sampled(u) {
                    self.gather(u);
                }
                self.units[u].inputs.real.clone()
            })
            .collect()
    }

    /// `max |u(t + H) − u(t)| / (tol·(1 + |u(t)|))` over the Real connections into the
    /// stepped units.
    fn extrapolation_error(
        &self,
        controlled: &Controlled,
        held: &[Vec<f64>],
        tolerance: f64,
    ) -> f64 {
        let mut err: f64 = 0.0;
        for (u, (unit, held)) in self.units.iter().zip(held).enumerate() {
            if controlled.is_sampled(u) {
                continue;
            }
            for l in &unit.real_links {
                let now = self.units[l.from].outputs.real[l.from_index] * l.factor + l.offset;
                let before = held[l.to_index];
                err = err.max((now - before).abs() / (tolerance * (1.0 + before.abs())));
            }
        }
        err
    }

    fn restore_outputs(&mut self, saved: Vec<SignalValues>) {
        for (unit, values) in self.units.iter_mut().zip(saved) {
            unit.outputs.restore(values);
        }
    }

    /// One Jacobi step from `t` of `h`: the inputs as gathered pushed, every step started
    /// before any is waited for (isolated FMUs step at once), outputs fetched; under step
    /// control the sampled units are left to [`Self::step_sampled`]. `Some(u)` when unit
    /// `u` ended the simulation.
    pub(super) fn jacobi_step(
        &mut self,
        t: f64,
        h: f64,
        controlled: Option<&Controlled>,
    ) -> Result<Option<usize>, Error> {
        let stepped = |u: usize| controlled.is_none_or(|c| !c.is_sampled(u));
        for (u, unit) in self.units.iter_mut().enumerate() {
            if stepped(u) {
                unit.inputs.push(&mut unit.instance)?;
            }
        }
        for (u, unit) in self.units.iter_mut().enumerate() {
            if stepped(u) {
                unit.instance.start_step(t, h);
            }
        }
        let mut ended = None;
        for u in (0..self.units.len()).filter(|&u| stepped(u)) {
            if !self.step_unit(u, t, h, true)? && ended.is_none() {
                ended = Some(u);
            }
        }
        for (u, unit) in self.units.iter_mut().enumerate() {
            if stepped(u) {
                unit.outputs.fetch(&mut unit.instance)?;
            }
        }
        Ok(ended)
    }
}

/// The step's factor for an error `err` (1 on the tolerance): the input change grows
/// with `h` (first order), the step-doubling difference with `h²` (a first-order
/// coupling's local error); 0.9 for safety.
fn factor(err: f64, estimator: Estimator) -> f64 {
    match estimator {
        Estimator::InputChange => 0.9 / err,
        Estimator::StepDoubling => 0.9 / err.sqrt(),
    }
}

/// The factor of a rejected step, at least 0.2.
fn shrink(err: f64, estimator: Estimator) -> f64 {
    factor(err, estimator).max(0.2)
}
