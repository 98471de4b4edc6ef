//! What a model author implements.

use serde::{Serialize, de::DeserializeOwned};

use crate::info::ModelInfo;
use crate::logger::Logger;
use crate::status::Status;

/// A model behind an FMU.
///
/// `Clone` is the FMU state (`fmi2GetFMUstate`); serde gives `fmi2SerializeFMUstate`. Keep
/// the model free of heap data so that clone and `do_step` never allocate.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The static declaration (build it once, e.g. in a `static INFO: LazyLock<..>`).
    fn info() -> &'static ModelInfo<Self>;

    /// A new instance before start values are applied. The layer then applies every declared
    /// start value through its setter, so start values live only in the declaration.
    fn new(resource_location: Option<&std::path::Path>) -> Self;

    /// Cross-variable parameter checks (e.g. section ends increasing). Called by the layer at
    /// `fmi2ExitInitializationMode` and after every set of tunable parameters in step mode
    /// (where a failure rolls the whole set call back). `Err` names the variable.
    fn check_parameters(&self) -> Result<(), String> {
        Ok(())
    }

    /// `fmi2SetupExperiment`.
    fn setup_experiment(&mut self, _start_time: f64, _stop_time: Option<f64>) {}

    /// `fmi2ExitInitializationMode`: initial outputs at start time.
    fn exit_initialization_mode(&mut self, log: &mut dyn Logger) -> Status;

    /// Recompute outputs from inputs and state at the current communication point
    /// (Reference-FMUs' `calculateValues`). The layer calls it before a get or a `do_step`
    /// whenever a set happened since the last call, and only then: events driven by a new
    /// input sample (the controller's heel strike) belong here.
    fn calculate_values(&mut self, log: &mut dyn Logger) -> Status;

    /// [`Model::calculate_values`] when every set since the model last computed its outputs
    /// (`exit_initialization_mode`, `calculate_values`, this, or `do_step`) was a set of
    /// inputs only: time and parameters are as at that computation. The layer calls
    /// `calculate_values` for the first computation and after any set of a parameter.
    ///
    /// A model may skip what depends on parameters and time alone, but must produce the same
    /// outputs, log messages and status as `calculate_values` would. The default calls it.
    fn calculate_values_inputs_only(&mut self, log: &mut dyn Logger) -> Status {
        self.calculate_values(log)
    }

    /// Advance from `current_time` by `step_size`, leaving the outputs at the new time.
    fn do_step(&mut self, current_time: f64, step_size: f64, log: &mut dyn Logger) -> Status;

    /// The model asks to end the simulation: its `do_step` returned [`Status::Discard`] with
    /// this true, its outputs at the step's end. The layers say so as the standard does (FMI
    /// 2.0: `fmi2Discard`, then `fmi2GetBooleanStatus(fmi2Terminated)` true and
    /// `fmi2LastSuccessfulTime` the step's end; FMI 3.0: `terminateSimulation` with fmi3OK),
    /// and a master ends the run there (fmpy and `legsim run` do). The default never asks.
    fn terminated(&self) -> bool {
        false
    }

    /// Partial derivative d unknown / d known at the current point, for
    /// `fmi2GetDirectionalDerivative`; `None` where not provided.
    fn partial_derivative(&mut self, _unknown: u32, _known: u32) -> Option<f64> {
        None
    }
}
