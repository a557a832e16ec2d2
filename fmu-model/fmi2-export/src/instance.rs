//! One FMU instance, of either FMI version: the co-simulation state machine (whose rules
//! are the version's table in [`crate::rules`]), argument checks, time keeping and
//! value-reference dispatch (per-store references; FMI 3.0's are decoded by
//! [`crate::vr3`] before they get here), generic over the [`Model`].

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::ffi::Status;
use crate::logger::{Category, Logger};
use crate::model::{Host, Model, Values};
use crate::rules::{Call, Rules};
use crate::variable::{Causality, EnumType, Kind, Store, Variable};

/// The states of FMI 2.0 §4.2.4 that a synchronous slave can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl Phase {
    /// The FMI 2.0 name of the state (FMI 3.0's: [`Rules::phase_name`]).
    pub fn name(self) -> &'static str {
        crate::rules::FMI2.phase_name(self)
    }
}

use Phase::*;

/// Everything that makes up an FMU state: `fmi2GetFMUstate` clones it, serialization
/// encodes it with postcard behind a versioned header.
#[derive(Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub phase: Phase,
    pub values: Values,
    pub model: M,
    /// Communication point the instance is at.
    pub time: f64,
    /// `time = anchor + steps·step` while the step size stays the same, so that uniform
    /// steps never accumulate rounding error.
    pub anchor: f64,
    pub steps: u64,
    pub step: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The outputs are up to date with the inputs and parameters: false after a set,
    /// until initialization (in initialization mode) or [`Model::update_outputs`] (after
    /// it) or a step brings them up to date again.
    pub initialized: bool,
}

impl<M: Model> Snapshot<M> {
    fn fresh() -> Self {
        Snapshot {
            phase: Instantiated,
            values: Values::from_start(M::VARIABLES),
            model: M::default(),
            time: 0.0,
            anchor: 0.0,
            steps: 0,
            step: 0.0,
            start_time: 0.0,
            stop_time: None,
            initialized: false,
        }
    }
}

/// Value reference → position in `M::VARIABLES`, per store: every get and set checks each
/// value reference it is given, and a linear search of the declarations made that the
/// largest cost of a `fmi2GetReal` of all outputs (issue 6, BENCHMARKS.md).
struct VrIndex([Vec<u16>; 4]);

impl VrIndex {
    fn new(vars: &[Variable]) -> VrIndex {
        let mut index: [Vec<u16>; 4] = Default::default();
        for (i, v) in vars.iter().enumerate() {
            let slots = &mut index[Self::slot(v.kind.store())];
            let vr = v.vr as usize;
            if slots.len() <= vr {
                slots.resize(vr + 1, u16::MAX);
            }
            slots[vr] = u16::try_from(i).expect("fewer than 65535 variables");
        }
        VrIndex(index)
    }

    fn slot(store: Store) -> usize {
        match store {
            Store::Real => 0,
            Store::Integer => 1,
            Store::Boolean => 2,
            Store::String => 3,
        }
    }

    fn get(&self, vars: &'static [Variable], store: Store, vr: u32) -> Option<&'static Variable> {
        let i = *self.0[Self::slot(store)].get(usize::try_from(vr).ok()?)?;
        vars.get(i as usize)
    }
}

pub struct Instance<M: Model> {
    index: VrIndex,
    /// The version's state machine and call names (FMI 2.0 or 3.0).
    pub rules: &'static Rules,
    /// The GUID (2.0) or instantiationToken (3.0) this instance was created with; a
    /// serialized state carries it.
    pub token: String,
    pub logger: Logger,
    pub resource_dir: Option<PathBuf>,
    pub data: Snapshot<M>,
    warned: HashSet<&'static str>,
    /// Strings returned by the last `fmi2GetString`; valid until the next call.
    pub string_out: Vec<std::ffi::CString>,
}

/// A failed call: the message is logged at Error and the instance enters the Error state.
pub type CallResult = Result<Status, String>;

struct InstanceHost<'a> {
    logger: &'a Logger,
    warned: &'a mut HashSet<&'static str>,
    resource_dir: Option<&'a Path>,
}

