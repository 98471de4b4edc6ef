//! The one description of an FMU, of either FMI version: the parts of `modelDescription.xml`
//! a co-simulation master uses. FMI 2.0 text is read by [`ModelDescription::parse`], FMI 3.0
//! text by [`ModelDescription::parse_fmi3`], and [`ModelDescription::read`] picks by the
//! `fmiVersion` attribute. FMI 3.0 is read into the same shape: `guid` holds the
//! instantiation token, `Float64` is [`ScalarType::Real`] and `Int32` is
//! [`ScalarType::Integer`], its other types keep their names (`Float32`, `Int8` to `UInt64`,
//! `Binary`, `Clock`), value references are kept as declared; an array variable carries its
//! [`Dimension`]s ([`ModelDescription::shape`] gives its sizes), a clocked one its clocks.
//!
//! Beyond what a master uses, a description also carries what the file declares for reports
//! such as `legsim info` ([`Declared`]: metadata, the interface elements' attributes as
//! written, units, log categories), and each variable its `initial`, `min` and `max`.

use anyhow::Context as _;
use legsim_model::{Causality, Variability};
use serde::Deserialize;

use crate::error::ImportError;

mod declared;
mod fmi2;
mod fmi3;

/// The type of a variable, in FMI 2.0's names where FMI 2.0 has the type (FMI 3.0's
/// `Float64` is [`ScalarType::Real`], its `Int32` [`ScalarType::Integer`]), FMI 3.0's for the
/// types only FMI 3.0 has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    /// `Real` (FMI 3.0: `Float64`): `f64`.
    Real,
    /// `Integer` (FMI 3.0: `Int32`): `i32`.
    Integer,
    /// `Boolean`: 0/1 as `i32` at the [`crate::Component`] calls.
    Boolean,
    /// `Enumeration`: FMI 2.0 sets and reads it as an Integer (`i32`), FMI 3.0 as an `Int64`.
    Enumeration,
    /// `String`.
    String,
    /// FMI 3.0 `Float32`: `f32`.
    Float32,
    /// FMI 3.0 `Int8`.
    Int8,
    /// FMI 3.0 `UInt8`.
    UInt8,
    /// FMI 3.0 `Int16`.
    Int16,
    /// FMI 3.0 `UInt16`.
    UInt16,
    /// FMI 3.0 `UInt32`.
    UInt32,
    /// FMI 3.0 `Int64`.
    Int64,
    /// FMI 3.0 `UInt64`.
    UInt64,
    /// FMI 3.0 `Binary`: a byte string (its start values are written in hex).
    Binary,
    /// FMI 3.0 `Clock`: read so that a report can show it; no master here runs clocks.
    Clock,
}

impl ScalarType {
    /// The type's element name in the FMI version `fmi_version` (`Real` or `Float64`, ...).
    pub fn element_name(self, fmi_version: &str) -> &'static str {
        let fmi3 = fmi_version.starts_with("3.");
        match self {
            ScalarType::Real if fmi3 => "Float64",
            ScalarType::Real => "Real",
            ScalarType::Integer if fmi3 => "Int32",
            ScalarType::Integer => "Integer",
            ScalarType::Boolean => "Boolean",
            ScalarType::Enumeration => "Enumeration",
            ScalarType::String => "String",
            ScalarType::Float32 => "Float32",
            ScalarType::Int8 => "Int8",
            ScalarType::UInt8 => "UInt8",
            ScalarType::Int16 => "Int16",
            ScalarType::UInt16 => "UInt16",
            ScalarType::UInt32 => "UInt32",
            ScalarType::Int64 => "Int64",
            ScalarType::UInt64 => "UInt64",
            ScalarType::Binary => "Binary",
            ScalarType::Clock => "Clock",
        }
    }
}

/// One `<Dimension>` of an FMI 3.0 array variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// `start`: a fixed size.
    Fixed(u64),
    /// `valueReference`: the size is the value of that (structural parameter) variable.
    Parameter(u32),
}

