//! One FMI 2.0 and 3.0 co-simulation layer for every FMU of the workspace, after the
//! Modelica Reference FMUs: a model implements [`Model`] (its variables, its
//! initialization and its step) and its cdylib crate says `fmi2_export::export_fmu!(TheModel);`.
//! This crate owns all the rest: the state machines (one table per version, [`rules`]),
//! argument checks, logging, value-reference dispatch ([`vr3`] for FMI 3.0), FMU state and
//! its serialization, and both modelDescription.xml files. The binary exports the `fmi2*`
//! functions ([`ffi`]) and the `fmi3*` ones ([`fmi3_ffi`], [`export_fmi3!`]).

pub mod description;
pub mod ffi;
pub mod fmi3_description;
pub mod fmi3_ffi;
mod fmi3_macro;
pub mod instance;
pub mod logger;
pub mod model;
pub mod named;
pub mod rules;
pub mod state;
pub mod units;
pub mod variable;
pub mod vr3;

pub use description::{guid, model_description, variable_table};
pub use fmi3_description::{check_fmi3, instantiation_token, model_description3};
pub use model::{Host, Model, ModelError, ModelInfo, SilentHost, Values};
pub use variable::{
    check_declarations, Causality, EnumType, Initial, Kind, Start, Store, Variability, Variable,
};

/// The `#[no_mangle] unsafe extern "C"` entry points of [`export_fmu!`] and
/// [`export_fmi3!`], one per `name(arguments) -> return => body;` line, where `body` calls
/// the generic function of [`ffi`], [`fmi3_ffi`] or [`state`] that implements it.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_entry_points {
    ($($name:ident ( $($arg:ident : $t:ty),* $(,)? ) $(-> $ret:ty)? => $body:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $t),*) $(-> $ret)? {
                // SAFETY: the body calls the generic function implementing this FMI
                // function with this function's own arguments, unchanged or cast to the
                // same C layout (an FMI 3.0 `bool` byte widened to the `int` FMI 2.0 uses,
                // `uint8_t*` as `char*`). That function's `# Safety` section asks what
                // the FMI standard asks of every importer calling this symbol, which is
                // this function's contract: an instance NULL or one this library returned
                // and has not freed, used by one call at a time; each array as long as its
                // count; each string NULL or NUL-terminated.
                unsafe { $body }
            }
        )*
    };
}

