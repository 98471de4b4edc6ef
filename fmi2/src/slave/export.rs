//! The `export_fmi2!` macro: the 34 `extern "C"` functions of one model.

/// Emits the 34 `fmi2*` functions of an FMI 2.0 Co-Simulation FMU for one model type.
///
/// ```ignore
/// legsim_fmi2::export_fmi2!(impedance_controller::Controller);
/// ```
///
/// Invoke it once per cdylib (or test binary), at module level: the functions are items of
/// the invoking module, so tests can call them directly. Enum parameters of the C API
/// (`fmi2Type`, `fmi2StatusKind`) are taken as `int`, so that an out-of-range value from a
/// master is an error rather than undefined behaviour.
///
/// Every function forwards its arguments unchanged to the generic function of the same name
/// in [`crate::slave`], whose safety contract is what FMI 2.0 demands of the master.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// FMI 2.0 `fmi2GetTypesPlatform`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> $crate::types::fmi2String {
            $crate::slave::get_types_platform()
        }
        /// FMI 2.0 `fmi2GetVersion`.
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> $crate::types::fmi2String {
            $crate::slave::get_version()
        }
        $crate::export_fmi2!(@fn $model, fmi2SetDebugLogging => set_debug_logging(
            c: $crate::types::fmi2Component, on: $crate::types::fmi2Boolean, n: usize,
            categories: *const $crate::types::fmi2String) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2Instantiate => instantiate(
            name: $crate::types::fmi2String, fmu_type: ::std::ffi::c_int,
            guid: $crate::types::fmi2String, resources: $crate::types::fmi2String,
            functions: *const $crate::types::fmi2CallbackFunctions,
            visible: $crate::types::fmi2Boolean, logging_on: $crate::types::fmi2Boolean)
            -> $crate::types::fmi2Component);
        $crate::export_fmi2!(@fn $model, fmi2FreeInstance => free_instance(
            c: $crate::types::fmi2Component) -> ());
        $crate::export_fmi2!(@fn $model, fmi2SetupExperiment => setup_experiment(
            c: $crate::types::fmi2Component, tolerance_defined: $crate::types::fmi2Boolean,
            tolerance: f64, start: f64, stop_defined: $crate::types::fmi2Boolean, stop: f64)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2EnterInitializationMode =>
            enter_initialization_mode(c: $crate::types::fmi2Component)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2ExitInitializationMode =>
            exit_initialization_mode(c: $crate::types::fmi2Component)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2Terminate => terminate(
            c: $crate::types::fmi2Component) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2Reset => reset(
            c: $crate::types::fmi2Component) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@get_set $model,
            fmi2GetReal get_real fmi2SetReal set_real f64,
            fmi2GetInteger get_integer fmi2SetInteger set_integer $crate::types::fmi2Integer,
            fmi2GetBoolean get_boolean fmi2SetBoolean set_boolean $crate::types::fmi2Boolean,
            fmi2GetString get_string fmi2SetString set_string $crate::types::fmi2String);
        $crate::export_fmi2!(@fn $model, fmi2GetFMUstate => get_fmu_state(
            c: $crate::types::fmi2Component, state: *mut $crate::types::fmi2FMUstate)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2SetFMUstate => set_fmu_state(
            c: $crate::types::fmi2Component, state: $crate::types::fmi2FMUstate)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2FreeFMUstate => free_fmu_state(
            c: $crate::types::fmi2Component, state: *mut $crate::types::fmi2FMUstate)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2SerializedFMUstateSize =>
            serialized_fmu_state_size(c: $crate::types::fmi2Component,
            state: $crate::types::fmi2FMUstate, size: *mut usize)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2SerializeFMUstate => serialize_fmu_state(
            c: $crate::types::fmi2Component, state: $crate::types::fmi2FMUstate,
            bytes: *mut $crate::types::fmi2Byte, size: usize) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2DeSerializeFMUstate => de_serialize_fmu_state(
            c: $crate::types::fmi2Component, bytes: *const $crate::types::fmi2Byte,
            size: usize, state: *mut $crate::types::fmi2FMUstate)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2GetDirectionalDerivative =>
            get_directional_derivative(c: $crate::types::fmi2Component,
            unknown: *const $crate::types::fmi2ValueReference, n_unknown: usize,
            known: *const $crate::types::fmi2ValueReference, n_known: usize,
            dv_known: *const f64, dv_unknown: *mut f64) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2SetRealInputDerivatives =>
            set_real_input_derivatives(c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference, nvr: usize,
            order: *const $crate::types::fmi2Integer, value: *const f64)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2GetRealOutputDerivatives =>
            get_real_output_derivatives(c: $crate::types::fmi2Component,
            vr: *const $crate::types::fmi2ValueReference, nvr: usize,
            order: *const $crate::types::fmi2Integer, value: *mut f64)
            -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2DoStep => do_step(
            c: $crate::types::fmi2Component, t: f64, h: f64,
            no_set_prior: $crate::types::fmi2Boolean) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@fn $model, fmi2CancelStep => cancel_step(
            c: $crate::types::fmi2Component) -> $crate::types::fmi2Status);
        $crate::export_fmi2!(@status $model,
            fmi2GetStatus get_status $crate::types::fmi2Status,
            fmi2GetRealStatus get_real_status f64,
            fmi2GetIntegerStatus get_integer_status $crate::types::fmi2Integer,
            fmi2GetBooleanStatus get_boolean_status $crate::types::fmi2Boolean,
            fmi2GetStringStatus get_string_status $crate::types::fmi2String);
    };
    (@fn $model:ty, $name:ident => $target:ident($($arg:ident: $t:ty),*) -> $ret:ty) => {
        #[doc = concat!("FMI 2.0 `", stringify!($name), "`, forwarded to `legsim_fmi2::slave::",
            stringify!($target), "`.")]
        ///
        /// # Safety
        /// The master's obligations under FMI 2.0 for this function.
        #[allow(clippy::unused_unit)]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret {
            // SAFETY: the arguments are forwarded unchanged; the target's contract is the
            // one FMI 2.0 places on the master calling this function.
            unsafe { $crate::slave::$target::<$model>($($arg),*) }
        }
    };
    (@get_set $model:ty, $($get:ident $get_fn:ident $set:ident $set_fn:ident $t:ty),*) => {
        $(
            $crate::export_fmi2!(@fn $model, $get => $get_fn(c: $crate::types::fmi2Component,
                vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *mut $t)
                -> $crate::types::fmi2Status);
            $crate::export_fmi2!(@fn $model, $set => $set_fn(c: $crate::types::fmi2Component,
                vr: *const $crate::types::fmi2ValueReference, nvr: usize, value: *const $t)
                -> $crate::types::fmi2Status);
        )*
    };
    (@status $model:ty, $($name:ident $target:ident $t:ty),*) => {
        $(
            $crate::export_fmi2!(@fn $model, $name => $target(c: $crate::types::fmi2Component,
                kind: ::std::ffi::c_int, value: *mut $t) -> $crate::types::fmi2Status);
        )*
    };
}