/// The first name two of `variables` share, if any: a name must be unique in ModelVariables
/// (FMI 2.0, 2.2.7; FMI 3.0, 2.4.7), and a master addresses variables by it.
pub fn duplicate_name(variables: &[ModelVariable]) -> Option<&str> {
    let mut seen = std::collections::HashSet::with_capacity(variables.len());
    variables
        .iter()
        .map(|v| v.name.as_str())
        .find(|name| !seen.insert(*name))
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelVariable {
    /// The variable's unique name.
    pub name: String,
    /// The handle the calls use.
    pub value_reference: u32,
    /// Its type.
    pub scalar_type: ScalarType,
    /// Parameter, input, output, local, ...
    pub causality: Causality,
    /// When its value may change.
    pub variability: Variability,
    /// The `start` attribute as written (type-specific parsing is the caller's business).
    pub start: Option<String>,
    /// The `unit` attribute (`N.m`, `rad`, ...), if declared.
    pub unit: Option<String>,
    /// The `description` attribute, if declared.
    pub description: Option<String>,
    /// The `initial` attribute as written, if declared.
    pub initial: Option<String>,
    /// The `min` attribute as written, if declared.
    pub min: Option<String>,
    /// The `max` attribute as written, if declared.
    pub max: Option<String>,
    /// FMI 3.0: the `<Dimension>`s of an array variable, outermost first (empty: a scalar).
    pub dimensions: Vec<Dimension>,
    /// FMI 3.0: declared `causality="structuralParameter"` (read as [`Causality::Parameter`]).
    pub structural: bool,
    /// FMI 3.0: the value references of its `clocks` attribute (empty: not clocked).
    pub clocks: Vec<u32>,
}

impl ModelVariable {
    /// The causality as the attribute spells it (`input`, `parameter`, ...).
    pub fn causality_name(&self) -> &'static str {
        legsim_model::validate::causality_name(self.causality)
    }

    /// The variability as the attribute spells it (`continuous`, `fixed`, ...).
    pub fn variability_name(&self) -> &'static str {
        legsim_model::validate::variability_name(self.variability)
    }
}

/// How an output depends on a known (`dependenciesKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DependencyKind {
    /// No particular structure (the general case).
    Dependent,
    /// A constant factor.
    Constant,
    /// A factor fixed after initialization.
    Fixed,
    /// A factor that changes only when a tunable parameter does.
    Tunable,
    /// A factor that changes only at events.
    Discrete,
}

/// `<ModelStructure><Outputs><Unknown>`: which variables an output depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDependencies {
    /// Index into [`ModelDescription::variables`] (0-based; the XML's are 1-based).
    pub output: usize,
    /// `None`: the attribute is absent, so the output may depend on every known (the
    /// standard's conservative default). `Some(empty)`: depends on no input directly.
    pub dependencies: Option<Vec<usize>>,
    /// The kind of each dependency, if declared (same order as `dependencies`).
    pub kinds: Option<Vec<DependencyKind>>,
}

/// The `<DefaultExperiment>` element: what the FMU proposes, each attribute optional. FMI 2.0
/// and 3.0 name the attributes alike, so both readers deserialize it directly.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct DefaultExperimentInfo {
    /// `startTime` (s).
    #[serde(rename = "@startTime")]
    pub start_time: Option<f64>,
    /// `stopTime` (s).
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<f64>,
    /// `tolerance` (relative).
    #[serde(rename = "@tolerance")]
    pub tolerance: Option<f64>,
    /// `stepSize` (s).
    #[serde(rename = "@stepSize")]
    pub step_size: Option<f64>,
}

/// The `<CoSimulation>` element.
#[derive(Debug, Clone, PartialEq)]
/// (The attributes keep the standard's names, FMI 2.0's misspelling
/// `canRunAsynchronuously` included; FMI 3.0 attributes FMI 2.0 lacks are not read.)
pub struct CoSimulationCapabilities {
    /// `modelIdentifier`: the binary's file name without extension.
    pub model_identifier: String,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs` (FMI 2.0).
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder` (FMI 2.0).
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (FMI 2.0).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions` (FMI 2.0; true for FMI 3.0, which has none).
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative` (FMI 3.0: `providesDirectionalDerivatives`).
    pub provides_directional_derivative: bool,
}

