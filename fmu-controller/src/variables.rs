//! The FMI declaration of the controller: every variable once, with its unit, range, start
//! value, getter and setter (the model core checks the declared range before a setter runs).
//! Value reference = index into `INFO.variables`.

use std::sync::LazyLock;

use legsim_model::{
    Causality::{Input, Output, Parameter},
    DefaultExperiment, HasParameters, ModelInfo,
    Variability::{Continuous, Discrete, Fixed},
    Variable, in_value_reference_order, placed_from,
};

use crate::controller::{Controller, PhaseMode};
use crate::doc::DOCUMENTATION_HTML;
use crate::law::LawParameters;
use crate::phase::PhaseParameters;
use crate::state_phase::{ThighPhaseParameters, WINTER_THIGH_AT_STRIKE};

/// Value references of the inputs and outputs and of the variables declared here (the order
/// of [`INFO`]), for the code that addresses them.
pub mod vr {
    pub const ANKLE_ANGLE: u32 = 0;
    pub const ANKLE_VELOCITY: u32 = 1;
    pub const HEEL_FORCE: u32 = 2;
    pub const ANKLE_TORQUE: u32 = 3;
    pub const PHASE: u32 = 4;
    pub const STIFFNESS: u32 = 5;
    pub const DAMPING: u32 = 6;
    pub const THETA_EQ: u32 = 7;
    pub const MISSED_STRIKES: u32 = 8;
    pub const CLAMPING_ACTIVE: u32 = 9;
    pub const TORQUE_SATURATED: u32 = 10;
    /// Beyond the paper, after the paper's parameters (the parameter blocks' entries state
    /// their own references: `k[0]` at 11, `eq_blend` at 47, `thigh_center` at 50, ...).
    pub const PHASE_MODE: u32 = 48;
    pub const THIGH_ANGLE: u32 = 49;

    /// Whether `vr` is an input, as the declaration ([`super::INFO`]) says: an input appended
    /// there is one here (the ranges were kept by hand, and a new input would have had no
    /// derivative).
    pub fn is_input(vr: u32) -> bool {
        causality(vr) == Some(legsim_model::Causality::Input)
    }

    /// Whether `vr` is an output, as the declaration says.
    pub fn is_output(vr: u32) -> bool {
        causality(vr) == Some(legsim_model::Causality::Output)
    }

    fn causality(vr: u32) -> Option<legsim_model::Causality> {
        super::INFO.variables.get(vr as usize).map(|v| v.causality)
    }
}

/// Every input, as the torque's dependencies (`Variable::depends_on` takes a static list; the
/// test `every_input_is_a_dependency_of_the_torque` fails when an input is declared and not
/// named here).
const ALL_INPUTS: &[&str] = &["ankle_angle", "ankle_velocity", "heel_force", "thigh_angle"];
/// The phase-driven outputs: heel_force through the heel strike, thigh_angle through the
/// state-based phase (phase_mode = 1; with the default time-based phase it has no effect).
const HEEL_FORCE_ONLY: &[&str] = &["heel_force", "thigh_angle"];

pub static INFO: LazyLock<ModelInfo<Controller>> = LazyLock::new(|| ModelInfo {
    model_identifier: "ImpedanceController",
    model_name: "ImpedanceController",
    description: "Ankle impedance controller with continuously varying stance stiffness and \
                  damping and multiple equilibria (Anil Kumar, Hong, Hur), time-based phase \
                  reset by heel strike; options: state-based (thigh phase portrait) phase, \
                  smooth equilibrium transitions",
    author: "legsim contributors",
    // The model's interface version, not the crate's: the newest of its releases.
    version: legsim_model::current_version(crate::releases::RELEASES),
    copyright: "legsim contributors",
    license: "MIT OR Apache-2.0",
    log_categories: &[(
        crate::controller::LOG_CONDITIONS,
        "Expected, documented conditions of the law, reported with fmi2OK: stiffness or \
         damping clamped to 0 (clamping_active), ankle_torque limited to torque_limit \
         (torque_saturated), a stride without heel strike (missed_strikes); once per stride \
         and condition",
    )],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 13.0,
        tolerance: None,
        step_size: 0.001,
    },
    can_handle_variable_communication_step_size: true,
    provides_directional_derivative: true,
    documentation_html: DOCUMENTATION_HTML,
    variables: declaration(),
});

