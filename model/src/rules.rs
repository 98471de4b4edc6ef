//! The call rules both FMI shells apply, so that an FMI 2.0 and an FMI 3.0 run of the same
//! model give the same numbers: how an instance starts, which variables may be set when, and
//! which step arguments are accepted. The shells add only their version's state machine,
//! names and C types.

use std::fmt;

use crate::model::Model;
use crate::variable::{Causality, Variability, Variable};

/// Relative tolerance for communication points and constant step sizes.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Whether `a` and `b` are the same communication point (relative to the larger of `|a|`
/// and 1, so that times near 0 compare absolutely).
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_TOLERANCE * a.abs().max(1.0)
}

/// Why the arguments of a step are refused; `Display` gives the reason without the name of
/// the call, which the shell puts in front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepRefusal {
    /// The communication point is NaN or infinite.
    PointNotFinite(f64),
    /// The step size is not a finite positive number.
    SizeNotPositive(f64),
    /// Point plus step overflows.
    Overflow(f64, f64),
    /// The point is not the instance's time.
    NotAtTime {
        /// The step's communication point.
        point: f64,
        /// The instance's time.
        time: f64,
    },
    /// A model that cannot vary its step got another step size than the first one.
    SizeChanged {
        /// This step's size.
        size: f64,
        /// The first step's size.
        first: f64,
    },
}

impl fmt::Display for StepRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            StepRefusal::PointNotFinite(t) => {
                write!(f, "currentCommunicationPoint must be finite, got {t}")
            }
            StepRefusal::SizeNotPositive(h) => {
                write!(f, "communicationStepSize must be finite and > 0, got {h}")
            }
            StepRefusal::Overflow(t, h) => write!(
                f,
                "currentCommunicationPoint + communicationStepSize overflows ({t:e} + {h:e})"
            ),
            StepRefusal::NotAtTime { point, time } => write!(
                f,
                "currentCommunicationPoint {point} does not match the FMU's time {time}"
            ),
            StepRefusal::SizeChanged { size, first } => write!(
                f,
                "step size {size} differs from the first one {first} \
                 (canHandleVariableCommunicationStepSize=false)"
            ),
        }
    }
}

/// Checks a step from `point` by `size` on an instance of `M` at `time`. `first_size` is the
/// instance's first step size: set here by the first step of a model that cannot handle a
/// variable step, and compared with every later one.
pub fn check_step<M: Model>(
    time: f64,
    point: f64,
    size: f64,
    first_size: &mut Option<f64>,
) -> Result<(), StepRefusal> {
    if !point.is_finite() {
        return Err(StepRefusal::PointNotFinite(point));
    }
    if !(size > 0.0 && size.is_finite()) {
        return Err(StepRefusal::SizeNotPositive(size));
    }
    if !(point + size).is_finite() {
        return Err(StepRefusal::Overflow(point, size));
    }
    if !same_time(time, point) {
        return Err(StepRefusal::NotAtTime { point, time });
    }
    if !M::info().can_handle_variable_communication_step_size {
        match *first_size {
            None => *first_size = Some(size),
            Some(first) if (size - first).abs() <= TIME_TOLERANCE * first => {}
            Some(first) => return Err(StepRefusal::SizeChanged { size, first }),
        }
    }
    Ok(())
}

/// Why a variable cannot be set now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotSettable {
    /// A constant.
    Constant,
    /// A fixed parameter after the exit of initialization mode (the shell names that call).
    FixedAfterInitialization,
    /// A parameter that is neither fixed nor tunable (an invalid declaration).
    InvalidParameter,
    /// An output.
    Output,
    /// A calculated parameter.
    CalculatedParameter,
    /// A local variable.
    Local,
    /// The independent variable.
    Independent,
}

impl NotSettable {
    /// The reason in words; [`NotSettable::FixedAfterInitialization`] has the shell's own,
    /// which names its version's exit call.
    pub fn reason(self) -> &'static str {
        match self {
            NotSettable::Constant => "it is a constant",
            NotSettable::FixedAfterInitialization => {
                "a fixed parameter can only be set during initialization"
            }
            NotSettable::InvalidParameter => {
                "its declaration is invalid (parameter neither fixed nor tunable)"
            }
            NotSettable::Output => "it is an output",
            NotSettable::CalculatedParameter => "it is a calculated parameter",
            NotSettable::Local => "it is a local variable",
            NotSettable::Independent => "it is the independent variable",
        }
    }
}

/// Whether the standard lets `var` be set, before (`initialized = false`) or after the exit
/// of initialization mode: inputs and tunable parameters always, fixed parameters only
/// before.
pub fn settable<M>(var: &Variable<M>, initialized: bool) -> Result<(), NotSettable> {
    use Causality::*;
    use Variability::*;
    match (var.causality, var.variability) {
        (_, Constant) => Err(NotSettable::Constant),
        (Parameter, Fixed) if initialized => Err(NotSettable::FixedAfterInitialization),
        (Parameter, Fixed | Tunable) | (Input, _) => Ok(()),
        (Parameter, _) => Err(NotSettable::InvalidParameter),
        (Output, _) => Err(NotSettable::Output),
        (CalculatedParameter, _) => Err(NotSettable::CalculatedParameter),
        (Local, _) => Err(NotSettable::Local),
        (Independent, _) => Err(NotSettable::Independent),
    }
}

/// `M::new` followed by every declared start value, checked and written as a master's set
/// would be ([`Variable::write`]; texts through their setter): start values live only in
/// the declaration.
pub fn model_with_start_values<M: Model>(resource: Option<&std::path::Path>) -> Result<M, String> {
    let mut model = M::new(resource);
    for var in &M::info().variables {
        if let (Some(start), Some(_)) = (var.start, var.set) {
            var.write(&mut model, start)
                .map_err(|e| format!("start value {start} of `{}` rejected: {e}", var.name))?;
        }
        if let Some(text) = var.text.as_ref()
            && let (Some(start), Some(set)) = (text.start, text.set)
        {
            set(&mut model, start)
                .map_err(|e| format!("start value {start:?} of `{}` rejected: {e}", var.name))?;
        }
    }
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_near_zero_compare_absolutely_and_large_ones_relatively() {
        assert!(same_time(0.0, 5e-10));
        assert!(!same_time(0.0, 2e-9));
        assert!(same_time(1e6, 1e6 + 5e-4));
        assert!(!same_time(1e6, 1e6 + 2e-3));
    }
}
