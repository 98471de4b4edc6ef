//! FMI 3.0 `modelDescription.xml` read into [`ModelDescription`]: the subset a fixed-step
//! master needs (scalar `Float64`, `Int32`, `Boolean`, `String`; Co-Simulation), so that the
//! master's setup is the same for both versions.

use anyhow::{Context as _, Result, bail};
use legsim_model::{Causality, Variability};
use serde::Deserialize;

use super::{
    CoSimulationCapabilities, Declared, DefaultExperimentInfo, DependencyKind, ModelDescription,
    ModelVariable, OutputDependencies, ScalarType,
};

#[derive(Deserialize)]
struct RawDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<DefaultExperimentInfo>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<RawVariables>,
    #[serde(rename = "ModelStructure")]
    model_structure: Option<RawStructure>,
}

#[derive(Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: Option<bool>,
    #[serde(rename = "@canGetAndSetFMUState")]
    can_get_and_set_fmu_state: Option<bool>,
    #[serde(rename = "@canSerializeFMUState")]
    can_serialize_fmu_state: Option<bool>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: Option<bool>,
    #[serde(rename = "@providesDirectionalDerivatives")]
    provides_directional_derivatives: Option<bool>,
}

#[derive(Deserialize)]
struct RawVariables {
    #[serde(rename = "$value", default)]
    variables: Vec<RawVariable>,
}

/// One variable element; the element name is its type.
#[derive(Deserialize)]
enum RawVariable {
    Float64(RawScalar),
    Int32(RawScalar),
    Boolean(RawScalar),
    String(RawScalar),
    #[serde(other)]
    Other,
}

#[derive(Deserialize)]
struct RawScalar {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@initial")]
    initial: Option<String>,
    #[serde(rename = "@min")]
    min: Option<String>,
    #[serde(rename = "@max")]
    max: Option<String>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
struct RawStructure {
    #[serde(rename = "$value", default)]
    unknowns: Vec<RawUnknownKind>,
}

#[derive(Deserialize)]
enum RawUnknownKind {
    Output(RawUnknown),
    #[serde(other)]
    Other,
}

#[derive(Deserialize)]
struct RawUnknown {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind")]
    dependencies_kind: Option<String>,
}

fn causality(text: Option<&str>) -> Result<Causality> {
    Ok(match text.unwrap_or("local") {
        "parameter" | "structuralParameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => bail!("unknown causality {other:?}"),
    })
}

fn variability(text: Option<&str>, is_float: bool) -> Result<Variability> {
    Ok(match text {
        None if is_float => Variability::Continuous,
        None => Variability::Discrete,
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(other) => bail!("unknown variability {other:?}"),
    })
}

fn dependency_kind(text: &str) -> Result<DependencyKind> {
    Ok(match text {
        "dependent" => DependencyKind::Dependent,
        "constant" => DependencyKind::Constant,
        "fixed" => DependencyKind::Fixed,
        "tunable" => DependencyKind::Tunable,
        "discrete" => DependencyKind::Discrete,
        other => bail!("unknown dependenciesKind {other:?}"),
    })
}

impl ModelDescription {
    /// Reads an FMI 3.0 `modelDescription.xml` into the common description:
    /// `guid` holds the instantiation token, variables keep their FMI 3.0 value references,
    /// `Float64` is [`ScalarType::Real`] and `Int32` [`ScalarType::Integer`].
    pub fn parse_fmi3(xml: &str) -> Result<ModelDescription> {
        let raw: RawDescription =
            quick_xml::de::from_str(xml).context("modelDescription.xml (FMI 3.0)")?;
        if !raw.fmi_version.starts_with("3.") {
            bail!("fmiVersion {:?} is not 3.x", raw.fmi_version);
        }
        let mut variables = Vec::new();
        for v in raw.model_variables.map(|m| m.variables).unwrap_or_default() {
            let (scalar_type, s) = match v {
                RawVariable::Float64(s) => (ScalarType::Real, s),
                RawVariable::Int32(s) => (ScalarType::Integer, s),
                RawVariable::Boolean(s) => (ScalarType::Boolean, s),
                RawVariable::String(s) => (ScalarType::String, s),
                RawVariable::Other => {
                    bail!("a variable of a type other than Float64, Int32, Boolean, String")
                }
            };
            let context = || format!("variable {:?}", s.name);
            if !s.dimensions.is_empty() {
                bail!("{}: array variables are not supported", context());
            }
            variables.push(ModelVariable {
                causality: causality(s.causality.as_deref()).with_context(context)?,
                variability: variability(s.variability.as_deref(), scalar_type == ScalarType::Real)
                    .with_context(context)?,
                name: s.name,
                value_reference: s.value_reference,
                scalar_type,
                start: s.start,
                unit: s.unit,
                description: s.description,
                initial: s.initial,
                min: s.min,
                max: s.max,
            });
        }
        if let Some(name) = super::duplicate_name(&variables) {
            bail!("two variables are named {name:?} (a name must be unique in ModelVariables)");
        }
        let index_of = |vr: u32| variables.iter().position(|v| v.value_reference == vr);
        let mut outputs = Vec::new();
        for unknown in raw.model_structure.map(|s| s.unknowns).unwrap_or_default() {
            let RawUnknownKind::Output(u) = unknown else {
                continue;
            };
            let output = index_of(u.value_reference).with_context(|| {
                format!(
                    "ModelStructure: Output valueReference {} is not a variable",
                    u.value_reference
                )
            })?;
            let dependencies = u
                .dependencies
                .map(|d| {
                    d.split_whitespace()
                        .map(|t| {
                            let vr: u32 = t.parse().with_context(|| format!("dependency {t:?}"))?;
                            index_of(vr)
                                .with_context(|| format!("dependency {vr} is not a variable"))
                        })
                        .collect::<Result<Vec<_>>>()
                })
                .transpose()?;
            let kinds = u
                .dependencies_kind
                .map(|k| k.split_whitespace().map(dependency_kind).collect())
                .transpose()?;
            outputs.push(OutputDependencies {
                output,
                dependencies,
                kinds,
            });
        }
        let co_simulation = raw.co_simulation.map(|c| CoSimulationCapabilities {
            model_identifier: c.model_identifier,
            needs_execution_tool: c.needs_execution_tool.unwrap_or(false),
            can_handle_variable_communication_step_size: c
                .can_handle_variable_communication_step_size
                .unwrap_or(false),
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: c
                .can_be_instantiated_only_once_per_process
                .unwrap_or(false),
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: c.can_get_and_set_fmu_state.unwrap_or(false),
            can_serialize_fmu_state: c.can_serialize_fmu_state.unwrap_or(false),
            provides_directional_derivative: c.provides_directional_derivatives.unwrap_or(false),
        });
        Ok(ModelDescription {
            fmi_version: raw.fmi_version,
            model_name: raw.model_name,
            guid: raw.instantiation_token,
            description: raw.description,
            generation_tool: raw.generation_tool,
            co_simulation,
            default_experiment: raw.default_experiment,
            variables,
            outputs,
            declared: Declared::read(xml).context("modelDescription.xml (FMI 3.0)")?,
        })
    }
}
