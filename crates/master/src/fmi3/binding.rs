//! The FMI 3.0 C interface a co-simulation importer calls (FMI 3.0 §2.3, §4.2), written
//! from the standard's `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`: `fmi3Boolean` is
//! C99 `bool` (Rust `bool`), `fmi3String` a `const char*`, `fmi3Binary` a `const uint8_t*`,
//! `fmi3Instance`, `fmi3InstanceEnvironment` and `fmi3FMUState` opaque pointers, statuses
//! the `fmi3Status` enum (OK 0 ... Fatal 4, kept as raw ints: a foreign FMU may answer
//! any int). What the FMU writes as an `fmi3Boolean` (out-arguments, `fmi3GetBoolean`'s
//! values) is read as a byte ([`Bool`]), never as a Rust `bool`: a foreign FMU may write
//! 2, which a `bool` must not hold. Only the functions this master calls are required of a binary; the
//! model-exchange, clock and scheduled-execution ones are not resolved.

use std::ffi::{c_char, c_void};
use std::path::Path;

use crate::calls::Status;
use crate::Error;

pub type Instance3 = *mut c_void;
pub type FmuState3 = *mut c_void;
pub type ValueReference = u32;

/// `fmi3LogMessageCallback`.
pub type LogMessageFn = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

/// `fmi3IntermediateUpdateCallback`: (env, intermediateUpdateTime,
/// intermediateVariableSetRequested, intermediateVariableGetAllowed,
/// intermediateStepFinished, canReturnEarly, earlyReturnRequested*, earlyReturnTime*).
pub type IntermediateUpdateFn =
    unsafe extern "C" fn(*mut c_void, f64, bool, bool, bool, bool, *mut bool, *mut f64);

type Vr = *const ValueReference;

/// An `fmi3Boolean` the FMU writes: any byte, non-zero is true.
pub type Bool = u8;

