//! The FMI 3.0 `modelDescription.xml` of a model core, generated from the same
//! [`ModelInfo`] of the model core (`legsim-model`) as the FMI 2.0 one, so both variants always
//! declare the same variables.
//!
//! Value references: `time` (the independent variable fmi-export adds) is 0 and the model's
//! variable `i` of [`ModelInfo::variables`] is `i + 1`, the numbering of fmi-export's get/set
//! dispatch. FMI 2.0 `Real` becomes `Float64`, `Integer` `Int32`, `Boolean` `Boolean`.
//!
//! The instantiation token is the FMI 2.0 GUID ([`instantiation_token`]): a hash of the
//! interface, so it changes exactly when the declaration does.

use std::fmt::Write as _;

use legsim_model::logger::LAYER_CATEGORIES;
use legsim_model::units;
use legsim_model::validate::{
    causality_name, effective_initial, initial_name, validate, variability_name,
};
use legsim_model::{Causality, Initial, Model, ModelInfo, Release, VarType, Variable};

/// `generationTool` attribute.
pub const GENERATION_TOOL: &str = concat!(
    "legsim-fmi3 ",
    env!("CARGO_PKG_VERSION"),
    " (rust-fmi fmi-export 0.3)"
);

/// The value reference of model variable `index` (0-based index into the declaration).
pub const fn value_reference(index: usize) -> u32 {
    index as u32 + 1
}

/// The `instantiationToken` of model `M` (the interface hash of the FMI 2.0 GUID).
pub fn instantiation_token<M: Model>() -> String {
    legsim_model::guid::<M>()
}

/// XML-escaped attribute text.
fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            _ => out.push(c),
        }
    }
    out
}

fn real(v: f64) -> String {
    assert!(v.is_finite(), "non-finite number {v} in the description");
    format!("{v:?}")
}

fn typed(t: VarType, v: f64) -> String {
    match t {
        VarType::Real => real(v),
        VarType::Integer => format!("{}", v as i64),
        VarType::Boolean => (v != 0.0).to_string(),
        // A String's value is text (its `<Start value>` element), never a number.
        VarType::String => String::new(),
    }
}

