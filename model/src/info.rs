//! The static declaration of a model: identity, capabilities, documentation and variables.

use crate::variable::Variable;

/// `<DefaultExperiment>` of the modelDescription.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    /// `startTime` in s.
    pub start_time: f64,
    /// `stopTime` in s.
    pub stop_time: f64,
    /// `tolerance`, if the model suggests one.
    pub tolerance: Option<f64>,
    /// `stepSize` in s: the communication step the model is meant for.
    pub step_size: f64,
}

/// Everything the layer needs to know about a model; built once per model type.
pub struct ModelInfo<M> {
    /// `modelIdentifier`: the binary's name and the archive's stem.
    pub model_identifier: &'static str,
    /// `modelName`.
    pub model_name: &'static str,
    /// One paragraph: what the model is.
    pub description: &'static str,
    /// `author`.
    pub author: &'static str,
    /// The interface version (not the crate's): the newest entry of the model's release
    /// registry, [`crate::current_version`].
    pub version: &'static str,
    /// `copyright`.
    pub copyright: &'static str,
    /// `license`.
    pub license: &'static str,
    /// Model-specific log categories `(name, description)`, in addition to the layer's own
    /// (`logEvents`, `logStatusWarning`, `logStatusDiscard`, `logStatusError`, `logStatusFatal`).
    pub log_categories: &'static [(&'static str, &'static str)],
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
    /// Whether the step size may change from step to step (else the layer refuses a change).
    pub can_handle_variable_communication_step_size: bool,
    /// Whether [`crate::Model::partial_derivative`] answers.
    pub provides_directional_derivative: bool,
    /// HTML fragment for `documentation/index.html`: the equations, conventions, sources.
    pub documentation_html: &'static str,
    /// Value reference = index into this vector.
    pub variables: Vec<Variable<M>>,
}

impl<M> ModelInfo<M> {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        self.variables.get(vr as usize)
    }

    /// The value reference of the variable named `name`.
    pub fn value_reference(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }
}
