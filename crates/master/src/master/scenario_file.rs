//! Scenario files: YAML or JSON (JSON is read as the YAML it is), in libcosim's format
//! with two additions of ours.
//!
//! ```yaml
//! description: the left drive weakens, then a wet section   # optional
//! defaults: { model: robot, action: override }               # optional, per event key
//! events:
//!   - { time: 20, variable: drive_gain_left, value: 0.7 }
//!   - { time: 40, variable: slip_scale_left, action: ramp, value: 2, duration: 5 }
//!   - { time: 60, variable: slip_scale_left, action: reset }
//!   - { time: 30, model: sensors, variable: heading_bias, action: bias, value: 0.0175, duration: 10 }
//! end: 90                                                    # optional
//! ```
//!
//! libcosim's keys mean what they mean there: `time` [s] after the run's start, `model`
//! (the component), `variable`, `action` `override` (the value replaces the variable's),
//! `bias` (the value is added to it) or `reset` (the variable is released: its own value,
//! or its connection's, again), `value` (not for `reset`), and `end` [s]: there every
//! modification still in force is released, as libcosim's scenario manager does when it
//! finishes. Ours: the action `ramp` (from the value in force to `value`, linearly over
//! `duration`, then held), and `duration` on `override` and `bias`, after which the
//! variable is released. One difference: a file without `end` keeps its modifications to
//! the stop time here, where libcosim releases them one step after its last event.
//!
//! Every key is checked: an unknown one (a typo) is refused, as are a missing `time` or
//! `value`, an unknown action, a negative or non-finite time, value or duration.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::scenario::{Action, Event, Scenario};
use crate::ssp::ParameterValue;
use crate::Error;

/// Largest scenario file read (a scenario of 100,000 events is a few MiB).
const MAX_SCENARIO_BYTES: u64 = 64 << 20;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    description: Option<String>,
    #[serde(default)]
    defaults: Defaults,
    events: Vec<EventEntry>,
    end: Option<f64>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Defaults {
    model: Option<String>,
    variable: Option<String>,
    action: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventEntry {
    time: f64,
    model: Option<String>,
    variable: Option<String>,
    action: Option<String>,
    value: Option<serde_yaml::Value>,
    duration: Option<f64>,
}

fn invalid(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("scenario {}: {reason}", path.display()))
}

/// A YAML scalar as the typed value a binding has: a Boolean, an Integer when it fits
/// 32 bits, a Real, or text (an enumeration item's name, digits of a larger integer).
fn scalar(value: &serde_yaml::Value) -> Option<ParameterValue> {
    use serde_yaml::Value as Y;
    match value {
        Y::Bool(b) => Some(ParameterValue::Boolean(*b)),
        Y::Number(n) => match n.as_i64() {
            Some(i) => Some(
                i32::try_from(i)
                    .map(ParameterValue::Integer)
                    .unwrap_or_else(|_| ParameterValue::Text(i.to_string())),
            ),
            None => n.as_f64().map(ParameterValue::Real),
        },
        Y::String(s) => Some(ParameterValue::Text(s.clone())),
        _ => None,
    }
}

/// Reads a scenario file; every event checked for what can be checked without the
/// system (names and types are checked when a run resolves it).
pub fn read(path: &Path) -> Result<Scenario, Error> {
    use std::io::Read;
    let mut bytes = Vec::new();
    crate::input::open(path)?
        .take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|reason| Error::File {
            path: path.to_owned(),
            reason,
        })?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(invalid(
            path,
            format!(
                "larger than {} MiB; refusing to read it",
                MAX_SCENARIO_BYTES >> 20
            ),
        ));
    }
    let text = String::from_utf8(bytes).map_err(|_| invalid(path, "not UTF-8 text"))?;
    parse(&text, path)
}