/// A `<Unit>` of `<UnitDefinitions>` (FMI 2.0 section 2.2.2, FMI 3.0 section 2.4.3).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitDefinition {
    /// `name`, the unit a variable's `unit` attribute names.
    pub name: String,
    /// Its `<BaseUnit>`, if it has a readable one (`None`: nothing is known of it).
    pub base: Option<BaseUnit>,
}

/// A `<BaseUnit>`: a value `v` in the unit is `factor * v + offset` in the SI base units to the
/// exponents (`kg`, `m`, `s`, `A`, `K`, `mol`, `cd`, `rad`, in [`BaseUnit::NAMES`]'s order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    /// The exponents of [`BaseUnit::NAMES`] (0 where the attribute is absent).
    pub exponents: [i32; 8],
    /// Default 1.
    pub factor: f64,
    /// Default 0.
    pub offset: f64,
}

impl BaseUnit {
    /// The base units' attribute names, in the order of [`BaseUnit::exponents`].
    pub const NAMES: [&'static str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

    /// The quantity as `kg.m2.s-2` (`1` for a dimensionless one).
    pub fn quantity(&self) -> String {
        let parts: Vec<String> = Self::NAMES
            .iter()
            .zip(self.exponents)
            .filter(|(_, e)| *e != 0)
            .map(|(n, e)| {
                if e == 1 {
                    n.to_string()
                } else {
                    format!("{n}{e}")
                }
            })
            .collect();
        if parts.is_empty() {
            "1".to_owned()
        } else {
            parts.join(".")
        }
    }
}

/// What a `modelDescription.xml` declares beyond what a master uses, as written (for reports:
/// `legsim info`). The attribute values are the file's text, unparsed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Declared {
    /// `version` (of the model), if any.
    pub version: Option<String>,
    /// `author`, if any.
    pub author: Option<String>,
    /// `copyright`, if any.
    pub copyright: Option<String>,
    /// `license`, if any.
    pub license: Option<String>,
    /// `generationDateAndTime`, if any.
    pub generation_date_and_time: Option<String>,
    /// `variableNamingConvention`, if any.
    pub variable_naming_convention: Option<String>,
    /// FMI 2.0's `numberOfEventIndicators` attribute, or FMI 3.0's count of `EventIndicator`
    /// elements when there is at least one.
    pub number_of_event_indicators: Option<String>,
    /// The `<CoSimulation>` element's attributes (`modelIdentifier` and the capability flags)
    /// in document order, if the element is there.
    pub co_simulation: Option<Vec<(String, String)>>,
    /// The `<ModelExchange>` element's attributes in document order, if the element is there.
    pub model_exchange: Option<Vec<(String, String)>>,
    /// The `<DefaultExperiment>` element's attributes in document order (empty without one).
    pub default_experiment: Vec<(String, String)>,
    /// The names of the `<UnitDefinitions>` units.
    pub units: Vec<String>,
    /// The `<UnitDefinitions>` units with their `<BaseUnit>`s: what a master converts
    /// connected values between units with.
    pub unit_definitions: Vec<UnitDefinition>,
    /// The names of the `<LogCategories>` categories.
    pub log_categories: Vec<String>,
    /// The number of continuous states: FMI 2.0's `<Derivatives>` unknowns, FMI 3.0's
    /// `<ContinuousStateDerivative>` elements.
    pub continuous_states: usize,
}

/// A `modelDescription.xml` of either version, as a master needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion` as written (`2.0`, `3.0`).
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// FMI 2.0's `guid`, or FMI 3.0's `instantiationToken`: what instantiation must pass.
    pub guid: String,
    /// `description`, if any.
    pub description: Option<String>,
    /// `generationTool`, if any.
    pub generation_tool: Option<String>,
    /// The Co-Simulation interface; `None` for a Model Exchange-only FMU.
    pub co_simulation: Option<CoSimulationCapabilities>,
    /// The proposed experiment, if any.
    pub default_experiment: Option<DefaultExperimentInfo>,
    /// Every scalar variable, in declaration order.
    pub variables: Vec<ModelVariable>,
    /// The outputs' declared dependencies (`ModelStructure`).
    pub outputs: Vec<OutputDependencies>,
    /// What the file declares beyond that, as written (metadata, interfaces, units, ...).
    pub declared: Declared,
}