/// Every variable at its value reference. The paper's variables come first, in the paper's
/// order; those beyond it (issue #9 on) are appended, so no earlier reference moves. The
/// parameter blocks declare their fields themselves, arrays element by element
/// (`LawParameters`, `PhaseParameters`, `ThighPhaseParameters`, each with its references);
/// the inputs, the outputs and the state-based phase's mode and input are declared here.
fn declaration() -> Vec<Variable<Controller>> {
    let mut v: Vec<(u32, Variable<Controller>)> = Vec::with_capacity(64);
    v.extend(placed_from(vr::ANKLE_ANGLE, inputs()));
    v.extend(placed_from(vr::ANKLE_TORQUE, outputs()));
    v.extend(LawParameters::declared());
    v.extend(PhaseParameters::declared());
    v.extend(placed_from(vr::PHASE_MODE, state_phase_variables()));
    v.extend(ThighPhaseParameters::declared());
    in_value_reference_order(v)
}

impl HasParameters<LawParameters> for Controller {
    fn parameters(&self) -> &LawParameters {
        &self.law
    }
    fn parameters_mut(&mut self) -> &mut LawParameters {
        &mut self.law
    }
}

impl HasParameters<PhaseParameters> for Controller {
    fn parameters(&self) -> &PhaseParameters {
        &self.phase_parameters
    }
    fn parameters_mut(&mut self) -> &mut PhaseParameters {
        &mut self.phase_parameters
    }
}

impl HasParameters<ThighPhaseParameters> for Controller {
    fn parameters(&self) -> &ThighPhaseParameters {
        &self.thigh_parameters
    }
    fn parameters_mut(&mut self) -> &mut ThighPhaseParameters {
        &mut self.thigh_parameters
    }
}

fn state_phase_variables() -> [Variable<Controller>; 2] {
    [
        Variable::integer("phase_mode", Parameter, Fixed, |c: &Controller| match c.phase_mode {
            PhaseMode::Time => 0.0,
            PhaseMode::Thigh => 1.0,
        })
        .description("0: the paper's time-based phase (t - t_strike) / stride_period; 1: state-based phase, the polar angle of the thigh angle's phase portrait (thigh_angle vs its integral), normalised per stride and anchored at heel strike")
        .min(0.0)
        .max(1.0)
        .start(0.0)
        .setter(|c, x| {
            c.phase_mode = match x as usize {
                0 => PhaseMode::Time,
                _ => PhaseMode::Thigh,
            };
            Ok(())
        }),
        Variable::real("thigh_angle", Input, Continuous, |c: &Controller| {
            c.inputs.thigh_angle
        })
        .description("thigh segment angle, counter-clockwise from the walking direction (pi/2 vertical), as the plant's thigh_angle; used only with phase_mode = 1")
        .unit("rad")
        .start(WINTER_THIGH_AT_STRIKE)
        .setter(|c, x| {
            c.inputs.thigh_angle = x;
            Ok(())
        }),
    ]
}

fn inputs() -> [Variable<Controller>; 3] {
    [
        Variable::real("ankle_angle", Input, Continuous, |c: &Controller| {
            c.inputs.ankle_angle
        })
        .description("measured ankle angle, dorsiflexion positive")
        .unit("rad")
        .start(0.0)
        .setter(|c, x| {
            c.inputs.ankle_angle = x;
            Ok(())
        }),
        Variable::real("ankle_velocity", Input, Continuous, |c: &Controller| {
            c.inputs.ankle_velocity
        })
        .description("measured ankle velocity, dorsiflexion positive")
        .unit("rad/s")
        .start(0.0)
        .setter(|c, x| {
            c.inputs.ankle_velocity = x;
            Ok(())
        }),
        Variable::real("heel_force", Input, Continuous, |c: &Controller| {
            c.inputs.heel_force
        })
        .description("heel load-cell force; a new sample reaching heel_strike_threshold after re-arming is a heel strike")
        .unit("N")
        .start(0.0)
        .setter(|c, x| {
            c.inputs.heel_force = x;
            Ok(())
        }),
    ]
}