crate::library::functions! {
    /// The FMI 3.0 common and co-simulation functions of one binary.
    get_version: "fmi3GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi3SetDebugLogging" => fn(Instance3, bool, usize, *const *const c_char) -> Status;
    instantiate_co_simulation: "fmi3InstantiateCoSimulation" => fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, Vr, usize, *mut c_void, Option<LogMessageFn>, Option<IntermediateUpdateFn>) -> Instance3;
    free_instance: "fmi3FreeInstance" => fn(Instance3);
    enter_initialization_mode: "fmi3EnterInitializationMode" => fn(Instance3, bool, f64, f64, bool, f64) -> Status;
    exit_initialization_mode: "fmi3ExitInitializationMode" => fn(Instance3) -> Status;
    enter_event_mode: "fmi3EnterEventMode" => fn(Instance3) -> Status;
    terminate: "fmi3Terminate" => fn(Instance3) -> Status;
    reset: "fmi3Reset" => fn(Instance3) -> Status;
    get_float32: "fmi3GetFloat32" => fn(Instance3, Vr, usize, *mut f32, usize) -> Status;
    get_float64: "fmi3GetFloat64" => fn(Instance3, Vr, usize, *mut f64, usize) -> Status;
    get_int8: "fmi3GetInt8" => fn(Instance3, Vr, usize, *mut i8, usize) -> Status;
    get_uint8: "fmi3GetUInt8" => fn(Instance3, Vr, usize, *mut u8, usize) -> Status;
    get_int16: "fmi3GetInt16" => fn(Instance3, Vr, usize, *mut i16, usize) -> Status;
    get_uint16: "fmi3GetUInt16" => fn(Instance3, Vr, usize, *mut u16, usize) -> Status;
    get_int32: "fmi3GetInt32" => fn(Instance3, Vr, usize, *mut i32, usize) -> Status;
    get_uint32: "fmi3GetUInt32" => fn(Instance3, Vr, usize, *mut u32, usize) -> Status;
    get_int64: "fmi3GetInt64" => fn(Instance3, Vr, usize, *mut i64, usize) -> Status;
    get_uint64: "fmi3GetUInt64" => fn(Instance3, Vr, usize, *mut u64, usize) -> Status;
    get_boolean: "fmi3GetBoolean" => fn(Instance3, Vr, usize, *mut Bool, usize) -> Status;
    get_string: "fmi3GetString" => fn(Instance3, Vr, usize, *mut *const c_char, usize) -> Status;
    get_binary: "fmi3GetBinary" => fn(Instance3, Vr, usize, *mut usize, *mut *const u8, usize) -> Status;
    set_float32: "fmi3SetFloat32" => fn(Instance3, Vr, usize, *const f32, usize) -> Status;
    set_float64: "fmi3SetFloat64" => fn(Instance3, Vr, usize, *const f64, usize) -> Status;
    set_int8: "fmi3SetInt8" => fn(Instance3, Vr, usize, *const i8, usize) -> Status;
    set_uint8: "fmi3SetUInt8" => fn(Instance3, Vr, usize, *const u8, usize) -> Status;
    set_int16: "fmi3SetInt16" => fn(Instance3, Vr, usize, *const i16, usize) -> Status;
    set_uint16: "fmi3SetUInt16" => fn(Instance3, Vr, usize, *const u16, usize) -> Status;
    set_int32: "fmi3SetInt32" => fn(Instance3, Vr, usize, *const i32, usize) -> Status;
    set_uint32: "fmi3SetUInt32" => fn(Instance3, Vr, usize, *const u32, usize) -> Status;
    set_int64: "fmi3SetInt64" => fn(Instance3, Vr, usize, *const i64, usize) -> Status;
    set_uint64: "fmi3SetUInt64" => fn(Instance3, Vr, usize, *const u64, usize) -> Status;
    set_boolean: "fmi3SetBoolean" => fn(Instance3, Vr, usize, *const Bool, usize) -> Status;
    set_string: "fmi3SetString" => fn(Instance3, Vr, usize, *const *const c_char, usize) -> Status;
    set_binary: "fmi3SetBinary" => fn(Instance3, Vr, usize, *const usize, *const *const u8, usize) -> Status;
    get_fmu_state: "fmi3GetFMUState" => fn(Instance3, *mut FmuState3) -> Status;
    set_fmu_state: "fmi3SetFMUState" => fn(Instance3, FmuState3) -> Status;
    free_fmu_state: "fmi3FreeFMUState" => fn(Instance3, *mut FmuState3) -> Status;
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => fn(Instance3, FmuState3, *mut usize) -> Status;
    serialize_fmu_state: "fmi3SerializeFMUState" => fn(Instance3, FmuState3, *mut u8, usize) -> Status;
    deserialize_fmu_state: "fmi3DeserializeFMUState" => fn(Instance3, *const u8, usize, *mut FmuState3) -> Status;
    update_discrete_states: "fmi3UpdateDiscreteStates" => fn(Instance3, *mut Bool, *mut Bool, *mut Bool, *mut Bool, *mut Bool, *mut f64) -> Status;
    enter_step_mode: "fmi3EnterStepMode" => fn(Instance3) -> Status;
    do_step: "fmi3DoStep" => fn(Instance3, f64, f64, bool, *mut Bool, *mut Bool, *mut Bool, *mut f64) -> Status;
}

/// A loaded FMI 3.0 binary; the library stays loaded as long as this value (and so every
/// instance holding an `Arc` of it) lives.
pub struct Binary {
    pub functions: Functions,
    /// Set when any instance returned fmi3Fatal: FMI 3.0 then forbids calls to every
    /// instance of the FMU.
    pub fatal: std::sync::Arc<std::sync::atomic::AtomicBool>,
    _library: libloading::Library,
}

impl Binary {
    /// Loads `path` and resolves every function.
    pub fn load(path: &Path) -> Result<Binary, Error> {
        let library = crate::library::load(path)?;
        // SAFETY: Functions::resolve reads each `fmi3*` symbol as the signature that
        // fmi3FunctionTypes.h gives it (the table above is written from that header), what
        // an FMI 3.0 binary exporting that name promises; as for FMI 2.0, a binary that
        // exports something else under an FMI name cannot be told apart by its symbol.
        let functions = unsafe { Functions::resolve(&library, path)? };
        Ok(Binary {
            functions,
            fatal: Default::default(),
            _library: library,
        })
    }
}
