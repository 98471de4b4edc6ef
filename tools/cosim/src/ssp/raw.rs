//! The XML shapes of SSD and SSV files as serde reads them (local names; namespace prefixes
//! are not checked).

use super::*;

#[derive(Deserialize)]
pub(super) struct RawSsd {
    #[serde(rename = "@version")]
    pub(super) version: String,
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "System")]
    pub(super) system: RawSystem,
    #[serde(rename = "DefaultExperiment")]
    pub(super) default_experiment: Option<RawDefaultExperiment>,
}

#[derive(Deserialize)]
pub(super) struct RawSystem {
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "Connectors")]
    pub(super) connectors: Option<RawConnectors>,
    #[serde(rename = "ParameterBindings")]
    pub(super) bindings: Option<RawBindings>,
    #[serde(rename = "Elements")]
    pub(super) elements: Option<RawElements>,
    #[serde(rename = "Connections")]
    pub(super) connections: Option<RawConnections>,
}

#[derive(Deserialize)]
pub(super) struct RawElements {
    #[serde(rename = "Component", default)]
    pub(super) components: Vec<RawComponent>,
    #[serde(rename = "System", default)]
    pub(super) systems: Vec<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
pub(super) struct RawComponent {
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "@source")]
    pub(super) source: String,
    #[serde(rename = "@type")]
    pub(super) mime: Option<String>,
    #[serde(rename = "@implementation")]
    pub(super) implementation: Option<String>,
    #[serde(rename = "Connectors")]
    pub(super) connectors: Option<RawConnectors>,
    #[serde(rename = "ParameterBindings")]
    pub(super) bindings: Option<RawBindings>,
}

#[derive(Deserialize)]
pub(super) struct RawConnectors {
    #[serde(rename = "Connector", default)]
    pub(super) connectors: Vec<RawConnector>,
}

#[derive(Deserialize)]
pub(super) struct RawConnector {
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "@kind")]
    pub(super) kind: String,
}

#[derive(Deserialize)]
pub(super) struct RawConnections {
    #[serde(rename = "Connection", default)]
    pub(super) connections: Vec<RawConnection>,
}

#[derive(Deserialize)]
pub(super) struct RawConnection {
    #[serde(rename = "@startElement")]
    pub(super) start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    pub(super) start_connector: String,
    #[serde(rename = "@endElement")]
    pub(super) end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    pub(super) end_connector: String,
    #[serde(rename = "LinearTransformation")]
    pub(super) linear: Option<RawLinear>,
    #[serde(rename = "BooleanMappingTransformation")]
    pub(super) boolean_mapping: Option<serde::de::IgnoredAny>,
    #[serde(rename = "IntegerMappingTransformation")]
    pub(super) integer_mapping: Option<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
pub(super) struct RawLinear {
    #[serde(rename = "@factor")]
    pub(super) factor: Option<String>,
    #[serde(rename = "@offset")]
    pub(super) offset: Option<String>,
}

#[derive(Deserialize)]
pub(super) struct RawBindings {
    #[serde(rename = "ParameterBinding", default)]
    pub(super) bindings: Vec<RawBinding>,
}

#[derive(Deserialize)]
pub(super) struct RawBinding {
    #[serde(rename = "@source")]
    pub(super) source: Option<String>,
    #[serde(rename = "@sourceBase")]
    pub(super) source_base: Option<String>,
    #[serde(rename = "@prefix")]
    pub(super) prefix: Option<String>,
    #[serde(rename = "@type")]
    pub(super) mime: Option<String>,
    #[serde(rename = "ParameterValues")]
    pub(super) values: Option<RawParameterValues>,
    #[serde(rename = "ParameterMapping")]
    pub(super) mapping: Option<RawMappingRef>,
}

#[derive(Deserialize)]
pub(super) struct RawParameterValues {
    #[serde(rename = "ParameterSet")]
    pub(super) set: RawParameterSet,
}

#[derive(Deserialize)]
pub(super) struct RawMappingRef {
    #[serde(rename = "@source")]
    pub(super) source: Option<String>,
    #[serde(rename = "ParameterMapping")]
    pub(super) inline: Option<RawMapping>,
}

#[derive(Deserialize)]
pub(super) struct RawMapping {
    #[serde(rename = "MappingEntry", default)]
    pub(super) entries: Vec<RawMappingEntry>,
}

#[derive(Deserialize)]
pub(super) struct RawMappingEntry {
    #[serde(rename = "@source")]
    pub(super) source: String,
    #[serde(rename = "@target")]
    pub(super) target: String,
}

#[derive(Deserialize)]
pub(super) struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    pub(super) start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    pub(super) stop_time: Option<f64>,
    #[serde(rename = "Annotations")]
    pub(super) annotations: Option<RawAnnotations>,
}

#[derive(Deserialize)]
pub(super) struct RawAnnotations {
    #[serde(rename = "Annotation", default)]
    pub(super) annotations: Vec<RawAnnotation>,
}

#[derive(Deserialize)]
pub(super) struct RawAnnotation {
    #[serde(rename = "@type")]
    pub(super) kind: String,
    #[serde(rename = "Algorithm")]
    pub(super) algorithm: Option<RawAlgorithm>,
}

#[derive(Deserialize)]
pub(super) struct RawAlgorithm {
    #[serde(rename = "FixedStepAlgorithm")]
    pub(super) fixed_step: Option<RawFixedStep>,
}

#[derive(Deserialize)]
pub(super) struct RawFixedStep {
    #[serde(rename = "@baseStepSize")]
    pub(super) base_step_size: f64,
}

#[derive(Deserialize)]
pub(super) struct RawParameterSet {
    #[serde(rename = "@version")]
    pub(super) version: Option<String>,
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "Parameters")]
    pub(super) parameters: Option<RawParameters>,
}

#[derive(Deserialize)]
pub(super) struct RawParameters {
    #[serde(rename = "Parameter", default)]
    pub(super) parameters: Vec<RawParameter>,
}

#[derive(Deserialize)]
pub(super) struct RawValue {
    #[serde(rename = "@value")]
    pub(super) value: String,
}

#[derive(Deserialize)]
pub(super) struct RawParameter {
    #[serde(rename = "@name")]
    pub(super) name: String,
    #[serde(rename = "Real")]
    pub(super) real: Option<RawValue>,
    #[serde(rename = "Integer")]
    pub(super) integer: Option<RawValue>,
    #[serde(rename = "Boolean")]
    pub(super) boolean: Option<RawValue>,
    #[serde(rename = "String")]
    pub(super) string: Option<RawValue>,
    #[serde(rename = "Enumeration")]
    pub(super) enumeration: Option<RawValue>,
}

// ---- conversion ----
