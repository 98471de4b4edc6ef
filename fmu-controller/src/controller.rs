//! The controller's state and its evaluation: inputs, the phase detector, the law, outputs and
//! reporting (what the FMI layer calls is [`crate::model`]; its declaration [`crate::variables`]).

use legsim_model::{Logger, Status};
use serde::{Deserialize, Serialize};

use crate::law::{self, Impedance, LawParameters, Torque};
use crate::phase::{Detection, PhaseParameters, PhaseState};
use crate::state_phase::{ThighPhaseParameters, ThighPhaseState};

/// The latest input samples, as set by the master.
///
/// Inputs may be NaN or infinite (the model answers with a safe torque), and the FMU state
/// must survive serialization even then, which plain JSON numbers cannot express.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// Measured ankle angle (rad, dorsiflexion positive).
    #[serde(with = "any_f64")]
    pub ankle_angle: f64,
    /// Measured ankle velocity (rad/s).
    #[serde(with = "any_f64")]
    pub ankle_velocity: f64,
    /// Heel load-cell force (N).
    #[serde(with = "any_f64")]
    pub heel_force: f64,
    /// Thigh segment angle (rad, counter-clockwise from the walking direction, pi/2
    /// vertical, as the plant's `thigh_angle`); used only with `phase_mode = 1`.
    #[serde(with = "any_f64", default = "winter_thigh_at_strike")]
    pub thigh_angle: f64,
}

fn winter_thigh_at_strike() -> f64 {
    crate::state_phase::WINTER_THIGH_AT_STRIKE
}

/// An f64 that may be non-finite: finite values as numbers, others as "NaN", "inf", "-inf".
mod any_f64 {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        match *x {
            x if x.is_finite() => s.serialize_f64(x),
            x if x.is_nan() => s.serialize_str("NaN"),
            x if x > 0.0 => s.serialize_str("inf"),
            _ => s.serialize_str("-inf"),
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Repr::deserialize(d)? {
            Repr::Number(x) => Ok(x),
            Repr::Text(t) => match t.as_str() {
                "NaN" => Ok(f64::NAN),
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                other => Err(D::Error::custom(format!("not a number: {other}"))),
            },
        }
    }
}

impl Inputs {
    /// The inputs in use that are NaN or infinite, by contract name (`thigh_angle` only when
    /// the phase comes from it).
    fn non_finite(&self, mode: PhaseMode) -> impl Iterator<Item = (&'static str, f64)> {
        let thigh = match mode {
            PhaseMode::Time => 0.0,
            PhaseMode::Thigh => self.thigh_angle,
        };
        [
            ("ankle_angle", self.ankle_angle),
            ("ankle_velocity", self.ankle_velocity),
            ("heel_force", self.heel_force),
            ("thigh_angle", thigh),
        ]
        .into_iter()
        .filter(|(_, v)| !v.is_finite())
    }
}

/// Where the gait phase comes from (`phase_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PhaseMode {
    /// 0: the paper's time-based phase, reset at heel strike.
    #[default]
    Time,
    /// 1: the thigh angle's phase portrait (see [`crate::state_phase`]).
    Thigh,
}

/// Everything the output variables report at the current communication point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    pub phase: f64,
    pub impedance: Impedance,
    pub torque: Torque,
    /// Some input was not finite, so the torque is the safe 0.
    pub input_fault: bool,
}

/// The log category of the controller's expected, documented conditions: K or D clamped to
/// 0, the torque limited to `torque_limit`, a missed heel strike. They are reported with
/// fmi2OK (the step did what the documentation says) in this category, which a user
/// switches on with `fmi2SetDebugLogging`, and flagged by the outputs `clamping_active`,
/// `torque_saturated` and `missed_strikes` (fmu-controller/README.md, "Status and logging").
pub const LOG_CONDITIONS: &str = "logConditions";

/// Whether this stride's report of K clamped, D clamped and the torque limited went out
/// already.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ClampingReported {
    /// K was clamped to 0 (reported).
    pub stiffness: bool,
    /// D was clamped to 0 (reported).
    pub damping: bool,
    /// The torque was limited to `torque_limit` (reported).
    #[serde(default)]
    pub torque: bool,
}

