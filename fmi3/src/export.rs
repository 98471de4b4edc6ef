//! The adapter from a legsim model core ([`legsim_model::Model`]) onto rust-fmi's `fmi-export`
//! (FMI 3.0 Co-Simulation), and [`export_fmi3!`](crate::export_fmi3) that emits the exports.
//!
//! fmi-export's `#[derive(FmuModel)]` wants the variables declared a second time, as
//! annotated struct fields. Instead, the generated wrapper implements fmi-export's traits
//! (`Model`, `UserModel`, `ModelGetSet`, `ModelGetSetStates`) by hand, dispatching every value
//! reference through the core's one declaration ([`legsim_model::ModelInfo`]); so a variable added
//! to a core appears in both FMI variants without touching this crate.
//!
//! The adapter reproduces the FMI 2.0 layer's call semantics that decide the numbers (start
//! values through the setters, `calculate_values` only after a set and
//! `calculate_values_inputs_only` after a set of inputs only, the refresh before `do_step`,
//! the step-argument checks, the cross-parameter check after a set of tunable parameters in
//! step mode), so FMI 2.0 and FMI 3.0 runs give identical trajectories. Every call into the
//! core runs under `catch_unwind`: a panic becomes `fmi3Fatal`, never an unwind into C.
//!
//! Differences from the FMI 2.0 variant, all due to fmi-export 0.3:
//! - no FMU state (its `fmi3GetFMUState` & co. are `todo!()`; the description says
//!   `canGetAndSetFMUState="false"`);
//! - a set call is applied value by value (fmi-export hands the values over one at a time),
//!   so a refused value leaves the earlier values of the same call set;
//! - outputs are not recomputed on a get in initialization mode (fmi-export has no hook for
//!   `fmi3EnterInitializationMode`); they are computed at `fmi3ExitInitializationMode`;
//! - fmi-export passes a null `instanceEnvironment` to the log callback, and formats each
//!   message into a `String` (so a message logged with logging on allocates).

use std::cmp::Ordering;
use std::fmt;
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::str::FromStr;

use fmi::fmi3::{Fmi3Error, Fmi3Res, Fmi3Status};
use fmi_export::fmi3::{CSDoStepResult, Context, ModelLoggingCategory, ModelState, UserModel};
use legsim_model::rules::{self, NotSettable, model_with_start_values};
use legsim_model::{Causality, Logger, Model as Core, Status, VarType};

/// A log category of the FMI 3.0 variant of `M`: an index into
/// [`crate::description::log_categories`], or the hidden trace category of fmi-export's own
/// per-call messages (never enabled, so `fmi3DoStep` does not format a trace line).
pub struct Category<M> {
    index: u8,
    model: PhantomData<fn() -> M>,
}

const TRACE: u8 = u8::MAX;

impl<M> Clone for Category<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Category<M> {}
impl<M> PartialEq for Category<M> {
    fn eq(&self, other: &Self) -> bool {
        self.index == other.index
    }
}
impl<M> Eq for Category<M> {}
impl<M> PartialOrd for Category<M> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<M> Ord for Category<M> {
    fn cmp(&self, other: &Self) -> Ordering {
        self.index.cmp(&other.index)
    }
}

impl<M: Core> Category<M> {
    fn new(index: u8) -> Self {
        Category {
            index,
            model: PhantomData,
        }
    }

    fn names() -> impl Iterator<Item = (&'static str, &'static str)> {
        crate::description::log_categories(M::info())
    }

    /// The category named `name`; unknown names of the core go to `logStatusError`
    /// (the declaration check of the FMI 2.0 layer makes that impossible for valid cores).
    fn named(name: &str) -> Self {
        Self::from_str(name).unwrap_or_else(|_| Self::error())
    }

    fn error() -> Self {
        Self::from_str("logStatusError").unwrap_or(Self::new(0))
    }
}

impl<M: Core> Default for Category<M> {
    /// fmi-export's own error messages (call sequence, unknown categories) use the default.
    fn default() -> Self {
        Self::error()
    }
}

