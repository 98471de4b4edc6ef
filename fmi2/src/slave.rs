//! The generic FMI 2.0 Co-Simulation slave behind the exported `fmi2*` functions.
//!
//! [`export_fmi2!`](crate::export_fmi2) emits the 34 `extern "C"` functions of a CS FMU for one
//! [`Model`] type; each forwards to the generic function of the same name here, which owns
//! the state machine of the standard (FMI 2.0, section 4.2.4), the set/get rules by causality
//! and variability, logging, FMU states, and keeps panics from crossing the C ABI.
//!
//! An `fmi2Component` is a `Box<Instance<M>>`; there is no global mutable state, so any
//! number of instances may live in one process on any threads (calls to one instance are
//! serialized by the master, as the standard requires).
//!
//! Error policy: an illegal call sequence or a bad argument returns `fmi2Error`, logs the
//! reason and leaves the instance as it was (set calls are atomic), so the master may go on
//! or restore a state. A failure of the model itself (`Status::Error` from a callback, or a
//! panic) puts the instance into the `error` state; `Status::Fatal`, or a panic inside
//! `fmi2Reset`/`fmi2SetFMUstate` (the calls meant to recover), into `fatal`.

mod export;
pub mod fmu_state;
mod lifecycle;
pub mod log;
mod state_calls;
mod step;
mod text;
mod uri;
mod values;

pub use lifecycle::*;
pub use state_calls::*;
pub use step::*;
pub use values::*;

use std::any::Any;
use std::ffi::{CStr, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::description::guid;
use crate::model::{Causality, Model, ModelInfo, Status, VarType, Variable};
use crate::types::*;
use fmu_state::{Snapshot, StateBox};
use legsim_model::rules;
use log::{LogContext, MAX_CATEGORIES, Sink};

use fmi2Status::{fmi2Discard, fmi2Error, fmi2Fatal, fmi2OK, fmi2Warning};

/// The states of the CS state machine that a synchronous FMU can be in (`stepInProgress`
/// and `stepCanceled` need an asynchronous `fmi2DoStep`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl FmiState {
    const fn bit(self) -> u8 {
        1 << self as u8
    }

    pub fn name(self) -> &'static str {
        match self {
            FmiState::Instantiated => "instantiated",
            FmiState::InitializationMode => "initializationMode",
            FmiState::StepComplete => "stepComplete",
            FmiState::StepFailed => "stepFailed",
            FmiState::Terminated => "terminated",
            FmiState::Error => "error",
            FmiState::Fatal => "fatal",
        }
    }
}

/// Sets of states in which a function may be called (FMI 2.0, CS state machine table).
mod allowed {
    use super::FmiState::*;
    const fn all_but_fatal() -> u8 {
        Instantiated.bit()
            | InitializationMode.bit()
            | StepComplete.bit()
            | StepFailed.bit()
            | Terminated.bit()
            | Error.bit()
    }
    pub const SET_DEBUG_LOGGING: u8 = all_but_fatal();
    pub const SETUP_EXPERIMENT: u8 = Instantiated.bit();
    pub const ENTER_INITIALIZATION_MODE: u8 = Instantiated.bit();
    pub const EXIT_INITIALIZATION_MODE: u8 = InitializationMode.bit();
    pub const TERMINATE: u8 = StepComplete.bit() | StepFailed.bit();
    pub const RESET: u8 = all_but_fatal();
    /// In `instantiated` only variables with a start value (initial exact/approx, inputs).
    pub const GET: u8 = all_but_fatal();
    pub const SET: u8 = Instantiated.bit() | InitializationMode.bit() | StepComplete.bit();
    pub const FMU_STATE: u8 = all_but_fatal();
    pub const DIRECTIONAL_DERIVATIVE: u8 = all_but_fatal() & !Instantiated.bit();
    pub const SET_INPUT_DERIVATIVES: u8 = SET;
    pub const GET_OUTPUT_DERIVATIVES: u8 =
        StepComplete.bit() | StepFailed.bit() | Terminated.bit() | Error.bit();
    pub const DO_STEP: u8 = StepComplete.bit();
    /// Only in `stepInProgress`, which a synchronous FMU never enters.
    pub const CANCEL_STEP: u8 = 0;
    pub const GET_STATUS: u8 = StepComplete.bit() | StepFailed.bit() | Terminated.bit();
}

