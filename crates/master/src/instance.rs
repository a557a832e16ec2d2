//! The instance the master steps, of either standard: one enum over
//! [`crate::fmi2::Instance`] and [`crate::fmi3::Instance`] with the operations the master
//! needs (setup, initialization, the Real/Integer/Boolean banks by value reference, a
//! communication step and how it ended, terminate, free), so the master's own code
//! (`master/mod.rs`, `stepping.rs`, `signals.rs`, `parameters.rs`) never asks which
//! standard a component speaks. Each arm keeps its standard's rules: FMI 2.0's
//! `fmi2SetupExperiment` and Discard + `fmi2Terminated`; FMI 3.0's experiment passed to
//! `fmi3EnterInitializationMode`, event mode and early return inside a step.

use crate::fmi2;
use crate::fmi2::binding::{StatusKind, DISCARD, FATAL, OK, WARNING};
use crate::fmi3;
use crate::Error;

pub use crate::fmi3::Stepped;

pub enum Instance {
    V2(fmi2::Instance),
    V3(fmi3::Instance),
}

/// An FMU state saved by [`Instance::save_state`], of the instance that saved it;
/// [`Instance::free_state`] frees it (before the instance is freed).
#[derive(Default)]
pub struct SavedState(Slot);

#[derive(Default)]
enum Slot {
    #[default]
    Empty,
    V2(fmi2::binding::FmuState),
    V3(fmi3::binding::FmuState3),
}

/// The same call on either arm.
macro_rules! each {
    ($self:expr, $i:ident => $body:expr) => {
        match $self {
            Instance::V2($i) => $body,
            Instance::V3($i) => $body,
        }
    };
}

impl Instance {
    pub fn name(&self) -> &str {
        each!(self, i => &i.name)
    }

    pub fn is_fatal(&self) -> bool {
        each!(self, i => i.is_fatal())
    }

    pub fn mark_log(&mut self) {
        match self {
            Instance::V2(i) => i.mark_log(),
            Instance::V3(i) => i.log_mut().mark_log(),
        }
    }

    pub fn messages(&self) -> Vec<crate::calls::LogRecord> {
        match self {
            Instance::V2(i) => i.messages(),
            Instance::V3(i) => i.log().messages(),
        }
    }

