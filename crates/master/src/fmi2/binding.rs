//! Loading an FMI 2.0 shared library and resolving every common and co-simulation
//! function by name, as fmpy and OMSimulator do: a binary that lacks one is refused with
//! the missing symbol's name.

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::Path;

use crate::Error;

/// The C types come from `fmi2-types`, which the export layer shares: an importer needs
/// no exporter to know the FMI 2.0 layout. Statuses stay raw C ints here, since a foreign
/// FMU may answer any int.
pub use fmi2_types::{
    CallbackFunctions, Component, FmuState, LoggerFn, StatusKind, CO_SIMULATION, MODEL_EXCHANGE,
};

pub type Status = c_int;

pub const OK: Status = fmi2_types::Status::Ok.code();
pub const WARNING: Status = fmi2_types::Status::Warning.code();
pub const DISCARD: Status = fmi2_types::Status::Discard.code();
pub const ERROR: Status = fmi2_types::Status::Error.code();
pub const FATAL: Status = fmi2_types::Status::Fatal.code();
pub const PENDING: Status = fmi2_types::Status::Pending.code();

pub fn status_name(s: Status) -> &'static str {
    fmi2_types::Status::name_of(s)
}

extern "C" {
    /// The variadic logger of `logger_shim.c`.
    pub fn tunnel_cosim_fmi2_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// `allocateMemory` of fmi2CallbackFunctions, for FMUs that use it.
///
/// # Safety
/// Called by the FMU only, as `calloc`.
pub unsafe extern "C" fn calloc_callback(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no precondition: any `n` and `size` give memory or NULL (an
    // overflowing product included).
    unsafe { libc_calloc(n, size) }
}

/// `freeMemory` of fmi2CallbackFunctions.
///
/// # Safety
/// Called by the FMU only, as `free`, with memory from [`calloc_callback`] or NULL.
pub unsafe extern "C" fn free_callback(p: *mut c_void) {
    // SAFETY: `p` is NULL or memory from calloc_callback, so from the same C allocator,
    // not freed yet (this function's contract, FMI 2.0's for freeMemory).
    unsafe { libc_free(p) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

crate::library::functions! {
    /// Every FMI 2.0 common and co-simulation function of one binary.

    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(Component, c_int, usize, *const *const c_char) -> Status;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    reset: "fmi2Reset" => fn(Component) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const c_uint, usize, *mut f64) -> Status;
    get_integer: "fmi2GetInteger" => fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    get_boolean: "fmi2GetBoolean" => fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    get_string: "fmi2GetString" => fn(Component, *const c_uint, usize, *mut *const c_char) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const c_uint, usize, *const f64) -> Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const c_uint, usize, *const c_int) -> Status;
    set_boolean: "fmi2SetBoolean" => fn(Component, *const c_uint, usize, *const c_int) -> Status;
    set_string: "fmi2SetString" => fn(Component, *const c_uint, usize, *const *const c_char) -> Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut FmuState) -> Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Component, FmuState) -> Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut FmuState) -> Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Component, FmuState, *mut usize) -> Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Component, FmuState, *mut c_char, usize) -> Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Component, *const c_char, usize, *mut FmuState) -> Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Component, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const c_uint, usize, *const c_int, *const f64) -> Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Component, *const c_uint, usize, *const c_int, *mut f64) -> Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> Status;
    cancel_step: "fmi2CancelStep" => fn(Component) -> Status;
    get_status: "fmi2GetStatus" => fn(Component, c_int, *mut Status) -> Status;
    get_real_status: "fmi2GetRealStatus" => fn(Component, c_int, *mut f64) -> Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Component, c_int, *mut c_int) -> Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Component, c_int, *mut c_int) -> Status;
    get_string_status: "fmi2GetStringStatus" => fn(Component, c_int, *mut *const c_char) -> Status;
}

/// A loaded FMU binary. The library stays loaded as long as this value (and so every
/// instance holding an `Arc` of it) lives.
pub struct Binary {
    pub functions: Functions,
    /// Set when any instance returned fmi2Fatal: FMI 2.0 then forbids calls to every
    /// instance of the FMU.
    pub fatal: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// Where its instances run when the FMU is isolated: `functions` are then the proxies
    /// of [`super::isolated`] and no library is loaded into this process.
    pub isolation: Option<super::isolated::Isolated>,
    _library: Option<libloading::Library>,
}

impl Binary {
    /// Loads `path` and resolves every function.
    pub fn load(path: &Path) -> Result<Binary, Error> {
        let library = crate::library::load(path)?;
        // SAFETY: Functions::resolve reads each `fmi2*` symbol as the signature that
        // fmi2FunctionTypes.h gives it (the table above is written from that header), which
        // is what an FMI 2.0 binary exporting that name promises; a binary that exports a
        // different function under an FMI name breaks the standard, and no importer can
        // tell from the symbol.
        let functions = unsafe { Functions::resolve(&library, path)? };
        Ok(Binary {
            functions,
            fatal: Default::default(),
            isolation: None,
            _library: Some(library),
        })
    }

    /// A binary whose functions are already part of this program (an FMU it exports
    /// itself, as the protocol's fuzz target in `fuzz/` does): nothing is loaded.
    pub fn linked(functions: Functions) -> Binary {
        Binary {
            functions,
            fatal: Default::default(),
            isolation: None,
            _library: None,
        }
    }

    /// A binary whose instances each run in a child process (see [`super::isolated`]).
    pub fn isolated(isolated: super::isolated::Isolated) -> Binary {
        Binary {
            functions: super::isolated::proxy_functions(),
            fatal: Default::default(),
            isolation: Some(isolated),
            _library: None,
        }
    }
}