impl<M: Core> fmt::Display for Category<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.index == TRACE {
            return f.write_str("logTrace");
        }
        let name = Self::names()
            .nth(usize::from(self.index))
            .map_or("logStatusError", |(n, _)| n);
        f.write_str(name)
    }
}

impl<M> fmt::Debug for Category<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Category({})", self.index)
    }
}

impl<M: Core> FromStr for Category<M> {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::names()
            .position(|(n, _)| n == s)
            .and_then(|i| u8::try_from(i).ok())
            .map(Self::new)
            .ok_or_else(|| format!("unknown log category {s:?}"))
    }
}

impl<M: Core> ModelLoggingCategory for Category<M> {
    fn all_categories() -> impl Iterator<Item = Self> {
        let n = u8::try_from(Self::names().count()).unwrap_or(TRACE - 1);
        (0..n).map(Self::new)
    }
    fn trace_category() -> Self {
        Self::new(TRACE)
    }
    fn error_category() -> Self {
        Self::error()
    }
}

/// The wrapper type's user-model bound: its log categories are those of core `M`.
pub trait Wrapper<M: Core>: UserModel<LoggingCategory = Category<M>> + 'static {}
impl<M: Core, W: UserModel<LoggingCategory = Category<M>> + 'static> Wrapper<M> for W {}

/// The core's [`Logger`] writing to fmi-export's context.
struct Sink<'a, M, W: UserModel> {
    context: &'a dyn Context<W>,
    model: PhantomData<fn() -> M>,
}

impl<'a, M, W: UserModel> Sink<'a, M, W> {
    fn new(context: &'a dyn Context<W>) -> Self {
        Sink {
            context,
            model: PhantomData,
        }
    }
}

fn fmi3_status(status: Status) -> Fmi3Status {
    match status {
        Status::Ok => Fmi3Res::OK.into(),
        Status::Warning => Fmi3Res::Warning.into(),
        Status::Discard => Fmi3Error::Discard.into(),
        Status::Error => Fmi3Error::Error.into(),
        Status::Fatal => Fmi3Error::Fatal.into(),
    }
}

impl<M: Core, W: Wrapper<M>> Logger for Sink<'_, M, W> {
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>) {
        self.context
            .log(fmi3_status(status), Category::<M>::named(category), args);
    }
}

/// One FMI 3.0 instance's model: the core and the layer state the FMI 2.0 layer keeps.
pub struct Adapter<M: Core> {
    model: M,
    /// Exit of initialization mode done: outputs exist and sets mark them stale.
    initialized: bool,
    /// Before that exit, the outputs were computed (a get in Initialization Mode after a set,
    /// as the FMI 2.0 layer answers it): they can be read.
    init_outputs: bool,
    /// A set happened since the model last computed its outputs.
    dirty: bool,
    /// One of those sets was of a parameter (or nothing was computed yet).
    parameters_dirty: bool,
    /// The first step size, for cores that cannot handle a variable one.
    fixed_step: Option<f64>,
    /// A start value was refused, the core panicked, or reported Error/Fatal: every further
    /// call fails.
    broken: Option<&'static str>,
}

impl<M: Core> Default for Adapter<M> {
    fn default() -> Self {
        Adapter {
            model: M::new(None),
            initialized: false,
            init_outputs: false,
            dirty: true,
            parameters_dirty: true,
            fixed_step: None,
            broken: None,
        }
    }
}

/// Runs `f` on the core, turning a panic into `Err`.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, ()> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|_| ())
}

impl<M: Core> Adapter<M> {
    /// The core (for tests).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// fmi-export's `set_start_values` (after instantiation and on `fmi3Reset`).
    pub fn set_start_values(&mut self) {
        *self = Adapter::default();
        match guarded(|| model_with_start_values::<M>(None)) {
            Ok(Ok(model)) => self.model = model,
            Ok(Err(_)) => self.broken = Some("a declared start value was refused"),
            Err(()) => self.broken = Some("the model panicked while applying start values"),
        }
    }

