//! The FMI face of the plant: the `Model` implementation and the one declaration of every
//! variable (value reference = index in [`ModelInfo::variables`]). The Real parameters are
//! declared in their blocks ([`crate::parameters`]), each entry with its value reference; the
//! inputs, the outputs and the Integer parameters here.

use std::sync::LazyLock;

use legsim_model::field::{ElementAccess, element_accessors};
use legsim_model::{
    Causality, DefaultExperiment, Getter, HasParameters, Logger, Model, ModelInfo, Setter, Status,
    Variability, Variable, in_value_reference_order, placed_from,
};
use serde::{Deserialize, Serialize};

use crate::amputee::Amputee;
use crate::anthropometry::{SegmentOverrides, leg_geometry};
use crate::gait_reference::Pattern;
use crate::parameters::{
    ActuatorParameters, ContactParameters, IntactParameters, KneeParameters, MotorParameters,
    SocketParameters, StopParameters, VariabilityParameters, WalkerParameters,
};
pub use crate::parameters::{KneeRange, Parameters};
use crate::system::{Physics, Rig, Snapshot, State, learn_feedforward};
use crate::walker::{Feedforward, ResidualLimb};
use neuromuscular_subject::body::{Joint, PITCH, Side, X};
use neuromuscular_subject::reflex::Gains;

/// The ProsthesisPlant model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plant {
    params: Parameters,
    physics: Physics,
    state: State,
    out: Snapshot,
    command: f64,
    start_time: f64,
    stepping: bool,
    /// The walker's learned feedforward and the parameters it was learned for.
    learned: Option<(Parameters, Feedforward)>,
    /// The neuromuscular amputee (`subject = 2`, walking rig).
    #[serde(default)]
    amputee: Option<Amputee>,
}

impl Plant {
    /// The physics of the parameters, with the walker's feedforward learned once per set of
    /// parameters (the rest of the configuration is cheap) if `learn`; without it the
    /// feedforward stays zero, which changes no initial value but `hip_torque`.
    fn build_physics(&mut self, learn: bool) -> Physics {
        let mut physics = self.params.physics(self.start_time);
        if learn && physics.is_walker() {
            let mut key = self.params;
            key.walker.feedforward = Feedforward::default();
            let learned = match &self.learned {
                Some((k, ff)) if *k == key => *ff,
                _ => {
                    let ff = learn_feedforward(&physics);
                    self.learned = Some((key, ff));
                    ff
                }
            };
            physics.walker.feedforward = learned;
        }
        physics
    }

    /// Configures for stepping: the walker learns its feedforward here (about 0.1 s), once
    /// per parameter set.
    fn configure(&mut self) {
        self.configure_with(true);
    }

    /// Configures the start while parameters are still being set (initialization mode), where
    /// every set would otherwise repeat the walker's learning.
    fn configure_start(&mut self) {
        self.configure_with(false);
    }

    fn configure_with(&mut self, learn: bool) {
        self.physics = self.build_physics(learn);
        self.state = self.physics.initial_state(self.params.initial_ankle_angle);
        self.amputee = self.is_amputee().then(|| self.new_amputee());
        self.out = match &self.amputee {
            Some(a) => a.snapshot(&self.physics),
            None => self.physics.evaluate(&self.state).1,
        };
    }

    /// `subject = 2` on the walking rig (standing and hanging keep the plant's own rigs).
    fn is_amputee(&self) -> bool {
        self.params.neuromuscular && self.params.rig == Rig::Walking
    }

    fn new_amputee(&self) -> Amputee {
        let p = &self.params;
        let subject = crate::amputee::subject(
            &self.physics,
            (p.body_mass, p.body_height),
            p.limb_length_offset,
            p.subject_gains
                .unwrap_or_else(neuromuscular_subject::gains::amputee),
        );
        Amputee::new(&self.physics, subject)
    }