/// The layer's part of an FMU state (saved and restored with the model).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct LayerState {
    pub state: FmiState,
    pub time: f64,
    /// A set happened since the last `calculate_values`/`do_step`.
    pub dirty: bool,
    /// One of those sets touched a parameter, or the model has not computed its outputs yet:
    /// the refresh must be [`Model::calculate_values`], not
    /// [`Model::calculate_values_inputs_only`]. (States saved before this field existed
    /// restore as `true`, the safe choice.)
    #[serde(default = "yes")]
    pub parameters_dirty: bool,
    /// `fmi2Status` of the last `fmi2DoStep` as its ABI number.
    pub last_step_status: u8,
    pub stop_time: Option<f64>,
    /// The step size of the first `fmi2DoStep`, for models that need a constant one.
    pub fixed_step: Option<f64>,
}

fn yes() -> bool {
    true
}

impl LayerState {
    fn initial(start_time: f64) -> Self {
        LayerState {
            state: FmiState::Instantiated,
            time: start_time,
            dirty: true,
            parameters_dirty: true,
            last_step_status: fmi2OK as u8,
            stop_time: None,
            fixed_step: None,
        }
    }
}

/// Most values of an inputs-only set call undone without cloning the model.
const INPUT_UNDO: usize = 8;

/// One FMU instance: what an `fmi2Component` points to.
pub struct Instance<M: Model> {
    log: LogContext,
    layer: LayerState,
    model: M,
    resource: Option<PathBuf>,
    /// The texts of the last `fmi2GetString`, each NUL-terminated: the pointers it returned
    /// point in here and stay valid until the next `fmi2GetString` (reused, so it allocates
    /// only when a longer text than ever before is read).
    texts: Vec<u8>,
}