/// The ImpedanceController model: plain data, no heap, so clone (FMU state) never allocates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    pub law: LawParameters,
    pub phase_parameters: PhaseParameters,
    pub inputs: Inputs,
    pub(crate) phase_state: PhaseState,
    pub(crate) time: f64,
    /// Clamping is reported once per stride and quantity.
    pub(crate) clamping_reported: ClampingReported,
    pub(crate) outputs: Outputs,
    /// `phase_mode` (fixed): where the phase comes from.
    #[serde(default)]
    pub phase_mode: PhaseMode,
    /// The state-based phase's first-stride normalisation.
    #[serde(default)]
    pub thigh_parameters: ThighPhaseParameters,
    #[serde(default)]
    pub(crate) thigh_state: ThighPhaseState,
}

impl Default for Controller {
    fn default() -> Self {
        Controller {
            law: LawParameters::SET_B_TUNED,
            phase_parameters: PhaseParameters::DEFAULT,
            inputs: Inputs::default(),
            phase_state: PhaseState::started_at(0.0),
            time: 0.0,
            clamping_reported: ClampingReported::default(),
            outputs: Outputs::default(),
            phase_mode: PhaseMode::Time,
            thigh_parameters: ThighPhaseParameters::DEFAULT,
            thigh_state: ThighPhaseState::default(),
        }
    }
}

impl Controller {
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    pub fn phase_state(&self) -> &PhaseState {
        &self.phase_state
    }

    /// The time of the current communication point (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The state-based phase estimator (meaningful with `phase_mode = 1`).
    pub fn thigh_state(&self) -> &ThighPhaseState {
        &self.thigh_state
    }

    pub(crate) fn start_stride_at_start_time(&mut self, log: &mut dyn Logger) {
        self.phase_state = PhaseState::started_at(self.time);
        self.thigh_state = ThighPhaseState::started_at(
            &self.thigh_parameters,
            self.phase_parameters.stride_period,
            self.time,
        );
        self.clamping_reported = ClampingReported::default();
        log.event(format_args!(
            "simulation start at t = {:.6} s counts as a heel strike (phase 0, detector disarmed)",
            self.time
        ));
    }

    /// Whether the sample is a heel strike.
    pub(crate) fn detect_heel_strike(&mut self, log: &mut dyn Logger) -> bool {
        let previous = self.phase_state.last_strike_time;
        let detection =
            self.phase_state
                .detect(&self.phase_parameters, self.time, self.inputs.heel_force);
        if detection == Detection::HeelStrike {
            self.clamping_reported = ClampingReported::default();
            if self.phase_mode == PhaseMode::Thigh {
                self.thigh_state
                    .heel_strike(self.time, self.inputs.thigh_angle);
            }
            log.event(format_args!(
                "heel strike at t = {:.6} s (heel_force {} N), {:.6} s after the previous one",
                self.time,
                self.inputs.heel_force,
                self.time - previous
            ));
            return true;
        }
        false
    }

    /// Recompute every output at the current time from the held inputs; no event detection.
    pub(crate) fn update_outputs(&mut self, log: &mut dyn Logger) -> Status {
        let mut status = self.report_missed_strides(log);
        let phase = self.phase_now();
        let impedance = law::impedance(&self.law, phase);
        status = status.worst(self.report_clamping(log, phase, &impedance));
        self.outputs.phase = phase;
        self.outputs.impedance = impedance;
        status.worst(self.update_torque(log))
    }

    /// The phase at the current time from the held inputs.
    fn phase_now(&self) -> f64 {
        self.phase_with_thigh(self.inputs.thigh_angle)
    }

    pub(crate) fn phase_with_thigh(&self, thigh_angle: f64) -> f64 {
        match self.phase_mode {
            PhaseMode::Time => self.phase_state.phase(&self.phase_parameters, self.time),
            PhaseMode::Thigh => self.thigh_state.phase(self.time, thigh_angle),
        }
    }

