//! `--param INSTANCE.NAME=VALUE` parsed once ([`ParamOverride`]) and typed by the declared type
//! of the variable it sets ([`typed_value`]): the one reading of an override that `legsim run`,
//! `demo`, `sweep`, `tune` and `device` share, so that the same text is taken, or refused, the
//! same way by each.
//!
//! The typing rules (the crate README, "Parameter sets"): a Real takes a number; an Integer a
//! whole number in its range (`3`, `3.0`, `1e2`) or `true`/`false` (1/0); a Boolean `true`,
//! `false`, or a number equal to 1 or 0; a String the text after `=` exactly as written; every
//! other FMI 3.0 type and every array takes its text as FMI 3.0 writes a start value
//! ([`Values::parse_into`]), an array one value per element separated by spaces.

use std::fmt;
use std::str::FromStr;

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::{ModelDescription, ModelVariable, Values};
use legsim_model::{Causality, Variability};

use crate::master::{Kind, element_count, kind_of};
use crate::ssp::ParameterValue;

/// One `TARGET=VALUE` override as the user wrote it: `TARGET` is `INSTANCE.NAME`, the name
/// of a system-level parameter, or (one FMU run alone; the device's own instance) a variable's
/// name. Which of these it is depends on the system, so the target stays whole here and
/// [`ParamOverride::name_in`] asks for one instance's variable.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ParamOverride {
    /// The text as written (what records and messages quote).
    text: String,
    /// The byte index of the first `=` in `text`.
    eq: usize,
}

impl ParamOverride {
    /// The override `target=value`, for one a program composes (a grid point, a protocol's
    /// parameter): `target` is taken up to its first `=`, which a parsed one cannot contain.
    pub fn new(target: &str, value: impl fmt::Display) -> ParamOverride {
        let target = target.split('=').next().unwrap_or_default();
        ParamOverride {
            text: format!("{target}={value}"),
            eq: target.len(),
        }
    }

    /// `TARGET`, without the spaces around it.
    pub fn target(&self) -> &str {
        self.text[..self.eq].trim()
    }

    /// The text after the first `=`, exactly as written (a String variable takes it so).
    pub fn value_text(&self) -> &str {
        &self.text[self.eq + 1..]
    }

    /// The override as written, `TARGET=VALUE`.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The variable `NAME` when the target is `instance.NAME`; `None` for another instance's
    /// override or a system-level parameter.
    pub fn name_in(&self, instance: &str) -> Option<&str> {
        self.target()
            .strip_prefix(instance)?
            .strip_prefix('.')
            .filter(|name| !name.is_empty())
    }

    /// The value for `var` of `d`, typed by its declared type (the module's rules); the error
    /// says what the text is not.
    pub fn typed(&self, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
        typed_text(self.value_text(), var, d)
    }

    /// The value as a parameter set's value of `like`'s type, by the module's rules (a Real
    /// when `like` is `None`): what replaces a `.ssv` parameter it overrides, read as the
    /// master read the override against the variable.
    pub fn as_set_value(&self, like: Option<&ParameterValue>) -> Result<ParameterValue> {
        let text = self.value_text();
        Ok(match like {
            Some(ParameterValue::Integer(_)) => ParameterValue::Integer(i64::from(integer_number(
                number_text(text, "an Integer")?,
            )?)),
            Some(ParameterValue::Boolean(_)) => ParameterValue::Boolean(boolean_text(text)?),
            Some(ParameterValue::String(_)) => ParameterValue::String(text.to_owned()),
            Some(ParameterValue::Real(_)) | None => ParameterValue::Real(real_text(text)?),
        })
    }
}

impl FromStr for ParamOverride {
    type Err = String;

    /// `TARGET=VALUE`; refused without `=` or without a target.
    fn from_str(text: &str) -> Result<ParamOverride, String> {
        let Some(eq) = text.find('=') else {
            return Err(format!("{text:?}: expected INSTANCE.NAME=VALUE (no `=`)"));
        };
        if text[..eq].trim().is_empty() {
            return Err(format!(
                "{text:?}: expected INSTANCE.NAME=VALUE (no name before `=`)"
            ));
        }
        Ok(ParamOverride {
            text: text.to_owned(),
            eq,
        })
    }
}

impl fmt::Display for ParamOverride {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Recorded as written (`summary.json`, a sweep's options record), as the `String` it was.
impl serde::Serialize for ParamOverride {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> serde::Deserialize<'de> for ParamOverride {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<ParamOverride, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// The overrides `texts` (each `TARGET=VALUE`), the first malformed one refused naming
/// `option`.
pub fn parse_all<'a>(
    texts: impl IntoIterator<Item = &'a str>,
    option: &str,
) -> Result<Vec<ParamOverride>> {
    texts
        .into_iter()
        .map(|t| t.parse().map_err(|why| anyhow!("{option} {why}")))
        .collect()
}

/// The last of `overrides` that sets `instance.name`, if one does (a later one wins).
pub fn last_of<'a>(
    overrides: &'a [ParamOverride],
    instance: &str,
    name: &str,
) -> Option<&'a ParamOverride> {
    overrides
        .iter()
        .rev()
        .find(|o| o.name_in(instance) == Some(name))
}

