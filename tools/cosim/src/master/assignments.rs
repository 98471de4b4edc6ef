//! Parameter assignments (the SSD's bindings and the `--param` overrides): checked against the
//! variables' causality and type, then set before initialization. Every FMI 3.0 type takes a
//! value as FMI 3.0 writes a start value (a number in the type's range, `true`/`false`, hex
//! digits for a Binary); an array takes one value per element separated by spaces
//! (`--param 'StateSpace.x0=1 0 0'`), row-major. A structural parameter is refused by name:
//! the master sizes arrays from the structural parameters' start values and does not change
//! them (it has no Configuration Mode).

use anyhow::{Context, Result, bail};
use legsim_import::Component;
use legsim_import::{ModelDescription, ModelVariable, Values};
use legsim_model::{Causality, Variability};

use super::RunOptions;
use super::buffers::{Kind, element_count, kind_of};
use super::members::{Member, member_index, open_members};
use super::stages::unit_conversion;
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

/// The text of `a` for a variable of another FMI 3.0 type or an array: a `--param` value as
/// written, or an `.ssv` value printed as FMI 3.0 writes a start value.
fn start_text(a: &Assignment) -> String {
    if let Some(raw) = &a.raw {
        return raw.clone();
    }
    match &a.value {
        ParameterValue::Real(r) => format!("{r:?}"),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::String(s) => s.clone(),
    }
}

/// The values of `a` for `var` (of `d`), an array's elements from its space-separated text;
/// the error says which element is wrong, or how many were expected.
fn other_values(a: &Assignment, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
    let count = element_count(var, d)?;
    let text = start_text(a);
    let mut values = Values::new(var.scalar_type, count).context("a Clock has no value")?;
    let elements: Vec<&str> = if var.dimensions.is_empty() {
        vec![text.as_str()]
    } else {
        text.split_whitespace().collect()
    };
    if elements.len() != count {
        bail!(
            "{} values given for an array of {count} ({:?}); give one per element, separated \
             by spaces",
            elements.len(),
            d.shape(var)?
        );
    }
    for (i, element) in elements.iter().enumerate() {
        values
            .parse_into(i, element)
            .map_err(|why| anyhow::anyhow!("{why}"))?;
    }
    Ok(values)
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
    let from_binding = a.raw.is_none();
    member.substitute.is_some() && from_binding && member.variable(&a.variable).is_err()
}

/// The variable `a` sets, if it can be set to `a`'s value.
fn settable<'m>(member: &'m Member, a: &Assignment) -> Result<(Kind, &'m ModelVariable)> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let d = member.description();
    let Some(index) = d.variable_index(member.fmu_name(&a.variable)) else {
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
    if var.structural {
        bail!(
            "{}: a structural parameter (it sizes arrays): legsim's master takes array sizes \
             from the structural parameters' start values and cannot change them (no \
             Configuration Mode)",
            context()
        );
    }
    let kind = kind_of(var, d).with_context(context)?;
    match kind {
        Kind::Real => real_value(a).map(drop),
        Kind::Int => integer_value(a).map(drop),
        Kind::Bool => boolean_value(a).map(drop),
        Kind::Text => text_value(a).map(drop),
        Kind::Other(_) => other_values(a, var, d).map(drop),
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

fn apply_assignment(
    member: &Member,
    instance: &mut Instance,
    a: &Assignment,
    convert_units: bool,
    notes: &mut Vec<String>,
) -> Result<()> {
    let context = || format!("{}: {}.{}", a.origin, a.instance, a.variable);
    let (kind, var) = settable(member, a)?;
    let vr = [var.value_reference];
    // A substitute's value in the unit of the FMU it replaces, converted into its own.
    let conversion = match (kind, member.replaced_variable(&a.variable), convert_units) {
        (Kind::Real, Some(replaced), true) => {
            unit_conversion(replaced, (var, member.description())).with_context(context)?
        }
        _ => None,
    };
    match kind {
        Kind::Real => {
            let given = real_value(a).with_context(context)?;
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
        Kind::Int => instance.set_integer(&vr, &[integer_value(a).with_context(context)?]),
        Kind::Bool => {
            instance.set_boolean(&vr, &[i32::from(boolean_value(a).with_context(context)?)])
        }
        Kind::Text => instance.set_string(&vr, &[text_value(a).with_context(context)?.to_string()]),
        Kind::Other(_) => {
            let values = other_values(a, var, member.description()).with_context(context)?;
            instance.set_values(&vr, &values)
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn description() -> ModelDescription {
        ModelDescription::parse_fmi3(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="t">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>
    <Int8 name="i" valueReference="2" causality="parameter" variability="fixed" start="0"/>
    <Float32 name="a" valueReference="3" causality="parameter" variability="fixed" start="0 0">
      <Dimension valueReference="1"/>
    </Float32>
    <Binary name="b" valueReference="4" causality="parameter" variability="fixed"/>
  </ModelVariables>
</fmiModelDescription>"#,
        )
        .unwrap()
    }

    fn given(value: ParameterValue, raw: Option<&str>) -> Assignment {
        Assignment {
            instance: "m".into(),
            variable: "v".into(),
            value,
            origin: "test".into(),
            raw: raw.map(str::to_owned),
        }
    }

    #[test]
    fn other_types_take_ssv_values_and_arrays_a_value_per_element() {
        let d = description();
        let (i, a, b) = (&d.variables[1], &d.variables[2], &d.variables[3]);
        let whole = given(ParameterValue::Real(-3.0), None);
        assert_eq!(other_values(&whole, i, &d).unwrap(), Values::Int8(vec![-3]));
        let half = given(ParameterValue::Real(0.5), None);
        assert!(
            other_values(&half, i, &d)
                .unwrap_err()
                .to_string()
                .contains("Int8")
        );
        let pair = given(ParameterValue::String("0.5 -1".into()), Some("0.5 -1"));
        assert_eq!(
            other_values(&pair, a, &d).unwrap(),
            Values::Float32(vec![0.5, -1.0])
        );
        let one = given(ParameterValue::Real(0.5), Some("0.5"));
        let why = other_values(&one, a, &d).unwrap_err().to_string();
        assert!(
            why.contains("1 values given for an array of 2 ([2])"),
            "{why}"
        );
        let hex = given(ParameterValue::String("BEEF".into()), None);
        assert_eq!(
            other_values(&hex, b, &d).unwrap(),
            Values::Binary(vec![vec![0xbe, 0xef]])
        );
    }
}
