//! Which parameter values go to which instance variable: the selected parameter bindings of the
//! SSD (component-level with unqualified names, system-level with `instance.variable` names,
//! both after `prefix` and `ParameterMapping`), then the command line's `--param` overrides.
//! The rules are in the crate README ("Parameter sets").

use anyhow::{Result, bail};

use crate::ssp::{ConnectorKind, ParameterBinding, ParameterValue, SystemStructure};

mod overrides;

pub use overrides::{Given, ParamOverride, last_of, parse_all, settable_variable, typed_value};

/// One value to set in one instance, with where it came from (for error messages).
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The component whose variable is set.
    pub instance: String,
    /// The variable, by the system's name.
    pub variable: String,
    /// A binding's value or a `--param` text, typed against the variable when it is set.
    pub value: Given,
    /// Where it came from: the binding, or the option and its text (`--param a.b=1`).
    pub origin: String,
}

impl Assignment {
    /// Whether a command line's override gave it (a binding's parameter can be skipped on a
    /// substitute FMU that lacks it; an override never is).
    pub fn is_override(&self) -> bool {
        matches!(self.value, Given::Override(_))
    }
}

/// The bindings that apply on one element. By default every binding the SSD writes on it, in
/// document order (SSP 1.0, as OMSimulator applies them); the alternatives (`.ssv` files no
/// element binds, [`ParameterBinding::in_ssd`] false) never do. With `set`, an element that has
/// a binding or an alternative of that ParameterSet name applies those instead; the others keep
/// their default.
fn selected<'a>(bindings: &'a [ParameterBinding], set: Option<&str>) -> Vec<&'a ParameterBinding> {
    match set {
        Some(name) if bindings.iter().any(|b| b.set.name == name) => {
            bindings.iter().filter(|b| b.set.name == name).collect()
        }
        _ => bindings.iter().filter(|b| b.in_ssd).collect(),
    }
}

/// Every parameter set name bound anywhere in the system, in document order.
pub fn parameter_set_names(system: &SystemStructure) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    let all = system
        .components
        .iter()
        .flat_map(|c| &c.bindings)
        .chain(&system.system_bindings);
    for b in all {
        if !names.contains(&b.set.name) {
            names.push(b.set.name.clone());
        }
    }
    names
}

/// The (name, value) pairs a binding yields for its element: names starting with `prefix`
/// lose it (others are skipped), then mapping entries rename (one source may feed several
/// targets); unmapped names pass through unchanged.
fn binding_values(binding: &ParameterBinding) -> Vec<(String, ParameterValue)> {
    let mut out = Vec::new();
    for p in &binding.set.parameters {
        let Some(name) = p.name.strip_prefix(binding.prefix.as_str()) else {
            continue;
        };
        let targets: Vec<&str> = binding
            .mapping
            .iter()
            .filter(|m| m.source == name)
            .map(|m| m.target.as_str())
            .collect();
        if targets.is_empty() {
            out.push((name.to_string(), p.value.clone()));
        } else {
            out.extend(
                targets
                    .into_iter()
                    .map(|t| (t.to_string(), p.value.clone())),
            );
        }
    }
    out
}

/// `instance.variable` of a system-level name: the instance is the component named by the
/// text before the first dot. A system parameter connector is routed through its connections.
fn system_targets(system: &SystemStructure, name: &str) -> Vec<(String, String)> {
    let is_connector = system
        .system_connectors
        .iter()
        .any(|c| c.name == name && c.kind == ConnectorKind::Parameter);
    if is_connector {
        return system
            .connections
            .iter()
            .filter(|c| c.start.element.is_none() && c.start.connector == name)
            .filter_map(|c| Some((c.end.element.clone()?, c.end.connector.clone())))
            .collect();
    }
    match name.split_once('.') {
        Some((instance, variable)) if system.component(instance).is_some() => {
            vec![(instance.to_string(), variable.to_string())]
        }
        _ => Vec::new(),
    }
}

