//! FMI 3.0 `modelDescription.xml` read into [`ModelDescription`], so that the master's setup
//! is the same for both versions: every variable type of the standard (`Float32`, `Float64`,
//! `Int8` to `UInt64`, `Boolean`, `String`, `Binary`, `Enumeration`, `Clock`), arrays (their
//! `<Dimension>`s, fixed or a structural parameter's value), the `clocks` attribute, the
//! `<Start value>` children of String and Binary variables, and the Co-Simulation interface.
//! Reading a Clock or a clocked variable is not running it: the master refuses such an FMU by
//! name ([`ModelDescription::clocked_variables`]).

use anyhow::{Context as _, Result, bail};
use legsim_model::{Causality, Variability};
use serde::Deserialize;

use crate::error::ImportError;

use super::{
    CoSimulationCapabilities, Declared, DefaultExperimentInfo, DependencyKind, Dimension,
    ModelDescription, ModelVariable, OutputDependencies, ScalarType,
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
    Float32(RawScalar),
    Float64(RawScalar),
    Int8(RawScalar),
    UInt8(RawScalar),
    Int16(RawScalar),
    UInt16(RawScalar),
    Int32(RawScalar),
    UInt32(RawScalar),
    Int64(RawScalar),
    UInt64(RawScalar),
    Boolean(RawScalar),
    String(RawScalar),
    Binary(RawScalar),
    Enumeration(RawScalar),
    Clock(RawScalar),
    #[serde(other)]
    Other,
}

impl RawVariable {
    /// The type and the attributes; `None` for an element that is no variable type.
    fn typed(self) -> Option<(ScalarType, RawScalar)> {
        Some(match self {
            RawVariable::Float32(s) => (ScalarType::Float32, s),
            RawVariable::Float64(s) => (ScalarType::Real, s),
            RawVariable::Int8(s) => (ScalarType::Int8, s),
            RawVariable::UInt8(s) => (ScalarType::UInt8, s),
            RawVariable::Int16(s) => (ScalarType::Int16, s),
            RawVariable::UInt16(s) => (ScalarType::UInt16, s),
            RawVariable::Int32(s) => (ScalarType::Integer, s),
            RawVariable::UInt32(s) => (ScalarType::UInt32, s),
            RawVariable::Int64(s) => (ScalarType::Int64, s),
            RawVariable::UInt64(s) => (ScalarType::UInt64, s),
            RawVariable::Boolean(s) => (ScalarType::Boolean, s),
            RawVariable::String(s) => (ScalarType::String, s),
            RawVariable::Binary(s) => (ScalarType::Binary, s),
            RawVariable::Enumeration(s) => (ScalarType::Enumeration, s),
            RawVariable::Clock(s) => (ScalarType::Clock, s),
            RawVariable::Other => return None,
        })
    }
}

/// A `<Dimension>`: exactly one of `start` and `valueReference`.
#[derive(Deserialize)]
struct RawDimension {
    #[serde(rename = "@start")]
    start: Option<u64>,
    #[serde(rename = "@valueReference")]
    value_reference: Option<u32>,
}

/// A `<Start value>` child (String and Binary variables; one per element of an array).
#[derive(Deserialize)]
struct RawStart {
    #[serde(rename = "@value")]
    value: String,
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
    #[serde(rename = "@clocks")]
    clocks: Option<String>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<RawDimension>,
    #[serde(rename = "Start", default)]
    starts: Vec<RawStart>,
}

fn dimension(d: &RawDimension) -> Result<Dimension> {
    Ok(match (d.start, d.value_reference) {
        (Some(n), None) => Dimension::Fixed(n),
        (None, Some(vr)) => Dimension::Parameter(vr),
        _ => bail!("a Dimension needs exactly one of start and valueReference"),
    })
}

/// The `clocks` attribute's value references.
fn clock_references(text: Option<&str>) -> Result<Vec<u32>> {
    text.unwrap_or_default()
        .split_whitespace()
        .map(|t| {
            t.parse()
                .with_context(|| format!("clocks: {t:?} is no value reference"))
        })
        .collect()
}

/// The start as written: the attribute, or the `<Start value>` children joined by spaces
/// (a String or Binary array's elements; a scalar's one value as it is).
fn start_text(s: &RawScalar) -> Option<String> {
    if s.start.is_some() || s.starts.is_empty() {
        return s.start.clone();
    }
    let values: Vec<&str> = s.starts.iter().map(|v| v.value.as_str()).collect();
    Some(values.join(" "))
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
    /// `Float64` is [`ScalarType::Real`] and `Int32` [`ScalarType::Integer`], the other types
    /// keep their FMI 3.0 names.
    pub fn parse_fmi3(xml: &str) -> Result<ModelDescription, ImportError> {
        Ok(ModelDescription::read_fmi3(xml)?)
    }

    /// [`ModelDescription::parse_fmi3`] with its context chain, for the readers in this crate.
    pub(crate) fn read_fmi3(xml: &str) -> Result<ModelDescription> {
        let raw: RawDescription =
            quick_xml::de::from_str(xml).context("modelDescription.xml (FMI 3.0)")?;
        if !raw.fmi_version.starts_with("3.") {
            bail!("fmiVersion {:?} is not 3.x", raw.fmi_version);
        }
        let mut variables = Vec::new();
        for v in raw.model_variables.map(|m| m.variables).unwrap_or_default() {
            let Some((scalar_type, s)) = v.typed() else {
                bail!("ModelVariables: an element that is no FMI 3.0 variable type");
            };
            let context = || format!("variable {:?}", s.name);
            let dimensions = s.dimensions.iter().map(dimension).collect::<Result<_>>();
            let is_float = matches!(scalar_type, ScalarType::Real | ScalarType::Float32);
            variables.push(ModelVariable {
                causality: causality(s.causality.as_deref()).with_context(context)?,
                variability: variability(s.variability.as_deref(), is_float)
                    .with_context(context)?,
                dimensions: dimensions.with_context(context)?,
                structural: s.causality.as_deref() == Some("structuralParameter"),
                clocks: clock_references(s.clocks.as_deref()).with_context(context)?,
                start: start_text(&s),
                name: s.name,
                value_reference: s.value_reference,
                scalar_type,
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
