//! What a model provides: its declarations, its initialization and its step. Everything
//! FMI (state machine, argument checks, logging, dispatch, FMU state) lives elsewhere in
//! this crate, so a model file says only its physics.

use std::path::{Path, PathBuf};

use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crate::variable::{EnumType, Start, Store, Variable};

/// Values of every variable, indexed by value reference within each store.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Values {
    pub real: Vec<f64>,
    pub integer: Vec<i32>,
    pub boolean: Vec<bool>,
    pub string: Vec<String>,
}

impl Values {
    /// The start values of a declaration table; calculated variables start at 0 / false / "".
    pub fn from_start(vars: &[Variable]) -> Values {
        let count = |s: Store| vars.iter().filter(|v| v.kind.store() == s).count();
        let mut values = Values {
            real: vec![0.0; count(Store::Real)],
            integer: vec![0; count(Store::Integer)],
            boolean: vec![false; count(Store::Boolean)],
            string: vec![String::new(); count(Store::String)],
        };
        for v in vars {
            let i = v.vr as usize;
            match v.start {
                Start::Real(x) => values.real[i] = x,
                Start::Integer(x) => values.integer[i] = x,
                Start::Boolean(x) => values.boolean[i] = x,
                Start::String(x) => values.string[i] = x.to_owned(),
                Start::None => {}
            }
        }
        values
    }
}

/// Static facts about a model that go into modelDescription.xml.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// modelName and modelIdentifier: the binary is `binaries/linux64/<identifier>.so`.
    pub identifier: &'static str,
    pub description: &'static str,
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A failed initialization or step; the layer logs it and moves the instance to the Error
/// state.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl<T: Into<String>> From<T> for ModelError {
    fn from(s: T) -> Self {
        ModelError(s.into())
    }
}

/// What a model may ask of its host during initialization or a step.
pub trait Host {
    /// Logs a warning (category logStatusWarning) the first time `key` is seen on this
    /// instance since instantiation or reset; clamped inputs use it so a stream of
    /// out-of-range values does not flood the importer's log.
    fn warn_once(&mut self, key: &'static str, message: &dyn Fn() -> String);
    /// Logs an event (category logEvents), shown when debug logging is on.
    fn event(&mut self, message: &dyn Fn() -> String);
    /// The FMU's `resources/` folder, when the importer passed a usable location.
    fn resource_dir(&self) -> Option<&Path>;
}

/// A host that logs nothing: for calling models directly in-process (tests, benchmarks).
#[derive(Default)]
pub struct SilentHost {
    pub resources: Option<PathBuf>,
    pub warnings: Vec<String>,
}

impl Host for SilentHost {
    fn warn_once(&mut self, _key: &'static str, message: &dyn Fn() -> String) {
        if self.warnings.len() < 100 {
            self.warnings.push(message());
        }
    }
    fn event(&mut self, _message: &dyn Fn() -> String) {}
    fn resource_dir(&self) -> Option<&Path> {
        self.resources.as_deref()
    }
}

/// A co-simulation model. Implementors are plain data (their internal state), serialisable
/// so that FMU states are a versioned byte format rather than a memory copy.
pub trait Model: Clone + Default + Serialize + DeserializeOwned + Send + 'static {
    const INFO: ModelInfo;
    const VARIABLES: &'static [Variable];
    const ENUMERATIONS: &'static [EnumType] = &[];
    /// What the model itself logs as events ([`Host::event`]), for the logEvents category's
    /// description in modelDescription.xml; empty when it logs none (the layer's own events
    /// are described anyway).
    const EVENTS: &'static str = "";

    /// Sets the internal state from the parameters and start values, and writes the
    /// initial outputs. Called when the importer reads a calculated value in
    /// initialization mode and at `fmi2ExitInitializationMode`; must be idempotent.
    fn initialize(&mut self, values: &mut Values, host: &mut dyn Host) -> Result<(), ModelError>;

    /// Advances from `time` by `step` seconds with the inputs in `values`, and writes the
    /// outputs at `time + step`.
    fn step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        host: &mut dyn Host,
    ) -> Result<(), ModelError>;

    /// Recomputes the outputs declared with direct feedthrough ([`Variable::feedthrough`])
    /// from the inputs and tunable parameters set at the current communication point.
    /// Called before a get that follows such a set after initialization, as often as the
    /// importer sets them (a master solving a loop sets its inputs many times at one
    /// point), so it must not change the model's state. A model without feedthrough
    /// keeps the default, which changes nothing.
    fn update_outputs(&mut self, _values: &mut Values) -> Result<(), ModelError> {
        Ok(())
    }
}
