//! A ProsthesisPlant configured from a run's `--param INSTANCE.NAME=VALUE` list, in-process:
//! the geometry and masses that the OpenSim export and the demo's animations describe are then
//! those of the run's plant.

use anyhow::{Context, Result, anyhow, bail};
use legsim_model::{Causality, Logger, Model, Status};
use prosthesis_plant::Plant;

/// A plant with every `INSTANCE.NAME=VALUE` of `params` that names a plant parameter of
/// `instance` set (the others do not move the chain), configured as at initialisation.
pub fn configured_plant(instance: &str, params: &[String]) -> Result<Plant> {
    let mut plant = Plant::new(None);
    for param in params {
        let Some((name, value)) = assignment(instance, param) else {
            continue;
        };
        if is_plant_parameter(name) {
            let value = parse_value(value).with_context(|| format!("--param {param}"))?;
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

/// `INSTANCE.NAME=VALUE` as (`NAME`, `VALUE`); `None` for another instance's parameter.
fn assignment<'a>(instance: &str, param: &'a str) -> Option<(&'a str, &'a str)> {
    let (target, value) = param.split_once('=')?;
    let name = target.trim().strip_prefix(instance)?.strip_prefix('.')?;
    Some((name, value.trim()))
}

fn is_plant_parameter(name: &str) -> bool {
    let info = <Plant as Model>::info();
    info.value_reference(name).is_some_and(|vr| {
        let v = &info.variables[vr as usize];
        v.causality == Causality::Parameter && v.set.is_some()
    })
}

/// A parameter's value as `legsim run` takes it: a number, or an FMI Boolean's `true`/`false`.
fn parse_value(text: &str) -> Result<f64> {
    match text {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        _ => text
            .parse()
            .with_context(|| format!("`{text}` is not a number")),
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

    #[test]
    fn only_the_instance_s_plant_parameters_are_set() {
        let params = [
            "plant.body_mass=80".to_owned(),
            "controller.k[0]=5".to_owned(),
            "plantx.body_mass=90".to_owned(),
            "plant.ankle_angle=1".to_owned(),
        ];
        let plant = configured_plant("plant", &params).unwrap();
        assert_eq!(value_of(&plant, "body_mass"), Some(80.0));
        let e = configured_plant("plant", &["plant.body_mass=heavy".to_owned()]).unwrap_err();
        assert!(format!("{e:#}").contains("heavy"), "{e:#}");
    }
}