/// Exports every FMI 2.0 common and co-simulation function for `$model`. Importers
/// (fmpy, OMSimulator) resolve all of them by name, so capabilities we do not offer still
/// have an entry point that answers fmi2Error with the reason.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        const _: () = {
            use ::std::ffi::{c_char, c_int, c_uint};
            use $crate::ffi::{self, CallbackFunctions, Component, FmuState};
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::TYPES_PLATFORM.as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::VERSION.as_ptr()
            }
            $crate::__fmi_entry_points! {
                fmi2SetDebugLogging(
                    c: Component,
                    on: c_int,
                    n: usize,
                    categories: *const *const c_char,
                ) -> c_int => ffi::set_debug_logging::<M>(c, on, n, categories);
                fmi2Instantiate(
                    name: *const c_char,
                    fmu_type: c_int,
                    guid: *const c_char,
                    resources: *const c_char,
                    functions: *const CallbackFunctions,
                    visible: c_int,
                    logging_on: c_int,
                ) -> Component => ffi::instantiate::<M>(
                    name, fmu_type, guid, resources, functions, visible, logging_on,
                );
                fmi2FreeInstance(c: Component) => ffi::free_instance::<M>(c);
                fmi2SetupExperiment(
                    c: Component,
                    tol_defined: c_int,
                    tol: f64,
                    start: f64,
                    stop_defined: c_int,
                    stop: f64,
                ) -> c_int => ffi::setup_experiment::<M>(
                    c, tol_defined, tol, start, stop_defined, stop,
                );
                fmi2EnterInitializationMode(c: Component) -> c_int
                    => ffi::enter_initialization_mode::<M>(c);
                fmi2ExitInitializationMode(c: Component) -> c_int
                    => ffi::exit_initialization_mode::<M>(c);
                fmi2Terminate(c: Component) -> c_int => ffi::terminate::<M>(c);
                fmi2Reset(c: Component) -> c_int => ffi::reset::<M>(c);
                fmi2GetReal(c: Component, vr: *const c_uint, n: usize, v: *mut f64) -> c_int
                    => ffi::get_real::<M>(c, vr, n, v);
                fmi2GetInteger(c: Component, vr: *const c_uint, n: usize, v: *mut c_int) -> c_int
                    => ffi::get_integer::<M>(c, vr, n, v);
                fmi2GetBoolean(c: Component, vr: *const c_uint, n: usize, v: *mut c_int) -> c_int
                    => ffi::get_boolean::<M>(c, vr, n, v);
                fmi2GetString(c: Component, vr: *const c_uint, n: usize, v: *mut *const c_char)
                    -> c_int => ffi::get_string::<M>(c, vr, n, v);
                fmi2SetReal(c: Component, vr: *const c_uint, n: usize, v: *const f64) -> c_int
                    => ffi::set_real::<M>(c, vr, n, v);
                fmi2SetInteger(c: Component, vr: *const c_uint, n: usize, v: *const c_int) -> c_int
                    => ffi::set_integer::<M>(c, vr, n, v);
                fmi2SetBoolean(c: Component, vr: *const c_uint, n: usize, v: *const c_int) -> c_int
                    => ffi::set_boolean::<M>(c, vr, n, v);
                fmi2SetString(c: Component, vr: *const c_uint, n: usize, v: *const *const c_char)
                    -> c_int => ffi::set_string::<M>(c, vr, n, v);
                fmi2GetFMUstate(c: Component, state: *mut FmuState) -> c_int
                    => ffi::get_fmu_state::<M>(c, state);
                fmi2SetFMUstate(c: Component, state: FmuState) -> c_int
                    => ffi::set_fmu_state::<M>(c, state);
                fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> c_int
                    => ffi::free_fmu_state::<M>(c, state);
                fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize) -> c_int
                    => ffi::serialized_fmu_state_size::<M>(c, state, size);
                fmi2SerializeFMUstate(
                    c: Component,
                    state: FmuState,
                    bytes: *mut c_char,
                    size: usize,
                ) -> c_int => ffi::serialize_fmu_state::<M>(c, state, bytes, size);
                fmi2DeSerializeFMUstate(
                    c: Component,
                    bytes: *const c_char,
                    size: usize,
                    state: *mut FmuState,
                ) -> c_int => ffi::deserialize_fmu_state::<M>(c, bytes, size, state);
                fmi2GetDirectionalDerivative(
                    c: Component,
                    _unknown: *const c_uint,
                    _n_unknown: usize,
                    _known: *const c_uint,
                    _n_known: usize,
                    _dv_known: *const f64,
                    _dv_unknown: *mut f64,
                ) -> c_int => ffi::unsupported::<M>(
                    c,
                    "fmi2GetDirectionalDerivative",
                    "not provided (providesDirectionalDerivative=\"false\")",
                );
                fmi2SetRealInputDerivatives(
                    c: Component,
                    _vr: *const c_uint,
                    _n: usize,
                    _order: *const c_int,
                    _v: *const f64,
                ) -> c_int => ffi::unsupported::<M>(
                    c,
                    "fmi2SetRealInputDerivatives",
                    "inputs are not interpolated (canInterpolateInputs=\"false\")",
                );
                fmi2GetRealOutputDerivatives(
                    c: Component,
                    _vr: *const c_uint,
                    _n: usize,
                    _order: *const c_int,
                    _v: *mut f64,
                ) -> c_int => ffi::unsupported::<M>(
                    c,
                    "fmi2GetRealOutputDerivatives",
                    "no output derivatives (maxOutputDerivativeOrder=\"0\")",
                );
                fmi2DoStep(c: Component, t: f64, h: f64, no_set_prior: c_int) -> c_int
                    => ffi::do_step::<M>(c, t, h, no_set_prior);
                fmi2CancelStep(c: Component) -> c_int => ffi::unsupported::<M>(
                    c,
                    "fmi2CancelStep",
                    "no step is in progress: fmi2DoStep runs synchronously",
                );
                fmi2GetStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int
                    => ffi::get_status::<M>(c, kind, v);
                fmi2GetRealStatus(c: Component, kind: c_int, v: *mut f64) -> c_int
                    => ffi::get_real_status::<M>(c, kind, v);
                fmi2GetIntegerStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int
                    => ffi::get_integer_status::<M>(c, kind, v);
                fmi2GetBooleanStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int
                    => ffi::get_boolean_status::<M>(c, kind, v);
                fmi2GetStringStatus(c: Component, kind: c_int, v: *mut *const c_char) -> c_int
                    => ffi::get_string_status::<M>(c, kind, v);
            }
        };
        // The same binary serves FMI 3.0 (dist/fmi3/<Model>.fmu).
        $crate::export_fmi3!($model);
    };
}