    fn check_usable<W: Wrapper<M>>(&self, context: &dyn Context<W>) -> Result<(), Fmi3Error> {
        match self.broken {
            None => Ok(()),
            Some(why) => {
                context.log(
                    Fmi3Error::Error.into(),
                    Category::error(),
                    format_args!("the instance is unusable: {why}"),
                );
                Err(Fmi3Error::Error)
            }
        }
    }

    /// A core status as fmi-export's result; Error and Fatal make the instance unusable.
    fn settle<W: Wrapper<M>>(
        &mut self,
        context: &dyn Context<W>,
        func: &str,
        status: Result<Status, ()>,
    ) -> Result<Fmi3Res, Fmi3Error> {
        let status = status.unwrap_or_else(|()| {
            self.broken = Some("the model panicked");
            Status::Fatal
        });
        match status {
            Status::Ok => Ok(Fmi3Res::OK),
            Status::Warning => Ok(Fmi3Res::Warning),
            Status::Discard => Err(Fmi3Error::Discard),
            Status::Error | Status::Fatal => {
                self.broken.get_or_insert("the model reported an error");
                context.log(
                    fmi3_status(status),
                    Category::error(),
                    format_args!("{func}: the model reported {status:?}"),
                );
                Err(if status == Status::Fatal {
                    Fmi3Error::Fatal
                } else {
                    Fmi3Error::Error
                })
            }
        }
    }