/// Why a single value of a set call was refused.
enum Refusal {
    UnknownVr,
    WrongType(VarType),
    NotSettable(&'static str),
    Setter(String),
    /// A String value that is null or not UTF-8.
    BadText(&'static str),
}

impl<M: Model> Instance<M> {
    fn info() -> &'static ModelInfo<M> {
        M::info()
    }

    pub fn state(&self) -> FmiState {
        self.layer.state
    }

    pub fn time(&self) -> f64 {
        self.layer.time
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    fn log_error(&self, args: std::fmt::Arguments<'_>) {
        self.log.log(Status::Error, "logStatusError", args);
    }

    fn log_event(&self, args: std::fmt::Arguments<'_>) {
        self.log.log(Status::Ok, "logEvents", args);
    }

    fn check_state(&self, func: &str, allowed: u8) -> bool {
        if allowed & self.layer.state.bit() != 0 {
            return true;
        }
        self.log_error(format_args!(
            "{func}: illegal call sequence (not allowed in state {})",
            self.layer.state.name()
        ));
        false
    }

    /// Turns a model callback's status into the call's status and state transition.
    /// `Discard` is legal only for `fmi2DoStep` (`stepFailed`); elsewhere it is refused.
    fn settle(&mut self, func: &str, status: Status, in_step: bool) -> fmi2Status {
        match status {
            Status::Ok => fmi2OK,
            Status::Warning => fmi2Warning,
            Status::Discard if in_step => {
                self.layer.state = FmiState::StepFailed;
                fmi2Discard
            }
            Status::Discard => {
                self.log_error(format_args!("{func}: the model discarded the computation"));
                fmi2Error
            }
            Status::Error => {
                self.layer.state = FmiState::Error;
                self.log_error(format_args!(
                    "{func}: the model reported an error; the instance is in the error state"
                ));
                fmi2Error
            }
            Status::Fatal => {
                self.layer.state = FmiState::Fatal;
                self.log.log(
                    Status::Fatal,
                    "logStatusFatal",
                    format_args!("{func}: fatal model error"),
                );
                fmi2Fatal
            }
        }
    }

    /// `calculate_values` when a set happened since the last computation.
    fn refresh(&mut self, func: &str) -> fmi2Status {
        if !self.layer.dirty || matches!(self.layer.state, FmiState::Instantiated | FmiState::Error)
        {
            return fmi2OK;
        }
        self.layer.dirty = false;
        let status = if self.layer.parameters_dirty {
            self.layer.parameters_dirty = false;
            self.model.calculate_values(&mut Sink(&self.log))
        } else {
            self.model
                .calculate_values_inputs_only(&mut Sink(&self.log))
        };
        self.settle(func, status, false)
    }

    fn readable_now(&self, var: &Variable<M>) -> bool {
        // Before initialization only start values exist (initial exact/approx, and inputs).
        self.layer.state != FmiState::Instantiated || var.has_start()
    }

    fn get_values(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[fmi2ValueReference],
        mut store: impl FnMut(usize, f64),
    ) -> fmi2Status {
        if vrs.is_empty() {
            return fmi2OK;
        }
        let status = self.refresh(func);
        if status > fmi2Warning {
            return status;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let Some(var) = Self::info().variable(vr) else {
                self.log_error(format_args!("{func}: unknown value reference {vr}"));
                return fmi2Error;
            };
            if var.var_type != ty {
                self.log_error(format_args!(
                    "{func}: `{}` (vr {vr}) is of type {:?}",
                    var.name, var.var_type
                ));
                return fmi2Error;
            }
            if !self.readable_now(var) {
                self.log_error(format_args!(
                    "{func}: `{}` (vr {vr}) has no value before fmi2EnterInitializationMode",
                    var.name
                ));
                return fmi2Error;
            }
            store(i, (var.get)(&self.model));
        }
        status
    }

    /// Atomic: a refusal of any value restores the model as it was before the call.
    fn set_values(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[fmi2ValueReference],
        value: impl Fn(usize) -> f64,
    ) -> fmi2Status {
        if vrs.is_empty() {
            return fmi2OK;
        }
        if let Some(status) = self.set_inputs(func, ty, vrs, &value) {
            return status;
        }
        let backup = self.model.clone();
        let mut touched_parameter = false;
        for (i, &vr) in vrs.iter().enumerate() {
            match self.set_one(vr, ty, value(i)) {
                Ok(is_parameter) => touched_parameter |= is_parameter,
                Err(refusal) => {
                    self.model = backup;
                    self.log_refusal(func, vr, &Number(value(i)), refusal);
                    return fmi2Error;
                }
            }
        }
        self.finish_set(func, vrs, backup, touched_parameter)
    }

    /// The end of a set call whose every value was stored: the cross-parameter check (in step
    /// mode, where a failure restores `backup`) and the flags that make the next get compute.
    fn finish_set(
        &mut self,
        func: &str,
        vrs: &[fmi2ValueReference],
        backup: M,
        touched_parameter: bool,
    ) -> fmi2Status {
        if touched_parameter
            && self.layer.state == FmiState::StepComplete
            && let Err(reason) = self.model.check_parameters()
        {
            self.model = backup;
            self.log_error(format_args!(
                "{func}: parameters rejected: {reason} (parameters in this call: {}); nothing set",
                ParameterNames::<M>::new(vrs)
            ));
            return fmi2Error;
        }
        self.layer.dirty = true;
        self.layer.parameters_dirty |= touched_parameter;
        fmi2OK
    }

    /// The common case of a set call, inputs only (a master's every step), without the
    /// model clone: a refused value is undone by setting the previous values back through the
    /// setters, which for an input only store the value (see [`crate::model::Setter`]).
    /// `None` (nothing changed) when some value reference is not a settable input of type
    /// `ty` or there are more than [`INPUT_UNDO`] values: the general path then handles the
    /// call and its messages.
    fn set_inputs(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[fmi2ValueReference],
        value: &impl Fn(usize) -> f64,
    ) -> Option<fmi2Status> {
        if vrs.len() > INPUT_UNDO {
            return None;
        }
        let info = Self::info();
        for &vr in vrs {
            let var = info.variable(vr)?;
            if var.causality != Causality::Input
                || var.var_type != ty
                || var.set.is_none()
                || settable_in(var, self.layer.state).is_err()
            {
                return None;
            }
        }
        let mut previous = [0.0; INPUT_UNDO];
        for (i, &vr) in vrs.iter().enumerate() {
            let var = &info.variables[vr as usize];
            previous[i] = (var.get)(&self.model);
            if let Err(reason) = var.write(&mut self.model, value(i)) {
                for (j, &undo) in vrs[..i].iter().enumerate().rev() {
                    let var = &info.variables[undo as usize];
                    let restored = var.set.map(|set| set(&mut self.model, previous[j]));
                    debug_assert!(
                        matches!(restored, Some(Ok(()))),
                        "input `{}` refused its previous value",
                        var.name
                    );
                }
                self.log_refusal(func, vr, &Number(value(i)), Refusal::Setter(reason));
                return Some(fmi2Error);
            }
        }
        self.layer.dirty = true;
        Some(fmi2OK)
    }

    fn set_one(
        &mut self,
        vr: fmi2ValueReference,
        ty: VarType,
        value: f64,
    ) -> Result<bool, Refusal> {
        let var = Self::info().variable(vr).ok_or(Refusal::UnknownVr)?;
        if var.var_type != ty {
            return Err(Refusal::WrongType(var.var_type));
        }
        settable_in(var, self.layer.state).map_err(Refusal::NotSettable)?;
        if var.set.is_none() {
            return Err(Refusal::NotSettable("it has no setter"));
        }
        var.write(&mut self.model, value).map_err(Refusal::Setter)?;
        Ok(var.causality == Causality::Parameter)
    }

    fn log_refusal(
        &self,
        func: &str,
        vr: fmi2ValueReference,
        value: &dyn std::fmt::Display,
        refusal: Refusal,
    ) {
        let name = Self::info().variable(vr).map_or("?", |v| v.name);
        match refusal {
            Refusal::UnknownVr => self.log_error(format_args!(
                "{func}: unknown value reference {vr}; nothing set"
            )),
            Refusal::WrongType(t) => self.log_error(format_args!(
                "{func}: `{name}` (vr {vr}) is of type {t:?}; nothing set"
            )),
            Refusal::NotSettable(why) => self.log_error(format_args!(
                "{func}: `{name}` (vr {vr}) cannot be set in state {}: {why}; nothing set",
                self.layer.state.name()
            )),
            Refusal::Setter(why) => self.log_error(format_args!(
                "{func}: `{name}` (vr {vr}) = {value}: {why}; nothing set"
            )),
            Refusal::BadText(why) => self.log_error(format_args!(
                "{func}: `{name}` (vr {vr}): the value {why}; nothing set"
            )),
        }
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            layer: self.layer,
            model: self.model.clone(),
        }
    }

    fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.layer = snapshot.layer;
        self.model.clone_from(&snapshot.model);
    }
}

