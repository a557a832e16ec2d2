//! [`crate::export_fmi3!`]: the `fmi3*` symbols of one model, every function of FMI 3.0's
//! `fmi3Functions.h`. [`crate::export_fmu!`] invokes it, so each cdylib serves FMI 2.0
//! and 3.0 from one binary (the names never clash). Capabilities the modelDescription
//! declares absent (model exchange, scheduled execution, clocks, event mode,
//! configuration mode, derivatives, types we have no variables of) still have an entry
//! point that answers fmi3Error with the reason, because importers resolve every symbol.

/// An entry point that answers fmi3Error with `$reason`; the arguments after the
/// instance are ignored.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_unsupported {
    ($m:ty, $name:ident ( $($arg:ident : $t:ty),* ) => $reason:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: *mut ::std::ffi::c_void,
            $($arg: $t),*
        ) -> ::std::ffi::c_int {
            $( let _ = $arg; )*
            // SAFETY: ffi::unsupported reads only `instance`, which the FMI standard requires
            // to be NULL or an instance this library returned and has not freed, used by one
            // call at a time: this function's contract and unsupported's. The other
            // arguments are not touched.
            unsafe { $crate::ffi::unsupported::<$m>(instance, stringify!($name), $reason) }
        }
    };
}

/// Get and set of a type none of our variables has.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_such_type {
    ($m:ty, $type_name:literal, $get:ident, $set:ident, $t:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: *mut ::std::ffi::c_void,
            vr: *const u32,
            n_vr: usize,
            _values: *mut $t,
            _n_values: usize,
        ) -> ::std::ffi::c_int {
            // SAFETY: no_such_type reads `instance` and the `n_vr` value references at `vr`,
            // which the FMI standard requires to be NULL or a live instance of this library
            // and an array of `n_vr` elements: this function's contract and no_such_type's.
            // The values array is not touched.
            unsafe {
                $crate::fmi3_ffi::no_such_type::<$m>(
                    instance,
                    stringify!($get),
                    $type_name,
                    vr,
                    n_vr,
                )
            }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: *mut ::std::ffi::c_void,
            vr: *const u32,
            n_vr: usize,
            _values: *const $t,
            _n_values: usize,
        ) -> ::std::ffi::c_int {
            // SAFETY: as in the getter above: `instance` and `vr` as FMI requires, the values
            // not touched.
            unsafe {
                $crate::fmi3_ffi::no_such_type::<$m>(
                    instance,
                    stringify!($set),
                    $type_name,
                    vr,
                    n_vr,
                )
            }
        }
    };
}