fn describe(binding: &ParameterBinding, element: &str) -> String {
    let source = binding
        .source
        .as_deref()
        .unwrap_or("inline ParameterValues");
    format!(
        "parameter set {:?} ({source}) bound on {element}",
        binding.set.name
    )
}

/// The assignments of the SSD's bindings for the chosen parameter set, in application order:
/// system-level bindings first, then each component's own (so a component's binding wins).
pub fn binding_assignments(system: &SystemStructure, set: Option<&str>) -> Result<Vec<Assignment>> {
    if let Some(name) = set {
        let names = parameter_set_names(system);
        if !names.iter().any(|n| n == name) {
            bail!(
                "no parameter set named {name:?} in the system (available: {})",
                names.join(", ")
            );
        }
    }
    let mut out = Vec::new();
    for binding in selected(&system.system_bindings, set) {
        let origin = describe(binding, "the system");
        for (name, value) in binding_values(binding) {
            let targets = system_targets(system, &name);
            if targets.is_empty() {
                bail!(
                    "{origin}: parameter {name:?} names no component variable (expected INSTANCE.NAME)"
                );
            }
            for (instance, variable) in targets {
                out.push(Assignment {
                    instance,
                    variable,
                    value: Given::Binding(value.clone()),
                    origin: origin.clone(),
                });
            }
        }
    }
    for component in &system.components {
        for binding in selected(&component.bindings, set) {
            let origin = describe(binding, &component.name);
            for (name, value) in binding_values(binding) {
                out.push(Assignment {
                    instance: component.name.clone(),
                    variable: name,
                    value: Given::Binding(value),
                    origin: origin.clone(),
                });
            }
        }
    }
    Ok(out)
}

/// The assignments of `--param NAME=VALUE` arguments. `NAME` is `INSTANCE.VARIABLE`, or the
/// name of a system-level parameter (a system parameter connector, or a parameter of a
/// selected system-level binding that a ParameterMapping routes to instances).
pub fn override_assignments(
    system: &SystemStructure,
    set: Option<&str>,
    overrides: &[ParamOverride],
) -> Result<Vec<Assignment>> {
    override_assignments_as(system, set, overrides, "--param")
}