    /// While stepping, after a tunable parameter changed (its setter only stores the value):
    /// rebuild the derived constants (the gait scaling's targets, the phase rate) and keep the
    /// state. Called by `calculate_values`, which the layer calls after every set of a
    /// parameter before the next get or step, and by `do_step`; a no-op when `belt_speed` and
    /// `stride_period` are those the physics was built with.
    fn retune(&mut self) {
        let p = &self.params;
        if self.physics.belt_speed == p.belt_speed
            && self.physics.gait.stride_period == p.stride_period
        {
            return;
        }
        // The subject keeps the learned pattern of the stride it started with.
        let feedforward = self.physics.walker.feedforward;
        self.physics = self.params.physics(self.start_time);
        self.physics.walker.feedforward = feedforward;
        if let Some(a) = &mut self.amputee {
            a.set_belt_speed(self.physics.belt_speed);
        }
    }

    /// Kinetic plus gravitational energy of the moving segments and the passive springs (J), for
    /// validation ([`Physics::mechanical_energy`]).
    pub fn mechanical_energy(&self) -> f64 {
        match &self.amputee {
            Some(a) => a.walker().energy(),
            None => self.physics.mechanical_energy(&self.state),
        }
    }

    /// Sets the neuromuscular subject's reflex gains (before initialisation; `None` restores the
    /// committed ones).
    pub fn set_subject_gains(&mut self, gains: Option<neuromuscular_subject::reflex::Gains>) {
        self.params.subject_gains = gains;
        if !self.stepping {
            self.configure_start();
        }
    }

    /// The neuromuscular amputee, with `subject = 2`.
    pub fn amputee(&self) -> Option<&Amputee> {
        self.amputee.as_ref()
    }

    /// The configured physics (derived constants such as the gait scaling), for validation.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// Everything observable now, including what is not an FMI variable.
    pub fn snapshot(&self) -> &Snapshot {
        &self.out
    }
}

/// The parameter blocks the generated setters reach ([`crate::parameters`]).
macro_rules! holds {
    ($($block:ty => $($field:ident).*;)*) => {$(
        impl HasParameters<$block> for Plant {
            fn parameters(&self) -> &$block {
                &self.params$(.$field)*
            }
            fn parameters_mut(&mut self) -> &mut $block {
                &mut self.params$(.$field)*
            }
        }
    )*};
}

holds! {
    Parameters => ;
    ActuatorParameters => actuator;
    MotorParameters => actuator.motor;
    StopParameters => stops;
    KneeRange => knee_range;
    ContactParameters => contact;
    KneeParameters => knee;
    IntactParameters => intact;
    SocketParameters => socket;
    VariabilityParameters => variability;
    WalkerParameters => walker;
}