fn type_element(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// Appends ` key="value"` for each pair with a non-empty value.
fn attributes(out: &mut String, pairs: &[(&str, &str)]) {
    for (key, value) in pairs {
        if !value.is_empty() {
            let _ = write!(out, " {key}=\"{}\"", esc(value));
        }
    }
}

/// The log categories of the FMI 3.0 variant: the layer's (as in FMI 2.0, without `logAll`,
/// which fmi-export's own categories do not have) and the model's.
pub fn log_categories<M>(
    info: &ModelInfo<M>,
) -> impl Iterator<Item = (&'static str, &'static str)> + use<M> {
    LAYER_CATEGORIES
        .iter()
        .copied()
        .filter(|(name, _)| *name != "logAll")
        .chain(info.log_categories.iter().copied())
}

/// The complete FMI 3.0 modelDescription.xml of model `M`.
///
/// # Panics
/// If the declaration is invalid (see [`legsim_model::validate::validate`]).
pub fn model_description_xml_for<M: Model>(release: &Release<'_>) -> String {
    let info = M::info();
    if let Err(problem) = validate(info) {
        panic!(
            "invalid declaration of model {}: {problem}",
            info.model_identifier
        );
    }
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription");
    attributes(
        &mut x,
        &[
            ("fmiVersion", "3.0"),
            ("modelName", info.model_name),
            ("instantiationToken", &instantiation_token::<M>()),
            ("description", info.description),
            ("author", info.author),
            ("version", info.version),
            ("copyright", info.copyright),
            ("license", info.license),
            ("generationTool", &release.generation_tool(GENERATION_TOOL)),
            ("generationDateAndTime", release.date_and_time),
            ("variableNamingConvention", "structured"),
        ],
    );
    x.push_str(">\n  <CoSimulation");
    let flag = |b: bool| if b { "true" } else { "false" };
    attributes(
        &mut x,
        &[
            ("modelIdentifier", info.model_identifier),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            // fmi-export 0.3 does not implement fmi3GetFMUState & co. (they are `todo!()`).
            ("canGetAndSetFMUState", "false"),
            ("canSerializeFMUState", "false"),
            ("providesDirectionalDerivatives", "false"),
            ("providesAdjointDerivatives", "false"),
            ("providesPerElementDependencies", "false"),
            (
                "canHandleVariableCommunicationStepSize",
                flag(info.can_handle_variable_communication_step_size),
            ),
            ("maxOutputDerivativeOrder", "0"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ],
    );
    x.push_str("/>\n");
    write_units(&mut x, info);
    x.push_str("  <LogCategories>\n");
    for (name, description) in log_categories(info) {
        x.push_str("    <Category");
        let description = description.replace("fmi2", "fmi3");
        attributes(&mut x, &[("name", name), ("description", &description)]);
        x.push_str("/>\n");
    }
    x.push_str("  </LogCategories>\n");
    let e = &info.default_experiment;
    let _ = write!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\"",
        real(e.start_time),
        real(e.stop_time)
    );
    if let Some(tolerance) = e.tolerance {
        let _ = write!(x, " tolerance=\"{}\"", real(tolerance));
    }
    let _ = writeln!(x, " stepSize=\"{}\"/>", real(e.step_size));
    x.push_str("  <ModelVariables>\n");
    x.push_str(
        "    <Float64 name=\"time\" valueReference=\"0\" causality=\"independent\" \
         variability=\"continuous\" description=\"Simulation time\" unit=\"s\"/>\n",
    );
    for (i, var) in info.variables.iter().enumerate() {
        write_variable(&mut x, i, var);
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for (i, var) in info.variables.iter().enumerate() {
        if var.causality == Causality::Output {
            let deps = dependencies(info, var);
            let _ = writeln!(
                x,
                "    <Output valueReference=\"{}\" dependencies=\"{deps}\"/>",
                value_reference(i)
            );
        }
    }
    for (i, var) in info.variables.iter().enumerate() {
        if is_initial_unknown(var) {
            let deps = initial_dependencies(info, var);
            let _ = writeln!(
                x,
                "    <InitialUnknown valueReference=\"{}\" dependencies=\"{deps}\"/>",
                value_reference(i)
            );
        }
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

fn write_units<M>(x: &mut String, info: &ModelInfo<M>) {
    let mut names: Vec<&'static str> = vec!["s"];
    for unit in info.variables.iter().filter_map(|v| v.unit) {
        if !names.contains(&unit) {
            names.push(unit);
        }
    }
    x.push_str("  <UnitDefinitions>\n");
    for name in names {
        let base = units::base_unit(name).unwrap_or_else(|| panic!("unknown unit `{name}`"));
        let _ = write!(x, "    <Unit name=\"{}\">\n      <BaseUnit", esc(name));
        for (n, e) in units::BASE_NAMES.iter().zip(base.exponents) {
            if e != 0 {
                let _ = write!(x, " {n}=\"{e}\"");
            }
        }
        if base.factor != 1.0 {
            let _ = write!(x, " factor=\"{}\"", real(base.factor));
        }
        x.push_str("/>\n    </Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n");
}

fn write_variable<M>(x: &mut String, index: usize, var: &Variable<M>) {
    let t = var.var_type;
    let _ = write!(
        x,
        "    <{} name=\"{}\" valueReference=\"{}\"",
        type_element(t),
        esc(var.name),
        value_reference(index)
    );
    attributes(
        x,
        &[
            ("description", var.description),
            ("causality", causality_name(var.causality)),
            ("variability", variability_name(var.variability)),
            ("initial", effective_initial(var).map_or("", initial_name)),
        ],
    );
    if t == VarType::Real
        && let Some(unit) = var.unit
    {
        let _ = write!(x, " unit=\"{}\"", esc(unit));
    }
    if let Some(start) = var.text.as_ref().and_then(|text| text.start) {
        // FMI 3.0 writes a String's start as a child element.
        let _ = write!(
            x,
            ">\n      <Start value=\"{}\"/>\n    </String>\n",
            esc(start)
        );
        return;
    }
    if !matches!(t, VarType::Boolean | VarType::String) {
        for (key, bound) in [("min", var.min), ("max", var.max)] {
            if let Some(v) = bound.filter(|v| v.is_finite()) {
                let _ = write!(x, " {key}=\"{}\"", typed(t, v));
            }
        }
    }
    if let Some(start) = var.start {
        let _ = write!(x, " start=\"{}\"", typed(t, start));
    }
    x.push_str("/>\n");
}

/// Value references of the inputs `var` depends on directly, ascending.
fn dependencies<M>(info: &ModelInfo<M>, var: &Variable<M>) -> String {
    let mut vrs: Vec<u32> = var
        .depends_on
        .iter()
        .filter_map(|name| info.value_reference(name))
        .map(|vr| value_reference(vr as usize))
        .collect();
    vrs.sort_unstable();
    vrs.dedup();
    vrs.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
}

/// Value references of the knowns of Initialization Mode an initial unknown depends on,
/// ascending: its direct inputs (as in `<Output>`) and every parameter with `initial="exact"`
/// (a superset; the FMI 2.0 layer writes the same, see `legsim_fmi2::description`). Explicit, so that
/// a master does not read "depends on every known" and find a loop between the FMUs.
fn initial_dependencies<M>(info: &ModelInfo<M>, var: &Variable<M>) -> String {
    let mut vrs: Vec<u32> = var
        .depends_on
        .iter()
        .filter_map(|name| info.value_reference(name))
        .map(|vr| value_reference(vr as usize))
        .chain(
            info.variables
                .iter()
                .enumerate()
                .filter(|(_, v)| {
                    v.causality == Causality::Parameter
                        && effective_initial(v) == Some(Initial::Exact)
                })
                .map(|(i, _)| value_reference(i)),
        )
        .collect();
    vrs.sort_unstable();
    vrs.dedup();
    vrs.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
}

fn is_initial_unknown<M>(var: &Variable<M>) -> bool {
    match var.causality {
        Causality::Output => matches!(
            effective_initial(var),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}