    /// Whether the standard lets variable `vr0` (0-based) be set in `state` (the model core's
    /// rule, with this version's exit call in its message).
    pub fn validate_variable_setting(vr0: u32, state: &ModelState) -> Result<(), &'static str> {
        let var = M::info().variable(vr0).ok_or("unknown value reference")?;
        let initialized = !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        rules::settable(var, initialized).map_err(|why| match why {
            NotSettable::FixedAfterInitialization => {
                "a fixed parameter can only be set before fmi3ExitInitializationMode"
            }
            NotSettable::InvalidParameter | NotSettable::Independent => "it cannot be set",
            other => other.reason(),
        })
    }

    /// The value of variable `vr0` (0-based) of type `ty`.
    pub fn get<W: Wrapper<M>>(
        &self,
        vr0: u32,
        ty: VarType,
        context: &dyn Context<W>,
    ) -> Result<f64, Fmi3Error> {
        self.check_usable(context)?;
        let refuse = |why: fmt::Arguments<'_>| {
            context.log(Fmi3Error::Error.into(), Category::error(), why);
            Err(Fmi3Error::Error)
        };
        let Some(var) = M::info().variable(vr0) else {
            return refuse(format_args!(
                "get: unknown value reference {}",
                crate::description::value_reference(vr0 as usize)
            ));
        };
        if var.var_type != ty {
            return refuse(format_args!(
                "get: `{}` is of type {:?}",
                var.name, var.var_type
            ));
        }
        if !self.initialized && !self.init_outputs && !var.has_start() {
            return refuse(format_args!(
                "get: `{}` has no value before fmi3ExitInitializationMode",
                var.name
            ));
        }
        guarded(|| (var.get)(&self.model)).map_err(|()| Fmi3Error::Fatal)
    }

    /// Sets variable `vr0` (0-based) of type `ty` (settability was checked by
    /// [`Adapter::validate_variable_setting`]).
    pub fn set<W: Wrapper<M>>(
        &mut self,
        vr0: u32,
        ty: VarType,
        value: f64,
        context: &dyn Context<W>,
    ) -> Result<(), Fmi3Error> {
        self.check_usable(context)?;
        let refuse = |why: fmt::Arguments<'_>| {
            context.log(Fmi3Error::Error.into(), Category::error(), why);
            Err(Fmi3Error::Error)
        };
        let Some(var) = M::info().variable(vr0) else {
            return refuse(format_args!("set: unknown value reference"));
        };
        if var.var_type != ty {
            return refuse(format_args!(
                "set: `{}` is of type {:?}",
                var.name, var.var_type
            ));
        }
        if var.set.is_none() {
            return refuse(format_args!("set: `{}` has no setter", var.name));
        }
        let is_parameter = var.causality == Causality::Parameter;
        // A parameter set in step mode is checked against the others and undone if refused.
        let backup = (is_parameter && self.initialized).then(|| self.model.clone());
        let result = guarded(|| var.write(&mut self.model, value)).map_err(|()| {
            self.broken = Some("the model panicked in a setter");
            Fmi3Error::Fatal
        })?;
        if let Err(why) = result {
            return refuse(format_args!(
                "set: `{}` = {value}: {why}; not set",
                var.name
            ));
        }
        if let Some(backup) = backup {
            match guarded(|| self.model.check_parameters()) {
                Ok(Ok(())) => {}
                Ok(Err(why)) => {
                    self.model = backup;
                    return refuse(format_args!(
                        "set: parameters rejected: {why} (`{}`); not set",
                        var.name
                    ));
                }
                Err(()) => {
                    self.broken = Some("the model panicked checking parameters");
                    return Err(Fmi3Error::Fatal);
                }
            }
        }
        self.dirty = true;
        self.parameters_dirty |= is_parameter;
        Ok(())
    }

    /// The FMI 2.0 layer's refresh: recompute the outputs when a set happened since.
    pub fn calculate_values<W: Wrapper<M>>(
        &mut self,
        context: &dyn Context<W>,
    ) -> Result<Fmi3Res, Fmi3Error> {
        self.check_usable(context)?;
        if !self.initialized {
            return self.calculate_initial_values(context);
        }
        if !self.dirty {
            return Ok(Fmi3Res::OK);
        }
        self.dirty = false;
        let parameters = std::mem::replace(&mut self.parameters_dirty, false);
        let model = &mut self.model;
        let status = guarded(|| {
            let mut sink = Sink::<M, W>::new(context);
            if parameters {
                model.calculate_values(&mut sink)
            } else {
                model.calculate_values_inputs_only(&mut sink)
            }
        });
        self.settle(context, "calculate values", status)
    }

    /// Outputs in Initialization Mode (fmi-export calls `calculate_values` before a get that
    /// follows a set): the experiment's start time, then the model's `calculate_values`, as the
    /// FMI 2.0 layer computes them there. A master that sorts the initialization by the
    /// InitialUnknowns (OMSimulator) reads the plant's outputs before the controller's exit.
    fn calculate_initial_values<W: Wrapper<M>>(
        &mut self,
        context: &dyn Context<W>,
    ) -> Result<Fmi3Res, Fmi3Error> {
        let (start, stop) = (context.time(), context.stop_time());
        let model = &mut self.model;
        let status = guarded(|| {
            model.setup_experiment(start, stop);
            model.calculate_values(&mut Sink::<M, W>::new(context))
        });
        self.init_outputs = true;
        self.settle(context, "calculate values", status)
    }

    /// fmi-export's `configurate` (end of `fmi3ExitInitializationMode`): the experiment, the
    /// cross-parameter check, and the initial outputs.
    pub fn exit_initialization_mode<W: Wrapper<M>>(
        &mut self,
        context: &dyn Context<W>,
    ) -> Result<(), Fmi3Error> {
        self.check_usable(context)?;
        let (start, stop) = (context.time(), context.stop_time());
        let model = &mut self.model;
        let checked = guarded(|| {
            model.setup_experiment(start, stop);
            model.check_parameters()
        });
        match checked {
            Ok(Ok(())) => {}
            Ok(Err(why)) => {
                context.log(
                    Fmi3Error::Error.into(),
                    Category::error(),
                    format_args!("fmi3ExitInitializationMode: parameters rejected: {why}"),
                );
                // fmi-export has already left initialization mode, so unlike FMI 2.0 the
                // master cannot correct the parameters and exit again.
                self.broken = Some("parameters were rejected at fmi3ExitInitializationMode");
                return Err(Fmi3Error::Error);
            }
            Err(()) => {
                self.broken = Some("the model panicked");
                return Err(Fmi3Error::Fatal);
            }
        }
        let model = &mut self.model;
        let status = guarded(|| model.exit_initialization_mode(&mut Sink::<M, W>::new(context)));
        self.initialized = true;
        self.dirty = false;
        self.parameters_dirty = false;
        self.settle(context, "fmi3ExitInitializationMode", status)
            .map(|_| ())
    }

    fn step_arguments_valid<W: Wrapper<M>>(
        &mut self,
        context: &dyn Context<W>,
        t: f64,
        h: f64,
    ) -> bool {
        let time = context.time();
        match rules::check_step::<M>(time, t, h, &mut self.fixed_step) {
            Ok(()) => true,
            Err(refusal) => {
                context.log(
                    Fmi3Error::Error.into(),
                    Category::error(),
                    format_args!("fmi3DoStep: {refusal}"),
                );
                false
            }
        }
    }

    /// `fmi3DoStep`: the refresh, then the core's step; no heap allocation unless a message
    /// is logged with logging on.
    pub fn do_step<W: Wrapper<M>>(
        &mut self,
        context: &mut dyn Context<W>,
        t: f64,
        h: f64,
    ) -> Result<CSDoStepResult, Fmi3Error> {
        self.check_usable(&*context)?;
        if !self.step_arguments_valid(&*context, t, h) {
            return Err(Fmi3Error::Error);
        }
        self.calculate_values(&*context)?;
        let model = &mut self.model;
        let ctx: &dyn Context<W> = &*context;
        let status = guarded(|| model.do_step(t, h, &mut Sink::<M, W>::new(ctx)));
        self.dirty = false;
        self.parameters_dirty = false;
        if status == Ok(Status::Discard) && self.model.terminated() {
            // The step is complete and the model ends the run (FMI 3.0, 4.2.1).
            context.set_time(t + h);
            return Ok(CSDoStepResult {
                terminate_simulation: true,
                ..CSDoStepResult::completed(t + h)
            });
        }
        self.settle(&*context, "fmi3DoStep", status)?;
        context.set_time(t + h);
        Ok(CSDoStepResult::completed(t + h))
    }
}