/// A value for a message: plain for ordinary magnitudes, in exponent form for huge and tiny
/// ones (Display of 1e308 has 309 digits, which would fill the log buffer).
struct Number(f64);

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// The parameters among the value references of a set call, as `` `a`, `b` `` (for the
/// message of a refused cross-parameter check; formatted into the log buffer, no heap).
struct ParameterNames<'a, M> {
    vrs: &'a [fmi2ValueReference],
    model: std::marker::PhantomData<M>,
}

impl<'a, M: Model> ParameterNames<'a, M> {
    fn new(vrs: &'a [fmi2ValueReference]) -> Self {
        ParameterNames {
            vrs,
            model: std::marker::PhantomData,
        }
    }
}

impl<M: Model> std::fmt::Display for ParameterNames<'_, M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parameters = self
            .vrs
            .iter()
            .filter_map(|&vr| M::info().variable(vr))
            .filter(|v| v.causality == Causality::Parameter);
        for (i, var) in parameters.enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "`{}`", var.name)?;
        }
        Ok(())
    }
}

// Where the shared rules live; re-exported for the FMI 3.0 shell and tools that used them here.
pub use legsim_model::rules::model_with_start_values;
pub use legsim_model::validate::effective_initial;

/// Whether the standard lets a variable be set in a state (the state itself is already one
/// of `allowed::SET`): the model core's rule, with this version's exit call in its message.
fn settable_in<M>(var: &Variable<M>, state: FmiState) -> Result<(), &'static str> {
    rules::settable(var, state == FmiState::StepComplete).map_err(|why| match why {
        rules::NotSettable::FixedAfterInitialization => {
            "a fixed parameter can only be set before fmi2ExitInitializationMode"
        }
        other => other.reason(),
    })
}

