//! Which call is allowed in which state, one table per FMI version.
//!
//! The FMI 2.0 co-simulation state machine (§4.2.4) and FMI 3.0's (§4.1, without event
//! mode, configuration mode or intermediate updates, none of which our FMUs declare)
//! have the same shape for a synchronous slave: instantiated → initialization mode →
//! stepping → terminated, with error and fatal beside them. They differ in what a state
//! is called, in the C names of the calls, and in a few cells: FMI 3.0 folds
//! `fmi2SetupExperiment` into `fmi3EnterInitializationMode` and lets an importer read
//! start values before initialization (as the Modelica Reference FMUs' `fmi3Functions.c`
//! masks do). Every rule of both versions is in the two tables below; the instance
//! methods only ask [`Rules::allowed`].

use crate::instance::Phase::{self, *};
use crate::variable::Store;

/// Every call whose state the instance checks. Get and Set carry the value store, since
/// FMI 3.0 names them by type (`fmi3GetFloat64`, `fmi3SetInt32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    /// fmi2SetupExperiment; in FMI 3.0 the experiment part of fmi3EnterInitializationMode.
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get(Store),
    Set(Store),
    DoStep,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    /// fmi2GetStatus (`None`) and fmi2GetRealStatus ... fmi2GetStringStatus (the store
    /// of the value asked); FMI 2.0 only.
    GetStatus(Option<Store>),
    FreeInstance,
    /// A call with no state rule of its own (capabilities we do not offer): its C name.
    Named(&'static str),
}

/// One version's state machine: the C name of each call, the states it is allowed in,
/// and the name of each state in messages.
pub struct Rules {
    /// "2.0" or "3.0".
    pub version: &'static str,
    table: &'static [(Call, &'static str, &'static [Phase])],
    phase_names: &'static [(Phase, &'static str)],
}

impl Rules {
    fn entry(&self, call: Call) -> Option<&(Call, &'static str, &'static [Phase])> {
        self.table.iter().find(|(c, _, _)| *c == call)
    }

    /// The C name of `call` in this version.
    pub fn name(&self, call: Call) -> &'static str {
        match call {
            Call::Named(name) => name,
            _ => self.entry(call).map_or("(unknown call)", |e| e.1),
        }
    }

    /// The states `call` is allowed in; a call without a row is allowed in every state
    /// but fatal (which the C boundary refuses before any rule is read).
    pub fn allowed(&self, call: Call) -> &'static [Phase] {
        self.entry(call).map_or(ALL, |e| e.2)
    }

    pub fn phase_name(&self, phase: Phase) -> &'static str {
        self.phase_names
            .iter()
            .find(|(p, _)| *p == phase)
            .map_or("unknown", |p| p.1)
    }
}

const ALL: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
const NOT_ERROR: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
];
const READABLE2: &[Phase] = &[
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
const SETTABLE: &[Phase] = &[Instantiated, InitializationMode, StepComplete];
const STEPPED: &[Phase] = &[StepComplete, StepFailed];
const STATUS: &[Phase] = &[StepComplete, StepFailed, Terminated];

/// FMI 2.0 §4.2.4, as the layer has always answered it.
pub static FMI2: Rules = Rules {
    version: "2.0",
    table: &[
        (Call::SetDebugLogging, "fmi2SetDebugLogging", ALL),
        (
            Call::SetupExperiment,
            "fmi2SetupExperiment",
            &[Instantiated],
        ),
        (
            Call::EnterInitializationMode,
            "fmi2EnterInitializationMode",
            &[Instantiated],
        ),
        (
            Call::ExitInitializationMode,
            "fmi2ExitInitializationMode",
            &[InitializationMode],
        ),
        (Call::Terminate, "fmi2Terminate", STEPPED),
        (Call::Reset, "fmi2Reset", ALL),
        (Call::Get(Store::Real), "fmi2GetReal", READABLE2),
        (Call::Get(Store::Integer), "fmi2GetInteger", READABLE2),
        (Call::Get(Store::Boolean), "fmi2GetBoolean", READABLE2),
        (Call::Get(Store::String), "fmi2GetString", READABLE2),
        (Call::Set(Store::Real), "fmi2SetReal", SETTABLE),
        (Call::Set(Store::Integer), "fmi2SetInteger", SETTABLE),
        (Call::Set(Store::Boolean), "fmi2SetBoolean", SETTABLE),
        (Call::Set(Store::String), "fmi2SetString", SETTABLE),
        (Call::DoStep, "fmi2DoStep", &[StepComplete]),
        (Call::GetFmuState, "fmi2GetFMUstate", NOT_ERROR),
        (Call::SetFmuState, "fmi2SetFMUstate", ALL),
        (Call::FreeFmuState, "fmi2FreeFMUstate", ALL),
        (
            Call::SerializedFmuStateSize,
            "fmi2SerializedFMUstateSize",
            ALL,
        ),
        (Call::SerializeFmuState, "fmi2SerializeFMUstate", ALL),
        (Call::DeserializeFmuState, "fmi2DeSerializeFMUstate", ALL),
        (Call::GetStatus(None), "fmi2GetStatus", STATUS),
        (
            Call::GetStatus(Some(Store::Real)),
            "fmi2GetRealStatus",
            STATUS,
        ),
        (
            Call::GetStatus(Some(Store::Integer)),
            "fmi2GetIntegerStatus",
            STATUS,
        ),
        (
            Call::GetStatus(Some(Store::Boolean)),
            "fmi2GetBooleanStatus",
            STATUS,
        ),
        (
            Call::GetStatus(Some(Store::String)),
            "fmi2GetStringStatus",
            STATUS,
        ),
        (Call::FreeInstance, "fmi2FreeInstance", ALL),
    ],
    phase_names: &[
        (Instantiated, "instantiated"),
        (InitializationMode, "initializationMode"),
        (StepComplete, "stepComplete"),
        (StepFailed, "stepFailed"),
        (Terminated, "terminated"),
        (Error, "error"),
        (Fatal, "fatal"),
    ],
};

/// Getters before initialization read start values (the instance refuses calculated
/// variables there, which have none yet).
const READABLE3: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
];

