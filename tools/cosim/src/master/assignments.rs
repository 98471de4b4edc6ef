//! Parameter assignments (the SSD's bindings and the `--param` overrides): checked against the
//! variables' causality and type, then set before initialization.

use anyhow::{Context, Result, bail};
use fmi2::{Causality, Variability};
use legsim_import::Component;
use legsim_import::{ModelDescription, ModelVariable};

use super::RunOptions;
use super::buffers::{Kind, kind_of};
use super::members::{Member, member_index, open_members};
use crate::params::{self, Assignment};
use crate::ssp::{Package, ParameterValue, SystemStructure};
use legsim_import::component::Instance;

fn integer_value(a: &Assignment) -> Result<i32> {
    let v = match &a.value {
        ParameterValue::Integer(i) => *i as f64,
        ParameterValue::Real(r) => *r,
        ParameterValue::Boolean(b) => f64::from(u8::from(*b)),
        ParameterValue::String(s) => bail!("{:?} is not an Integer", s),
    };
    if v.fract() != 0.0 || v < f64::from(i32::MIN) || v > f64::from(i32::MAX) {
        bail!("{v} is not an Integer");
    }
    Ok(v as i32)
}

fn boolean_value(a: &Assignment) -> Result<bool> {
    Ok(match &a.value {
        ParameterValue::Boolean(b) => *b,
        ParameterValue::Integer(i) if *i == 0 || *i == 1 => *i == 1,
        ParameterValue::Real(r) if *r == 0.0 || *r == 1.0 => *r == 1.0,
        other => bail!("{other:?} is not a Boolean"),
    })
}

/// The text for a String variable: a `--param` value as written, or an `ssv:String`; a
/// number or Boolean of an `.ssv` is refused (its type says it is not a text).
fn text_value(a: &Assignment) -> Result<&str> {
    if let Some(raw) = &a.raw {
        return Ok(raw);
    }
    match &a.value {
        ParameterValue::String(s) => Ok(s),
        other => bail!("{other:?} is not a String"),
    }
}

fn real_value(a: &Assignment) -> Result<f64> {
    Ok(match &a.value {
        ParameterValue::Real(r) => *r,
        ParameterValue::Integer(i) => *i as f64,
        other => bail!("{other:?} is not a Real"),
    })
}

/// Checks, without instantiating anything, that every parameter binding of the selected set
/// and every `--param` override of `options` names a settable variable of one of the
/// package's FMUs and has a value of its type: what a sweep or a tuning checks before its
/// first run (a misspelt name would otherwise fail every run).
pub fn check_assignments(package: &Package, options: &RunOptions) -> Result<()> {
    check_assignments_with(package, options, &[], "--param")
}

/// [`check_assignments`] of `options` and of `extra` `INSTANCE.NAME=VALUE` values the user gave
/// through `option` (a sweep's `--grid`, a tuning's `--tune`), whose messages quote it.
pub fn check_assignments_with(
    package: &Package,
    options: &RunOptions,
    extra: &[String],
    option: &str,
) -> Result<()> {
    let members = open_members(package)?;
    let set = options.parameter_set.as_deref();
    let mut all = assignments(&package.structure, options)?;
    all.extend(params::override_assignments_as(
        &package.structure,
        set,
        extra,
        option,
    )?);
    for a in &all {
        let m = member_index(&members, &a.instance).with_context(|| a.origin.clone())?;
        settable(&members[m], a)?;
    }
    Ok(())
}

/// The variable `a` sets, if it can be set to `a`'s value.
fn settable<'m>(member: &'m Member, a: &Assignment) -> Result<(Kind, &'m ModelVariable)> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let d = member.description();
    let Some(index) = d.variable_index(&a.variable) else {
        bail!(
            "{}: instance {} ({}) has no variable {:?}; its parameters and inputs are: {}",
            context(),
            member.name,
            d.model_name,
            a.variable,
            settable_names(d)
        );
    };
    let var = &d.variables[index];
    if !matches!(var.causality, Causality::Parameter | Causality::Input)
        || var.variability == Variability::Constant
    {
        bail!(
            "{}: not settable (causality {:?}, variability {:?})",
            context(),
            var.causality,
            var.variability
        );
    }
    let kind = kind_of(var)?;
    match kind {
        Kind::Real => real_value(a).map(drop),
        Kind::Int => integer_value(a).map(drop),
        Kind::Bool => boolean_value(a).map(drop),
        Kind::Text => text_value(a).map(drop),
    }
    .with_context(context)?;
    Ok((kind, var))
}

/// The names `--param` can set in `d`, for an error message (the first 20, then a count).
fn settable_names(d: &ModelDescription) -> String {
    let names: Vec<&str> = d
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input))
        .filter(|v| v.variability != Variability::Constant)
        .map(|v| v.name.as_str())
        .collect();
    match names.len() {
        0 => "none".into(),
        n if n > 20 => format!("{}, ... ({n} in all)", names[..20].join(", ")),
        _ => names.join(", "),
    }
}

fn apply_assignment(member: &Member, instance: &mut Instance, a: &Assignment) -> Result<()> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let (kind, var) = settable(member, a)?;
    let vr = [var.value_reference];
    match kind {
        Kind::Real => instance.set_real(&vr, &[real_value(a).with_context(context)?]),
        Kind::Int => instance.set_integer(&vr, &[integer_value(a).with_context(context)?]),
        Kind::Bool => {
            instance.set_boolean(&vr, &[i32::from(boolean_value(a).with_context(context)?)])
        }
        Kind::Text => instance.set_string(&vr, &[text_value(a).with_context(context)?.to_string()]),
    }
    .map_err(anyhow::Error::from)
    .with_context(context)
}

/// The assignments of a run in the order they are set: the selected set's bindings first, so
/// that a `--param` override, set after them, wins.
fn assignments(system: &SystemStructure, options: &RunOptions) -> Result<Vec<Assignment>> {
    let set = options.parameter_set.as_deref();
    let mut assignments = params::binding_assignments(system, set)?;
    assignments.extend(params::override_assignments(system, set, &options.params)?);
    Ok(assignments)
}

/// Sets every assignment of `options` in its instance (before initialization).
pub(super) fn apply_assignments(
    system: &SystemStructure,
    members: &[Member],
    instances: &mut [Instance],
    options: &RunOptions,
) -> Result<()> {
    for a in &assignments(system, options)? {
        let m = member_index(members, &a.instance).with_context(|| a.origin.clone())?;
        apply_assignment(&members[m], &mut instances[m], a)?;
    }
    Ok(())
}