/// Exports every FMI 3.0 function for `$model` (see the module doc).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use ::std::ffi::{c_char, c_int, c_void};
            use $crate::fmi3_ffi::{self as f3, Fmi3Instance, IntermediateUpdateFn};
            use $crate::logger::LogMessageFn;
            use $crate::state::FmuState;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                f3::VERSION.as_ptr()
            }
            $crate::__fmi_entry_points! {
                fmi3SetDebugLogging(
                    c: Fmi3Instance,
                    on: u8,
                    n: usize,
                    categories: *const *const c_char,
                ) -> c_int => $crate::ffi::set_debug_logging::<M>(c, on as c_int, n, categories);
                fmi3InstantiateCoSimulation(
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
                ) -> Fmi3Instance => f3::instantiate_co_simulation::<M>(
                    name,
                    token,
                    resources,
                    visible,
                    logging_on,
                    event_mode_used,
                    early_return_allowed,
                    required,
                    n_required,
                    environment,
                    log,
                    intermediate,
                );
                fmi3InstantiateModelExchange(
                    name: *const c_char,
                    _token: *const c_char,
                    _resources: *const c_char,
                    _visible: u8,
                    _logging_on: u8,
                    environment: *mut c_void,
                    log: Option<LogMessageFn>,
                ) -> Fmi3Instance => f3::instantiate_other::<M>(
                    "fmi3InstantiateModelExchange",
                    name,
                    environment,
                    log,
                );
                fmi3InstantiateScheduledExecution(
                    name: *const c_char,
                    _token: *const c_char,
                    _resources: *const c_char,
                    _visible: u8,
                    _logging_on: u8,
                    environment: *mut c_void,
                    log: Option<LogMessageFn>,
                    _clock_update: Option<unsafe extern "C" fn(*mut c_void)>,
                    _lock: Option<unsafe extern "C" fn()>,
                    _unlock: Option<unsafe extern "C" fn()>,
                ) -> Fmi3Instance => f3::instantiate_other::<M>(
                    "fmi3InstantiateScheduledExecution",
                    name,
                    environment,
                    log,
                );
                fmi3FreeInstance(c: Fmi3Instance) => $crate::ffi::free_instance::<M>(c);
                fmi3EnterInitializationMode(
                    c: Fmi3Instance,
                    tolerance_defined: u8,
                    tolerance: f64,
                    start: f64,
                    stop_defined: u8,
                    stop: f64,
                ) -> c_int => f3::enter_initialization_mode::<M>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start,
                    stop_defined,
                    stop,
                );
                fmi3ExitInitializationMode(c: Fmi3Instance) -> c_int
                    => $crate::ffi::exit_initialization_mode::<M>(c);
                fmi3Terminate(c: Fmi3Instance) -> c_int => $crate::ffi::terminate::<M>(c);
                fmi3Reset(c: Fmi3Instance) -> c_int => $crate::ffi::reset::<M>(c);
                fmi3GetFloat64(c: Fmi3Instance, vr: *const u32, n_vr: usize, v: *mut f64, n: usize)
                    -> c_int => f3::get_float64::<M>(c, vr, n_vr, v, n);
                fmi3GetInt32(c: Fmi3Instance, vr: *const u32, n_vr: usize, v: *mut i32, n: usize)
                    -> c_int => f3::get_int32::<M>(c, vr, n_vr, v, n);
                fmi3GetBoolean(c: Fmi3Instance, vr: *const u32, n_vr: usize, v: *mut u8, n: usize)
                    -> c_int => f3::get_boolean::<M>(c, vr, n_vr, v, n);
                fmi3GetString(
                    c: Fmi3Instance,
                    vr: *const u32,
                    n_vr: usize,
                    v: *mut *const c_char,
                    n: usize,
                ) -> c_int => f3::get_string::<M>(c, vr, n_vr, v, n);
                fmi3SetFloat64(
                    c: Fmi3Instance,
                    vr: *const u32,
                    n_vr: usize,
                    v: *const f64,
                    n: usize,
                ) -> c_int => f3::set_float64::<M>(c, vr, n_vr, v, n);
                fmi3SetInt32(c: Fmi3Instance, vr: *const u32, n_vr: usize, v: *const i32, n: usize)
                    -> c_int => f3::set_int32::<M>(c, vr, n_vr, v, n);
                fmi3SetBoolean(c: Fmi3Instance, vr: *const u32, n_vr: usize, v: *const u8, n: usize)
                    -> c_int => f3::set_boolean::<M>(c, vr, n_vr, v, n);
                fmi3SetString(
                    c: Fmi3Instance,
                    vr: *const u32,
                    n_vr: usize,
                    v: *const *const c_char,
                    n: usize,
                ) -> c_int => f3::set_string::<M>(c, vr, n_vr, v, n);
                fmi3DoStep(
                    c: Fmi3Instance,
                    t: f64,
                    h: f64,
                    no_set_prior: u8,
                    event_handling_needed: *mut u8,
                    terminate_simulation: *mut u8,
                    early_return: *mut u8,
                    last_successful_time: *mut f64,
                ) -> c_int => f3::do_step::<M>(
                    c,
                    t,
                    h,
                    no_set_prior,
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                );
                fmi3GetFMUState(c: Fmi3Instance, s: *mut FmuState) -> c_int
                    => $crate::state::get_fmu_state::<M>(c, s);
                fmi3SetFMUState(c: Fmi3Instance, s: FmuState) -> c_int
                    => $crate::state::set_fmu_state::<M>(c, s);
                fmi3FreeFMUState(c: Fmi3Instance, s: *mut FmuState) -> c_int
                    => $crate::state::free_fmu_state::<M>(c, s);
                fmi3SerializedFMUStateSize(c: Fmi3Instance, s: FmuState, size: *mut usize) -> c_int
                    => $crate::state::serialized_fmu_state_size::<M>(c, s, size);
                fmi3SerializeFMUState(c: Fmi3Instance, s: FmuState, bytes: *mut u8, size: usize)
                    -> c_int => $crate::state::serialize_fmu_state::<M>(
                        c,
                        s,
                        bytes as *mut c_char,
                        size,
                    );
                fmi3DeserializeFMUState(
                    c: Fmi3Instance,
                    bytes: *const u8,
                    size: usize,
                    s: *mut FmuState,
                ) -> c_int => $crate::state::deserialize_fmu_state::<M>(
                    c,
                    bytes as *const c_char,
                    size,
                    s,
                );
                fmi3GetNumberOfContinuousStates(c: Fmi3Instance, n: *mut usize) -> c_int
                    => f3::zero_count::<M>(c, "fmi3GetNumberOfContinuousStates", n);
                fmi3GetNumberOfEventIndicators(c: Fmi3Instance, n: *mut usize) -> c_int
                    => f3::zero_count::<M>(c, "fmi3GetNumberOfEventIndicators", n);
            }

            $crate::__fmi3_no_such_type!(M, "Float32", fmi3GetFloat32, fmi3SetFloat32, f32);
            $crate::__fmi3_no_such_type!(M, "Int8", fmi3GetInt8, fmi3SetInt8, i8);
            $crate::__fmi3_no_such_type!(M, "UInt8", fmi3GetUInt8, fmi3SetUInt8, u8);
            $crate::__fmi3_no_such_type!(M, "Int16", fmi3GetInt16, fmi3SetInt16, i16);
            $crate::__fmi3_no_such_type!(M, "UInt16", fmi3GetUInt16, fmi3SetUInt16, u16);
            $crate::__fmi3_no_such_type!(M, "UInt32", fmi3GetUInt32, fmi3SetUInt32, u32);
            $crate::__fmi3_no_such_type!(M, "Int64", fmi3GetInt64, fmi3SetInt64, i64);
            $crate::__fmi3_no_such_type!(M, "UInt64", fmi3GetUInt64, fmi3SetUInt64, u64);
            $crate::__fmi3_no_such_type!(M, "Binary", fmi3GetBinary, fmi3SetBinary, *const u8);

            const NO_CLOCKS: &str = "the FMU has no clocks (co-simulation without scheduled execution)";
            const NO_EVENTS: &str = "the FMU has no event mode (hasEventMode=\"false\")";
            const CS_ONLY: &str = "a model-exchange function; the FMU is co-simulation only";
            const NO_CONFIG: &str = "the FMU has no structural parameters (no configuration mode)";
            const NO_DEPS: &str = "not provided: the dependencies are in the modelDescription's ModelStructure";
            $crate::__fmi3_unsupported!(M, fmi3GetClock(vr: *const u32, n: usize, v: *mut u8) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3SetClock(vr: *const u32, n: usize, v: *const u8) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3GetIntervalDecimal(vr: *const u32, n: usize, i: *mut f64, q: *mut c_int) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3GetIntervalFraction(vr: *const u32, n: usize, c: *mut u64, r: *mut u64, q: *mut c_int) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3GetShiftDecimal(vr: *const u32, n: usize, s: *mut f64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3GetShiftFraction(vr: *const u32, n: usize, c: *mut u64, r: *mut u64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3SetIntervalDecimal(vr: *const u32, n: usize, i: *const f64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3SetIntervalFraction(vr: *const u32, n: usize, c: *const u64, r: *const u64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3SetShiftDecimal(vr: *const u32, n: usize, s: *const f64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3SetShiftFraction(vr: *const u32, n: usize, c: *const u64, r: *const u64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3ActivateModelPartition(clock: u32, t: f64) => NO_CLOCKS);
            $crate::__fmi3_unsupported!(M, fmi3GetNumberOfVariableDependencies(vr: u32, n: *mut usize) => NO_DEPS);
            $crate::__fmi3_unsupported!(M, fmi3GetVariableDependencies(vr: u32, e: *mut usize, i: *mut u32, ei: *mut usize, k: *mut c_int, n: usize) => NO_DEPS);
            $crate::__fmi3_unsupported!(M, fmi3GetDirectionalDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) => "not provided (providesDirectionalDerivatives=\"false\")");
            $crate::__fmi3_unsupported!(M, fmi3GetAdjointDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) => "not provided (providesAdjointDerivatives=\"false\")");
            $crate::__fmi3_unsupported!(M, fmi3EnterConfigurationMode() => NO_CONFIG);
            $crate::__fmi3_unsupported!(M, fmi3ExitConfigurationMode() => NO_CONFIG);
            $crate::__fmi3_unsupported!(M, fmi3EnterEventMode() => NO_EVENTS);
            $crate::__fmi3_unsupported!(M, fmi3EnterStepMode() => "the instance enters Step Mode by fmi3ExitInitializationMode: it has no event mode (hasEventMode=\"false\")");
            $crate::__fmi3_unsupported!(M, fmi3EvaluateDiscreteStates() => NO_EVENTS);
            $crate::__fmi3_unsupported!(M, fmi3UpdateDiscreteStates(a: *mut u8, b: *mut u8, c: *mut u8, d: *mut u8, e: *mut u8, t: *mut f64) => NO_EVENTS);
            $crate::__fmi3_unsupported!(M, fmi3EnterContinuousTimeMode() => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3CompletedIntegratorStep(p: u8, e: *mut u8, t: *mut u8) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3SetTime(t: f64) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3SetContinuousStates(x: *const f64, n: usize) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3GetContinuousStateDerivatives(x: *mut f64, n: usize) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3GetEventIndicators(x: *mut f64, n: usize) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3GetContinuousStates(x: *mut f64, n: usize) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3GetNominalsOfContinuousStates(x: *mut f64, n: usize) => CS_ONLY);
            $crate::__fmi3_unsupported!(M, fmi3GetOutputDerivatives(vr: *const u32, n: usize, o: *const i32, v: *mut f64, nv: usize) => "no output derivatives (maxOutputDerivativeOrder=\"0\")");
        };
    };
}
