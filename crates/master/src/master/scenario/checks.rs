//! A scenario's events checked against the system ([`super::Runtime::resolve`]): the
//! component and variable each names, whether it may change during the run, the change
//! converted and range-checked, and its target.

use super::super::parameters::{convert, kind_of, no_component, outside_range};
use super::super::signals::Bank;
use super::super::Unit;
use super::{scalar, seconds, Action, Change, Event, Target};
use crate::fmu::{Causality, Fmu, ScalarVariable, Value, Variability, VariableType};
use crate::ssp::SystemSpec;
use crate::Error;

/// Why [`resolve_event`] refused an event: a reason to name with the event, or the
/// system's own error.
pub(super) enum Refused {
    Because(String),
    Error(Error),
}

impl From<String> for Refused {
    fn from(reason: String) -> Refused {
        Refused::Because(reason)
    }
}

/// Event `e`'s component, variable and change against the system: the index of its
/// target in `targets` (added when new) and what it does.
pub(super) fn resolve_event(
    e: &Event,
    spec: &SystemSpec,
    units: &[Unit],
    targets: &mut Vec<Target>,
) -> Result<(usize, Change), Refused> {
    let u = units
        .iter()
        .position(|unit| unit.name == e.component)
        .ok_or_else(|| no_component(spec, &e.component))?;
    let fmu = &units[u].fmu;
    let v = fmu
        .variable(&e.variable)
        .ok_or_else(|| fmu.no_variable(&e.variable))?;
    modifiable(v)?;
    let kind = kind_of(spec, &e.component, v).map_err(Refused::Error)?;
    let bank = super::super::signals::bank(kind)
        .ok_or_else(|| format!("{} variables are not supported", kind.name()))?;
    let connected = match units[u].inputs.slots.get(&v.name) {
        Some(&(_, index)) if v.causality == Causality::Input => Some(index),
        _ => None,
    };
    let change = event_change(e, fmu, v, kind, connected)?;
    Ok((
        target_of(targets, u, v.value_reference, bank, connected),
        change,
    ))
}

/// `event 3 at t = 4.005 s: robot.motor_time_constant ramp to 0.3 over 1 s`: event `k`
/// (from 0) of the file, for its notes.
pub(super) fn event_line(k: usize, e: &Event, what: &str, start: f64) -> String {
    let mut line = format!(
        "event {} at t = {} s: {what} {}",
        k + 1,
        seconds(start + e.time),
        e.action.text()
    );
    match (&e.action, e.duration) {
        (Action::Override(_) | Action::Bias(_), Some(d)) => line += &format!(" for {d} s"),
        (Action::Ramp(_), Some(d)) => line += &format!(" over {d} s"),
        _ => {}
    }
    line
}

/// Can a scenario change `v` once the run is initialized? Inputs and tunable parameters.
fn modifiable(v: &ScalarVariable) -> Result<(), String> {
    match (v.causality, v.variability) {
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, _) => Err(format!("a {:?} parameter cannot change once the run is initialized (only tunable ones can); set it before the run with --param", v.variability).to_lowercase()),
        (c, _) => Err(format!("the variable is {c:?}, not an input or a tunable parameter (a scenario does not modify outputs)").to_lowercase()),
    }
}

/// What event `e` does to `v` (of type `kind`; `connected` when a connection feeds it),
/// its value converted and checked against the variable's range.
fn event_change(
    e: &Event,
    fmu: &Fmu,
    v: &ScalarVariable,
    kind: VariableType,
    connected: Option<usize>,
) -> Result<Change, String> {
    let check_range = |x: Value| match outside_range(v, &x) {
        Some(range) => Err(format!("{x}: {range}")),
        None => Ok(x),
    };
    Ok(match &e.action {
        Action::Override(value) => {
            let x = convert(fmu, v, kind, value)?;
            Change::Set(scalar(check_range(x)?).expect("a bank's type"))
        }
        Action::Bias(b) => match kind {
            VariableType::Real => Change::Bias(*b),
            VariableType::Integer if connected.is_none() && b.fract() == 0.0 => Change::Bias(*b),
            VariableType::Integer if connected.is_none() => {
                return Err(format!("bias {b} on an Integer variable"))
            }
            _ => {
                return Err(format!(
                    "bias needs a Real variable or an unconnected Integer one, this one is {}{}",
                    kind.name(),
                    if connected.is_some() {
                        " and connected"
                    } else {
                        ""
                    }
                ))
            }
        },
        Action::Ramp(to) => {
            if kind != VariableType::Real {
                return Err(format!(
                    "a ramp needs a Real variable, this one is {}",
                    kind.name()
                ));
            }
            check_range(Value::Real(*to))?;
            Change::Ramp {
                to: *to,
                seconds: e.duration.expect("the reader requires it"),
            }
        }
        Action::Reset => Change::Release,
    })
}

/// The index of the target `(unit, vr, bank)` in `targets`, added when it is new.
fn target_of(
    targets: &mut Vec<Target>,
    unit: usize,
    vr: u32,
    bank: Bank,
    connected: Option<usize>,
) -> usize {
    if let Some(t) = targets
        .iter()
        .position(|t| t.unit == unit && t.vr == vr && t.bank == bank)
    {
        return t;
    }
    targets.push(Target {
        unit,
        vr,
        bank,
        connected,
        own: None,
        active: None,
        held_real: Vec::new(),
        held: Vec::new(),
        link_offset: None,
    });
    targets.len() - 1
}