/// Emits the FMI 3.0 Co-Simulation exports (through `fmi_export::export_fmu!`) for the model
/// core `$core` as the wrapper type `$wrapper`. `$name` and `$token` are the model name and
/// instantiation token as constants (the wrapper crates' build scripts compute them from the
/// declaration with [`crate::description::instantiation_token`]).
///
/// The calling crate needs `fmi-export` and `fmi` (feature `fmi3`) as
/// dependencies (the macros of fmi-export name them by absolute path).
#[macro_export]
macro_rules! export_fmi3 {
    ($wrapper:ident, $core:ty, $name:expr, $token:expr) => {
        /// The FMI 3.0 model: the core behind [`legsim_fmi3::export::Adapter`].
        #[derive(Default)]
        pub struct $wrapper($crate::export::Adapter<$core>);

        impl ::fmi_export::fmi3::Model for $wrapper {
            const MODEL_NAME: &'static str = $name;
            const INSTANTIATION_TOKEN: &'static str = $token;
            const MAX_EVENT_INDICATORS: usize = 0;
            const SUPPORTS_MODEL_EXCHANGE: bool = false;
            const SUPPORTS_CO_SIMULATION: bool = true;
            const SUPPORTS_SCHEDULED_EXECUTION: bool = false;

            /// Counts the variables only: legsim writes modelDescription.xml itself
            /// (`legsim_fmi3::description`), from the same declaration.
            fn build_metadata(
                _variables: &mut ::fmi::schema::fmi3::ModelVariables,
                _model_structure: &mut ::fmi::schema::fmi3::ModelStructure,
                _vr_offset: u32,
                _prefix: Option<&str>,
            ) -> u32 {
                <$core as $crate::model::Model>::info().variables.len() as u32
            }

            fn set_start_values(&mut self) {
                self.0.set_start_values();
            }

            fn validate_variable_setting(
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                state: &::fmi_export::fmi3::ModelState,
            ) -> Result<(), &'static str> {
                $crate::export::Adapter::<$core>::validate_variable_setting(vr, state)
            }
        }

        impl ::fmi_export::fmi3::UserModel for $wrapper {
            type LoggingCategory = $crate::export::Category<$core>;

            fn configurate(
                &mut self,
                context: &dyn ::fmi_export::fmi3::Context<Self>,
            ) -> Result<(), ::fmi::fmi3::Fmi3Error> {
                self.0.exit_initialization_mode(context)
            }

            fn calculate_values(
                &mut self,
                context: &dyn ::fmi_export::fmi3::Context<Self>,
            ) -> Result<::fmi::fmi3::Fmi3Res, ::fmi::fmi3::Fmi3Error> {
                self.0.calculate_values(context)
            }

            fn do_step(
                &mut self,
                context: &mut dyn ::fmi_export::fmi3::Context<Self>,
                current_communication_point: f64,
                communication_step_size: f64,
                _no_set_fmu_state_prior_to_current_point: bool,
            ) -> Result<::fmi_export::fmi3::CSDoStepResult, ::fmi::fmi3::Fmi3Error> {
                self.0.do_step(
                    context,
                    current_communication_point,
                    communication_step_size,
                )
            }
        }

        impl ::fmi_export::fmi3::ModelGetSet<$wrapper> for $wrapper {
            const FIELD_COUNT: usize = 0;

            fn get_float64(
                &self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &mut [f64],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let slot = values.first_mut().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                *slot = self.0.get(vr, $crate::model::VarType::Real, context)?;
                Ok(1)
            }

            fn set_float64(
                &mut self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &[f64],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let value = *values.first().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                self.0
                    .set(vr, $crate::model::VarType::Real, value, context)?;
                Ok(1)
            }

            fn get_int32(
                &self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &mut [i32],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let slot = values.first_mut().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                *slot = self.0.get(vr, $crate::model::VarType::Integer, context)? as i32;
                Ok(1)
            }

            fn set_int32(
                &mut self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &[i32],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let value = *values.first().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                self.0.set(
                    vr,
                    $crate::model::VarType::Integer,
                    f64::from(value),
                    context,
                )?;
                Ok(1)
            }

            fn get_boolean(
                &self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &mut [bool],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let slot = values.first_mut().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                *slot = self.0.get(vr, $crate::model::VarType::Boolean, context)? != 0.0;
                Ok(1)
            }

            fn set_boolean(
                &mut self,
                vr: ::fmi::fmi3::binding::fmi3ValueReference,
                values: &[bool],
                context: &dyn ::fmi_export::fmi3::Context<$wrapper>,
            ) -> Result<usize, ::fmi::fmi3::Fmi3Error> {
                let value = *values.first().ok_or(::fmi::fmi3::Fmi3Error::Error)?;
                let value = if value { 1.0 } else { 0.0 };
                self.0
                    .set(vr, $crate::model::VarType::Boolean, value, context)?;
                Ok(1)
            }
        }

        impl ::fmi_export::fmi3::ModelGetSetStates for $wrapper {
            const NUM_STATES: usize = 0;
            fn get_continuous_states(
                &self,
                _states: &mut [f64],
            ) -> Result<(), ::fmi::fmi3::Fmi3Error> {
                Ok(())
            }
            fn set_continuous_states(
                &mut self,
                _states: &[f64],
            ) -> Result<(), ::fmi::fmi3::Fmi3Error> {
                Ok(())
            }
            fn get_continuous_state_derivatives(
                &mut self,
                _derivatives: &mut [f64],
            ) -> Result<(), ::fmi::fmi3::Fmi3Error> {
                Ok(())
            }
        }

        ::fmi_export::export_fmu!($wrapper);
    };
}