fn panic_message(payload: &(dyn Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

/// Borrows the instance behind `c` and checks the state; `None` for null or an illegal call.
///
/// # Safety
/// `c` must be null or a live component returned by [`instantiate`] for the same `M`, not
/// used concurrently (the master's obligation under FMI 2.0).
unsafe fn instance<'a, M: Model>(
    c: fmi2Component,
    func: &str,
    allowed: u8,
) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    // SAFETY: the caller's guarantee: `c` came from Box::<Instance<M>>::into_raw.
    let instance = unsafe { &mut *c.cast::<Instance<M>>() };
    instance.check_state(func, allowed).then_some(instance)
}

/// Runs one entry point on an instance with the panic guard; a panic puts it into the error
/// state (`fatal` when `fatal_on_panic`: the call was meant to make the instance trustworthy).
///
/// # Safety
/// As for `instance`.
unsafe fn entry<M: Model>(
    c: fmi2Component,
    func: &str,
    allowed: u8,
    fatal_on_panic: bool,
    body: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    let Some(instance) = (unsafe { instance::<M>(c, func, allowed) }) else {
        return fmi2Error;
    };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            let (state, status, log_status) = if fatal_on_panic {
                (FmiState::Fatal, fmi2Fatal, Status::Fatal)
            } else {
                (FmiState::Error, fmi2Error, Status::Error)
            };
            instance.layer.state = state;
            let category = if fatal_on_panic {
                "logStatusFatal"
            } else {
                "logStatusError"
            };
            instance.log.log(
                log_status,
                category,
                format_args!(
                    "{func}: panic: {message}; the instance is in the {} state",
                    state.name()
                ),
            );
            status
        }
    }
}