/// [`override_assignments`] of values the user gave through `option` (`--grid`, `--tune`):
/// their messages quote that option.
pub fn override_assignments_as(
    system: &SystemStructure,
    set: Option<&str>,
    overrides: &[ParamOverride],
    option: &str,
) -> Result<Vec<Assignment>> {
    let mut out = Vec::new();
    for o in overrides {
        let name = o.target();
        let targets = override_targets(system, set, name);
        if targets.is_empty() {
            bail!(
                "{option} {o}: {name:?} is neither INSTANCE.NAME of a component ({}) nor a system-level parameter",
                system
                    .components
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let origin = format!("{option} {o}");
        for (instance, variable) in targets {
            out.push(Assignment {
                instance,
                variable,
                value: Given::Override(o.clone()),
                origin: origin.clone(),
            });
        }
    }
    Ok(out)
}

fn override_targets(
    system: &SystemStructure,
    set: Option<&str>,
    name: &str,
) -> Vec<(String, String)> {
    let direct = system_targets(system, name);
    if !direct.is_empty() {
        return direct;
    }
    // One FMU run alone: NAME is its variable (the master checks that it is one).
    if let [only] = system.components.as_slice()
        && system.system_bindings.is_empty()
        && system.system_connectors.is_empty()
    {
        return vec![(only.name.clone(), name.to_string())];
    }
    let mut targets = Vec::new();
    for binding in selected(&system.system_bindings, set) {
        let mapped = binding.mapping.iter().filter(|m| m.source == name);
        for m in mapped {
            targets.extend(system_targets(system, &m.target));
        }
    }
    targets
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ssp::{Component, MappingEntry, Parameter, ParameterSet};

    fn set(name: &str, params: &[(&str, f64)]) -> ParameterSet {
        ParameterSet {
            name: name.into(),
            parameters: params
                .iter()
                .map(|(n, v)| Parameter {
                    name: n.to_string(),
                    value: ParameterValue::Real(*v),
                })
                .collect(),
        }
    }

    fn binding(s: ParameterSet) -> ParameterBinding {
        ParameterBinding {
            source: None,
            prefix: String::new(),
            set: s,
            mapping: Vec::new(),
            in_ssd: true,
        }
    }

    fn system() -> SystemStructure {
        let controller = Component {
            name: "controller".into(),
            source: "resources/C.fmu".into(),
            bindings: vec![
                binding(set("B_tuned", &[("k[0]", 2.0)])),
                ParameterBinding {
                    in_ssd: false,
                    ..binding(set("A_tuned", &[("k[0]", 1.0)]))
                },
            ],
            connectors: Vec::new(),
        };
        let plant = Component {
            name: "plant".into(),
            source: "resources/P.fmu".into(),
            bindings: Vec::new(),
            connectors: Vec::new(),
        };
        let mut gait = binding(set("gait", &[("stride_period", 1.3)]));
        gait.mapping = vec![
            MappingEntry {
                source: "stride_period".into(),
                target: "controller.stride_period".into(),
            },
            MappingEntry {
                source: "stride_period".into(),
                target: "plant.stride_period".into(),
            },
        ];
        SystemStructure {
            name: "t".into(),
            system_name: "s".into(),
            components: vec![controller, plant],
            system_connectors: Vec::new(),
            system_bindings: vec![gait],
            connections: Vec::new(),
            experiment: Default::default(),
        }
    }

    #[test]
    fn the_ssd_bindings_are_the_default_and_a_name_selects_an_alternative() {
        let s = system();
        let default = binding_assignments(&s, None).unwrap();
        let k0: Vec<_> = default.iter().filter(|a| a.variable == "k[0]").collect();
        assert_eq!(k0.len(), 1);
        assert_eq!(k0[0].value, Given::Binding(ParameterValue::Real(2.0)));
        let a = binding_assignments(&s, Some("A_tuned")).unwrap();
        let k0: Vec<_> = a.iter().filter(|a| a.variable == "k[0]").collect();
        assert_eq!(k0.len(), 1);
        assert_eq!(k0[0].value, Given::Binding(ParameterValue::Real(1.0)));
        // The system's gait binding has no alternative named A_tuned: it still applies.
        assert_eq!(
            a.iter().filter(|a| a.variable == "stride_period").count(),
            2
        );
        assert!(binding_assignments(&s, Some("Z")).is_err());
        // Two bindings written in the SSD both apply, in document order (SSP 1.0).
        let mut two = system();
        two.components[0].bindings[1].in_ssd = true;
        let k0: Vec<_> = binding_assignments(&two, None)
            .unwrap()
            .into_iter()
            .filter(|a| a.variable == "k[0]")
            .map(|a| a.value)
            .collect();
        let ssv = |v| Given::Binding(ParameterValue::Real(v));
        assert_eq!(k0, [ssv(2.0), ssv(1.0)]);
    }

    #[test]
    fn mapping_fans_one_system_parameter_out_and_overrides_follow_it() {
        let s = system();
        let default = binding_assignments(&s, None).unwrap();
        let periods: Vec<_> = default
            .iter()
            .filter(|a| a.variable == "stride_period")
            .collect();
        assert_eq!(periods.len(), 2);
        let given = |t: &str| vec![t.parse::<ParamOverride>().unwrap()];
        let o = override_assignments(&s, None, &given("stride_period=1.1")).unwrap();
        let targets: Vec<_> = o
            .iter()
            .map(|a| format!("{}.{}", a.instance, a.variable))
            .collect();
        assert_eq!(targets, ["controller.stride_period", "plant.stride_period"]);
        let why = override_assignments(&s, None, &given("nobody.x=1")).unwrap_err();
        assert!(
            why.to_string()
                .starts_with("--param nobody.x=1: \"nobody.x\" is neither")
        );
        assert!(override_assignments(&s, None, &given("controller.k[1]=3")).is_ok());
    }
}