/// The variable `fmu_name` of `d` (the system's `name` of `instance`), if a parameter
/// assignment can set it: a parameter or an input, not a constant. The error names the
/// instance, its model, the variable, and what can be set instead.
pub fn settable_variable<'d>(
    d: &'d ModelDescription,
    instance: &str,
    name: &str,
    fmu_name: &str,
) -> Result<&'d ModelVariable> {
    let Some(var) = d.variable(fmu_name) else {
        bail!(
            "{instance}.{name}: instance {instance} ({}) has no variable {name:?}; its parameters \
             and inputs are: {}",
            d.model_name,
            settable_names(d)
        );
    };
    if !settable(var) {
        bail!(
            "{instance}.{name}: not settable (causality {:?}, variability {:?})",
            var.causality,
            var.variability
        );
    }
    Ok(var)
}

/// Whether a parameter assignment may set `var`.
fn settable(var: &ModelVariable) -> bool {
    matches!(var.causality, Causality::Parameter | Causality::Input)
        && var.variability != Variability::Constant
}

/// The names a parameter assignment can set in `d`, for an error message (the first 20, then
/// a count).
fn settable_names(d: &ModelDescription) -> String {
    let names: Vec<&str> = d
        .variables
        .iter()
        .filter(|v| settable(v))
        .map(|v| v.name.as_str())
        .collect();
    match names.len() {
        0 => "none".into(),
        n if n > 20 => format!("{}, ... ({n} in all)", names[..20].join(", ")),
        _ => names.join(", "),
    }
}

/// What one parameter assignment gives: a parameter set's value (typed by the `.ssv`, or a
/// TOML value) or a `--param` text (typed by the variable).
#[derive(Debug, Clone, PartialEq)]
pub enum Given {
    /// A value of a parameter set (or of the device's TOML config).
    Binding(ParameterValue),
    /// A command line's override.
    Override(ParamOverride),
}

/// The value `given` sets on `var` of `d`, typed by the variable's declared type: an
/// override's text by the module's rules, a binding's typed value converted where it is
/// exact (an `ssv:Integer` for a Real, an `ssv:Real` 3.0 for an Integer).
pub fn typed_value(given: &Given, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
    match given {
        Given::Override(o) => o.typed(var, d),
        Given::Binding(v) => typed_binding(v, var, d),
    }
}

/// `text` (an override's value) for `var` of `d`.
fn typed_text(text: &str, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
    Ok(match kind_of(var, d)? {
        Kind::Real => Values::Float64(vec![real_text(text)?]),
        Kind::Int => Values::Int32(vec![integer_number(number_text(text, "an Integer")?)?]),
        Kind::Bool => Values::Boolean(vec![boolean_text(text)?]),
        Kind::Text => Values::String(vec![text.to_owned()]),
        Kind::Other(_) => start_values(text, var, d)?,
    })
}

fn real_text(text: &str) -> Result<f64> {
    let t = text.trim();
    t.parse()
        .map_err(|_| anyhow!("{t:?} is not a Real (a number)"))
}

/// A number, or `true`/`false` as 1/0 (as an Integer takes them).
fn number_text(text: &str, what: &str) -> Result<f64> {
    match text.trim() {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        t => t.parse().map_err(|_| anyhow!("{t:?} is not {what}")),
    }
}

fn boolean_text(text: &str) -> Result<bool> {
    match number_text(text, "a Boolean (true or false)")? {
        1.0 => Ok(true),
        0.0 => Ok(false),
        _ => bail!("{:?} is not a Boolean (true or false)", text.trim()),
    }
}

/// A whole `v` in the range of an FMI Integer (`i32`).
fn integer_number(v: f64) -> Result<i32> {
    if v.fract() != 0.0 || v < f64::from(i32::MIN) || v > f64::from(i32::MAX) {
        bail!("{v} is not an Integer (a whole number in -2147483648..=2147483647)");
    }
    Ok(v as i32)
}

