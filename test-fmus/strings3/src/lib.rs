//! The `Strings` test model as an FMI 3.0 Co-Simulation binary, for the FMI 3.0 importer's
//! String support (issue 17).
//!
//! A minimal FMI 3.0 shell over the model core: exactly the functions legsim's FMI 3.0
//! importer loads (fmi3GetVersion, fmi3InstantiateCoSimulation, fmi3FreeInstance, fmi3Enter/
//! ExitInitializationMode, fmi3Terminate, fmi3Get/SetFloat64, Int32, Boolean, String,
//! fmi3DoStep), no events, no FMU state. It is hand-written because rust-fmi's fmi-export 0.3,
//! which makes our shipped FMI 3.0 variants, returns from `fmi3GetString` pointers into a
//! vector it frees on return. Call semantics as the FMI 2.0 layer's for the values that matter
//! here: start values through the setters, `calculate_values` after a set and before the next
//! get or step, `check_parameters` and `exit_initialization_mode` on leaving initialization.
//! Value references are the declaration's index + 1 (legsim-fmi3's description). Every call
//! runs under `catch_unwind`: a panic becomes fmi3Fatal, never an unwind into C.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind};

use legsim_fmi2::{Logger, Model, Status, VarType};
use legsim_test_models::Strings;

const OK: c_int = 0;
const ERROR: c_int = 3;
const FATAL: c_int = 4;

type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// One instance: the model, where it is in the FMI 3.0 state machine, and the texts last
/// returned by `fmi3GetString` (valid until the next call, as the standard asks).
struct Shell<M> {
    model: M,
    initialized: bool,
    dirty: bool,
    environment: *mut c_void,
    log: Option<LogMessage>,
    returned: Vec<CString>,
}

/// The FMU's log callback as the model's [`Logger`].
struct Callback {
    environment: *mut c_void,
    log: Option<LogMessage>,
}

fn status_code(status: Status) -> c_int {
    match status {
        Status::Ok => 0,
        Status::Warning => 1,
        Status::Discard => 2,
        Status::Error => 3,
        Status::Fatal => 4,
    }
}

impl Logger for Callback {
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>) {
        let Some(log) = self.log else { return };
        let text = CString::new(args.to_string().replace('\0', " ")).unwrap_or_default();
        let category = CString::new(category).unwrap_or_default();
        // SAFETY: the callback the master passed at instantiation, with its own environment
        // pointer and two NUL-terminated strings that outlive the call.
        unsafe {
            log(
                self.environment,
                status_code(status),
                category.as_ptr(),
                text.as_ptr(),
            )
        };
    }
}

impl<M: Model> Shell<M> {
    fn logger(&self) -> Callback {
        Callback {
            environment: self.environment,
            log: self.log,
        }
    }

    fn error(&self, args: fmt::Arguments<'_>) -> c_int {
        self.logger().log(Status::Error, "logStatusError", args);
        ERROR
    }

