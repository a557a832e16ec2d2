//! A safe handle on one FMI 3.0 co-simulation instance: owns the instance pointer and
//! the logger environment (the [`CallLog`] FMI 2.0 instances use too), frees the instance
//! on drop, never calls an FMU again after fmi3Fatal, and moves values by the master's
//! banks (Real, Integer, Boolean) through the typed getters and setters of each
//! variable's own FMI 3.0 type.

use std::collections::HashMap;
use std::ffi::{c_char, CString};
use std::sync::Arc;

use super::binding::{Binary, Functions, Instance3};
use crate::calls::{lossy, CallLog, Standard, Status, DISCARD, FATAL, OK, WARNING};
use crate::fmu::{Fmi3Type, ModelDescription};
use crate::Error;

/// Options for [`Instance::instantiate`].
#[derive(Clone, Debug, Default)]
pub struct InstantiateOptions {
    /// The unpacked `resources/` folder, an absolute path with a trailing separator
    /// (FMI 3.0 §2.3.1 `resourcePath`).
    pub resource_path: Option<String>,
    pub logging_on: bool,
    pub echo: bool,
    pub silent: bool,
    /// `eventModeUsed`: the master enters event mode when a step says
    /// `eventHandlingNeeded` (only for FMUs that declare `hasEventMode`).
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`.
    pub early_return_allowed: bool,
}

/// What `fmi3DoStep` answered (FMI 3.0 §4.2.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    pub status: Status,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// How one communication step of the master ended for this instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stepped {
    /// It reached the step's end.
    Done,
    /// It asked to end the simulation (terminateSimulation) at this time, if it said
    /// one inside the step.
    Ended { at: Option<f64> },
}

/// As for FMI 2.0 ([`crate::fmi2::Instance`]), the unsafe calls rest on one invariant:
/// `instance` is the non-NULL pointer `binary`'s fmi3InstantiateCoSimulation returned,
/// live until [`Instance::release`] frees it and sets it to NULL (only `free` and `Drop`
/// do), so every call through [`Instance::guarded`] gets a live instance of the binary
/// whose functions it calls, one call at a time (`&mut self`). What the other arguments
/// need is said where each call is made.
pub struct Instance {
    binary: Arc<Binary>,
    instance: Instance3,
    log: CallLog,
    /// Each variable's type and name, by value reference (unique in FMI 3.0).
    variables: Arc<HashMap<u32, (Fmi3Type, String)>>,
    event_mode_used: bool,
    /// `fmi3EnterInitializationMode`'s (tolerance, start, stop), set by [`Instance::setup`].
    experiment: (Option<f64>, f64, Option<f64>),
    /// A step done at once by [`Instance::start_step`], collected by `finish_step`.
    started: Option<Result<Stepped, Error>>,
    _keep_alive: Option<Arc<dyn std::any::Any + Send + Sync>>,
    pub name: String,
}

// SAFETY: as for FMI 2.0 instances: the raw pointers are what keeps Instance from being
// Send; FMI 3.0 lets an importer call an instance from any thread as long as calls to it
// do not overlap, which `&mut self` ensures, and the log environment the FMU writes to
// from whatever thread is Sync.
unsafe impl Send for Instance {}

/// Value references by type, with where each value sits in the master's bank.
type Groups = Vec<(Fmi3Type, Vec<u32>, Vec<usize>)>;

/// A typed getter or setter of the binding.
type Get<T> = unsafe extern "C" fn(Instance3, *const u32, usize, *mut T, usize) -> Status;
type Set<T> = unsafe extern "C" fn(Instance3, *const u32, usize, *const T, usize) -> Status;

/// The variables of a description by value reference, for [`Instance::instantiate`].
pub fn variables_of(md: &ModelDescription) -> Arc<HashMap<u32, (Fmi3Type, String)>> {
    Arc::new(
        md.variables()
            .iter()
            .filter_map(|v| Some((v.value_reference, (v.fmi3_type?, v.name.clone()))))
            .collect(),
    )
}

impl Instance {
    pub fn instantiate(
        binary: Arc<Binary>,
        name: &str,
        token: &str,
        variables: Arc<HashMap<u32, (Fmi3Type, String)>>,
        options: &InstantiateOptions,
    ) -> Result<Instance, Error> {
        let log = CallLog::new(
            name,
            options.echo,
            options.silent,
            Standard::Fmi3,
            binary.fatal.clone(),
        );
        let text = |s: &str, what: &str| {
            CString::new(s).map_err(|_| Error::Invalid(format!("{what} {s:?} contains NUL")))
        };
        let (c_name, c_token) = (text(name, "instance name")?, text(token, "token")?);
        let c_resources = options
            .resource_path
            .as_deref()
            .map(|r| text(r, "resource path"))
            .transpose()?;
        // SAFETY: the function has fmi3InstantiateCoSimulation's signature (resolved by
        // name). The three strings are CStrings alive across the call; no required
        // intermediate variables (NULL with count 0); the environment is the CallLog's,
        // which lives as long as the instance (for ever after a Fatal: see Drop), and
        // fmi3_log_message has the fmi3LogMessageCallback signature.
        let instance = unsafe {
            (binary.functions.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_resources
                    .as_ref()
                    .map_or(std::ptr::null(), |c| c.as_ptr()),
                false,
                options.logging_on,
                options.event_mode_used,
                options.early_return_allowed,
                std::ptr::null(),
                0,
                log.env_ptr(),
                Some(crate::calls::fmi3_log_message),
                None,
            )
        };
        if instance.is_null() {
            return Err(Error::Instantiate {
                instance: name.to_owned(),
                messages: log.texts(),
            });
        }
        Ok(Instance {
            binary,
            instance,
            log,
            variables,
            event_mode_used: options.event_mode_used,
            experiment: (None, 0.0, None),
            started: None,
            _keep_alive: None,
            name: name.to_owned(),
        })
    }

    pub fn keep_alive(&mut self, guard: Arc<dyn std::any::Any + Send + Sync>) {
        self._keep_alive = Some(guard);
    }

    /// One call into the FMU, unless an instance of it returned fmi3Fatal before (then
    /// the call is not made and answers fmi3Fatal); a Fatal is recorded here.
    fn guarded(&mut self, call: impl FnOnce(&Functions, Instance3) -> Status) -> Status {
        if !self.log.begin() {
            return FATAL;
        }
        let status = call(&self.binary.functions, self.instance);
        self.log.record(status)
    }

    /// A guarded call, checked: `Err` for Discard, Error and Fatal with what the FMU
    /// logged during it.
    pub fn call(
        &mut self,
        name: &'static str,
        call: impl FnOnce(&Functions, Instance3) -> Status,
    ) -> Result<Status, Error> {
        self.log.mark_log();
        let status = self.guarded(call);
        self.log.check(name, status)
    }

    pub fn log(&self) -> &CallLog {
        &self.log
    }

    pub fn log_mut(&mut self) -> &mut CallLog {
        &mut self.log
    }

    pub fn is_fatal(&self) -> bool {
        self.log.is_fatal()
    }

    /// The raw instance, for tests that probe the C interface directly.
    pub fn raw(&self) -> Instance3 {
        self.instance
    }

    /// What [`Instance::enter_initialization_mode`] passes on.
    pub fn setup(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) {
        self.experiment = (tolerance, start, stop);
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        let (tolerance, start, stop) = self.experiment;
        self.call("fmi3EnterInitializationMode", |f, i| {
            // SAFETY: `i` is live (the struct's invariant); no other pointer.
            unsafe {
                (f.enter_initialization_mode)(
                    i,
                    tolerance.is_some(),
                    tolerance.unwrap_or(0.0),
                    start,
                    stop.is_some(),
                    stop.unwrap_or(0.0),
                )
            }
        })
        .map(drop)
    }

    /// Leaves initialization mode; with event mode used the FMU is then in event mode
    /// (FMI 3.0 §4.2.2), so the discrete states are settled and step mode entered.
    /// `Ok(false)` when the FMU asks to terminate there.
    pub fn exit_initialization_mode(&mut self) -> Result<bool, Error> {
        // SAFETY: `i` is live (the struct's invariant); no other pointer.
        self.call("fmi3ExitInitializationMode", |f, i| unsafe {
            (f.exit_initialization_mode)(i)
        })?;
        if !self.event_mode_used {
            return Ok(true);
        }
        self.settle_discrete_states()
    }

    /// Event mode's iteration: `fmi3UpdateDiscreteStates` until no
    /// `discreteStatesNeedUpdate`, then `fmi3EnterStepMode`. `Ok(false)` when the FMU
    /// asked to terminate the simulation (step mode is then not entered).
    fn settle_discrete_states(&mut self) -> Result<bool, Error> {
        // An FMU that never settles is broken; FMI 3.0 bounds nothing, we do.
        for _ in 0..10_000 {
            let mut flags = [0u8; 5];
            let mut next_event_time = 0.0;
            let [need, terminate, nominals, values, next] = &mut flags;
            self.call("fmi3UpdateDiscreteStates", |f, i| {
                // SAFETY: `i` is live (the struct's invariant); each out-argument is a
                // distinct writable local (the five flags split out of one array).
                unsafe {
                    (f.update_discrete_states)(
                        i,
                        need,
                        terminate,
                        nominals,
                        values,
                        next,
                        &mut next_event_time,
                    )
                }
            })?;
            if flags[1] != 0 {
                return Ok(false);
            }
            if flags[0] == 0 {
                // SAFETY: `i` is live (the struct's invariant); no other pointer.
                self.call("fmi3EnterStepMode", |f, i| unsafe {
                    (f.enter_step_mode)(i)
                })?;
                return Ok(true);
            }
        }
        Err(self.failure(
            "fmi3UpdateDiscreteStates",
            "discreteStatesNeedUpdate was still true after 10,000 calls",
        ))
    }

    fn failure(&self, call: &'static str, why: &str) -> Error {
        Error::Call {
            instance: self.name.clone(),
            call,
            status: "fmi3Error",
            messages: vec![why.to_owned()],
        }
    }

    /// `fmi3DoStep`, unchecked.
    pub fn do_step(&mut self, t: f64, h: f64) -> StepReport {
        let mut flags = [0u8; 3];
        let mut last = t;
        let [event, terminate, early] = &mut flags;
        let status = self.guarded(|f, i| {
            // SAFETY: `i` is live (the struct's invariant); each out-argument is a
            // distinct writable local (three flags split out of one array, and `last`).
            unsafe { (f.do_step)(i, t, h, true, event, terminate, early, &mut last) }
        });
        StepReport {
            status,
            event_handling_needed: flags[0] != 0,
            terminate_simulation: flags[1] != 0,
            early_return: flags[2] != 0,
            last_successful_time: last,
        }
    }

    /// Starts a communication step; in process it is done here and kept for
    /// [`Instance::finish_step`] (the Jacobi master starts every step before it waits
    /// for any).
    pub fn start_step(&mut self, t: f64, h: f64) {
        self.started = Some(self.communication_step(t, h));
    }

    pub fn finish_step(&mut self) -> Result<Stepped, Error> {
        self.started.take().unwrap_or(Ok(Stepped::Done))
    }

    /// The master's step from `t` to `t + h`, with events and early returns inside it:
    /// on `eventHandlingNeeded` (event mode used) event mode settles the discrete states;
    /// on `earlyReturn` at `lastSuccessfulTime` < `t + h` the step is completed from
    /// there (`fmi3DoStep(t_e, t + h - t_e)`, as fmpy continues to its next regular
    /// point), so every component stays on the master's grid; `terminateSimulation` ends
    /// it, at `lastSuccessfulTime` when that lies inside the step.
    pub fn communication_step(&mut self, t: f64, h: f64) -> Result<Stepped, Error> {
        let t_end = t + h;
        let (mut now, mut size) = (t, h);
        loop {
            self.log.mark_log();
            let r = self.do_step(now, size);
            let inside = r.last_successful_time > now && r.last_successful_time <= t_end;
            if r.terminate_simulation && matches!(r.status, OK | WARNING | DISCARD) {
                // Where the FMU got to (as fmpy records it): lastSuccessfulTime when it
                // lies inside the step; an FMU that leaves it at the step's start said none.
                return Ok(Stepped::Ended {
                    at: inside.then_some(r.last_successful_time),
                });
            }
            if r.status != OK && r.status != WARNING {
                let mut e = self.log.check("fmi3DoStep", r.status).expect_err("not OK");
                if let Error::Call { messages, .. } = &mut e {
                    messages.insert(0, format!("in the step from t = {now}"));
                    if r.status == DISCARD {
                        messages.push(format!("the step from t = {now} was discarded without terminateSimulation; a fixed-step master cannot retry a smaller step"));
                    }
                }
                return Err(e);
            }
            if r.event_handling_needed && self.event_mode_used {
                // SAFETY: `i` is live (the struct's invariant); no other pointer.
                self.call("fmi3EnterEventMode", |f, i| unsafe {
                    (f.enter_event_mode)(i)
                })?;
                if !self.settle_discrete_states()? {
                    let at = r.early_return && inside;
                    return Ok(Stepped::Ended {
                        at: Some(if at { r.last_successful_time } else { t_end }),
                    });
                }
            }
            if !r.early_return || r.last_successful_time >= t_end {
                return Ok(Stepped::Done);
            }
            if !(r.last_successful_time > now) {
                return Err(self.failure("fmi3DoStep", &format!("returned early at t = {} without getting past t = {now}, the step from t = {t} cannot be completed", r.last_successful_time)));
            }
            now = r.last_successful_time;
            size = t_end - now;
        }
    }

    /// The type and name of `vr`, or an error for one the description lacks.
    fn type_of(&self, vr: u32) -> Result<Fmi3Type, Error> {
        self.variables.get(&vr).map(|(t, _)| *t).ok_or_else(|| {
            Error::Invalid(format!(
                "{}: no variable has value reference {vr}",
                self.name
            ))
        })
    }

    /// `vrs` split by type, each with the positions of its values.
    fn groups(&self, vrs: &[u32]) -> Result<Groups, Error> {
        let mut groups: Groups = Vec::new();
        for (k, &vr) in vrs.iter().enumerate() {
            let t = self.type_of(vr)?;
            match groups.iter_mut().find(|g| g.0 == t) {
                Some(g) => {
                    g.1.push(vr);
                    g.2.push(k);
                }
                None => groups.push((t, vec![vr], vec![k])),
            }
        }
        Ok(groups)
    }

    fn get_typed<T: Copy + Default>(
        &mut self,
        call: &'static str,
        get: fn(&Functions) -> Get<T>,
        vrs: &[u32],
    ) -> Result<Vec<T>, Error> {
        let mut out = vec![T::default(); vrs.len()];
        self.call(call, |f, i| {
            // SAFETY: `i` is live (the struct's invariant); `vrs` holds the nValueReferences
            // passed and `out` the nValues passed, which bounds what the FMU may write.
            unsafe { get(f)(i, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out)
    }

    fn set_typed<T: Copy>(
        &mut self,
        call: &'static str,
        set: fn(&Functions) -> Set<T>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), Error> {
        self.call(call, |f, i| {
            // SAFETY: `i` is live (the struct's invariant); `vrs` holds the nValueReferences
            // passed and `values` the nValues passed, which bounds what the FMU may read.
            unsafe { set(f)(i, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
        })
        .map(drop)
    }

    /// Whether every one of `vrs` is a Float64 (then one call moves them, no copies).
    fn all_float64(&self, vrs: &[u32]) -> bool {
        vrs.iter()
            .all(|vr| matches!(self.variables.get(vr), Some((Fmi3Type::Float64, _))))
    }

    /// The Real bank: Float64 and Float32 variables (a Float32 widened exactly).
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Error> {
        if self.all_float64(vrs) {
            return self
                .call("fmi3GetFloat64", |f, i| {
                    // SAFETY: `i` is live (the struct's invariant); `vrs` and `out` hold the
                    // nValueReferences and nValues passed, which bound what the FMU touches.
                    unsafe {
                        (f.get_float64)(i, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
                    }
                })
                .map(drop);
        }
        for (t, vr, at) in self.groups(vrs)? {
            let values: Vec<f64> = match t {
                Fmi3Type::Float64 => self.get_typed("fmi3GetFloat64", |f| f.get_float64, &vr)?,
                Fmi3Type::Float32 => self
                    .get_typed("fmi3GetFloat32", |f| f.get_float32, &vr)?
                    .into_iter()
                    .map(f64::from)
                    .collect(),
                other => return Err(self.not_in_bank(vr[0], other, "Real")),
            };
            at.iter().zip(values).for_each(|(&k, v)| out[k] = v);
        }
        Ok(())
    }

    /// Sets Real-bank values; into a Float32 the nearest f32 (FMI 3.0 has no rule; an
    /// SSP Real into a Float32 input is rounded as C's conversion rounds).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        if self.all_float64(vrs) {
            return self.set_typed("fmi3SetFloat64", |f| f.set_float64, vrs, values);
        }
        for (t, vr, at) in self.groups(vrs)? {
            match t {
                Fmi3Type::Float64 => {
                    let v: Vec<f64> = at.iter().map(|&k| values[k]).collect();
                    self.set_typed("fmi3SetFloat64", |f| f.set_float64, &vr, &v)?
                }
                Fmi3Type::Float32 => {
                    let v: Vec<f32> = at.iter().map(|&k| values[k] as f32).collect();
                    self.set_typed("fmi3SetFloat32", |f| f.set_float32, &vr, &v)?
                }
                other => return Err(self.not_in_bank(vr[0], other, "Real")),
            }
        }
        Ok(())
    }

    fn not_in_bank(&self, vr: u32, t: Fmi3Type, bank: &str) -> Error {
        let name = self.variables.get(&vr).map_or("?", |(_, n)| n.as_str());
        Error::Invalid(format!(
            "{}: {name} is an FMI 3.0 {}, not a {bank}",
            self.name,
            t.name()
        ))
    }

    /// A value out of the master's 32-bit Integer (SSP 1.0's Integer is 32-bit): a
    /// limit of this master, so a broken input, not a failed FMU.
    fn out_of_range(&self, vr: u32, value: i128) -> Error {
        let (t, name) = self
            .variables
            .get(&vr)
            .map_or(("?", "?"), |(t, n)| (t.name(), n.as_str()));
        Error::Unsupported(format!("{}: {name} = {value} (FMI 3.0 {t}) is outside the master's 32-bit Integer (SSP 1.0's Integer), which carries every FMI 3.0 integer type", self.name))
    }

    /// fmi3Boolean values, read as bytes (see [`super::binding::Bool`]).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), Error> {
        let raw = self.get_typed::<u8>("fmi3GetBoolean", |f| f.get_boolean, vrs)?;
        out.iter_mut().zip(raw).for_each(|(o, r)| *o = r != 0);
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        let raw: Vec<u8> = values.iter().map(|&b| b as u8).collect();
        self.set_typed("fmi3SetBoolean", |f| f.set_boolean, vrs, &raw)
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), Error> {
        let c = CString::new(value.replace('\0', "")).unwrap_or_default();
        let ptr: *const c_char = c.as_ptr();
        self.set_typed("fmi3SetString", |f| f.set_string, &[vr], &[ptr])
    }

    pub fn get_string(&mut self, vr: u32) -> Result<String, Error> {
        let raw = self.get_typed::<*const c_char>("fmi3GetString", |f| f.get_string, &[vr]);
        // SAFETY: the pointer is NULL or a string of the FMU, which FMI 3.0 keeps valid
        // until the next call to the instance; it is copied here before any.
        raw.map(|p| unsafe { lossy(p[0]) })
    }

    pub fn set_binary(&mut self, vr: u32, value: &[u8]) -> Result<(), Error> {
        let (size, ptr) = (value.len(), value.as_ptr());
        self.call("fmi3SetBinary", |f, i| {
            // SAFETY: `i` is live (the struct's invariant); one value reference, one size and
            // one pointer to `size` bytes of `value`, all alive across the call.
            unsafe { (f.set_binary)(i, &vr, 1, &size, &ptr, 1) }
        })
        .map(drop)
    }

    pub fn get_binary(&mut self, vr: u32) -> Result<Vec<u8>, Error> {
        let (mut size, mut ptr) = (0usize, std::ptr::null::<u8>());
        self.call("fmi3GetBinary", |f, i| {
            // SAFETY: `i` is live (the struct's invariant); one value reference, and writable
            // locals for the one size and the one pointer the FMU answers.
            unsafe { (f.get_binary)(i, &vr, 1, &mut size, &mut ptr, 1) }
        })?;
        if ptr.is_null() {
            return Ok(Vec::new());
        }
        // SAFETY: not NULL (checked), so `size` bytes the FMU keeps valid until the next
        // call to the instance (FMI 3.0's rule for fmi3GetBinary), copied here before any.
        Ok(unsafe { std::slice::from_raw_parts(ptr, size) }.to_vec())
    }

    pub fn terminate(&mut self) -> Result<(), Error> {
        // SAFETY: `i` is live (the struct's invariant); no other pointer.
        self.call("fmi3Terminate", |f, i| unsafe { (f.terminate)(i) })
            .map(drop)
    }

    /// Frees the instance (not after a Fatal: see [`Drop`]).
    pub fn free(mut self) -> Result<(), Error> {
        self.release();
        Ok(())
    }

    fn release(&mut self) {
        if self.instance.is_null() || self.is_fatal() {
            return;
        }
        self.log.print_held();
        // SAFETY: the instance is live and not NULL (checked above; the struct's
        // invariant), and is set to NULL right after, so it is freed once and no call
        // reaches it afterwards.
        unsafe { (self.binary.functions.free_instance)(self.instance) };
        self.instance = std::ptr::null_mut();
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.is_fatal() {
            // FMI 3.0 §2.2.3: after fmi3Fatal no function may be called, not even
            // fmi3FreeInstance; what the FMU may still use stays valid (leaked).
            std::mem::forget(self.binary.clone());
            self.log.leak(self._keep_alive.take());
            return;
        }
        self.release();
    }
}

mod integers;
