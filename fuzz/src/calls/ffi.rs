//! The C functions of the model under test, as its FMU exports them: declared here,
//! defined in each `fmi_*` target (and `isolation_frames`) by `export_fmu!`.

use std::ffi::{c_char, c_int, c_uint, c_void};

use fmi2_export::Model;
use fmi2_types::{CallbackFunctions, Component, FmuState};

pub type Instance3 = *mut c_void;
pub type LogMessageFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
pub type IntermediateUpdateFn =
    unsafe extern "C" fn(*mut c_void, f64, bool, bool, bool, bool, *mut bool, *mut f64);

extern "C" {
    pub fn fmi2Instantiate(
        name: *const c_char,
        kind: c_int,
        guid: *const c_char,
        resources: *const c_char,
        functions: *const CallbackFunctions,
        visible: c_int,
        logging_on: c_int,
    ) -> Component;
    pub fn fmi2FreeInstance(c: Component);
    pub fn fmi2SetDebugLogging(
        c: Component,
        on: c_int,
        n: usize,
        cats: *const *const c_char,
    ) -> c_int;
    pub fn fmi2SetupExperiment(
        c: Component,
        td: c_int,
        tol: f64,
        t0: f64,
        sd: c_int,
        stop: f64,
    ) -> c_int;
    pub fn fmi2EnterInitializationMode(c: Component) -> c_int;
    pub fn fmi2ExitInitializationMode(c: Component) -> c_int;
    pub fn fmi2Terminate(c: Component) -> c_int;
    pub fn fmi2Reset(c: Component) -> c_int;
    pub fn fmi2GetReal(c: Component, vr: *const c_uint, n: usize, v: *mut f64) -> c_int;
    pub fn fmi2GetInteger(c: Component, vr: *const c_uint, n: usize, v: *mut c_int) -> c_int;
    pub fn fmi2GetBoolean(c: Component, vr: *const c_uint, n: usize, v: *mut c_int) -> c_int;
    pub fn fmi2GetString(c: Component, vr: *const c_uint, n: usize, v: *mut *const c_char)
        -> c_int;
    pub fn fmi2SetReal(c: Component, vr: *const c_uint, n: usize, v: *const f64) -> c_int;
    pub fn fmi2SetInteger(c: Component, vr: *const c_uint, n: usize, v: *const c_int) -> c_int;
    pub fn fmi2SetBoolean(c: Component, vr: *const c_uint, n: usize, v: *const c_int) -> c_int;
    pub fn fmi2SetString(
        c: Component,
        vr: *const c_uint,
        n: usize,
        v: *const *const c_char,
    ) -> c_int;
    pub fn fmi2GetFMUstate(c: Component, s: *mut FmuState) -> c_int;
    pub fn fmi2SetFMUstate(c: Component, s: FmuState) -> c_int;
    pub fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> c_int;
    pub fn fmi2SerializedFMUstateSize(c: Component, s: FmuState, size: *mut usize) -> c_int;
    pub fn fmi2SerializeFMUstate(
        c: Component,
        s: FmuState,
        bytes: *mut c_char,
        size: usize,
    ) -> c_int;
    pub fn fmi2DeSerializeFMUstate(
        c: Component,
        bytes: *const c_char,
        size: usize,
        s: *mut FmuState,
    ) -> c_int;
    pub fn fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> c_int;
    pub fn fmi2CancelStep(c: Component) -> c_int;
    pub fn fmi2GetStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetRealStatus(c: Component, kind: c_int, v: *mut f64) -> c_int;
    pub fn fmi2GetIntegerStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetBooleanStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    pub fn fmi2GetStringStatus(c: Component, kind: c_int, v: *mut *const c_char) -> c_int;
    pub fn fmi2GetDirectionalDerivative(
        c: Component,
        u: *const c_uint,
        nu: usize,
        k: *const c_uint,
        nk: usize,
        dk: *const f64,
        du: *mut f64,
    ) -> c_int;

    pub fn fmi3InstantiateCoSimulation(
        name: *const c_char,
        token: *const c_char,
        resources: *const c_char,
        visible: u8,
        logging_on: u8,
        event_mode_used: u8,
        early_return_allowed: u8,
        required: *const u32,
        n_required: usize,
        environment: *mut c_void,
        log: Option<LogMessageFn>,
        intermediate: Option<IntermediateUpdateFn>,
    ) -> Instance3;
    pub fn fmi3FreeInstance(c: Instance3);
    pub fn fmi3SetDebugLogging(c: Instance3, on: u8, n: usize, cats: *const *const c_char)
        -> c_int;
    pub fn fmi3EnterInitializationMode(
        c: Instance3,
        td: u8,
        tol: f64,
        t0: f64,
        sd: u8,
        stop: f64,
    ) -> c_int;
    pub fn fmi3ExitInitializationMode(c: Instance3) -> c_int;
    pub fn fmi3Terminate(c: Instance3) -> c_int;
    pub fn fmi3Reset(c: Instance3) -> c_int;
    pub fn fmi3GetFloat64(c: Instance3, vr: *const u32, nvr: usize, v: *mut f64, n: usize)
        -> c_int;
    pub fn fmi3GetInt32(c: Instance3, vr: *const u32, nvr: usize, v: *mut i32, n: usize) -> c_int;
    pub fn fmi3GetBoolean(c: Instance3, vr: *const u32, nvr: usize, v: *mut u8, n: usize) -> c_int;
    pub fn fmi3GetString(
        c: Instance3,
        vr: *const u32,
        nvr: usize,
        v: *mut *const c_char,
        n: usize,
    ) -> c_int;
    pub fn fmi3SetFloat64(
        c: Instance3,
        vr: *const u32,
        nvr: usize,
        v: *const f64,
        n: usize,
    ) -> c_int;
    pub fn fmi3SetInt32(c: Instance3, vr: *const u32, nvr: usize, v: *const i32, n: usize)
        -> c_int;
    pub fn fmi3SetBoolean(
        c: Instance3,
        vr: *const u32,
        nvr: usize,
        v: *const u8,
        n: usize,
    ) -> c_int;
    pub fn fmi3SetString(
        c: Instance3,
        vr: *const u32,
        nvr: usize,
        v: *const *const c_char,
        n: usize,
    ) -> c_int;
    pub fn fmi3GetUInt8(c: Instance3, vr: *const u32, nvr: usize, v: *mut u8, n: usize) -> c_int;
    pub fn fmi3DoStep(
        c: Instance3,
        t: f64,
        h: f64,
        no_set_prior: u8,
        event_handling_needed: *mut u8,
        terminate: *mut u8,
        early_return: *mut u8,
        last_successful_time: *mut f64,
    ) -> c_int;
    pub fn fmi3GetFMUState(c: Instance3, s: *mut FmuState) -> c_int;
    pub fn fmi3SetFMUState(c: Instance3, s: FmuState) -> c_int;
    pub fn fmi3FreeFMUState(c: Instance3, s: *mut FmuState) -> c_int;
    pub fn fmi3SerializedFMUStateSize(c: Instance3, s: FmuState, size: *mut usize) -> c_int;
    pub fn fmi3SerializeFMUState(c: Instance3, s: FmuState, bytes: *mut u8, size: usize) -> c_int;
    pub fn fmi3DeserializeFMUState(
        c: Instance3,
        bytes: *const u8,
        size: usize,
        s: *mut FmuState,
    ) -> c_int;
    pub fn fmi3EnterEventMode(c: Instance3) -> c_int;
    pub fn fmi3GetNumberOfContinuousStates(c: Instance3, n: *mut usize) -> c_int;
}

