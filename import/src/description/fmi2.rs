//! FMI 2.0 `modelDescription.xml` read into [`ModelDescription`].

use legsim_model::{Causality, Variability};
use serde::Deserialize;

use super::{
    CoSimulationCapabilities, Declared, DefaultExperimentInfo, DependencyKind, ModelDescription,
    ModelVariable, OutputDependencies, ScalarType,
};
use crate::error::ImportError;

#[derive(Deserialize)]
struct RawDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<DefaultExperimentInfo>,
    #[serde(rename = "ModelVariables")]
    model_variables: RawModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: Option<RawModelStructure>,
}

#[derive(Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: Option<bool>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: Option<bool>,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: Option<bool>,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: Option<u32>,
    #[serde(rename = "@canRunAsynchronuously")]
    can_run_asynchronuously: Option<bool>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: Option<bool>,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: Option<bool>,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: Option<bool>,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: Option<bool>,
}

#[derive(Deserialize)]
struct RawModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<RawScalarVariable>,
}

#[derive(Deserialize, Default)]
struct RawTyped {
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@min")]
    min: Option<String>,
    #[serde(rename = "@max")]
    max: Option<String>,
}

#[derive(Deserialize)]
struct RawScalarVariable {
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
    #[serde(rename = "@initial")]
    initial: Option<String>,
    #[serde(rename = "Real")]
    real: Option<RawTyped>,
    #[serde(rename = "Integer")]
    integer: Option<RawTyped>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawTyped>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<RawTyped>,
    #[serde(rename = "String")]
    string: Option<RawTyped>,
}

#[derive(Deserialize)]
struct RawModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Option<RawUnknowns>,
}

#[derive(Deserialize)]
struct RawUnknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<RawUnknown>,
}

#[derive(Deserialize)]
struct RawUnknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind")]
    dependencies_kind: Option<String>,
}

fn invalid(message: String) -> ImportError {
    ImportError::Description(message)
}

fn parse_causality(text: Option<&str>, name: &str) -> Result<Causality, ImportError> {
    Ok(match text.unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => {
            return Err(invalid(format!(
                "variable {name}: unknown causality {other:?}"
            )));
        }
    })
}

fn parse_variability(text: Option<&str>, name: &str) -> Result<Variability, ImportError> {
    Ok(match text.unwrap_or("continuous") {
        "constant" => Variability::Constant,
        "fixed" => Variability::Fixed,
        "tunable" => Variability::Tunable,
        "discrete" => Variability::Discrete,
        "continuous" => Variability::Continuous,
        other => {
            return Err(invalid(format!(
                "variable {name}: unknown variability {other:?}"
            )));
        }
    })
}

fn typed_part(
    raw: RawScalarVariable,
) -> Result<(ScalarType, RawTyped, RawScalarVariable), ImportError> {
    let mut raw = raw;
    let (ty, typed) = if let Some(t) = raw.real.take() {
        (ScalarType::Real, t)
    } else if let Some(t) = raw.integer.take() {
        (ScalarType::Integer, t)
    } else if let Some(t) = raw.boolean.take() {
        (ScalarType::Boolean, t)
    } else if let Some(t) = raw.enumeration.take() {
        (ScalarType::Enumeration, t)
    } else if let Some(t) = raw.string.take() {
        (ScalarType::String, t)
    } else {
        return Err(invalid(format!(
            "variable {} has no type element",
            raw.name
        )));
    };
    Ok((ty, typed, raw))
}

fn convert_variable(raw: RawScalarVariable) -> Result<ModelVariable, ImportError> {
    let (scalar_type, typed, raw) = typed_part(raw)?;
    Ok(ModelVariable {
        causality: parse_causality(raw.causality.as_deref(), &raw.name)?,
        variability: parse_variability(raw.variability.as_deref(), &raw.name)?,
        name: raw.name,
        value_reference: raw.value_reference,
        scalar_type,
        start: typed.start,
        unit: typed.unit,
        description: raw.description,
        initial: raw.initial,
        min: typed.min,
        max: typed.max,
        dimensions: Vec::new(),
        structural: false,
        clocks: Vec::new(),
    })
}