    /// The experiment: `fmi2SetupExperiment` now, or what `fmi3EnterInitializationMode`
    /// will pass.
    pub fn setup(&mut self, tolerance: Option<f64>, start: f64, stop: f64) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2SetupExperiment", |i| {
                    i.setup_experiment_with_tolerance(tolerance, start, Some(stop))
                })
                .map(drop),
            Instance::V3(i) => {
                i.setup(tolerance, start, Some(stop));
                Ok(())
            }
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2EnterInitializationMode", |i| {
                    i.enter_initialization_mode()
                })
                .map(drop),
            Instance::V3(i) => i.enter_initialization_mode(),
        }
    }

    /// `Ok(false)` when an FMI 3.0 FMU asked to terminate in the event mode that follows
    /// initialization.
    pub fn exit_initialization_mode(&mut self) -> Result<bool, Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2ExitInitializationMode", |i| {
                    i.exit_initialization_mode()
                })
                .map(|_| true),
            Instance::V3(i) => i.exit_initialization_mode(),
        }
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i.call("fmi2GetReal", |i| i.get_real(vrs, out)).map(drop),
            Instance::V3(i) => i.get_real(vrs, out),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i.call("fmi2SetReal", |i| i.set_real(vrs, values)).map(drop),
            Instance::V3(i) => i.set_real(vrs, values),
        }
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2GetInteger", |i| i.get_integer(vrs, out))
                .map(drop),
            Instance::V3(i) => i.get_integer(vrs, out),
        }
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2SetInteger", |i| i.set_integer(vrs, values))
                .map(drop),
            Instance::V3(i) => i.set_integer(vrs, values),
        }
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2GetBoolean", |i| i.get_boolean(vrs, out))
                .map(drop),
            Instance::V3(i) => i.get_boolean(vrs, out),
        }
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2SetBoolean", |i| i.set_boolean(vrs, values))
                .map(drop),
            Instance::V3(i) => i.set_boolean(vrs, values),
        }
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i
                .call("fmi2SetString", |i| i.set_string(&[vr], &[value]))
                .map(drop),
            Instance::V3(i) => i.set_string(vr, value),
        }
    }

    /// FMI 3.0 only: FMI 2.0 has no Binary variables.
    pub fn set_binary(&mut self, vr: u32, value: &[u8]) -> Result<(), Error> {
        match self {
            Instance::V2(i) => Err(Error::Invalid(format!(
                "{}: FMI 2.0 has no Binary variables",
                i.name
            ))),
            Instance::V3(i) => i.set_binary(vr, value),
        }
    }

    /// Starts the communication step from `t` of `h` (see [`fmi2::Instance::start_step`]).
    pub fn start_step(&mut self, t: f64, h: f64) {
        each!(self, i => i.start_step(t, h))
    }

    /// Steps at once (Gauss-Seidel), as [`Instance::start_step`] + `finish_step`.
    pub fn step(&mut self, t: f64, h: f64) -> Result<Stepped, Error> {
        self.start_step(t, h);
        self.finish_step(t, h)
    }

    /// How the step [`Instance::start_step`] began ended: [`Stepped::Ended`] when the FMU
    /// ended the simulation in it (FMI 2.0: Discard + fmi2Terminated, at
    /// fmi2LastSuccessfulTime; FMI 3.0: terminateSimulation, at lastSuccessfulTime),
    /// with the time it got to when that lies inside the step.
    pub fn finish_step(&mut self, t: f64, h: f64) -> Result<Stepped, Error> {
        match self {
            Instance::V2(i) => finish_fmi2_step(i, t, h),
            Instance::V3(i) => i.finish_step(),
        }
    }

    /// Saves the FMU's state into `saved` (`fmi2GetFMUstate` / `fmi3GetFMUState`, into
    /// the state `saved` already holds after the first call), for a rollback.
    pub fn save_state(&mut self, saved: &mut SavedState) -> Result<(), Error> {
        match (self, &mut saved.0) {
            (Instance::V2(i), slot) => {
                let mut state = match slot {
                    Slot::V2(s) => *s,
                    _ => std::ptr::null_mut(),
                };
                // SAFETY: `state` is NULL or the live state this instance saved before
                // (a SavedState is used with one instance only, and freed by it).
                i.call("fmi2GetFMUstate", |i| unsafe {
                    i.get_fmu_state(&mut state)
                })?;
                *slot = Slot::V2(state);
            }
            (Instance::V3(i), slot) => {
                let mut state = match slot {
                    Slot::V3(s) => *s,
                    _ => std::ptr::null_mut(),
                };
                // SAFETY: `i` is live (the instance's invariant); `state` is NULL or the
                // live state this instance saved before.
                i.call("fmi3GetFMUState", |f, c| unsafe {
                    (f.get_fmu_state)(c, &mut state)
                })?;
                *slot = Slot::V3(state);
            }
        }
        Ok(())
    }

    /// Restores the state [`Instance::save_state`] saved in `saved`.
    pub fn restore_state(&mut self, saved: &SavedState) -> Result<(), Error> {
        match (self, &saved.0) {
            // SAFETY: the state is live: saved by this instance and not freed (only
            // free_state frees it, and empties the slot).
            (Instance::V2(i), Slot::V2(s)) => i
                .call("fmi2SetFMUstate", |i| unsafe { i.set_fmu_state(*s) })
                .map(drop),
            // SAFETY: as above, for FMI 3.0.
            (Instance::V3(i), Slot::V3(s)) => i
                .call("fmi3SetFMUState", |f, c| unsafe {
                    (f.set_fmu_state)(c, *s)
                })
                .map(drop),
            (i, _) => Err(Error::Invalid(format!(
                "{}: no saved state to restore",
                i.name()
            ))),
        }
    }

    /// Frees the state in `saved`, which is empty afterwards.
    pub fn free_state(&mut self, saved: &mut SavedState) -> Result<(), Error> {
        let result = match (self, &mut saved.0) {
            // SAFETY: a live state this instance saved (see restore_state).
            (Instance::V2(i), Slot::V2(s)) => i
                .call("fmi2FreeFMUstate", |i| unsafe { i.free_fmu_state(s) })
                .map(drop),
            // SAFETY: as above, for FMI 3.0.
            (Instance::V3(i), Slot::V3(s)) => i
                .call("fmi3FreeFMUState", |f, c| unsafe {
                    (f.free_fmu_state)(c, s)
                })
                .map(drop),
            _ => Ok(()),
        };
        saved.0 = Slot::Empty;
        result
    }

    pub fn terminate(&mut self) -> Result<(), Error> {
        match self {
            Instance::V2(i) => i.call("fmi2Terminate", |i| i.terminate()).map(drop),
            Instance::V3(i) => i.terminate(),
        }
    }

    pub fn free(self) -> Result<(), Error> {
        each!(self, i => i.free())
    }

    /// The FMI 2.0 instance, for code that calls FMI 2.0 directly (the benchmarks).
    pub fn into_fmi2(self) -> Result<fmi2::Instance, Error> {
        match self {
            Instance::V2(i) => Ok(i),
            Instance::V3(i) => Err(Error::Unsupported(format!(
                "{} is an FMI 3.0 instance",
                i.name
            ))),
        }
    }
}

/// FMI 2.0's end of a step: Discard with fmi2Terminated ends the run (at
/// fmi2LastSuccessfulTime when the FMU says a time inside the step), any other Discard,
/// Error and Fatal are errors.
fn finish_fmi2_step(i: &mut fmi2::Instance, t: f64, h: f64) -> Result<Stepped, Error> {
    let status = i.finish_step(); // start_step marked the log
    if status == DISCARD {
        let mut terminated = false;
        i.mark_log();
        let asked = i.get_boolean_status(StatusKind::Terminated, &mut terminated);
        if asked == OK && terminated {
            let mut last = f64::NAN;
            let slack = 1e-9 * h;
            let reached = i.get_real_status(StatusKind::LastSuccessfulTime, &mut last);
            let at = (reached == OK && last > t && last <= t + h + slack).then_some(last);
            return Ok(Stepped::Ended { at });
        }
        if asked == FATAL {
            return Err(i
                .check("fmi2GetBooleanStatus", asked)
                .expect_err("Fatal is an error"));
        }
        let mut e = i
            .check("fmi2DoStep", status)
            .expect_err("Discard is an error");
        if let Error::Call { messages, .. } = &mut e {
            messages.retain(|m| !m.starts_with("the FMU logged no reason"));
            messages.push(format!("the step from t = {t} was discarded without fmi2Terminated; a fixed-step master cannot retry a smaller step"));
        }
        return Err(e);
    }
    if status != OK && status != WARNING {
        i.check("fmi2DoStep", status).map_err(|mut e| {
            if let Error::Call { messages, .. } = &mut e {
                messages.insert(0, format!("in the step from t = {t}"));
            }
            e
        })?;
    }
    Ok(Stepped::Done)
}
