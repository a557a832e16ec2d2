//! Scenarios: timed changes of a system's inputs and tunable parameters during a run
//! (a sensor that sticks, a drive that weakens), read from a file by
//! [`super::scenario_file`] and applied by the master at communication points.
//!
//! - **When.** An event at `time` (seconds after the run's start) takes effect at the
//!   first communication point at or after it, before the step that starts there; one
//!   between two points is said so (a warning, and in the result's header). An event at
//!   or after the stop time never applies, and is said so too.
//! - **What.** `override` replaces the variable's value, `bias` adds to it, `ramp` goes
//!   linearly from the value in force to its target over its duration and holds it,
//!   `reset` releases the variable; `duration` releases an override or bias by itself.
//!   A later event on a variable replaces the earlier one's modification (a bias is
//!   added to the variable's own value, not to an override), as in libcosim.
//! - **How.** A connected input keeps its connection: a bias is added to the
//!   connection's offset (so Gauss-Seidel still hands it the value of this step), an
//!   override or ramp holds the connection aside while it lasts and writes the input.
//!   An unconnected input or a tunable parameter is set on the FMU when it changes
//!   (and at every point of a ramp); released, it gets back the value read from the FMU
//!   before its first change.
//! - **Which variables.** Inputs, and parameters of variability `tunable` (a fixed one
//!   cannot change once initialized, FMI 2.0 §4.2.4: set it with `--param`). Outputs are
//!   refused: libcosim's output modifiers are not supported.

use std::path::{Path, PathBuf};

use super::parameters::system_error;
use super::signals::{Bank, Link, RealLink};
use super::{Simulation, Unit};
use crate::fmu::Value;
use crate::ssp::{ParameterValue, SystemSpec};
use crate::Error;
use checks::{event_line, resolve_event, Refused};

mod checks;

/// A scenario as read from its file.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub file: PathBuf,
    pub description: Option<String>,
    pub events: Vec<Event>,
    /// libcosim's `end` [s after the start]: every modification still in force is
    /// released there (or one step after the last event, if that is later).
    pub end: Option<f64>,
}

impl Scenario {
    /// Reads a scenario file (YAML or JSON, libcosim's format and ours).
    pub fn load(path: &Path) -> Result<Scenario, Error> {
        super::scenario_file::read(path)
    }
}

#[derive(Clone, Debug)]
pub struct Event {
    /// Seconds after the run's start.
    pub time: f64,
    pub component: String,
    pub variable: String,
    pub action: Action,
    /// An override or bias is released this many seconds after it took effect; a ramp
    /// lasts this long.
    pub duration: Option<f64>,
}

#[derive(Clone, Debug)]
pub enum Action {
    Override(ParameterValue),
    Bias(f64),
    /// To this value, over the event's duration.
    Ramp(f64),
    Reset,
}