impl Model for Plant {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        let mut p = Plant {
            params: Parameters::DEFAULT,
            physics: Parameters::DEFAULT.physics(0.0),
            state: State::default(),
            out: Snapshot::default(),
            command: 0.0,
            start_time: 0.0,
            stepping: false,
            learned: None,
            amputee: None,
        };
        p.configure_start();
        p
    }

    fn check_parameters(&self) -> Result<(), String> {
        let p = &self.params;
        let leg = leg_geometry(
            p.body_mass,
            p.body_height,
            p.limb_length_offset,
            SegmentOverrides {
                shank_inertia: None,
                foot_inertia: None,
                ..p.segment_overrides()
            },
        );
        if leg.hip_mass <= 0.0 {
            return Err("shank_mass + foot_mass must stay below body_mass".into());
        }
        if leg.shank_length <= leg.shank_com.max(0.05) {
            return Err("limb_length_offset shortens the shank below 5 cm".into());
        }
        Ok(())
    }

    fn setup_experiment(&mut self, start_time: f64, _stop_time: Option<f64>) {
        self.start_time = start_time;
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Logger) -> Status {
        self.configure();
        self.stepping = true;
        Status::Ok
    }

    fn calculate_values(&mut self, log: &mut dyn Logger) -> Status {
        // Outputs depend on the state only; before stepping, a parameter set moves the start,
        // while stepping a tunable one retunes the physics.
        if self.stepping {
            self.retune();
        } else {
            self.configure_start();
        }
        self.outputs_status(log)
    }

    fn do_step(&mut self, current_time: f64, step_size: f64, log: &mut dyn Logger) -> Status {
        self.retune();
        if !(step_size > 0.0 && step_size.is_finite()) {
            log.error(format_args!("step size {step_size} must be positive"));
            return Status::Error;
        }
        if step_size / self.physics.max_substep > MAX_SUBSTEPS_PER_STEP {
            log.error(format_args!(
                "step size {step_size:e} s needs more than {MAX_SUBSTEPS_PER_STEP:e} internal \
                 substeps of {:e} s: take shorter communication steps",
                self.physics.max_substep
            ));
            return Status::Error;
        }
        self.state.time = current_time;
        self.out = match &mut self.amputee {
            Some(a) => {
                if !a.advance(&self.physics, self.command, step_size) {
                    log.error(format_args!(
                        "the subject diverged at t = {current_time}: check the prosthesis's \
                         parameters and its controller"
                    ));
                    return Status::Error;
                }
                self.state.energy = *a.energy();
                self.state.drive_limited = a.drive_limited();
                a.snapshot(&self.physics)
            }
            None => {
                if !self
                    .physics
                    .advance(&mut self.state, self.command, step_size)
                {
                    log.error(format_args!(
                        "plant diverged at t = {current_time}: check contact and gain parameters"
                    ));
                    return Status::Error;
                }
                self.physics.evaluate(&self.state).1
            }
        };
        self.state.samples += 1;
        self.out.heel_force += self.physics.variability.heel_noise(self.state.samples);
        let status = self.outputs_status(log);
        match self.amputee.as_ref().and_then(Amputee::ended) {
            Some(how) if status <= Status::Warning => {
                log.log(
                    Status::Discard,
                    "logStatusDiscard",
                    format_args!(
                        "the subject {how} at t = {}: the experiment ends here (the plant asks \
                         to terminate the simulation; its outputs are those at this time)",
                        current_time + step_size
                    ),
                );
                Status::Discard
            }
            _ => status,
        }
    }

    /// The neuromuscular subject fell or stepped off the belt ([`Amputee::ended`]).
    fn terminated(&self) -> bool {
        self.amputee.as_ref().and_then(Amputee::ended).is_some()
    }

    /// d output / d input at a communication point: exactly 0. Every output is a function of
    /// the state alone (the torque command acts through the actuator lag and the integration
    /// inside `fmi2DoStep`), the structural zeros the ModelStructure declares with
    /// `dependencies=""`. A master may therefore order the plant first in Gauss-Seidel and
    /// needs no iteration for it. Derivatives with respect to parameters are not provided.
    fn partial_derivative(&mut self, unknown: u32, known: u32) -> Option<f64> {
        let causality = |vr| INFO.variable(vr).map(|v| v.causality);
        (causality(unknown) == Some(Causality::Output)
            && causality(known) == Some(Causality::Input))
        .then_some(0.0)
    }
}

/// A communication step may take at most this many internal substeps, so that a huge step
/// size returns an error promptly instead of integrating for hours.
const MAX_SUBSTEPS_PER_STEP: f64 = 1e7;

impl Plant {
    /// Error when an output is not finite (extreme parameter values can overflow the contact
    /// forces): a master must never read inf or NaN with fmi2OK.
    fn outputs_status(&self, log: &mut dyn Logger) -> Status {
        let info = Plant::info();
        match info
            .variables
            .iter()
            .find(|v| v.causality == legsim_model::Causality::Output && !(v.get)(self).is_finite())
        {
            Some(v) => {
                log.error(format_args!(
                    "output {} is not finite ({}): check the contact and actuator parameters",
                    v.name,
                    (v.get)(self)
                ));
                Status::Error
            }
            None => Status::Ok,
        }
    }
}