/// A slice from a C array; `None` when `n > 0` and the pointer is null.
///
/// # Safety
/// A non-null `p` must point to `n` valid `T`s that outlive `'a`.
unsafe fn c_slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match (n, p.is_null()) {
        (0, _) => Some(&[]),
        (_, true) => None,
        // SAFETY: the caller's guarantee for a non-null pointer.
        (_, false) => Some(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// # Safety
/// As for `c_slice`, and the memory must be writable and not aliased.
unsafe fn c_slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    match (n, p.is_null()) {
        (0, _) => Some(&mut []),
        (_, true) => None,
        // SAFETY: the caller's guarantee for a non-null pointer.
        (_, false) => Some(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

fn null_argument<M: Model>(instance: &Instance<M>, func: &str, what: &str) -> fmi2Status {
    instance.log_error(format_args!("{func}: {what} is a null pointer"));
    fmi2Error
}

#[cfg(test)]
mod tests {
    use std::ffi::CString;
    use std::sync::LazyLock;

    use serde::{Deserialize, Serialize};

    use super::*;
    use crate::model::{DefaultExperiment, Logger, Variability::Continuous};

    /// Two inputs (`b` refuses negative values), one tunable parameter, and a count of which
    /// refresh the layer chose.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    struct Probe {
        a: f64,
        b: f64,
        gain: f64,
        full: u32,
        inputs_only: u32,
    }

    static PROBE: LazyLock<ModelInfo<Probe>> = LazyLock::new(|| ModelInfo {
        model_identifier: "Probe",
        model_name: "Probe",
        description: "",
        author: "",
        version: "0",
        copyright: "",
        license: "",
        log_categories: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: None,
            step_size: 0.1,
        },
        can_handle_variable_communication_step_size: true,
        provides_directional_derivative: false,
        documentation_html: "",
        variables: vec![
            Variable::real("a", Causality::Input, Continuous, |m: &Probe| m.a)
                .start(0.0)
                .setter(|m, x| {
                    m.a = x;
                    Ok(())
                }),
            Variable::real("b", Causality::Input, Continuous, |m: &Probe| m.b)
                .start(0.0)
                .setter(|m, x| {
                    if x < 0.0 {
                        return Err(format!("must be >= 0, got {x}"));
                    }
                    m.b = x;
                    Ok(())
                }),
            Variable::real(
                "gain",
                Causality::Parameter,
                crate::model::Variability::Tunable,
                |m: &Probe| m.gain,
            )
            .start(1.0)
            .setter(|m, x| {
                m.gain = x;
                Ok(())
            }),
        ],
    });

    impl Model for Probe {
        fn info() -> &'static ModelInfo<Self> {
            &PROBE
        }
        fn new(_: Option<&std::path::Path>) -> Self {
            Probe::default()
        }
        fn exit_initialization_mode(&mut self, _: &mut dyn Logger) -> Status {
            Status::Ok
        }
        fn calculate_values(&mut self, _: &mut dyn Logger) -> Status {
            self.full += 1;
            Status::Ok
        }
        fn calculate_values_inputs_only(&mut self, _: &mut dyn Logger) -> Status {
            self.inputs_only += 1;
            Status::Ok
        }
        fn do_step(&mut self, _: f64, _: f64, _: &mut dyn Logger) -> Status {
            Status::Ok
        }
    }

    fn stepping() -> Instance<Probe> {
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let mut layer = LayerState::initial(0.0);
        layer.state = FmiState::StepComplete;
        layer.parameters_dirty = false;
        layer.dirty = false;
        Instance {
            log: LogContext::new(CString::new("probe").unwrap(), callbacks, &[], false),
            layer,
            model: model_with_start_values::<Probe>(None).unwrap(),
            resource: None,
            texts: Vec::new(),
        }
    }

    #[test]
    fn a_refused_input_undoes_the_inputs_set_before_it() {
        let mut inst = stepping();
        let values = [5.0, 2.0, 7.0, -1.0];
        let vrs = [0, 1, 0, 1];
        assert_eq!(
            inst.set_values("fmi2SetReal", VarType::Real, &vrs, |i| values[i]),
            fmi2Error
        );
        assert_eq!((inst.model.a, inst.model.b), (0.0, 0.0));
        assert!(!inst.layer.dirty);
        let ok = [3.0, 4.0];
        assert_eq!(
            inst.set_values("fmi2SetReal", VarType::Real, &[0, 1], |i| ok[i]),
            fmi2OK
        );
        assert_eq!((inst.model.a, inst.model.b), (3.0, 4.0));
    }

    #[test]
    fn inputs_only_refresh_until_a_parameter_is_set() {
        let mut inst = stepping();
        inst.set_values("fmi2SetReal", VarType::Real, &[0], |_| 1.0);
        inst.refresh("fmi2GetReal");
        assert_eq!((inst.model.full, inst.model.inputs_only), (0, 1));
        inst.set_values("fmi2SetReal", VarType::Real, &[0, 2], |_| 2.0);
        inst.set_values("fmi2SetReal", VarType::Real, &[1], |_| 2.0);
        inst.refresh("fmi2GetReal");
        assert_eq!((inst.model.full, inst.model.inputs_only), (1, 1));
        inst.set_values("fmi2SetReal", VarType::Real, &[1], |_| 3.0);
        inst.refresh("fmi2GetReal");
        assert_eq!((inst.model.full, inst.model.inputs_only), (1, 2));
        assert!(LayerState::initial(0.0).parameters_dirty);
    }
}
