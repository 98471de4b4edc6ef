//! The controller as an FMI model: the [`Model`] callbacks the layer calls (its declaration
//! is [`crate::variables::INFO`]; the evaluation they run is [`crate::controller`]), the
//! parameters' cross rules and the partial derivatives of the outputs by the inputs.

use std::path::Path;

use legsim_model::{Logger, Model, ModelInfo, Status};

use crate::controller::{Controller, PhaseMode};
use crate::law;
use crate::phase::PhaseState;
use crate::variables::{self, vr};

impl Controller {
    /// d output / d thigh_angle by a central difference of the (pure) evaluation: 0 with the
    /// time-based phase, through the phase with the state-based one.
    fn thigh_sensitivity(&self, unknown: u32) -> f64 {
        if self.phase_mode == PhaseMode::Time
            || self.outputs.input_fault
            || !matches!(
                unknown,
                vr::ANKLE_TORQUE | vr::PHASE | vr::STIFFNESS | vr::DAMPING | vr::THETA_EQ
            )
        {
            return 0.0;
        }
        let delta = 1e-7;
        let at = |thigh: f64| {
            let phase = self.phase_with_thigh(thigh);
            let imp = law::impedance(&self.law, phase);
            let torque = law::torque(
                &imp,
                self.inputs.ankle_angle,
                self.inputs.ankle_velocity,
                self.law.torque_limit,
            );
            match unknown {
                vr::PHASE => phase,
                vr::STIFFNESS => imp.stiffness,
                vr::DAMPING => imp.damping,
                vr::THETA_EQ => imp.theta_eq,
                _ => torque.value,
            }
        };
        let x = self.inputs.thigh_angle;
        (at(x + delta) - at(x - delta)) / (2.0 * delta)
    }
}

impl Model for Controller {
    fn info() -> &'static ModelInfo<Self> {
        &variables::INFO
    }

    fn new(_resource_location: Option<&Path>) -> Self {
        Controller::default()
    }

    fn check_parameters(&self) -> Result<(), String> {
        self.law.check_section_ends()?;
        self.phase_parameters.check_detector()
    }

    fn setup_experiment(&mut self, start_time: f64, _stop_time: Option<f64>) {
        self.time = start_time;
        self.phase_state = PhaseState::started_at(start_time);
    }

    fn exit_initialization_mode(&mut self, log: &mut dyn Logger) -> Status {
        self.start_stride_at_start_time(log);
        self.update_outputs(log)
    }

    fn calculate_values(&mut self, log: &mut dyn Logger) -> Status {
        self.detect_heel_strike(log);
        self.update_outputs(log)
    }

    /// A new input sample at the time and with the parameters of the last evaluation. Without
    /// a heel strike the phase, the impedance, the missed-stride count and the clamping
    /// reports are what that evaluation left (they depend on time, parameters and the strike
    /// time only), so only the torque is recomputed: the same bits, logs and status as
    /// `calculate_values` at a fraction of the cost (the layer calls this before every
    /// `do_step` that follows a set of the inputs).
    fn calculate_values_inputs_only(&mut self, log: &mut dyn Logger) -> Status {
        // The state-based phase depends on the new thigh sample.
        if self.detect_heel_strike(log) || self.phase_mode == PhaseMode::Thigh {
            self.update_outputs(log)
        } else {
            self.update_torque(log)
        }
    }

    fn do_step(&mut self, current_time: f64, step_size: f64, log: &mut dyn Logger) -> Status {
        if !(current_time.is_finite() && step_size.is_finite() && step_size >= 0.0) {
            log.error(format_args!(
                "do_step: invalid current_time {current_time} s or step_size {step_size} s"
            ));
            return Status::Error;
        }
        if self.phase_mode == PhaseMode::Thigh {
            self.thigh_state
                .commit(self.time, self.inputs.thigh_angle, self.outputs.phase);
        }
        self.time = current_time + step_size;
        self.update_outputs(log)
    }

    fn partial_derivative(&mut self, unknown: u32, known: u32) -> Option<f64> {
        if !vr::is_input(known) || !vr::is_output(unknown) {
            return None;
        }
        if known == vr::THIGH_ANGLE {
            return Some(self.thigh_sensitivity(unknown));
        }
        if unknown != vr::ANKLE_TORQUE || self.outputs.input_fault {
            // Every other output is piecewise constant in the inputs (heel_force acts only
            // through the heel-strike event), and a faulted torque is the constant 0.
            return Some(0.0);
        }
        let (d_angle, d_velocity) =
            law::torque_sensitivity(&self.outputs.impedance, &self.outputs.torque);
        match known {
            vr::ANKLE_ANGLE => Some(d_angle),
            vr::ANKLE_VELOCITY => Some(d_velocity),
            // The heel force acts only through the heel-strike event.
            vr::HEEL_FORCE => Some(0.0),
            // An input declared after these has no derivative until it is given one here:
            // refused, never a silent 0.
            _ => None,
        }
    }
}