/// The FMI 2.0 function table of model `M` for the master's importer
/// ([`cosim_master::fmi2::Binary::linked`]): the symbols `export_fmu!(M)` defines in
/// the calling target.
pub fn fmi2_functions<M: Model>() -> cosim_master::fmi2::binding::Functions {
    extern "C" {
        fn fmi2GetTypesPlatform() -> *const c_char;
        fn fmi2GetVersion() -> *const c_char;
        fn fmi2SetRealInputDerivatives(
            c: Component,
            vr: *const c_uint,
            n: usize,
            order: *const c_int,
            v: *const f64,
        ) -> c_int;
        fn fmi2GetRealOutputDerivatives(
            c: Component,
            vr: *const c_uint,
            n: usize,
            order: *const c_int,
            v: *mut f64,
        ) -> c_int;
    }
    cosim_master::fmi2::binding::Functions {
        get_types_platform: fmi2GetTypesPlatform,
        get_version: fmi2GetVersion,
        set_debug_logging: fmi2SetDebugLogging,
        instantiate: fmi2Instantiate,
        free_instance: fmi2FreeInstance,
        setup_experiment: fmi2SetupExperiment,
        enter_initialization_mode: fmi2EnterInitializationMode,
        exit_initialization_mode: fmi2ExitInitializationMode,
        terminate: fmi2Terminate,
        reset: fmi2Reset,
        get_real: fmi2GetReal,
        get_integer: fmi2GetInteger,
        get_boolean: fmi2GetBoolean,
        get_string: fmi2GetString,
        set_real: fmi2SetReal,
        set_integer: fmi2SetInteger,
        set_boolean: fmi2SetBoolean,
        set_string: fmi2SetString,
        get_fmu_state: fmi2GetFMUstate,
        set_fmu_state: fmi2SetFMUstate,
        free_fmu_state: fmi2FreeFMUstate,
        serialized_fmu_state_size: fmi2SerializedFMUstateSize,
        serialize_fmu_state: fmi2SerializeFMUstate,
        deserialize_fmu_state: fmi2DeSerializeFMUstate,
        get_directional_derivative: fmi2GetDirectionalDerivative,
        set_real_input_derivatives: fmi2SetRealInputDerivatives,
        get_real_output_derivatives: fmi2GetRealOutputDerivatives,
        do_step: fmi2DoStep,
        cancel_step: fmi2CancelStep,
        get_status: fmi2GetStatus,
        get_real_status: fmi2GetRealStatus,
        get_integer_status: fmi2GetIntegerStatus,
        get_boolean_status: fmi2GetBooleanStatus,
        get_string_status: fmi2GetStringStatus,
    }
}