/// FMI 3.0 co-simulation without event mode (`hasEventMode="false"`, so
/// `eventModeUsed` is refused at instantiation): after fmi3ExitInitializationMode the
/// instance is in Step Mode. `StepFailed` has no FMI 3.0 counterpart and is never
/// entered.
pub static FMI3: Rules = Rules {
    version: "3.0",
    table: &[
        (Call::SetDebugLogging, "fmi3SetDebugLogging", ALL),
        (
            Call::SetupExperiment,
            "fmi3EnterInitializationMode",
            &[Instantiated],
        ),
        (
            Call::EnterInitializationMode,
            "fmi3EnterInitializationMode",
            &[Instantiated],
        ),
        (
            Call::ExitInitializationMode,
            "fmi3ExitInitializationMode",
            &[InitializationMode],
        ),
        (Call::Terminate, "fmi3Terminate", &[StepComplete]),
        (Call::Reset, "fmi3Reset", ALL),
        (Call::Get(Store::Real), "fmi3GetFloat64", READABLE3),
        (Call::Get(Store::Integer), "fmi3GetInt32", READABLE3),
        (Call::Get(Store::Boolean), "fmi3GetBoolean", READABLE3),
        (Call::Get(Store::String), "fmi3GetString", READABLE3),
        (Call::Set(Store::Real), "fmi3SetFloat64", SETTABLE),
        (Call::Set(Store::Integer), "fmi3SetInt32", SETTABLE),
        (Call::Set(Store::Boolean), "fmi3SetBoolean", SETTABLE),
        (Call::Set(Store::String), "fmi3SetString", SETTABLE),
        (Call::DoStep, "fmi3DoStep", &[StepComplete]),
        (Call::GetFmuState, "fmi3GetFMUState", NOT_ERROR),
        (Call::SetFmuState, "fmi3SetFMUState", ALL),
        (Call::FreeFmuState, "fmi3FreeFMUState", ALL),
        (
            Call::SerializedFmuStateSize,
            "fmi3SerializedFMUStateSize",
            ALL,
        ),
        (Call::SerializeFmuState, "fmi3SerializeFMUState", ALL),
        (Call::DeserializeFmuState, "fmi3DeserializeFMUState", ALL),
        (Call::FreeInstance, "fmi3FreeInstance", ALL),
    ],
    phase_names: &[
        (Instantiated, "Instantiated"),
        (InitializationMode, "Initialization Mode"),
        (StepComplete, "Step Mode"),
        (StepFailed, "Step Mode (failed)"),
        (Terminated, "Terminated"),
        (Error, "error"),
        (Fatal, "fatal"),
    ],
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_call_of_both_versions_has_a_name_and_a_row() {
        let calls = [
            Call::SetDebugLogging,
            Call::SetupExperiment,
            Call::EnterInitializationMode,
            Call::ExitInitializationMode,
            Call::Terminate,
            Call::Reset,
            Call::DoStep,
            Call::GetFmuState,
            Call::SetFmuState,
            Call::FreeFmuState,
            Call::SerializedFmuStateSize,
            Call::SerializeFmuState,
            Call::DeserializeFmuState,
            Call::FreeInstance,
        ];
        let stores = [Store::Real, Store::Integer, Store::Boolean, Store::String];
        let all = calls
            .into_iter()
            .chain(stores.iter().map(|&s| Call::Get(s)))
            .chain(stores.iter().map(|&s| Call::Set(s)));
        for call in all {
            for rules in [&FMI2, &FMI3] {
                let name = rules.name(call);
                let prefix = format!("fmi{}", &rules.version[..1]);
                assert!(name.starts_with(&prefix), "{call:?}: {name}");
            }
        }
        let status = [
            None,
            Some(Store::Real),
            Some(Store::Integer),
            Some(Store::Boolean),
        ];
        for store in status.into_iter().chain([Some(Store::String)]) {
            let name = FMI2.name(Call::GetStatus(store));
            assert!(
                name.starts_with("fmi2Get") && name.ends_with("Status"),
                "{name}"
            );
            assert_eq!(FMI2.allowed(Call::GetStatus(store)), STATUS);
        }
        assert_eq!(FMI3.name(Call::Get(Store::Real)), "fmi3GetFloat64");
        assert!(FMI3.allowed(Call::Get(Store::Real)).contains(&Instantiated));
        assert!(!FMI2.allowed(Call::Get(Store::Real)).contains(&Instantiated));
    }
}