fn parse_indices(text: &str, count: usize) -> Result<Vec<usize>, ImportError> {
    text.split_whitespace()
        .map(|t| {
            let i: usize = t
                .parse()
                .map_err(|_| invalid(format!("bad variable index {t:?} in ModelStructure")))?;
            if i == 0 || i > count {
                return Err(invalid(format!(
                    "ModelStructure index {i} out of range 1..={count}"
                )));
            }
            Ok(i - 1)
        })
        .collect()
}

fn parse_kind(text: &str) -> Result<DependencyKind, ImportError> {
    Ok(match text {
        "dependent" => DependencyKind::Dependent,
        "constant" => DependencyKind::Constant,
        "fixed" => DependencyKind::Fixed,
        "tunable" => DependencyKind::Tunable,
        "discrete" => DependencyKind::Discrete,
        other => return Err(invalid(format!("unknown dependenciesKind {other:?}"))),
    })
}

fn convert_output(raw: RawUnknown, count: usize) -> Result<OutputDependencies, ImportError> {
    let output = parse_indices(&raw.index.to_string(), count)?[0];
    let dependencies = raw
        .dependencies
        .as_deref()
        .map(|d| parse_indices(d, count))
        .transpose()?;
    let kinds = raw
        .dependencies_kind
        .as_deref()
        .map(|k| {
            k.split_whitespace()
                .map(parse_kind)
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    Ok(OutputDependencies {
        output,
        dependencies,
        kinds,
    })
}

fn convert_co_simulation(raw: RawCoSimulation) -> CoSimulationCapabilities {
    CoSimulationCapabilities {
        model_identifier: raw.model_identifier,
        needs_execution_tool: raw.needs_execution_tool.unwrap_or(false),
        can_handle_variable_communication_step_size: raw
            .can_handle_variable_communication_step_size
            .unwrap_or(false),
        can_interpolate_inputs: raw.can_interpolate_inputs.unwrap_or(false),
        max_output_derivative_order: raw.max_output_derivative_order.unwrap_or(0),
        can_run_asynchronuously: raw.can_run_asynchronuously.unwrap_or(false),
        can_be_instantiated_only_once_per_process: raw
            .can_be_instantiated_only_once_per_process
            .unwrap_or(false),
        can_not_use_memory_management_functions: raw
            .can_not_use_memory_management_functions
            .unwrap_or(false),
        can_get_and_set_fmu_state: raw.can_get_and_set_fmu_state.unwrap_or(false),
        can_serialize_fmu_state: raw.can_serialize_fmu_state.unwrap_or(false),
        provides_directional_derivative: raw.provides_directional_derivative.unwrap_or(false),
    }
}

impl ModelDescription {
    /// Parses the text of an FMI 2.0 `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<ModelDescription, ImportError> {
        let raw: RawDescription =
            quick_xml::de::from_str(xml).map_err(|e| invalid(format!("not readable: {e}")))?;
        let variables = raw
            .model_variables
            .variables
            .into_iter()
            .map(convert_variable)
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(name) = super::duplicate_name(&variables) {
            return Err(invalid(format!(
                "two variables are named {name:?} (a name must be unique in ModelVariables)"
            )));
        }
        let count = variables.len();
        let outputs = raw
            .model_structure
            .and_then(|s| s.outputs)
            .map(|o| o.unknowns)
            .unwrap_or_default()
            .into_iter()
            .map(|u| convert_output(u, count))
            .collect::<Result<Vec<_>, _>>()?;
        let declared = Declared::read(xml).map_err(|e| invalid(format!("not readable: {e}")))?;
        Ok(ModelDescription {
            fmi_version: raw.fmi_version,
            model_name: raw.model_name,
            guid: raw.guid,
            description: raw.description,
            generation_tool: raw.generation_tool,
            co_simulation: raw.co_simulation.map(convert_co_simulation),
            default_experiment: raw.default_experiment,
            variables,
            outputs,
            declared,
        })
    }
}
