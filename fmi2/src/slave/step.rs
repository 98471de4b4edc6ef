//! fmi2DoStep, fmi2CancelStep, the status getters and the derivative calls.

use super::*;

/// `dvUnknown[i] = sum_j d unknown_i / d known_j * dvKnown[j]` from `M::partial_derivative`.
///
/// # Safety
/// Arrays of the given lengths (or null with length 0).
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    // SAFETY: forwarded; arrays checked for null, lengths are the caller's guarantee.
    unsafe {
        entry::<M>(c, F, allowed::DIRECTIONAL_DERIVATIVE, false, |inst| {
            if !M::info().provides_directional_derivative {
                inst.log_error(format_args!(
                    "{F}: not supported (providesDirectionalDerivative=false)"
                ));
                return fmi2Error;
            }
            let (Some(unknown), Some(known), Some(dv_known), Some(dv_unknown)) = (
                c_slice(unknown, n_unknown),
                c_slice(known, n_known),
                c_slice(dv_known, n_known),
                c_slice_mut(dv_unknown, n_unknown),
            ) else {
                return null_argument(inst, F, "an array argument");
            };
            let status = inst.refresh(F);
            if status > fmi2Warning {
                return status;
            }
            directional_derivative(inst, unknown, known, dv_known, dv_unknown).unwrap_or(fmi2Error)
        })
    }
}

fn directional_derivative<M: Model>(
    inst: &mut Instance<M>,
    unknown: &[fmi2ValueReference],
    known: &[fmi2ValueReference],
    dv_known: &[f64],
    dv_unknown: &mut [f64],
) -> Option<fmi2Status> {
    let info = M::info();
    for &vr in unknown.iter().chain(known) {
        if info.variable(vr).is_none() {
            inst.log_error(format_args!(
                "fmi2GetDirectionalDerivative: unknown value reference {vr}"
            ));
            return None;
        }
    }
    for (out, &u) in dv_unknown.iter_mut().zip(unknown) {
        let mut sum = 0.0;
        for (&k, &dk) in known.iter().zip(dv_known) {
            let Some(partial) = inst.model.partial_derivative(u, k) else {
                inst.log_error(format_args!(
                    "fmi2GetDirectionalDerivative: d `{}` / d `{}` is not provided",
                    info.variables[u as usize].name, info.variables[k as usize].name
                ));
                return None;
            };
            sum += partial * dk;
        }
        *out = sum;
    }
    Some(fmi2OK)
}

/// # Safety
/// `c` null or a live component of `M`.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    // SAFETY: forwarded.
    unsafe {
        entry::<M>(c, F, allowed::SET_INPUT_DERIVATIVES, false, |inst| {
            inst.log_error(format_args!(
                "{F}: not supported: this FMU cannot interpolate inputs (canInterpolateInputs=false)"
            ));
            fmi2Error
        })
    }
}

/// # Safety
/// `c` null or a live component of `M`.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    // SAFETY: forwarded.
    unsafe {
        entry::<M>(c, F, allowed::GET_OUTPUT_DERIVATIVES, false, |inst| {
            inst.log_error(format_args!(
                "{F}: not supported: maxOutputDerivativeOrder=0"
            ));
            fmi2Error
        })
    }
}

/// Synchronous: returns once the step is done, never `fmi2Pending`.
///
/// # Safety
/// `c` null or a live component of `M`.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    let (t, h) = (current_communication_point, communication_step_size);
    // SAFETY: forwarded.
    unsafe {
        entry::<M>(c, F, allowed::DO_STEP, false, |inst| {
            if !step_arguments_valid(inst, t, h) {
                return fmi2Error;
            }
            let status = inst.refresh(F);
            if status > fmi2Warning {
                return status;
            }
            let step = inst.model.do_step(t, h, &mut Sink(&inst.log));
            inst.layer.dirty = false;
            inst.layer.parameters_dirty = false;
            // A model that ends the run completed its step: fmi2LastSuccessfulTime is its end.
            if step <= Status::Warning || (step == Status::Discard && inst.model.terminated()) {
                inst.layer.time = t + h;
            }
            let step = inst.settle(F, step, true);
            inst.layer.last_step_status = step as u8;
            step.max(status)
        })
    }
}

fn step_arguments_valid<M: Model>(inst: &mut Instance<M>, t: f64, h: f64) -> bool {
    let time = inst.layer.time;
    match rules::check_step::<M>(time, t, h, &mut inst.layer.fixed_step) {
        Ok(()) => true,
        Err(refusal) => {
            inst.log_error(format_args!("fmi2DoStep: {refusal}"));
            false
        }
    }
}

/// # Safety
/// `c` null or a live component of `M`.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded; never legal, the state check logs why.
    unsafe {
        entry::<M>(c, "fmi2CancelStep", allowed::CANCEL_STEP, false, |_| {
            fmi2Error
        })
    }
}

/// Status kinds a synchronous FMU cannot answer: `fmi2Discard` (FMI 2.0, 4.2.3).
fn status_unavailable<M: Model>(inst: &Instance<M>, func: &str, kind: c_int) -> fmi2Status {
    let why = match kind {
        0 | 1 => "only meaningful after fmi2DoStep returned fmi2Pending, which this FMU never does",
        2 | 3 => "not of this type",
        _ => "unknown fmi2StatusKind",
    };
    inst.log_error(format_args!("{func}: status kind {kind}: {why}"));
    fmi2Discard
}

macro_rules! status_getter {
    ($(#[$doc:meta])* $name:ident, $func:literal, $t:ty, $answer:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` null or a live component of `M`; `value` writable.
        pub unsafe fn $name<M: Model>(c: fmi2Component, kind: c_int, value: *mut $t) -> fmi2Status {
            // SAFETY: forwarded; `value` checked for null.
            unsafe {
                entry::<M>(c, $func, allowed::GET_STATUS, false, |inst| {
                    if value.is_null() {
                        return null_argument(inst, $func, "value");
                    }
                    let answer: fn(&Instance<M>, c_int) -> Option<$t> = $answer;
                    match answer(inst, kind) {
                        Some(v) => {
                            *value = v;
                            fmi2OK
                        }
                        None => status_unavailable(inst, $func, kind),
                    }
                })
            }
        }
    };
}

status_getter!(get_status, "fmi2GetStatus", fmi2Status, |_, _| None);
status_getter!(
    /// `fmi2LastSuccessfulTime`: the end of the last completed step.
    get_real_status, "fmi2GetRealStatus", fmi2Real,
    |inst, kind| (kind == fmi2StatusKind::fmi2LastSuccessfulTime as c_int).then_some(inst.layer.time)
);
status_getter!(
    get_integer_status,
    "fmi2GetIntegerStatus",
    fmi2Integer,
    |_, _| None
);
status_getter!(
    /// `fmi2Terminated`: whether the model asks to end the simulation (`Model::terminated`).
    get_boolean_status, "fmi2GetBooleanStatus", fmi2Boolean,
    |inst, kind| (kind == fmi2StatusKind::fmi2Terminated as c_int)
        .then_some(if inst.model.terminated() { fmi2True } else { fmi2False })
);
status_getter!(
    get_string_status,
    "fmi2GetStringStatus",
    fmi2String,
    |_, _| None
);