    /// The declared variable behind value reference `vr` if it has type `t`.
    fn variable(&self, vr: u32, t: VarType) -> Option<&'static legsim_fmi2::Variable<M>> {
        let v = M::info().variables.get((vr as usize).checked_sub(1)?)?;
        (v.var_type == t).then_some(v)
    }

    /// Outputs brought up to date after a set, before a value is read or a step taken.
    fn refresh(&mut self) -> c_int {
        if self.dirty && self.initialized {
            self.dirty = false;
            let mut log = self.logger();
            return status_code(self.model.calculate_values(&mut log));
        }
        OK
    }

    fn set_number(&mut self, vr: u32, t: VarType, value: f64) -> c_int {
        let Some(v) = self.variable(vr, t) else {
            return self.error(format_args!("no {t:?} variable with value reference {vr}"));
        };
        let Some(set) = v.set else {
            return self.error(format_args!("`{}` cannot be set", v.name));
        };
        match set(&mut self.model, value) {
            Ok(()) => {
                self.dirty = true;
                OK
            }
            Err(e) => self.error(format_args!("`{}` = {value} refused: {e}", v.name)),
        }
    }

    fn get_number(&mut self, vr: u32, t: VarType) -> Result<f64, c_int> {
        let Some(v) = self.variable(vr, t) else {
            return Err(self.error(format_args!("no {t:?} variable with value reference {vr}")));
        };
        Ok((v.get)(&self.model))
    }

    fn set_text(&mut self, vr: u32, text: &str) -> c_int {
        let Some(v) = self.variable(vr, VarType::String) else {
            return self.error(format_args!("no String variable with value reference {vr}"));
        };
        let Some(set) = v.text.as_ref().and_then(|t| t.set) else {
            return self.error(format_args!("`{}` cannot be set", v.name));
        };
        match set(&mut self.model, text) {
            Ok(()) => {
                self.dirty = true;
                OK
            }
            Err(e) => self.error(format_args!("`{}` = {text:?} refused: {e}", v.name)),
        }
    }

    fn get_text(&mut self, vr: u32) -> Result<CString, c_int> {
        let Some(access) = self
            .variable(vr, VarType::String)
            .and_then(|v| v.text.as_ref())
        else {
            return Err(self.error(format_args!("no String variable with value reference {vr}")));
        };
        CString::new((access.get)(&self.model))
            .map_err(|_| self.error(format_args!("the text of vr {vr} contains a NUL byte")))
    }
}

/// Runs `f` on the instance behind `instance`; null is an error, a panic is fmi3Fatal.
///
/// # Safety
/// `instance` is null or a pointer returned by `fmi3InstantiateCoSimulation` and not freed.
unsafe fn with<M: Model>(instance: *mut c_void, f: impl FnOnce(&mut Shell<M>) -> c_int) -> c_int {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: per the contract above the pointer is a live Box<Shell<M>> of this library, and
    // the master calls one instance from one thread at a time (FMI 3.0, 2.2.3).
    let shell = unsafe { &mut *instance.cast::<Shell<M>>() };
    catch_unwind(AssertUnwindSafe(|| f(shell))).unwrap_or(FATAL)
}

/// The values array of a get or set call as a slice (empty for zero values).
///
/// # Safety
/// `ptr` points to `n` valid values of `T` when `n > 0`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> &'a [T] {
    if n == 0 || ptr.is_null() {
        &[]
    } else {
        // SAFETY: per the contract above.
        unsafe { std::slice::from_raw_parts(ptr, n) }
    }
}

/// As [`slice`], mutable.
///
/// # Safety
/// `ptr` points to `n` writable values of `T` when `n > 0`.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || ptr.is_null() {
        &mut []
    } else {
        // SAFETY: per the contract above.
        unsafe { std::slice::from_raw_parts_mut(ptr, n) }
    }
}

type Model3 = Strings;

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// The FMI 3.0 contract of `fmi3InstantiateCoSimulation`: the strings are null or
/// NUL-terminated, `requiredIntermediateVariables` points to `n` references.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    event_mode_used: bool,
    early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: Option<unsafe extern "C" fn()>,
) -> *mut c_void {
    let made = catch_unwind(|| {
        let log = Callback {
            environment: instance_environment,
            log: log_message,
        };
        let mut log = log;
        let token = if instantiation_token.is_null() {
            String::new()
        } else {
            // SAFETY: non-null and NUL-terminated per the contract above.
            unsafe { CStr::from_ptr(instantiation_token) }
                .to_string_lossy()
                .into_owned()
        };
        let expected = legsim_fmi3::description::instantiation_token::<Model3>();
        if token != expected {
            log.log(
                Status::Error,
                "logStatusError",
                format_args!("instantiation token {token:?}, expected {expected:?}"),
            );
            return std::ptr::null_mut();
        }
        if event_mode_used || early_return_allowed {
            log.log(
                Status::Error,
                "logStatusError",
                format_args!("event mode and early return are not supported"),
            );
            return std::ptr::null_mut();
        }
        match legsim_fmi2::slave::model_with_start_values::<Model3>(None) {
            Ok(model) => Box::into_raw(Box::new(Shell {
                model,
                initialized: false,
                dirty: false,
                environment: instance_environment,
                log: log_message,
                returned: Vec::new(),
            }))
            .cast(),
            Err(e) => {
                log.log(Status::Error, "logStatusError", format_args!("{e}"));
                std::ptr::null_mut()
            }
        }
    });
    made.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `instance` is null or a live instance of this library, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: a pointer from Box::into_raw in fmi3InstantiateCoSimulation, freed once.
        drop(unsafe { Box::from_raw(instance.cast::<Shell<Model3>>()) });
    }
}