/// A binding's value for `var` of `d`.
fn typed_binding(v: &ParameterValue, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
    Ok(match kind_of(var, d)? {
        Kind::Real => Values::Float64(vec![match v {
            ParameterValue::Real(r) => *r,
            ParameterValue::Integer(i) => *i as f64,
            other => bail!("{other:?} is not a Real"),
        }]),
        Kind::Int => Values::Int32(vec![match v {
            ParameterValue::Integer(i) => integer_number(*i as f64)?,
            ParameterValue::Real(r) => integer_number(*r)?,
            ParameterValue::Boolean(b) => i32::from(*b),
            ParameterValue::String(s) => bail!("{s:?} is not an Integer"),
        }]),
        Kind::Bool => Values::Boolean(vec![match v {
            ParameterValue::Boolean(b) => *b,
            ParameterValue::Integer(i) if *i == 0 || *i == 1 => *i == 1,
            ParameterValue::Real(r) if *r == 0.0 || *r == 1.0 => *r == 1.0,
            other => bail!("{other:?} is not a Boolean"),
        }]),
        // A number or Boolean of an `.ssv` is refused: its type says it is not a text.
        Kind::Text => match v {
            ParameterValue::String(s) => Values::String(vec![s.clone()]),
            other => bail!("{other:?} is not a String"),
        },
        Kind::Other(_) => start_values(&start_text(v), var, d)?,
    })
}

/// A binding's value printed as FMI 3.0 writes a start value.
fn start_text(v: &ParameterValue) -> String {
    match v {
        ParameterValue::Real(r) => format!("{r:?}"),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::String(s) => s.clone(),
    }
}

