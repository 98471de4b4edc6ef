//! The calls a master makes on one instance, the same for both FMI versions: the
//! [`Component`] trait that both backends ([`crate::fmi2`], [`crate::fmi3`]) implement, and
//! [`InstanceOptions`]. It uses neither backend, so the backends and the component over them
//! ([`crate::component`]) share it without using each other.

use legsim_model::Status;

use crate::error::CallError;
use crate::log::LogLine;
use crate::values::Values;

/// How to instantiate, in either FMI version.
#[derive(Debug, Clone, Default)]
pub struct InstanceOptions {
    /// `loggingOn` of `fmi2Instantiate` / `fmi3InstantiateCoSimulation`: lets the FMU send
    /// its debug categories.
    pub logging_on: bool,
    /// Also print every log line to stderr as it arrives.
    pub echo_log: bool,
}

/// The calls a fixed-step co-simulation master makes on one instance, the same for both FMI
/// versions. The value types follow [`crate::ScalarType`]: Real is FMI 3.0's `Float64`,
/// Integer its `Int32`, and Booleans are 0/1 integers in both. FMI 3.0 has no
/// `fmi3SetupExperiment`: its backend keeps the times for `fmi3EnterInitializationMode`.
///
/// Every call checks the status the FMU returned and reports a failure as a [`CallError`]
/// naming the standard's function (`fmi2GetReal`, `fmi3GetFloat64`, ...).
pub trait Component {
    /// The instance name given at instantiation.
    fn name(&self) -> &str;
    /// The instance's recent log lines, oldest first.
    fn recent_log(&self) -> Vec<LogLine>;
    /// The experiment's start and (optional) stop time.
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError>;
    /// Enter initialization mode.
    fn enter_initialization_mode(&mut self) -> Result<(), CallError>;
    /// Exit initialization mode.
    fn exit_initialization_mode(&mut self) -> Result<(), CallError>;
    /// End the simulation (the instance is freed on drop).
    fn terminate(&mut self) -> Result<(), CallError>;
    /// Reads Real (`Float64`) variables by value reference.
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError>;
    /// Writes Real (`Float64`) variables by value reference.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError>;
    /// Reads Integer (`Int32`) variables by value reference.
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError>;
    /// Writes Integer (`Int32`) variables by value reference.
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError>;
    /// Reads Boolean variables as 0/1.
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError>;
    /// Writes Boolean variables (non-zero is true).
    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError>;
    /// Reads String variables, each of `values` cleared and refilled in place.
    fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), CallError>;
    /// Writes String variables; a text with a NUL byte is refused before the call.
    fn set_string(&mut self, vrs: &[u32], values: &[String]) -> Result<(), CallError>;
    /// Reads variables of any FMI 3.0 type, arrays included, into `values` (whose variant is
    /// the type: [`Values::new`]); every element of each array in turn, row-major. FMI 2.0
    /// has no such call (its types are the ones above, its variables scalars): an error.
    fn get_values(&mut self, vrs: &[u32], values: &mut Values) -> Result<(), CallError> {
        let _ = values;
        Err(no_fmi2_call(
            self.name(),
            "fmi3Get (types and arrays FMI 2.0 lacks)",
            vrs,
        ))
    }
    /// Writes variables of any FMI 3.0 type, arrays included (as [`Component::get_values`]).
    fn set_values(&mut self, vrs: &[u32], values: &Values) -> Result<(), CallError> {
        let _ = values;
        Err(no_fmi2_call(
            self.name(),
            "fmi3Set (types and arrays FMI 2.0 lacks)",
            vrs,
        ))
    }
    /// One communication step from `time` by `step`; Discard is an error, unless the FMU asks
    /// to end the simulation with it ([`Component::ended`]).
    fn do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError>;
    /// [`Component::do_step`] that returns `Ok(Status::Discard)` instead of an error, for a
    /// master that retries the step. Backends that cannot report Discard usefully keep
    /// `do_step`'s behaviour (the default).
    fn try_do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError> {
        self.do_step(time, step)
    }
    /// The time the FMU's outputs are at when it asked, in its last step, to end the
    /// simulation (FMI 2.0: `fmi2Discard`, then `fmi2Terminated` true and
    /// `fmi2LastSuccessfulTime`; FMI 3.0: `terminateSimulation`, the step's end). That step
    /// returned `Ok(Status::Discard)`; the instance may still be read and terminated.
    fn ended(&self) -> Option<f64> {
        None
    }
}

/// The error of an FMI 3.0-only call on an FMI 2.0 instance.
fn no_fmi2_call(instance: &str, function: &'static str, vrs: &[u32]) -> CallError {
    CallError::refused(
        instance,
        function,
        0.0,
        format!("not called (value references {vrs:?}): an FMI 2.0 instance has no such call"),
    )
}