fn outputs() -> [Variable<Controller>; 8] {
    [
        Variable::real("ankle_torque", Output, Continuous, |c: &Controller| {
            c.outputs.torque.value
        })
        .description("commanded ankle torque K (theta - theta_eq) + D theta_dot after clamping and the torque limit; positive = plantarflexor moment; 0 while an input is not finite")
        .unit("N.m")
        .depends_on(ALL_INPUTS),
        Variable::real("phase", Output, Continuous, |c: &Controller| c.outputs.phase)
            .description("gait phase s: 0 at heel strike, rising linearly over stride_period, held at 1 while the next heel strike is late")
            .min(0.0)
            .max(1.0)
            .depends_on(HEEL_FORCE_ONLY),
        Variable::real("stiffness", Output, Continuous, |c: &Controller| {
            c.outputs.impedance.stiffness
        })
        .description("K applied now: max(alpha P_k(s) + gamma, 0)")
        .unit("N.m/rad")
        .min(0.0)
        .depends_on(HEEL_FORCE_ONLY),
        Variable::real("damping", Output, Continuous, |c: &Controller| {
            c.outputs.impedance.damping
        })
        .description("D applied now: max(beta P_d(s), 0)")
        .unit("N.m.s/rad")
        .min(0.0)
        .depends_on(HEEL_FORCE_ONLY),
        Variable::real("theta_eq", Output, Continuous, |c: &Controller| {
            c.outputs.impedance.theta_eq
        })
        .description("equilibrium angle applied now (theta_eq[j] of the section containing s)")
        .unit("rad")
        .depends_on(HEEL_FORCE_ONLY),
        Variable::integer("missed_strikes", Output, Discrete, |c: &Controller| {
            f64::from(c.phase_state.missed_strikes)
        })
        .description("strides that ended without a heel strike (raw phase passed n + missed_strike_margin), counted since the start")
        .min(0.0)
        // A heel_force sample that strikes now ends the stride before it can count as missed.
        .depends_on(&["heel_force"]),
        Variable::boolean("clamping_active", Output, Discrete, |c: &Controller| {
            bool_value(c.outputs.impedance.clamped())
        })
        .description("true while the tuned stiffness or damping polynomial is negative and clamped to 0")
        .depends_on(HEEL_FORCE_ONLY),
        Variable::boolean("torque_saturated", Output, Discrete, |c: &Controller| {
            bool_value(c.outputs.torque.saturated)
        })
        .description("true while |K (theta - theta_eq) + D theta_dot| exceeds torque_limit")
        .depends_on(ALL_INPUTS),
    ]
}

fn bool_value(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::{INFO, vr};

    #[test]
    fn the_named_inputs_and_outputs_are_the_declared_ones() {
        let n = INFO.variables.len() as u32;
        let inputs: Vec<u32> = (0..n).filter(|&r| vr::is_input(r)).collect();
        let outputs: Vec<u32> = (0..n).filter(|&r| vr::is_output(r)).collect();
        use vr::*;
        assert_eq!(
            inputs,
            [ANKLE_ANGLE, ANKLE_VELOCITY, HEEL_FORCE, THIGH_ANGLE]
        );
        assert_eq!(
            outputs,
            (ANKLE_TORQUE..=TORQUE_SATURATED).collect::<Vec<_>>()
        );
        assert!(!vr::is_input(n) && !vr::is_output(n));
        for (r, name) in [(ANKLE_TORQUE, "ankle_torque"), (THIGH_ANGLE, "thigh_angle")] {
            assert_eq!(INFO.variables[r as usize].name, name);
        }
    }

    #[test]
    fn every_input_is_a_dependency_of_the_torque() {
        let declared: Vec<&str> = INFO
            .variables
            .iter()
            .filter(|v| v.causality == legsim_model::Causality::Input)
            .map(|v| v.name)
            .collect();
        assert_eq!(declared, super::ALL_INPUTS);
    }
}