impl Action {
    fn text(&self) -> String {
        match self {
            Action::Override(v) => format!("override {}", v.text()),
            Action::Bias(b) => format!("bias {b}"),
            Action::Ramp(to) => format!("ramp to {to}"),
            Action::Reset => "reset".into(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Scalar {
    fn real(self) -> f64 {
        match self {
            Scalar::Real(x) => x,
            Scalar::Integer(n) => f64::from(n),
            Scalar::Boolean(b) => f64::from(u8::from(b)),
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Change {
    Set(Scalar),
    Bias(f64),
    Ramp { to: f64, seconds: f64 },
    Release,
}

#[derive(Clone, Copy, Debug)]
enum Active {
    Set,
    Bias,
    Ramp {
        from: f64,
        to: f64,
        since: f64,
        seconds: f64,
    },
}

/// One variable a scenario changes.
struct Target {
    unit: usize,
    vr: u32,
    bank: Bank,
    /// Its index in the unit's inputs of its bank when a connection feeds it.
    connected: Option<usize>,
    /// Its own value, read before its first change (unconnected variables).
    own: Option<Scalar>,
    active: Option<Active>,
    /// The connections into it, held aside while an override or ramp replaces them.
    held_real: Vec<RealLink>,
    held: Vec<Link>,
    /// The offset of the connection into it before a bias changed it.
    link_offset: Option<f64>,
}

#[derive(Clone, Copy, Debug)]
struct Scheduled {
    /// The communication point: `start + point·step`.
    point: usize,
    target: usize,
    change: Change,
}

/// A scenario resolved against a simulation's components, applied by
/// [`Simulation::scenario_point`].
pub(super) struct Runtime {
    targets: Vec<Target>,
    schedule: Vec<Scheduled>,
    next: usize,
    /// libcosim's end: every target released at this point.
    end_point: Option<usize>,
    /// What the run's result says of the scenario: one line each.
    notes: Vec<String>,
}

/// The index of the first communication point at or after `seconds` past the start,
/// and whether the time is on the grid (within 1e-9 of a step).
fn point_of(seconds: f64, step: f64) -> (usize, bool) {
    let ratio = seconds / step;
    if (ratio - ratio.round()).abs() <= 1e-9 * ratio.max(1.0) {
        (ratio.round() as usize, true)
    } else {
        (ratio.ceil() as usize, false)
    }
}

/// A time for a note, to the nanosecond (`201·0.01` is 2.0100000000000002).
fn seconds(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

fn scalar(v: Value) -> Option<Scalar> {
    match v {
        Value::Real(x) => Some(Scalar::Real(x)),
        Value::Integer(n) => Some(Scalar::Integer(n)),
        Value::Boolean(b) => Some(Scalar::Boolean(b)),
        Value::String(_) | Value::Binary(_) => None,
    }
}

impl Runtime {
    /// Checks every event against the system (components, variables, causality,
    /// variability, types, ranges) and schedules it on the communication grid.
    pub(super) fn resolve(
        scenario: &Scenario,
        spec: &SystemSpec,
        units: &[Unit],
        (start, stop, step): (f64, f64, f64),
    ) -> Result<Runtime, Error> {
        let file = scenario.file.display().to_string();
        let mut notes = vec![match &scenario.description {
            Some(d) => format!("scenario {file}: {}", d.replace(['\n', '\r'], " ")),
            None => format!("scenario {file}"),
        }];
        let mut targets: Vec<Target> = Vec::new();
        let mut schedule = Vec::new();
        let (steps, _) = point_of(stop - start, step);
        let mut last_point = None;
        for (k, e) in scenario.events.iter().enumerate() {
            let what = format!("{}.{}", e.component, e.variable);
            let refuse = |e: Refused| match e {
                Refused::Because(reason) => system_error(
                    spec,
                    format!("scenario {file}: event {} ({what}): {reason}", k + 1),
                ),
                Refused::Error(e) => e,
            };
            let (target, change) = resolve_event(e, spec, units, &mut targets).map_err(refuse)?;
            let (point, on_grid) = point_of(e.time, step);
            let at = start + point as f64 * step;
            let mut line = event_line(k, e, &what, start);
            if point >= steps {
                line += ", at or after the stop time: never applied";
                crate::diagnostics::report(format!("warning: scenario {file}: {line}"));
                notes.push(line);
                continue;
            }
            if !on_grid {
                line += &format!(
                    ", between communication points: applied at the next one, t = {} s",
                    seconds(at)
                );
                crate::diagnostics::report(format!("note: scenario {file}: {line}"));
            }
            notes.push(line);
            schedule.push(Scheduled {
                point,
                target,
                change,
            });
            last_point = last_point.max(Some(point));
            if let (Action::Override(_) | Action::Bias(_), Some(d)) = (&e.action, e.duration) {
                // Released `d` after it took effect, on the grid as any event.
                let (release, _) = point_of((at - start) + d, step);
                schedule.push(Scheduled {
                    point: release,
                    target,
                    change: Change::Release,
                });
            }
        }
        // Stable: events of one point apply in the file's order.
        schedule.sort_by_key(|s| s.point);
        let end_point = scenario.end.map(|end| {
            let (point, _) = point_of(end, step);
            let point = point.max(last_point.map_or(0, |p| p + 1));
            notes.push(format!(
                "end at t = {} s: every modification still in force released at t = {} s",
                seconds(start + end),
                seconds(start + point as f64 * step)
            ));
            point
        });
        Ok(Runtime {
            targets,
            schedule,
            next: 0,
            end_point,
            notes,
        })
    }

    pub(super) fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Applies what falls on communication point `point` (time `t`), before its step;
    /// whether anything changed.
    fn at_point(&mut self, point: usize, t: f64, units: &mut [Unit]) -> Result<bool, Error> {
        let mut changed = false;
        if self.end_point.is_some_and(|end| end <= point) {
            // Once: step-size control reaches a grid point more than once.
            self.end_point = None;
            for target in 0..self.targets.len() {
                self.change(target, Change::Release, t, units)?;
            }
            changed = true;
        }
        while let Some(&s) = self.schedule.get(self.next) {
            if s.point > point {
                break;
            }
            self.next += 1;
            self.change(s.target, s.change, t, units)?;
            changed = true;
        }
        for target in &mut self.targets {
            if let Some(Active::Ramp {
                from,
                to,
                since,
                seconds,
            }) = target.active
            {
                let done = ((t - since) / seconds).min(1.0);
                if done >= 1.0 {
                    target.active = Some(Active::Set);
                }
                target.write(Scalar::Real(from + (to - from) * done), units)?;
                changed = true;
            }
        }
        Ok(changed)
    }

    fn change(
        &mut self,
        target: usize,
        change: Change,
        t: f64,
        units: &mut [Unit],
    ) -> Result<(), Error> {
        let target = &mut self.targets[target];
        if target.connected.is_none() && target.own.is_none() {
            target.own = Some(target.read(units)?);
        }
        match change {
            Change::Set(x) => {
                target.active = Some(Active::Set);
                target.write(x, units)
            }
            Change::Ramp { to, seconds } => {
                let from = target.current(units)?;
                target.active = Some(Active::Ramp {
                    from,
                    to,
                    since: t,
                    seconds,
                });
                Ok(())
            }
            Change::Bias(b) => {
                target.active = Some(Active::Bias);
                match target.connected {
                    Some(_) => {
                        target.restore_links(units);
                        target.bias_links(b, units);
                        Ok(())
                    }
                    None => {
                        let biased = match target.own.expect("read above") {
                            Scalar::Integer(n) => Scalar::Integer(n.saturating_add(b as i32)),
                            own => Scalar::Real(own.real() + b),
                        };
                        target.write(biased, units)
                    }
                }
            }
            Change::Release => {
                if target.active.take().is_none() {
                    return Ok(());
                }
                match target.connected {
                    Some(_) => {
                        target.restore_links(units);
                        target.bias_links(0.0, units);
                        Ok(())
                    }
                    None => target.write(target.own.expect("read above"), units),
                }
            }
        }
    }
}

impl Target {
    /// The variable's value as the FMU holds it.
    fn read(&self, units: &mut [Unit]) -> Result<Scalar, Error> {
        let instance = &mut units[self.unit].instance;
        Ok(match self.bank {
            Bank::Real => {
                let mut x = [0.0];
                instance.get_real(&[self.vr], &mut x)?;
                Scalar::Real(x[0])
            }
            Bank::Integer => {
                let mut n = [0];
                instance.get_integer(&[self.vr], &mut n)?;
                Scalar::Integer(n[0])
            }
            Bank::Boolean => {
                let mut b = [false];
                instance.get_boolean(&[self.vr], &mut b)?;
                Scalar::Boolean(b[0])
            }
        })
    }

    /// The value in force: what the input was last handed, or the FMU's.
    fn current(&self, units: &mut [Unit]) -> Result<f64, Error> {
        match self.connected {
            Some(i) => Ok(units[self.unit].inputs.get((self.bank, i))),
            None => Ok(self.read(units)?.real()),
        }
    }

    /// Puts `x` in force: into the input (its connections held aside), or onto the FMU.
    fn write(&mut self, x: Scalar, units: &mut [Unit]) -> Result<(), Error> {
        let unit = &mut units[self.unit];
        match self.connected {
            Some(i) => {
                let held = unit.real_links.iter().filter(|l| l.to_index == i);
                if self.bank == Bank::Real {
                    self.held_real.extend(held);
                    unit.real_links.retain(|l| l.to_index != i);
                }
                let slot = (self.bank, i);
                self.held
                    .extend(unit.links.iter().filter(|l| l.to_slot == slot));
                unit.links.retain(|l| l.to_slot != slot);
                match x {
                    Scalar::Real(v) => unit.inputs.real[i] = v,
                    Scalar::Integer(n) => unit.inputs.integer[i] = n,
                    Scalar::Boolean(b) => unit.inputs.boolean[i] = b,
                }
                Ok(())
            }
            None => {
                let vr = [self.vr];
                match x {
                    Scalar::Real(v) => unit.instance.set_real(&vr, &[v]),
                    Scalar::Integer(n) => unit.instance.set_integer(&vr, &[n]),
                    Scalar::Boolean(b) => unit.instance.set_boolean(&vr, &[b]),
                }
            }
        }
    }

    /// Gives the connections held aside back to the input.
    fn restore_links(&mut self, units: &mut [Unit]) {
        let unit = &mut units[self.unit];
        unit.real_links.append(&mut self.held_real);
        unit.links.append(&mut self.held);
    }

    /// Makes the bias added to the offset of the connection into the input `b` (an
    /// input has one): its own offset plus `b`, so a release restores it bit for bit.
    fn bias_links(&mut self, b: f64, units: &mut [Unit]) {
        let Some(i) = self.connected else { return };
        let unit = &mut units[self.unit];
        let offset = unit
            .real_links
            .iter_mut()
            .filter(|l| l.to_index == i)
            .map(|l| &mut l.offset)
            .chain(
                unit.links
                    .iter_mut()
                    .filter(|l| l.to_slot == (Bank::Real, i))
                    .map(|l| &mut l.offset),
            )
            .next();
        if let Some(offset) = offset {
            let own = *self.link_offset.get_or_insert(*offset);
            *offset = if b == 0.0 { own } else { own + b };
        }
    }
}

impl Simulation {
    /// The scenario's part of communication point `point` (time `t`): called by the
    /// stepping loop before each step. When something changed, the outputs that feed
    /// through from inputs are settled again, so a change of a direct-feedthrough
    /// component's input reaches its consumers at this point, not one step later.
    pub(super) fn scenario_point(&mut self, point: usize, t: f64) -> Result<(), Error> {
        let changed = match &mut self.scenario {
            Some(runtime) => runtime.at_point(point, t, &mut self.units)?,
            None => false,
        };
        // With zero initial connectors the first step keeps its zeros.
        if changed && !self.zero_first_step {
            self.settle(t)?;
        }
        Ok(())
    }

    /// The first grid point after `point` where the scenario changes something (an
    /// event, a release, its end): step-size control lands on it.
    pub(super) fn next_event_point(&self, point: usize) -> Option<usize> {
        let runtime = self.scenario.as_ref()?;
        let scheduled = runtime.schedule[runtime.next..]
            .iter()
            .map(|s| s.point)
            .find(|&p| p > point);
        let end = runtime.end_point.filter(|&p| p > point);
        scheduled.into_iter().chain(end).min()
    }

    /// What the run's result should say of its scenario, one line each (empty without
    /// one): the file, each event and the communication point it applies at.
    pub fn scenario_notes(&self) -> &[String] {
        self.scenario.as_ref().map_or(&[], |s| s.notes())
    }
}