/// Only the `fmiVersion` attribute: enough to choose the reader.
#[derive(Deserialize)]
struct Version {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
}

/// The root's `fmiVersion` attribute as written, if the text has a readable one.
pub fn declared_version(xml: &str) -> Option<String> {
    quick_xml::de::from_str::<Version>(xml)
        .ok()
        .map(|v| v.fmi_version)
}

/// The major FMI version the text declares: 3 for a readable `fmiVersion` 3.x, otherwise 2
/// (so anything else goes the FMI 2.0 way and gets its messages).
pub fn declared_major_version(xml: &str) -> u32 {
    let is_fmi3 = declared_version(xml).is_some_and(|v| v.starts_with("3."));
    if is_fmi3 { 3 } else { 2 }
}

impl ModelDescription {
    /// Reads a `modelDescription.xml` of either version (see [`declared_major_version`]).
    pub fn read(xml: &str) -> Result<ModelDescription, ImportError> {
        Ok(match declared_major_version(xml) {
            3 => ModelDescription::read_fmi3(xml)?,
            _ => ModelDescription::parse(xml).context("modelDescription.xml (FMI 2.0)")?,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ModelVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Index of the variable called `name` in [`ModelDescription::variables`].
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The sizes of `variable`'s dimensions, outermost first (empty for a scalar): a
    /// `<Dimension start>`, or the `start` value of the structural parameter a
    /// `<Dimension valueReference>` names (a master that changes no structural parameter
    /// sees these sizes). The error names the variable and the dimension without a size.
    pub fn shape(&self, variable: &ModelVariable) -> Result<Vec<usize>, ImportError> {
        let size = |d: &Dimension| -> Result<usize, String> {
            let n = match *d {
                Dimension::Fixed(n) => n,
                Dimension::Parameter(vr) => {
                    let p = self.variables.iter().find(|v| v.value_reference == vr);
                    let p = p.ok_or(format!("valueReference {vr} is no variable"))?;
                    let start = p.start.as_deref().unwrap_or_default().trim();
                    start.parse::<u64>().map_err(|_| {
                        format!("its size {} has no whole start value ({start:?})", p.name)
                    })?
                }
            };
            usize::try_from(n).map_err(|_| format!("size {n} is too large"))
        };
        variable
            .dimensions
            .iter()
            .enumerate()
            .map(|(i, d)| {
                size(d).map_err(|why| {
                    ImportError::Description(format!(
                        "variable {:?}, Dimension {}: {why}",
                        variable.name,
                        i + 1
                    ))
                })
            })
            .collect()
    }

    /// The variables a master that runs no clocks cannot take: FMI 3.0 `Clock` variables and
    /// variables with a `clocks` attribute (clocked), by name in declaration order.
    pub fn clocked_variables(&self) -> Vec<&str> {
        self.variables
            .iter()
            .filter(|v| v.scalar_type == ScalarType::Clock || !v.clocks.is_empty())
            .map(|v| v.name.as_str())
            .collect()
    }

    /// The modelIdentifier of the Co-Simulation interface; an error for ME-only FMUs.
    pub fn co_simulation_identifier(&self) -> Result<&str, ImportError> {
        self.co_simulation
            .as_ref()
            .map(|c| c.model_identifier.as_str())
            .ok_or_else(|| {
                ImportError::Description(format!(
                    "{} has no CoSimulation interface",
                    self.model_name
                ))
            })
    }

    /// The inputs that output `output` (variable index) depends on *directly*. Without a
    /// ModelStructure entry or `dependencies` attribute this is every input (conservative).
    pub fn direct_input_dependencies(&self, output: usize) -> Vec<usize> {
        let all_inputs = || {
            self.variables
                .iter()
                .enumerate()
                .filter(|(_, v)| v.causality == Causality::Input)
                .map(|(i, _)| i)
                .collect::<Vec<_>>()
        };
        match self.outputs.iter().find(|o| o.output == output) {
            Some(OutputDependencies {
                dependencies: Some(deps),
                ..
            }) => deps
                .iter()
                .copied()
                .filter(|&i| self.variables[i].causality == Causality::Input)
                .collect(),
            _ => all_inputs(),
        }
    }
}