/// # Safety
/// `instance` is null or a live instance of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> c_int {
    let body = |s: &mut Shell<Model3>| {
        s.model
            .setup_experiment(start_time, stop_time_defined.then_some(stop_time));
        OK
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

/// # Safety
/// `instance` is null or a live instance of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> c_int {
    let body = |s: &mut Shell<Model3>| {
        if let Err(e) = s.model.check_parameters() {
            return s.error(format_args!("{e}"));
        }
        let mut log = s.logger();
        let status = s.model.exit_initialization_mode(&mut log);
        s.initialized = true;
        s.dirty = false;
        status_code(status)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

/// # Safety
/// `instance` is null or a live instance of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, |_| OK) }
}

/// Sets numbers of type `t` converted from `T`.
///
/// # Safety
/// The FMI 3.0 contract of a set call: `vrs` and `values` point to `nvr` and `nv` elements.
unsafe fn set_numbers<T: Copy>(
    instance: *mut c_void,
    vrs: *const u32,
    nvr: usize,
    values: *const T,
    nv: usize,
    t: VarType,
    to_f64: fn(T) -> f64,
) -> c_int {
    // SAFETY: per the contract above.
    let (vrs, values) = unsafe { (slice(vrs, nvr), slice(values, nv)) };
    let body = |s: &mut Shell<Model3>| {
        if vrs.len() != values.len() {
            return s.error(format_args!(
                "{} values for {} references",
                values.len(),
                vrs.len()
            ));
        }
        for (&vr, &v) in vrs.iter().zip(values) {
            let status = s.set_number(vr, t, to_f64(v));
            if status != OK {
                return status;
            }
        }
        OK
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

/// Gets numbers of type `t` converted to `T`.
///
/// # Safety
/// The FMI 3.0 contract of a get call: `vrs` and `values` point to `nvr` and `nv` elements.
unsafe fn get_numbers<T>(
    instance: *mut c_void,
    vrs: *const u32,
    nvr: usize,
    values: *mut T,
    nv: usize,
    t: VarType,
    from_f64: fn(f64) -> T,
) -> c_int {
    // SAFETY: per the contract above.
    let (vrs, values) = unsafe { (slice(vrs, nvr), slice_mut(values, nv)) };
    let body = |s: &mut Shell<Model3>| {
        if vrs.len() != values.len() {
            return s.error(format_args!(
                "{} values for {} references",
                values.len(),
                vrs.len()
            ));
        }
        let status = s.refresh();
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            match s.get_number(vr, t) {
                Ok(v) => *value = from_f64(v),
                Err(status) => return status,
            }
        }
        status
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

macro_rules! numbers {
    ($get:ident, $set:ident, $t:ty, $var:expr, $to:expr, $from:expr) => {
        /// # Safety
        /// The FMI 3.0 contract of a get call.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: *mut c_void,
            vrs: *const u32,
            nvr: usize,
            values: *mut $t,
            nv: usize,
        ) -> c_int {
            // SAFETY: forwarded contract.
            unsafe { get_numbers(instance, vrs, nvr, values, nv, $var, $from) }
        }

        /// # Safety
        /// The FMI 3.0 contract of a set call.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            instance: *mut c_void,
            vrs: *const u32,
            nvr: usize,
            values: *const $t,
            nv: usize,
        ) -> c_int {
            // SAFETY: forwarded contract.
            unsafe { set_numbers(instance, vrs, nvr, values, nv, $var, $to) }
        }
    };
}

numbers!(
    fmi3GetFloat64,
    fmi3SetFloat64,
    f64,
    VarType::Real,
    |v| v,
    |v| v
);
numbers!(
    fmi3GetInt32,
    fmi3SetInt32,
    i32,
    VarType::Integer,
    f64::from,
    |v| v as i32
);
numbers!(
    fmi3GetBoolean,
    fmi3SetBoolean,
    bool,
    VarType::Boolean,
    |v: bool| if v { 1.0 } else { 0.0 },
    |v| v != 0.0
);

/// # Safety
/// The FMI 3.0 contract of `fmi3GetString`: `vrs` and `values` point to `nvr` and `nv`
/// elements. The texts stay valid until the next call on this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: *mut c_void,
    vrs: *const u32,
    nvr: usize,
    values: *mut *const c_char,
    nv: usize,
) -> c_int {
    // SAFETY: per the contract above.
    let (vrs, values) = unsafe { (slice(vrs, nvr), slice_mut(values, nv)) };
    let body = |s: &mut Shell<Model3>| {
        if vrs.len() != values.len() {
            return s.error(format_args!(
                "{} values for {} references",
                values.len(),
                vrs.len()
            ));
        }
        let status = s.refresh();
        let mut texts = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match s.get_text(vr) {
                Ok(text) => texts.push(text),
                Err(status) => return status,
            }
        }
        // The previous call's texts are released only now: the pointers handed out below
        // point into the new ones, which the instance keeps until the next call.
        s.returned = texts;
        for (value, text) in values.iter_mut().zip(&s.returned) {
            *value = text.as_ptr();
        }
        status
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

/// # Safety
/// The FMI 3.0 contract of `fmi3SetString`: `vrs` and `values` point to `nvr` and `nv`
/// elements, each value a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: *mut c_void,
    vrs: *const u32,
    nvr: usize,
    values: *const *const c_char,
    nv: usize,
) -> c_int {
    // SAFETY: per the contract above.
    let (vrs, values) = unsafe { (slice(vrs, nvr), slice(values, nv)) };
    let body = |s: &mut Shell<Model3>| {
        if vrs.len() != values.len() {
            return s.error(format_args!(
                "{} values for {} references",
                values.len(),
                vrs.len()
            ));
        }
        for (&vr, &p) in vrs.iter().zip(values) {
            if p.is_null() {
                return s.error(format_args!("a null string for vr {vr}"));
            }
            // SAFETY: non-null and NUL-terminated per the contract above.
            let Ok(text) = unsafe { CStr::from_ptr(p) }.to_str() else {
                return s.error(format_args!("the text for vr {vr} is not UTF-8"));
            };
            let status = s.set_text(vr, text);
            if status != OK {
                return status;
            }
        }
        OK
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}

/// # Safety
/// `instance` is null or a live instance; the four out pointers are valid.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> c_int {
    let body = |s: &mut Shell<Model3>| {
        if !s.initialized {
            return s.error(format_args!("fmi3DoStep before fmi3ExitInitializationMode"));
        }
        let refreshed = s.refresh();
        if refreshed >= ERROR {
            return refreshed;
        }
        let mut log = s.logger();
        let status = s.model.do_step(
            current_communication_point,
            communication_step_size,
            &mut log,
        );
        let reached = current_communication_point + communication_step_size;
        for (p, v) in [
            (event_handling_needed, false),
            (terminate_simulation, false),
            (early_return, false),
        ] {
            if !p.is_null() {
                // SAFETY: a valid out pointer per the contract above.
                unsafe { *p = v };
            }
        }
        if !last_successful_time.is_null() {
            // SAFETY: a valid out pointer per the contract above.
            unsafe { *last_successful_time = reached };
        }
        status_code(status)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<Model3>(instance, body) }
}