impl Plant {
    /// A quantity of the neuromuscular subject, 0 without it.
    fn subject_output(&self, f: impl Fn(&neuromuscular_subject::walker::Walker) -> f64) -> f64 {
        self.amputee.as_ref().map_or(0.0, |a| f(a.walker()))
    }
}

/// The neuromuscular subject's gains ([`Gains::NAMES`]), element by element: the committed
/// amputee gains until one is set.
struct SubjectGain;

impl ElementAccess<Plant> for SubjectGain {
    fn get<const I: usize>(m: &Plant) -> f64 {
        Gains::GET[I](
            &m.params
                .subject_gains
                .unwrap_or_else(neuromuscular_subject::gains::amputee),
        )
    }

    fn set<const I: usize>(m: &mut Plant, x: f64) -> Result<(), String> {
        let gains = m
            .params
            .subject_gains
            .get_or_insert_with(neuromuscular_subject::gains::amputee);
        Gains::SET[I](gains, x);
        Ok(())
    }
}

/// The subject's gains as fixed parameters `gain_<name>` from value reference `first` on,
/// their start values the committed amputee gains (subject/gains/amputee.json).
fn gain_parameters(first: u32) -> Vec<(u32, Variable<Plant>)> {
    let start = neuromuscular_subject::gains::amputee().values();
    (0..)
        .zip(element_accessors::<Plant, SubjectGain>(
            neuromuscular_subject::reflex::COUNT,
        ))
        .map(|(i, (get, set))| {
            let variable = Variable::real(
                Gains::PARAMETER_NAMES[i],
                Causality::Parameter,
                Variability::Fixed,
                get,
            )
            .start(start[i])
            .setter(set)
            .min(0.0)
            .description(
                "a reflex or supraspinal gain of the neuromuscular subject (subject = 2; \
                 neuromuscular-subject's README names each); start: the committed amputee gains, \
                 found with an ideal biological ankle",
            );
            (first + i as u32, variable)
        })
        .collect()
}

/// The activation of unit `M` (in `Muscle` order) on side `S` (in `Side` order), 0 without the
/// neuromuscular subject.
fn activation<const S: usize, const M: usize>(m: &Plant) -> f64 {
    m.subject_output(|w| w.muscles()[S][M].activation)
}

fn output(
    name: &'static str,
    unit: Option<&'static str>,
    get: fn(&Plant) -> f64,
) -> Variable<Plant> {
    let v = Variable::real(name, Causality::Output, Variability::Continuous, get);
    match unit {
        Some(u) => v.unit(u),
        None => v,
    }
}

/// A fixed Integer parameter, a code in `0..=max`. The codes are declared here, the other
/// parameters in their blocks ([`crate::parameters`]): a code's setter maps it to an
/// enumeration and refuses the others by name, which a generated field write cannot.
fn code(
    name: &'static str,
    description: &'static str,
    start: f64,
    max: f64,
    get: Getter<Plant>,
    set: Setter<Plant>,
) -> Variable<Plant> {
    Variable::integer(name, Causality::Parameter, Variability::Fixed, get)
        .description(description)
        .start(start)
        .min(0.0)
        .max(max)
        .setter(set)
}

/// `subject`: 2 with the neuromuscular amputee, else the residual limb's code.
fn subject_code(p: &Parameters) -> f64 {
    if p.neuromuscular {
        2.0
    } else {
        p.walker.mode.code()
    }
}