/// [`read`] of a scenario's text; `path` names it in messages.
pub fn parse(text: &str, path: &Path) -> Result<Scenario, Error> {
    let file: File = serde_yaml::from_str(text).map_err(|e| invalid(path, e))?;
    let mut events = Vec::with_capacity(file.events.len());
    for (k, e) in file.events.into_iter().enumerate() {
        let at = |reason: String| invalid(path, format!("event {}: {reason}", k + 1));
        let pick = |own: Option<String>, default: &Option<String>, key: &str| {
            own.or_else(|| default.clone())
                .ok_or_else(|| at(format!("no {key}, in the event or in defaults")))
        };
        let component = pick(e.model, &file.defaults.model, "model")?;
        let variable = pick(e.variable, &file.defaults.variable, "variable")?;
        let action = pick(e.action, &file.defaults.action, "action")?;
        if !(e.time.is_finite() && e.time >= 0.0) {
            return Err(at(format!(
                "time {}: expected seconds >= 0 after the run's start",
                e.time
            )));
        }
        if let Some(d) = e.duration {
            if !(d.is_finite() && d > 0.0) {
                return Err(at(format!("duration {d}: expected seconds > 0")));
            }
        }
        let value = || -> Result<ParameterValue, Error> {
            let raw = e
                .value
                .as_ref()
                .ok_or_else(|| at(format!("{action} needs a value")))?;
            let v = scalar(raw).ok_or_else(|| {
                at(format!(
                    "value {raw:?}: expected a number, true/false or text"
                ))
            })?;
            if matches!(v, ParameterValue::Real(x) if !x.is_finite()) {
                return Err(at(format!("value {}: not a finite number", v.text())));
            }
            Ok(v)
        };
        let number = |v: ParameterValue| match v {
            ParameterValue::Real(x) => Ok(x),
            ParameterValue::Integer(n) => Ok(f64::from(n)),
            other => Err(at(format!(
                "{action} takes a number, not {:?}",
                other.text()
            ))),
        };
        let action = match action.as_str() {
            "override" => Action::Override(value()?),
            "bias" => Action::Bias(number(value()?)?),
            "ramp" => {
                if e.duration.is_none() {
                    return Err(at("ramp needs a duration (its length, s)".into()));
                }
                Action::Ramp(number(value()?)?)
            }
            "reset" => {
                if e.value.is_some() || e.duration.is_some() {
                    return Err(at("reset takes neither value nor duration".into()));
                }
                Action::Reset
            }
            other => {
                return Err(at(format!(
                    "unknown action {other:?}: override, bias, ramp or reset{}",
                    crate::suggest::did_you_mean(other, ["override", "bias", "ramp", "reset"])
                )))
            }
        };
        events.push(Event {
            time: e.time,
            component,
            variable,
            action,
            duration: e.duration,
        });
    }
    if let Some(end) = file.end {
        if !(end.is_finite() && end >= 0.0) {
            return Err(invalid(
                path,
                format!("end {end}: expected seconds >= 0 after the run's start"),
            ));
        }
    }
    Ok(Scenario {
        file: PathBuf::from(path),
        description: file.description,
        events,
        end: file.end,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<Scenario, Error> {
        parse(text, Path::new("s.yaml"))
    }

    #[test]
    fn libcosim_json_with_defaults_reads_as_its_yaml() {
        let json = r#"{ "description": "d", "defaults": { "model": "robot", "action": "override" },
            "events": [ { "time": 5, "variable": "drive_gain_left", "value": 0.7 },
                        { "time": 6.5, "variable": "u", "action": "bias", "value": -1 },
                        { "time": 7, "model": "c", "variable": "fnn_enabled", "value": false },
                        { "time": 8, "variable": "u", "action": "reset" } ],
            "end": 10 }"#;
        let yaml = "description: d\ndefaults: {model: robot, action: override}\nevents:\n  - {time: 5, variable: drive_gain_left, value: 0.7}\n  - {time: 6.5, variable: u, action: bias, value: -1}\n  - {time: 7, model: c, variable: fnn_enabled, value: false}\n  - {time: 8, variable: u, action: reset}\nend: 10\n";
        let (a, b) = (parse_str(json).unwrap(), parse_str(yaml).unwrap());
        assert_eq!(format!("{:?}", a.events), format!("{:?}", b.events));
        assert_eq!(a.end, Some(10.0));
        assert_eq!(a.events[0].component, "robot");
        assert!(
            matches!(a.events[0].action, Action::Override(ParameterValue::Real(x)) if x == 0.7)
        );
        assert!(matches!(a.events[1].action, Action::Bias(x) if x == -1.0));
        assert!(matches!(
            a.events[2].action,
            Action::Override(ParameterValue::Boolean(false))
        ));
        assert_eq!(a.events[2].component, "c");
        assert!(matches!(a.events[3].action, Action::Reset));
    }

    #[test]
    fn ramp_and_duration_are_ours() {
        let s = parse_str(
            "events:\n  - {time: 1, model: m, variable: v, action: ramp, value: 2, duration: 4}\n  - {time: 2, model: m, variable: w, action: override, value: 1, duration: 0.5}\n",
        )
        .unwrap();
        assert!(matches!(s.events[0].action, Action::Ramp(x) if x == 2.0));
        assert_eq!(s.events[0].duration, Some(4.0));
        assert_eq!(s.events[1].duration, Some(0.5));
        assert_eq!(s.end, None);
    }

    #[test]
    fn broken_events_are_refused_with_their_number_and_reason() {
        let cases = [
            (
                "events: [{time: 1, model: m, variable: v, valeu: 2, action: override}]",
                "unknown field `valeu`",
            ),
            (
                "events: [{model: m, variable: v, value: 2, action: override}]",
                "missing field `time`",
            ),
            (
                "events: [{time: 1, variable: v, value: 2, action: override}]",
                "event 1: no model",
            ),
            (
                "events: [{time: 1, model: m, variable: v, value: 2}]",
                "event 1: no action",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: overide, value: 2}]",
                "did you mean \"override\"",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: override}]",
                "override needs a value",
            ),
            (
                "events: [{time: -1, model: m, variable: v, action: reset}]",
                "time -1",
            ),
            (
                "events: [{time: .nan, model: m, variable: v, action: reset}]",
                "time NaN",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: ramp, value: 2}]",
                "ramp needs a duration",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: bias, value: 2, duration: 0}]",
                "duration 0",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: bias, value: true}]",
                "bias takes a number",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: override, value: .inf}]",
                "not a finite number",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: reset, value: 1}]",
                "reset takes neither",
            ),
            (
                "events: [{time: 1, model: m, variable: v, action: override, value: [1]}]",
                "expected a number",
            ),
            ("events: []\nend: -2", "end -2"),
            ("evnts: []", "unknown field `evnts`"),
            ("{", "s.yaml"),
        ];
        for (text, expected) in cases {
            let message = parse_str(text).expect_err(text).to_string();
            assert!(message.contains(expected), "{text}: {message}");
            assert!(message.starts_with("scenario s.yaml: "), "{message}");
        }
    }

    #[test]
    fn a_missing_or_oversized_file_is_a_clear_error() {
        let missing = read(Path::new("/nonexistent/s.yaml")).unwrap_err();
        assert!(
            missing.to_string().contains("/nonexistent/s.yaml"),
            "{missing}"
        );
        let dir = read(Path::new("/")).unwrap_err();
        assert!(dir.to_string().contains("not a regular file"), "{dir}");
    }
}
