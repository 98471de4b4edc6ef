//! A ProsthesisPlant configured from a run's `--param` overrides, in-process: the geometry and
//! masses that the OpenSim export and the demo's animations describe, and the gait pattern and
//! belt speed the normative comparison follows, are then those of the run's plant. Each
//! override is typed against the plant's own modelDescription (the one `--param` reading of
//! `legsim_cosim::params`), so a value the master would refuse is refused here the same way.

use std::sync::OnceLock;

use anyhow::{Context, Result, anyhow, bail};
use legsim_cosim::params::{Given, ParamOverride, last_of, typed_value};
use legsim_import::{ModelDescription, ModelVariable, Value};
use legsim_model::{Causality, Logger, Model, Status};
use prosthesis_plant::Plant;

/// A plant with every override of `params` that names a plant parameter of `instance` set
/// (the others do not move the chain), configured as at initialisation.
pub fn configured_plant(instance: &str, params: &[ParamOverride]) -> Result<Plant> {
    let mut plant = Plant::new(None);
    for param in params {
        let Some(name) = param.name_in(instance) else {
            continue;
        };
        if let Some(var) = plant_parameter(name)? {
            let value = number(param, var).with_context(|| format!("--param {param}"))?;
            set_plant_parameter(&mut plant, name, value)
                .with_context(|| format!("--param {param}"))?;
        }
    }
    plant
        .check_parameters()
        .map_err(|e| anyhow!("the plant parameters: {e}"))?;
    // Before initialisation a calculation reconfigures the physics from the parameters set.
    if plant.calculate_values(&mut QuietLogger) == Status::Error {
        bail!("the plant parameters do not configure a plant");
    }
    Ok(plant)
}

/// The value of the plant's variable `name` (its start value unless set).
pub fn value_of(plant: &Plant, name: &str) -> Option<f64> {
    let info = <Plant as Model>::info();
    info.value_reference(name)
        .map(|vr| (info.variables[vr as usize].get)(plant))
}

/// The value the last override of `plant.name` in `params` gives, typed by the plant's
/// variable; `None` when no override sets it.
pub fn overridden(params: &[ParamOverride], name: &str) -> Result<Option<f64>> {
    let Some(param) = last_of(params, "plant", name) else {
        return Ok(None);
    };
    let var = description()?
        .variable(name)
        .with_context(|| format!("--param {param}: the plant has no variable {name}"))?;
    number(param, var)
        .with_context(|| format!("--param {param}"))
        .map(Some)
}

/// The ProsthesisPlant's modelDescription, as its FMU ships it (written once per process).
fn description() -> Result<&'static ModelDescription> {
    static DESCRIPTION: OnceLock<Result<ModelDescription, String>> = OnceLock::new();
    DESCRIPTION
        .get_or_init(|| {
            ModelDescription::parse(&legsim_fmi2::description::model_description_xml::<Plant>())
                .map_err(|e| format!("the plant's modelDescription: {e}"))
        })
        .as_ref()
        .map_err(|e| anyhow!("{e}"))
}

/// The plant's settable parameter `name`, if it is one (an output or a constant is not).
fn plant_parameter(name: &str) -> Result<Option<&'static ModelVariable>> {
    let info = <Plant as Model>::info();
    let settable = info.value_reference(name).is_some_and(|vr| {
        let v = &info.variables[vr as usize];
        v.causality == Causality::Parameter && v.set.is_some()
    });
    Ok(if settable {
        description()?.variable(name)
    } else {
        None
    })
}

/// `param`'s value for the plant's variable `var` as the model carries it (an Integer or a
/// Boolean as a whole f64).
fn number(param: &ParamOverride, var: &ModelVariable) -> Result<f64> {
    let values = typed_value(&Given::Override(param.clone()), var, description()?)?;
    match values.get(0) {
        Value::Number(v) => Ok(v),
        _ => bail!("the plant's {} is not a number", var.name),
    }
}

fn set_plant_parameter(plant: &mut Plant, name: &str, value: f64) -> Result<()> {
    let info = <Plant as Model>::info();
    let var = info
        .value_reference(name)
        .map(|vr| &info.variables[vr as usize])
        .filter(|var| var.set.is_some())
        .with_context(|| format!("the plant has no settable variable `{name}`"))?;
    var.write(plant, value)
        .map_err(|e| anyhow!("plant.{name}: {e}"))
}

/// The plant's log has nothing to say here.
struct QuietLogger;

impl Logger for QuietLogger {
    fn log(&mut self, _status: Status, _category: &'static str, _args: std::fmt::Arguments<'_>) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn given(texts: &[&str]) -> Vec<ParamOverride> {
        legsim_cosim::params::parse_all(texts.iter().copied(), "--param").unwrap()
    }

    #[test]
    fn only_the_instance_s_plant_parameters_are_set() {
        let params = given(&[
            "plant.body_mass=80",
            "controller.k[0]=5",
            "plantx.body_mass=90",
            "plant.ankle_angle=1",
        ]);
        let plant = configured_plant("plant", &params).unwrap();
        assert_eq!(value_of(&plant, "body_mass"), Some(80.0));
        let e = configured_plant("plant", &given(&["plant.body_mass=heavy"])).unwrap_err();
        assert!(format!("{e:#}").contains("heavy"), "{e:#}");
    }

    #[test]
    fn an_override_is_typed_by_the_plant_s_variable() {
        let params = given(&[
            "plant.subject=2",
            "plant.subject=1.0",
            "plant.variability=true",
        ]);
        assert_eq!(overridden(&params, "subject").unwrap(), Some(1.0));
        assert_eq!(overridden(&params, "variability").unwrap(), Some(1.0));
        assert_eq!(overridden(&params, "gait_pattern").unwrap(), None);
        let e = overridden(&given(&["plant.subject=1.5"]), "subject").unwrap_err();
        assert!(format!("{e:#}").contains("1.5 is not an Integer"), "{e:#}");
        let e = configured_plant("plant", &given(&["plant.belt_speed=true"])).unwrap_err();
        assert!(format!("{e:#}").contains("\"true\" is not a Real"), "{e:#}");
    }
}