static INFO: LazyLock<ModelInfo<Plant>> = LazyLock::new(|| {
    const D: Parameters = Parameters::DEFAULT;
    let rig = code(
        "rig",
        "test rig: 0 treadmill walking, 1 quiet standing (belt stopped), 2 foot hanging free",
        D.rig.code(),
        2.0,
        |m| m.params.rig.code(),
        |m, v| {
            m.params.rig =
                Rig::from_code(v as i64).ok_or(format!("rig must be 0, 1 or 2, got {v}"))?;
            Ok(())
        },
    );
    let variability = code(
        "variability",
        "1: seeded human variability (stride times with stride_time_cv, heel load-cell noise heel_force_noise); 0: every stride nominal, the heel read exactly",
        f64::from(u8::from(D.variability.enabled)),
        1.0,
        |m| f64::from(u8::from(m.params.variability.enabled)),
        |m, v| {
            m.params.variability.enabled = match v as i64 {
                0 => false,
                1 => true,
                _ => return Err(format!("variability must be 0 or 1, got {v}")),
            };
            Ok(())
        },
    );
    let seed = code(
        "seed",
        "seed of the human variability: the same seed gives the same run bit for bit",
        D.variability.seed as f64,
        f64::from(i32::MAX),
        |m| m.params.variability.seed as f64,
        |m, v| {
            m.params.variability.seed = v as u64;
            Ok(())
        },
    );
    let residual_limb = code(
        "residual_limb",
        "residual limb: 0 prescribed (thigh angle imposed, hip fixed horizontally), 1 walker (thigh and hip x driven by the subject's hip impedance and the handrail)",
        D.walker.mode.code(),
        1.0,
        |m| m.params.walker.mode.code(),
        |m, v| {
            m.params.walker.mode = ResidualLimb::from_code(v as i64)
                .ok_or(format!("residual_limb must be 0 or 1, got {v}"))?;
            m.params.neuromuscular = false;
            Ok(())
        },
    );
    let subject = code(
        "subject",
        "who wears the prosthesis: 0 the prescribed residual limb (as residual_limb = 0), 1 the held walker (as residual_limb = 1), 2 the neuromuscular amputee (Geyer and Herr 2010's body, muscles and reflexes, amputated as in Thatte and Geyer 2016; balances itself on the belt)",
        subject_code(&D),
        2.0,
        |m| subject_code(&m.params),
        |m, v| {
            match v as i64 {
                2 => m.params.neuromuscular = true,
                code => {
                    m.params.walker.mode = ResidualLimb::from_code(code)
                        .ok_or(format!("subject must be 0, 1 or 2, got {v}"))?;
                    m.params.neuromuscular = false;
                }
            }
            Ok(())
        },
    );
    let gait_pattern = code(
        "gait_pattern",
        "normative stride of the residual limb: 0 Winter 2009 (1.43 m/s adult, stance 0.609), 1 Schwartz 2008 VerySlow (stance 0.68), 2 Schwartz 2008 Slow (stance 0.62, the group matching 0.7 m/s at 1.70 m)",
        D.pattern.code(),
        2.0,
        |m| m.params.pattern.code(),
        |m, v| {
            m.params.pattern = Pattern::from_code(v as i64)
                .ok_or(format!("gait_pattern must be 0, 1 or 2, got {v}"))?;
            Ok(())
        },
    );
    // Every variable at its value reference: these, then the Real parameters of the blocks.
    let mut placed: Vec<(u32, Variable<Plant>)> = Vec::with_capacity(128);
    placed.extend(placed_from(0, [
        Variable::real("ankle_torque", Causality::Input, Variability::Continuous, |m: &Plant| m.command)
            .description("commanded ankle torque, plantarflexor positive")
            .unit("N.m")
            .start(0.0)
            .setter(|m, v| {
                if !v.is_finite() {
                    return Err(format!("ankle_torque must be finite, got {v}"));
                }
                m.command = v;
                Ok(())
            }),
        output("ankle_angle", Some("rad"), |m| m.out.ankle_angle)
            .description("prosthetic ankle angle, dorsiflexion positive (0: sole perpendicular to the shank)"),
        output("ankle_velocity", Some("rad/s"), |m| m.out.ankle_velocity)
            .description("prosthetic ankle angular velocity, dorsiflexion positive"),
        output("heel_force", Some("N"), |m| m.out.heel_force)
            .description("normal (vertical) contact force at the heel point, as a heel load cell reads it"),
        output("toe_force", Some("N"), |m| m.out.toe_force)
            .description("normal (vertical) contact force at the toe point"),
        output("grf_x", Some("N"), |m| m.out.grf[0])
            .description("ground reaction force on the foot along the walking direction"),
        output("grf_y", Some("N"), |m| m.out.grf[1]).description("vertical ground reaction force on the foot, up positive"),
        output("ankle_power", Some("W"), |m| -m.out.applied_torque * m.out.ankle_velocity)
            .description("-applied_torque * ankle_velocity, positive = generation"),
        output("applied_torque", Some("N.m"), |m| m.out.applied_torque)
            .description("torque reaching the joint after lag, saturation and friction, plantarflexor positive"),
        output("foot_clearance", Some("m"), |m| m.out.foot_clearance)
            .description("height of the lowest foot point above the belt (negative: contact compression)"),
        output("gait_phase", None, |m| m.out.phase)
            .description("phase of the prescribed gait in [0, 1), 0 at its heel strike"),
        output("knee_angle", Some("rad"), |m| m.out.knee_angle).description("knee angle, flexion positive"),
        output("knee_velocity", Some("rad/s"), |m| m.out.knee_velocity).description("knee angular velocity"),
        output("knee_torque", Some("N.m"), |m| m.out.knee_torque)
            .description("knee controller torque on the shank, flexion positive"),
        output("knee_reference", Some("rad"), |m| m.out.knee_reference)
            .description("reference knee angle the knee controller tracks"),
        output("hip_height", Some("m"), |m| m.out.hip_height).description("hip joint height above the belt"),
        output("hip_velocity", Some("m/s"), |m| m.out.hip_velocity).description("hip vertical velocity"),
        output("hip_reference", Some("m"), |m| m.out.hip_reference)
            .description("reference hip height; the intact leg's rest length is this plus its extension"),
        output("thigh_angle", Some("rad"), |m| m.out.thigh_angle)
            .description("thigh segment angle (simulated with residual_limb = 1, prescribed with 0), counter-clockwise from the walking direction (pi/2 vertical)"),
        output("thigh_velocity", Some("rad/s"), |m| m.out.thigh_velocity).description("thigh angular velocity"),
        output("intact_force", Some("N"), |m| m.out.intact_force)
            .description("vertical force of the intact leg on the body"),
        output("foot_angle", Some("rad"), |m| m.out.foot_angle)
            .description("sole angle to the belt, toe up positive"),
        output("foot_velocity_x", Some("m/s"), |m| m.out.foot_velocity_x)
            .description("horizontal velocity of the sole's midpoint in the lab frame"),
        output("socket_force", Some("N"), |m| m.out.socket_force)
            .description("compressive force in the socket/pylon compliance (0 with a rigid socket)"),
        output("socket_compression", Some("m"), |m| m.out.socket_compression)
            .description("how far the body has sunk into the socket/pylon compliance"),
    ]));
    placed.extend(placed_from(30, [rig]));
    placed.extend(placed_from(55, [residual_limb, gait_pattern]));
    // Appended after every earlier variable, so no value reference of 0.2.0 moves.
    placed.extend(placed_from(61, [
        output("thigh_reference", Some("rad"), |m| m.out.thigh_reference)
            .description("reference thigh angle of the subject's hip drive (the prescribed angle with residual_limb = 0)"),
        output("hip_torque", Some("N.m"), |m| m.out.hip_torque)
            .description("subject's hip torque on the thigh, counter-clockwise (flexion) positive: learned feedforward plus hip impedance with residual_limb = 1, the residual thigh's muscles and soft limit with subject = 2 (0 with residual_limb = 0)"),
        output("hip_x", Some("m"), |m| m.out.hip_x)
            .description("hip position along the walking direction (0 with residual_limb = 0)"),
        output("handrail_force", Some("N"), |m| m.out.handrail_force)
            .description("horizontal force of the handrail hold on the hip (0 with residual_limb = 0)"),
        variability,
        seed,
    ]));
    // The reference device and the human variability (0.3.0), after every 0.2.0 variable.
    placed.extend(placed_from(79, [
        output("stop_torque", Some("N.m"), |m| m.out.stop_torque)
            .description("torque of the ankle's range-of-motion stops on the foot, plantarflexor positive (0 inside the range)"),
        output("motor_current", Some("A"), |m| m.out.motor_current)
            .description("motor current for the torque the drive delivers"),
        output("motor_voltage", Some("V"), |m| m.out.motor_voltage)
            .description("motor terminal voltage: winding drop plus back-EMF"),
        output("drive_limited", None, |m| if m.state.drive_limited { 1.0 } else { 0.0 })
            .description("1 if the drive's voltage or current envelope cut the torque during the last step, else 0"),
        output("electrical_energy", Some("J"), |m| m.state.energy.electrical)
            .description("energy drawn from the bus since the start (negative: regenerated)"),
        output("motor_work", Some("J"), |m| m.state.energy.motor)
            .description("work of the delivered motor torque on the joint since the start"),
        output("copper_loss", Some("J"), |m| m.state.energy.copper)
            .description("energy lost in the motor winding since the start"),
        output("friction_loss", Some("J"), |m| m.state.energy.friction)
            .description("energy dissipated by the joint friction since the start"),
        output("stop_work", Some("J"), |m| m.state.energy.stops)
            .description("work of the range-of-motion stops on the foot since the start (negative: absorbed)"),
    ]));
    // The knee's range of motion (0.4.0), after every 0.3.0 variable.
    placed.extend(placed_from(90, [
        output("knee_stop_torque", Some("N.m"), |m| m.out.knee_stop_torque)
            .description("torque of the knee's range-of-motion stops on the shank, extension positive (0 inside the range)"),
    ]));
    // The neuromuscular subject (0.5.0), after every 0.4.0 variable.
    placed.extend(placed_from(91, [
        subject,
        output("trunk_pitch", Some("rad"), |m| m.subject_output(|w| w.q()[PITCH]))
            .description("trunk (head-arms-trunk) pitch, forward lean positive (subject = 2; 0 otherwise: the trunk is upright)"),
        output("hip_angle", Some("rad"), |m| m.subject_output(|w| w.q()[Joint::Hip.index(Side::Right)]))
            .description("prosthetic-side hip flexion, thigh from the trunk (subject = 2; 0 otherwise)"),
        output("intact_hip_angle", Some("rad"), |m| m.subject_output(|w| w.q()[Joint::Hip.index(Side::Left)]))
            .description("intact-side hip flexion, thigh from the trunk (subject = 2; 0 otherwise)"),
        output("intact_knee_angle", Some("rad"), |m| m.subject_output(|w| w.q()[Joint::Knee.index(Side::Left)]))
            .description("intact knee flexion (subject = 2; 0 otherwise)"),
        output("intact_ankle_angle", Some("rad"), |m| m.subject_output(|w| w.q()[Joint::Ankle.index(Side::Left)]))
            .description("intact ankle dorsiflexion, 0 with the sole perpendicular to the shank (subject = 2; 0 otherwise)"),
        output("intact_grf_x", Some("N"), |m| m.subject_output(|w| w.grf()[Side::Left as usize][0]))
            .description("ground reaction on the intact foot along the walking direction (subject = 2; 0 otherwise)"),
        output("intact_grf_y", Some("N"), |m| m.subject_output(|w| w.grf()[Side::Left as usize][1]))
            .description("vertical ground reaction on the intact foot (subject = 2; 0 otherwise: see intact_force)"),
        output("walking_speed", Some("m/s"), |m| m.subject_output(|w| w.u()[X] + w.belt_speed))
            .description("the hip's speed over the belt surface (subject = 2; 0 otherwise)"),
        output("activation_sol", None, activation::<1, 0>)
            .description("activation of the intact soleus, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_ta", None, activation::<1, 1>)
            .description("activation of the intact tibialis anterior, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_gas", None, activation::<1, 2>)
            .description("activation of the intact gastrocnemius, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_vas", None, activation::<1, 3>)
            .description("activation of the intact vasti, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_ham", None, activation::<1, 4>)
            .description("activation of the intact hamstrings, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_glu", None, activation::<1, 5>)
            .description("activation of the intact gluteus maximus, 0.01-1 (subject = 2; 0 otherwise)"),
        output("activation_hfl", None, activation::<1, 6>)
            .description("activation of the intact hip flexors, 0.01-1 (subject = 2; 0 otherwise)"),
        output("residual_activation_ham", None, activation::<0, 4>)
            .description("activation of the residual (hip-only) hamstrings, 0.01-1 (subject = 2; 0 otherwise)"),
        output("residual_activation_glu", None, activation::<0, 5>)
            .description("activation of the residual gluteus maximus, 0.01-1 (subject = 2; 0 otherwise)"),
        output("residual_activation_hfl", None, activation::<0, 6>)
            .description("activation of the residual hip flexors, 0.01-1 (subject = 2; 0 otherwise)"),
    ]));
    placed.extend(Parameters::declared());
    placed.extend(ActuatorParameters::declared());
    placed.extend(MotorParameters::declared());
    placed.extend(StopParameters::declared());
    placed.extend(KneeRange::declared());
    placed.extend(ContactParameters::declared());
    placed.extend(KneeParameters::declared());
    placed.extend(IntactParameters::declared());
    placed.extend(SocketParameters::declared());
    placed.extend(VariabilityParameters::declared());
    placed.extend(WalkerParameters::declared());
    let first_gain = placed.len() as u32;
    placed.extend(gain_parameters(first_gain));
    // The whole body's loads (0.7.0), after every 0.6.0 variable: what an inverse dynamics of
    // the whole body needs (the intact foot's contact points) and gives back (its joints).
    placed.extend(placed_from(placed.len() as u32, [
        output("intact_heel_force", Some("N"), |m| m.subject_output(|w| w.point_forces()[Side::Left as usize][0][1]))
            .description("vertical contact force at the intact foot's heel point (subject = 2; 0 otherwise)"),
        output("intact_ball_force", Some("N"), |m| m.subject_output(|w| w.point_forces()[Side::Left as usize][1][1]))
            .description("vertical contact force at the intact foot's ball point (subject = 2; 0 otherwise)"),
        output("intact_hip_torque", Some("N.m"), |m| m.subject_output(|_| m.out.intact_joint_torques[Joint::Hip as usize]))
            .description("the intact hip's muscle and soft-limit torque on the thigh, flexion positive (subject = 2; 0 otherwise)"),
        output("intact_knee_torque", Some("N.m"), |m| m.subject_output(|_| m.out.intact_joint_torques[Joint::Knee as usize]))
            .description("the intact knee's muscle and soft-limit torque on the shank, flexion positive (subject = 2; 0 otherwise)"),
        output("intact_ankle_torque", Some("N.m"), |m| m.subject_output(|_| -m.out.intact_joint_torques[Joint::Ankle as usize]))
            .description("the intact ankle's muscle and soft-limit torque on the foot, plantarflexor positive as applied_torque (subject = 2; 0 otherwise)"),
    ]));
    let variables = in_value_reference_order(placed);
    ModelInfo {
        model_identifier: "ProsthesisPlant",
        model_name: "ProsthesisPlant",
        description: "Planar powered transfemoral prosthesis (Open-Source Leg ankle drive with its speed-torque envelope and range-of-motion stops, PD-controlled knee) on a treadmill, residual limb prescribed from a normative stride or walking under the subject's hip impedance (residual_limb), gait2d foot contact, seeded human variability",
        author: "legsim contributors",
        // The model's interface version, not the crate's: the newest of its releases.
        version: legsim_model::current_version(crate::releases::RELEASES),
        copyright: "legsim contributors",
        license: "MIT OR Apache-2.0",
        log_categories: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 13.0,
            tolerance: None,
            step_size: 1e-3,
        },
        can_handle_variable_communication_step_size: true,
        provides_directional_derivative: true,
        documentation_html: include_str!("documentation.html"),
        variables,
    }
});