impl Host for InstanceHost<'_> {
    fn warn_once(&mut self, key: &'static str, message: &dyn Fn() -> String) {
        if self.warned.insert(key) {
            self.logger.log(Category::StatusWarning, &message());
        }
    }
    fn event(&mut self, message: &dyn Fn() -> String) {
        self.logger.log(Category::Events, &message());
    }
    fn resource_dir(&self) -> Option<&Path> {
        self.resource_dir
    }
}

impl<M: Model> Instance<M> {
    pub fn new(
        rules: &'static Rules,
        token: String,
        logger: Logger,
        resource_dir: Option<PathBuf>,
    ) -> Self {
        Instance {
            index: VrIndex::new(M::VARIABLES),
            rules,
            token,
            logger,
            resource_dir,
            data: Snapshot::fresh(),
            warned: HashSet::new(),
            string_out: Vec::new(),
        }
    }

    pub fn phase(&self) -> Phase {
        self.data.phase
    }

    pub fn error(&self, message: &str) {
        self.logger.log(Category::StatusError, message);
    }

    pub fn fatal(&mut self, message: &str) {
        self.data.phase = Fatal;
        self.logger.log(Category::StatusFatal, message);
    }

    /// The C name of `call` in this instance's FMI version.
    pub fn name(&self, call: Call) -> &'static str {
        self.rules.name(call)
    }

    /// Rejects `call` unless the version's table allows it in the current state.
    pub fn require(&self, call: Call) -> Result<(), String> {
        let allowed = self.rules.allowed(call);
        if allowed.contains(&self.data.phase) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|&p| self.rules.phase_name(p)).collect();
        Err(format!(
            "{} is not allowed in state {}; allowed in: {}",
            self.name(call),
            self.rules.phase_name(self.data.phase),
            names.join(", ")
        ))
    }

    /// Turns a call's result into its status: errors are logged and move the instance to
    /// the Error state (the importer may then only read values, reset or free it).
    pub fn finish(&mut self, result: CallResult) -> Status {
        match result {
            Ok(status) => status,
            Err(message) => {
                self.error(&message);
                if self.data.phase != Fatal {
                    self.data.phase = Error;
                }
                Status::Error
            }
        }
    }

    /// The declaration of `vr` in `store`; FMI 3.0 callers pass the FMI 2.0-style
    /// per-store reference that [`crate::vr3`] decoded.
    pub fn lookup(&self, call: &str, store: Store, vr: u32) -> Result<&'static Variable, String> {
        self.index.get(M::VARIABLES, store, vr).ok_or_else(|| {
            format!(
                "{call}: unknown value reference {vr} (no {} variable has it)",
                store.name()
            )
        })
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        self.require(Call::SetDebugLogging)?;
        let call = self.name(Call::SetDebugLogging);
        self.logger.set_debug_logging(call, on, categories)?;
        Ok(Status::Ok)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        self.require(Call::SetupExperiment)?;
        let call = self.name(Call::SetupExperiment);
        if !start.is_finite() {
            return Err(format!("{call}: startTime {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(format!(
                    "{call}: stopTime {stop} is not a finite time >= startTime {start}"
                ));
            }
        }
        let d = &mut self.data;
        d.start_time = start;
        d.stop_time = stop;
        d.time = start;
        d.anchor = start;
        d.steps = 0;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.require(Call::EnterInitializationMode)?;
        self.data.phase = InitializationMode;
        self.data.initialized = false;
        Ok(Status::Ok)
    }

    /// Runs the model's initialization if a parameter or input changed since the last one.
    fn ensure_initialized(&mut self) -> Result<(), String> {
        if self.data.initialized {
            return Ok(());
        }
        let mut host = InstanceHost {
            logger: &self.logger,
            warned: &mut self.warned,
            resource_dir: self.resource_dir.as_deref(),
        };
        let d = &mut self.data;
        d.model
            .initialize(&mut d.values, &mut host)
            .map_err(|e| format!("initialization failed: {}", e.0))?;
        d.initialized = true;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.require(Call::ExitInitializationMode)?;
        self.ensure_initialized()?;
        self.data.phase = StepComplete;
        self.logger.log(Category::Events, "initialization done");
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> CallResult {
        self.require(Call::Terminate)?;
        self.data.phase = Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> CallResult {
        self.require(Call::Reset)?;
        self.data = Snapshot::fresh();
        self.warned.clear();
        self.string_out.clear();
        Ok(Status::Ok)
    }

    /// Common part of every getter: state, NULL/length, value references; brings initial
    /// outputs up to date in initialization mode. Before initialization (FMI 3.0 allows
    /// reads there) only variables with a start value can be read.
    fn prepare_get(&mut self, store: Store, vrs: &[u32]) -> Result<(), String> {
        self.require(Call::Get(store))?;
        let call = self.name(Call::Get(store));
        for &vr in vrs {
            let v = self.lookup(call, store, vr)?;
            if self.data.phase == Instantiated && v.start == crate::variable::Start::None {
                return Err(format!(
                    "{call}: {} is calculated and has no value before initialization mode",
                    v.name
                ));
            }
        }
        match self.data.phase {
            InitializationMode => self.ensure_initialized()?,
            StepComplete if !self.data.initialized => {
                let d = &mut self.data;
                d.model
                    .update_outputs(&mut d.values)
                    .map_err(|e| format!("{call} at t = {}: {}", d.time, e.0))?;
                d.initialized = true;
            }
            _ => {}
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.prepare_get(Store::Real, vrs)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.data.values.real[vr as usize];
        }
        Ok(Status::Ok)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.prepare_get(Store::Integer, vrs)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.data.values.integer[vr as usize];
        }
        Ok(Status::Ok)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.prepare_get(Store::Boolean, vrs)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.data.values.boolean[vr as usize];
        }
        Ok(Status::Ok)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, String> {
        self.prepare_get(Store::String, vrs)?;
        Ok(vrs
            .iter()
            .map(|&vr| self.data.values.string[vr as usize].clone())
            .collect())
    }

    /// Common part of every setter: state, causality/variability against the phase.
    fn prepare_set(&mut self, store: Store, vrs: &[u32]) -> Result<(), String> {
        self.require(Call::Set(store))?;
        let call = self.name(Call::Set(store));
        for &vr in vrs {
            let v = self.lookup(call, store, vr)?;
            self.check_settable(call, v)?;
        }
        self.data.initialized = false;
        Ok(())
    }

    /// May `v` be set in the current phase? (causality/variability against the phase)
    fn check_settable(&self, call: &str, v: &Variable) -> Result<(), String> {
        let initialized = self.data.phase == StepComplete;
        if v.settable(initialized) {
            return Ok(());
        }
        Err(match (v.causality, initialized) {
            (Causality::Parameter, true) => format!(
                "{call}: {} is a {} parameter and cannot be set after initialization",
                v.name,
                v.variability.as_str()
            ),
            _ => format!(
                "{call}: {} has causality {} and variability {}; it cannot be set",
                v.name,
                v.causality.as_str(),
                v.variability.as_str()
            ),
        })
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        // prepare_set's checks and the value checks in one pass over the value references
        // (this is the call a master makes every step).
        self.require(Call::Set(Store::Real))?;
        let call = self.name(Call::Set(Store::Real));
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.lookup(call, Store::Real, vr)?;
            self.check_settable(call, v)?;
            if !x.is_finite() {
                return Err(format!("{call}: {} = {x} is not a finite number", v.name));
            }
            if v.causality == Causality::Parameter
                && (v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m))
            {
                return Err(format!(
                    "{call}: parameter {} = {x} is outside its range [{}, {}]",
                    v.name,
                    v.min.unwrap_or(f64::NEG_INFINITY),
                    v.max.unwrap_or(f64::INFINITY)
                ));
            }
        }
        self.data.initialized = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            self.data.values.real[vr as usize] = x;
        }
        Ok(Status::Ok)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.prepare_set(Store::Integer, vrs)?;
        let call = self.name(Call::Set(Store::Integer));
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.lookup(call, Store::Integer, vr)?;
            if let Kind::Enumeration(t) = v.kind {
                let e: Option<&EnumType> = M::ENUMERATIONS.iter().find(|e| e.name == t);
                if e.and_then(|e| e.name_of(x)).is_none() {
                    return Err(format!(
                        "{call}: {x} is no item of enumeration {t} (variable {})",
                        v.name
                    ));
                }
            } else if let Kind::Choice(e) = v.kind {
                if e.name_of(x).is_none() {
                    return Err(format!(
                        "{call}: {} = {x} is none of its choices ({})",
                        v.name,
                        e.listing()
                    ));
                }
            } else if v.min.is_some_and(|m| (x as f64) < m) || v.max.is_some_and(|m| (x as f64) > m)
            {
                return Err(format!("{call}: {} = {x} is outside its range", v.name));
            }
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.data.values.integer[vr as usize] = x;
        }
        Ok(Status::Ok)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.prepare_set(Store::Boolean, vrs)?;
        for (&vr, &x) in vrs.iter().zip(values) {
            self.data.values.boolean[vr as usize] = x;
        }
        Ok(Status::Ok)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: Vec<String>) -> CallResult {
        self.prepare_set(Store::String, vrs)?;
        for (&vr, x) in vrs.iter().zip(values) {
            self.data.values.string[vr as usize] = x;
        }
        Ok(Status::Ok)
    }

    /// `fmi2DoStep`. Masters keep their own clocks: fmpy accumulates `t += h`,
    /// OMSimulator too and then lands on the stop time with a sliver step
    /// (`doStep(9.999999999999831, 1.7e-13)`). FMI 2.0 §4.2.2 lets the master choose its
    /// points, so the instance keeps an exact clock of its own (`anchor + n·h` over uniform
    /// steps) and accepts the master's point within what such a clock can be off: a
    /// millionth of the previous step (of this step on the first one) plus the rounding
    /// that `n` accumulated additions can gather, `(n/2 + 4)·ε·|t|`. A point further off
    /// is a master that skipped or repeated time, and is refused.
    ///
    /// Within that tolerance, a step size that differs from the previous one is the same
    /// step (the model sees exactly `h`, so every master's run gives the same bits), and a
    /// step no longer than the tolerance is the clock's shortfall, not time to simulate:
    /// the instance moves to its end without stepping the model (a sampled controller would
    /// otherwise sample again with dt = 1e-13 s). A real change of step size re-anchors
    /// the clock on the master's point.
    pub fn do_step(&mut self, current: f64, step: f64, _no_set_prior: bool) -> CallResult {
        self.require(Call::DoStep)?;
        let call = self.name(Call::DoStep);
        if !(step.is_finite() && step > 0.0) {
            return Err(format!(
                "{call}: communicationStepSize {step} must be a finite number > 0"
            ));
        }
        let d = &mut self.data;
        let previous_step = if d.step > 0.0 { d.step } else { step };
        let tolerance = 1e-6 * previous_step
            + (d.steps as f64 / 2.0 + 4.0) * f64::EPSILON * d.time.abs().max(previous_step);
        if !current.is_finite() || (current - d.time).abs() > tolerance {
            return Err(format!(
                "{call}: currentCommunicationPoint {current} does not match the instance's time {} (tolerance {tolerance:e}: a millionth of the previous step and the rounding of the master's clock)",
                d.time
            ));
        }
        if d.step > 0.0 && step <= tolerance {
            d.time = current + step;
            d.anchor = d.time;
            d.steps = 0;
            let message = format!("{call}: a step of {step:e} s after steps of {} s is the rounding of the master's clock: the time moves to {}, the model does not step", d.step, d.time);
            self.logger.log(Category::Events, &message);
            return Ok(Status::Ok);
        }
        let uniform = d.steps > 0 && (step - d.step).abs() <= (1e-9 * d.step).max(tolerance);
        if !uniform {
            d.anchor = current;
            d.time = current;
            d.steps = 0;
            d.step = step;
        }
        let mut host = InstanceHost {
            logger: &self.logger,
            warned: &mut self.warned,
            resource_dir: self.resource_dir.as_deref(),
        };
        let (time, h) = (d.time, d.step);
        if let Err(e) = d.model.step(&mut d.values, time, h, &mut host) {
            return Err(format!("{call} at t = {time}: {}", e.0));
        }
        d.steps += 1;
        d.time = d.anchor + d.steps as f64 * d.step;
        d.initialized = true;
        Ok(Status::Ok)
    }
}