/// The values of `text` for `var` (of `d`) of another FMI 3.0 type or an array, an array's
/// elements from its space-separated text; the error says which element is wrong, or how many
/// were expected.
fn start_values(text: &str, var: &ModelVariable, d: &ModelDescription) -> Result<Values> {
    let count = element_count(var, d)?;
    let mut values = Values::new(var.scalar_type, count).context("a Clock has no value")?;
    let elements: Vec<&str> = if var.dimensions.is_empty() {
        vec![text]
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
            .map_err(|why| anyhow!("{why}"))?;
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmi2() -> ModelDescription {
        ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="1" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="i" valueReference="2" causality="parameter" variability="fixed"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="3" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="4" causality="parameter" variability="fixed"><String start=""/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#,
        )
        .unwrap()
    }

    fn fmi3() -> ModelDescription {
        ModelDescription::parse_fmi3(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="t">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>
    <Int8 name="i8" valueReference="2" causality="parameter" variability="fixed" start="0"/>
    <Float32 name="a" valueReference="3" causality="parameter" variability="fixed" start="0 0">
      <Dimension valueReference="1"/>
    </Float32>
    <Binary name="bin" valueReference="4" causality="parameter" variability="fixed"/>
  </ModelVariables>
</fmiModelDescription>"#,
        )
        .unwrap()
    }

    fn typed(text: &str, name: &str, d: &ModelDescription) -> Result<Values> {
        let o: ParamOverride = format!("m.{name}={text}").parse().unwrap();
        o.typed(d.variable(name).unwrap(), d)
    }

    fn refused(text: &str, name: &str, d: &ModelDescription) -> String {
        format!("{:#}", typed(text, name, d).unwrap_err())
    }

    #[test]
    fn the_text_is_split_once_at_its_first_equals_sign() {
        let o: ParamOverride = " plant.belt_speed = 1.0".parse().unwrap();
        assert_eq!(o.target(), "plant.belt_speed");
        assert_eq!(o.value_text(), " 1.0");
        assert_eq!(o.to_string(), " plant.belt_speed = 1.0");
        assert_eq!(o.name_in("plant"), Some("belt_speed"));
        assert_eq!(o.name_in("plan"), None);
        assert_eq!(o.name_in("controller"), None);
        let eq: ParamOverride = "s.text=a=b".parse().unwrap();
        assert_eq!((eq.target(), eq.value_text()), ("s.text", "a=b"));
        assert_eq!(
            ParamOverride::new("plant.subject", 2).as_str(),
            "plant.subject=2"
        );
        assert_eq!(ParamOverride::new("x=y", 2).target(), "x");
    }

    #[test]
    fn a_set_value_is_read_as_the_variable_would_be() {
        let set = |text: &str, like: Option<ParameterValue>| {
            ParamOverride::new("m.x", text).as_set_value(like.as_ref())
        };
        use ParameterValue::{Boolean, Integer, Real, String as Text};
        assert_eq!(set("3.0", Some(Integer(1))).unwrap(), Integer(3));
        assert_eq!(set("true", Some(Integer(0))).unwrap(), Integer(1));
        assert_eq!(set("1", Some(Boolean(false))).unwrap(), Boolean(true));
        assert_eq!(set("2", None).unwrap(), Real(2.0));
        assert_eq!(
            set(" a b", Some(Text(String::new()))).unwrap(),
            Text(" a b".into())
        );
        for (text, like, why) in [
            ("2.5", Some(Integer(1)), "not an Integer"),
            ("yes", Some(Boolean(true)), "not a Boolean"),
            ("fast", Some(Real(1.0)), "not a Real"),
        ] {
            let e = format!("{:#}", set(text, like).unwrap_err());
            assert!(e.contains(why), "{e}");
        }
    }

    #[test]
    fn malformed_text_is_refused_naming_it() {
        let why = "plantbelt_speed".parse::<ParamOverride>().unwrap_err();
        assert!(
            why.contains("\"plantbelt_speed\"") && why.contains("no `=`"),
            "{why}"
        );
        let why = " =1".parse::<ParamOverride>().unwrap_err();
        assert!(why.contains("no name"), "{why}");
        let why = parse_all(["a.b=1", "c"], "--param")
            .unwrap_err()
            .to_string();
        assert!(why.starts_with("--param \"c\""), "{why}");
        // `plant.` names no variable of the plant.
        let bare: ParamOverride = "plant.=1".parse().unwrap();
        assert_eq!(bare.name_in("plant"), None);
    }

    #[test]
    fn every_fmi2_type_takes_its_values() {
        let d = fmi2();
        assert_eq!(typed(" 0.7", "r", &d).unwrap(), Values::Float64(vec![0.7]));
        assert_eq!(typed("3", "r", &d).unwrap(), Values::Float64(vec![3.0]));
        for (text, v) in [("3", 3), ("3.0", 3), ("1e2", 100), ("true", 1), ("-7", -7)] {
            assert_eq!(
                typed(text, "i", &d).unwrap(),
                Values::Int32(vec![v]),
                "{text}"
            );
        }
        for (text, v) in [
            ("true", true),
            ("false", false),
            ("1", true),
            ("0.0", false),
        ] {
            assert_eq!(
                typed(text, "b", &d).unwrap(),
                Values::Boolean(vec![v]),
                "{text}"
            );
        }
        let s = typed(" two words", "s", &d).unwrap();
        assert_eq!(s, Values::String(vec![" two words".into()]));
    }

    #[test]
    fn a_value_not_of_the_variable_s_type_is_refused_naming_it() {
        let d = fmi2();
        assert!(refused("fast", "r", &d).contains("\"fast\" is not a Real"));
        assert!(refused("true", "r", &d).contains("\"true\" is not a Real"));
        assert!(refused("2.5", "i", &d).contains("2.5 is not an Integer"));
        assert!(refused("many", "i", &d).contains("\"many\" is not an Integer"));
        assert!(refused("2", "b", &d).contains("\"2\" is not a Boolean"));
        // Out of the type's range.
        assert!(refused("99999999999", "i", &d).contains("99999999999 is not an Integer"));
        let d = fmi3();
        assert!(refused("300", "i8", &d).contains("\"300\" is not a value of type Int8"));
        assert!(refused("0.5", "a", &d).contains("1 values given for an array of 2"));
        assert!(refused("xyz", "bin", &d).contains("is not a Binary value"));
    }

    #[test]
    fn fmi3_types_and_arrays_take_their_start_value_text() {
        let d = fmi3();
        assert_eq!(typed("-128", "i8", &d).unwrap(), Values::Int8(vec![-128]));
        assert_eq!(
            typed("0.5 -1", "a", &d).unwrap(),
            Values::Float32(vec![0.5, -1.0])
        );
        assert_eq!(
            typed("BEEF", "bin", &d).unwrap(),
            Values::Binary(vec![vec![0xbe, 0xef]])
        );
    }

    #[test]
    fn a_binding_s_value_is_converted_only_where_exact() {
        let d = fmi2();
        let var = |n: &str| d.variable(n).unwrap();
        let given = |v| Given::Binding(v);
        let int = typed_value(&given(ParameterValue::Real(3.0)), var("i"), &d).unwrap();
        assert_eq!(int, Values::Int32(vec![3]));
        assert!(typed_value(&given(ParameterValue::Real(0.5)), var("i"), &d).is_err());
        assert!(typed_value(&given(ParameterValue::Real(1.0)), var("s"), &d).is_err());
        assert!(typed_value(&given(ParameterValue::Boolean(true)), var("r"), &d).is_err());
        let d = fmi3();
        let whole = typed_value(
            &given(ParameterValue::Real(-3.0)),
            d.variable("i8").unwrap(),
            &d,
        );
        assert_eq!(whole.unwrap(), Values::Int8(vec![-3]));
    }

    #[test]
    fn the_last_override_of_a_variable_is_found() {
        let all = parse_all(
            ["plant.subject=2", "controller.subject=1", "plant.subject=0"],
            "--param",
        )
        .unwrap();
        assert_eq!(last_of(&all, "plant", "subject").unwrap().value_text(), "0");
        assert!(last_of(&all, "plant", "body_mass").is_none());
    }
}