    /// Recompute the torque from the held inputs and `outputs.impedance`.
    pub(crate) fn update_torque(&mut self, log: &mut dyn Logger) -> Status {
        let i = &self.inputs;
        let thigh_ok = self.phase_mode == PhaseMode::Time || i.thigh_angle.is_finite();
        if !(i.ankle_angle.is_finite()
            & i.ankle_velocity.is_finite()
            & i.heel_force.is_finite()
            & thigh_ok)
        {
            return self.input_fault(log);
        }
        self.outputs.torque = law::torque(
            &self.outputs.impedance,
            self.inputs.ankle_angle,
            self.inputs.ankle_velocity,
            self.law.torque_limit,
        );
        self.outputs.input_fault = false;
        if self.outputs.torque.saturated && !self.clamping_reported.torque {
            self.clamping_reported.torque = true;
            log.log(
                Status::Ok,
                LOG_CONDITIONS,
                format_args!(
                    "ankle_torque limited to +-{} N.m at t = {:.6} s (torque_saturated = \
                     true); reported once per stride",
                    self.law.torque_limit, self.time
                ),
            );
        }
        Status::Ok
    }

    /// The safe torque for a non-finite input, with one warning per such input.
    #[cold]
    #[inline(never)]
    fn input_fault(&mut self, log: &mut dyn Logger) -> Status {
        for (name, value) in self.inputs.non_finite(self.phase_mode) {
            log.warning(format_args!(
                "input {name} = {value} is not finite at t = {:.6} s: ankle_torque set to 0",
                self.time
            ));
        }
        self.outputs.torque = Torque::default();
        self.outputs.input_fault = true;
        Status::Warning
    }

    /// One message per stride and quantity, at the first clamped sample, in
    /// [`LOG_CONDITIONS`] with fmi2OK: clamping the published polynomials is the documented
    /// law (every stride clamps), not a fault of the step; `clamping_active` flags it.
    fn report_clamping(&mut self, log: &mut dyn Logger, phase: f64, imp: &Impedance) -> Status {
        if imp.stiffness_unclamped < 0.0 && !self.clamping_reported.stiffness {
            self.clamping_reported.stiffness = true;
            log.log(
                Status::Ok,
                LOG_CONDITIONS,
                format_args!(
                    "stiffness clamped to 0 at t = {:.6} s, phase {phase:.4} (alpha*P_k + gamma \
                     = {:.3} N.m/rad); reported once per stride",
                    self.time, imp.stiffness_unclamped
                ),
            );
        }
        if imp.damping_unclamped < 0.0 && !self.clamping_reported.damping {
            self.clamping_reported.damping = true;
            log.log(
                Status::Ok,
                LOG_CONDITIONS,
                format_args!(
                    "damping clamped to 0 at t = {:.6} s, phase {phase:.4} (beta*P_d = {:.4} \
                     N.m.s/rad); reported once per stride",
                    self.time, imp.damping_unclamped
                ),
            );
        }
        Status::Ok
    }

    /// A stride that ended without a heel strike: counted in `missed_strikes` and reported
    /// in [`LOG_CONDITIONS`] with fmi2OK (the documented fallback applies).
    fn report_missed_strides(&mut self, log: &mut dyn Logger) -> Status {
        let new = self
            .phase_state
            .count_missed_strides(&self.phase_parameters, self.time);
        if new == 0 {
            return Status::Ok;
        }
        let consequence = match self.phase_mode {
            PhaseMode::Time => "phase held at 1",
            PhaseMode::Thigh => "the thigh phase runs on without re-anchoring",
        };
        log.log(
            Status::Ok,
            LOG_CONDITIONS,
            format_args!(
                "no heel strike for {:.3} stride periods at t = {:.6} s: {consequence}, \
                 missed_strikes = {}",
                self.phase_state
                    .raw_phase(&self.phase_parameters, self.time),
                self.time,
                self.phase_state.missed_strikes
            ),
        );
        Status::Ok
    }
}
