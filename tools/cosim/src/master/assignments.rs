//! Parameter assignments (the SSD's bindings and the `--param` overrides): checked against the
//! variables' causality and type, then set before initialization. Every FMI 3.0 type takes a
//! value as FMI 3.0 writes a start value (a number in the type's range, `true`/`false`, hex
//! digits for a Binary); an array takes one value per element separated by spaces
//! (`--param 'StateSpace.x0=1 0 0'`), row-major. A structural parameter is refused by name:
//! the master sizes arrays from the structural parameters' start values and does not change
//! them (it has no Configuration Mode).

use anyhow::{Context, Result, bail};
use legsim_import::Component;
use legsim_import::{ModelVariable, Values};

use super::RunOptions;
use super::buffers::{Kind, kind_of};
use super::members::{Member, member_index, open_members};
use super::stages::unit_conversion;
use crate::params::{self, Assignment, ParamOverride, typed_value};
use crate::ssp::{Package, SystemStructure};
use legsim_import::component::Instance;

/// The one value of a scalar's typed values of kind `kind` (what [`typed_value`] gives it).
fn scalar(values: &Values) -> Result<Scalar<'_>> {
    Ok(match values {
        Values::Float64(v) if v.len() == 1 => Scalar::Real(v[0]),
        Values::Int32(v) if v.len() == 1 => Scalar::Int(v[0]),
        Values::Boolean(v) if v.len() == 1 => Scalar::Bool(v[0]),
        Values::String(v) if v.len() == 1 => Scalar::Text(&v[0]),
        other => bail!("{other:?} is not one value of an FMI 2.0 type"),
    })
}

/// A scalar value of [`Kind::Real`], [`Kind::Int`], [`Kind::Bool`] or [`Kind::Text`].
enum Scalar<'a> {
    Real(f64),
    Int(i32),
    Bool(bool),
    Text(&'a str),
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
    extra: &[ParamOverride],
    option: &str,
) -> Result<()> {
    let members = open_members(package, options.substitute.as_ref())?;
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
        if !skipped(&members[m], a) {
            settable(&members[m], a)?;
        }
    }
    Ok(())
}

/// Whether `a` is a binding's parameter that the FMU in its component's place lacks: not set
/// (the binding was written for the FMU it replaces). A `--param` is never skipped.
fn skipped(member: &Member, a: &Assignment) -> bool {
    member.substitute.is_some() && !a.is_override() && member.variable(&a.variable).is_err()
}

/// The variable `a` sets and `a`'s value typed by it, if it can be set to that value.
fn settable<'m>(member: &'m Member, a: &Assignment) -> Result<(Kind, &'m ModelVariable, Values)> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let d = member.description();
    let var = params::settable_variable(d, &member.name, &a.variable, member.fmu_name(&a.variable))
        .with_context(|| a.origin.clone())?;
    if var.structural {
        bail!(
            "{}: a structural parameter (it sizes arrays): legsim's master takes array sizes \
             from the structural parameters' start values and cannot change them (no \
             Configuration Mode)",
            context()
        );
    }
    let kind = kind_of(var, d).with_context(context)?;
    let values = typed_value(&a.value, var, d).with_context(context)?;
    Ok((kind, var, values))
}

fn apply_assignment(
    member: &Member,
    instance: &mut Instance,
    a: &Assignment,
    convert_units: bool,
    notes: &mut Vec<String>,
) -> Result<()> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let (kind, var, values) = settable(member, a)?;
    let vr = [var.value_reference];
    // A substitute's value in the unit of the FMU it replaces, converted into its own.
    let conversion = match (kind, member.replaced_variable(&a.variable), convert_units) {
        (Kind::Real, Some(replaced), true) => {
            unit_conversion(replaced, (var, member.description())).with_context(context)?
        }
        _ => None,
    };
    if let Kind::Other(_) = kind {
        return instance
            .set_values(&vr, &values)
            .map_err(anyhow::Error::from)
            .with_context(context);
    }
    match scalar(&values).with_context(context)? {
        Scalar::Real(given) => {
            let value = conversion.map_or(given, |linear| linear.apply(given));
            if conversion.is_some() {
                notes.push(format!(
                    "{}: {given} {} set as {value} {}",
                    context(),
                    replaced_unit(member, &a.variable),
                    var.unit.as_deref().unwrap_or("")
                ));
            }
            instance.set_real(&vr, &[value])
        }
        Scalar::Int(v) => instance.set_integer(&vr, &[v]),
        Scalar::Bool(v) => instance.set_boolean(&vr, &[i32::from(v)]),
        Scalar::Text(v) => instance.set_string(&vr, &[v.to_string()]),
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

/// The unit of the system's variable `name` in the FMU a substitute replaces.
fn replaced_unit<'m>(member: &'m Member, name: &str) -> &'m str {
    member
        .replaced_variable(name)
        .and_then(|(v, _)| v.unit.as_deref())
        .unwrap_or("")
}

/// Sets every assignment of `options` in its instance (before initialization); what a
/// substitute changed goes to `notes`.
pub(super) fn apply_assignments(
    system: &SystemStructure,
    members: &[Member],
    instances: &mut [Instance],
    options: &RunOptions,
    notes: &mut Vec<String>,
) -> Result<()> {
    let mut not_set: Vec<String> = Vec::new();
    for a in &assignments(system, options)? {
        let m = member_index(members, &a.instance).with_context(|| a.origin.clone())?;
        if skipped(&members[m], a) {
            not_set.push(format!("{}.{}", a.instance, a.variable));
            continue;
        }
        apply_assignment(
            &members[m],
            &mut instances[m],
            a,
            !options.keep_units,
            notes,
        )?;
    }
    if !not_set.is_empty() {
        not_set.dedup();
        notes.push(format!(
            "not set (a binding's parameters the FMU in the component's place does not have; \
             its own values stand): {}",
            not_set.join(", ")
        ));
    }
    Ok(())
}
