//! The plant's parameters, each declared once with `legsim_model::parameters!`: its default
//! (the start value), its value reference and its FMI declaration in one entry. A setter only
//! stores the value; `Parameters::physics` is the one place that builds the physics from
//! them. The blocks keep the field names of the physics structs in the FMU state (`serde`
//! renames), so a state saved before they existed still loads.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::actuator::Actuator;
use crate::anthropometry::{SegmentOverrides, leg_geometry};
use crate::contact::ContactLaw;
use crate::drive::DcMotor;
use crate::gait_reference::{GaitScaling, Pattern};
use crate::stops::RangeOfMotion;
use crate::support::{IntactGeometry, IntactLeg, KneeController, Socket};
use crate::system::{GRAVITY, Physics, Rig, gait_scaling, intact_geometry};
use crate::variability::HumanVariability;
use crate::walker::{Feedforward, ResidualLimb, Walker};

/// The Open-Source Leg's ankle range of motion, +-30 deg either way of neutral (rad).
const OSL_ANKLE_RANGE: f64 = 30.0 * PI / 180.0;
/// The Open-Source Leg's knee range of motion, 0 to 120 deg (its hardware specifications).
const OSL_KNEE_FLEXION: f64 = 120.0 * PI / 180.0;

legsim_model::parameters! {
    /// The user-settable constants (all `fixed`, set before initialisation, except the tunable
    /// `stride_period` and `belt_speed`): the body, the treadmill and the prosthetic segments
    /// here, the other parts in their blocks. The Integer parameters (`rig`, `gait_pattern` and
    /// the codes in the blocks) are declared by hand in `plant.rs`: the macro declares Reals.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Parameters: DEFAULT {
        pub belt_speed: f64 = 0.7 => 25, Tunable
            .description("treadmill speed (the belt runs at -belt_speed under the hip); tunable: the gait's scaling follows a change within about one stride")
            .unit("m/s").min(0.0).max(3.0),
        pub body_mass: f64 = 68.0 => 26, Fixed
            .description("subject body mass")
            .unit("kg").min(20.0).max(250.0),
        pub body_height: f64 = 1.70 => 27, Fixed
            .description("subject body height")
            .unit("m").min(1.0).max(2.3),
        pub stride_period: f64 = 1.3 => 28, Tunable
            .description("period of the prescribed gait; tunable: the phase integrates dt/stride_period, so it stays continuous when this changes during a run")
            .unit("s").min(0.5).max(4.0),
        pub limb_length_offset: f64 = 0.0 => 29, Fixed
            .description("prosthetic shank lengthening (+) or shortening (-)")
            .unit("m").min(-0.2).max(0.2),
        pub rig: Rig = Rig::Walking,
        pub initial_ankle_angle: f64 = 0.0 => 31, Fixed
            .description("ankle angle at the start (rig 2: deflection from the hanging equilibrium)")
            .unit("rad").min(-1.0).max(1.0),
        /// Zero selects Winter's table value (so do the other segment parameters).
        pub shank_mass: f64 = 0.0 => 32, Fixed
            .description("prosthetic shank mass; 0 = Winter's 0.0465 body_mass")
            .unit("kg").min(0.0).max(30.0),
        pub shank_inertia: f64 = 0.0 => 33, Fixed
            .description("shank inertia about its COM; 0 = Winter (radius of gyration 0.302 L)")
            .unit("kg.m2").min(0.0).max(2.0),
        pub foot_mass: f64 = 0.0 => 34, Fixed
            .description("prosthetic foot mass; 0 = Winter's 0.0145 body_mass")
            .unit("kg").min(0.0).max(10.0),
        pub foot_inertia: f64 = 0.0 => 35, Fixed
            .description("foot inertia about its COM; 0 = Winter (radius of gyration 0.475 foot length)")
            .unit("kg.m2").min(0.0).max(0.5),
        pub actuator: ActuatorParameters = ActuatorParameters::DEFAULT,
        pub stops: StopParameters = StopParameters::DEFAULT,
        /// The knee's range of motion; its stops share the ankle stops' stiffness and damping.
        pub knee_range: KneeRange = KneeRange::DEFAULT,
        pub contact: ContactParameters = ContactParameters::DEFAULT,
        pub knee: KneeParameters = KneeParameters::DEFAULT,
        pub intact: IntactParameters = IntactParameters::DEFAULT,
        pub socket: SocketParameters = SocketParameters::DEFAULT,
        pub variability: VariabilityParameters = VariabilityParameters::DEFAULT,
        pub max_substep: f64 = 2e-4 => 54, Fixed
            .description("largest internal integration step")
            .unit("s").min(1e-6).max(1e-3),
        /// The residual limb: prescribed, or the walker with its hip impedance and handrail (the
        /// walker's feedforward is learned at configuration).
        pub walker: WalkerParameters = WalkerParameters::DEFAULT,
        /// The normative stride the residual limb follows (reference or prescribed motion).
        pub pattern: Pattern = Pattern::Winter,
        /// `subject = 2`: the neuromuscular amputee wears the prosthesis ([`crate::amputee`]); the
        /// residual-limb settings then do not apply.
        #[serde(default)]
        pub neuromuscular: bool = false,
        /// The neuromuscular subject's reflex gains; `None`: the committed amputee gains
        /// (`neuromuscular_subject::gains::amputee`). Not an FMI variable: set through
        /// [`crate::Plant::set_subject_gains`] (the optimisation of the gains does).
        #[serde(default)]
        pub subject_gains: Option<neuromuscular_subject::reflex::Gains> = None,
    }
}

legsim_model::parameters! {
    /// The ankle actuator: torque lag, saturation and joint friction ([`Actuator`]), on its
    /// drive.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct ActuatorParameters: DEFAULT {
        pub time_constant: f64 = 1.0 / (2.0 * PI * 18.0) => 36, Fixed
            .named("actuator_time_constant")
            .description("first-order torque lag, 1/(2 pi 18 Hz)")
            .unit("s").min(0.0).max(1.0),
        pub torque_limit: f64 = 150.0 => 37, Fixed
            .named("actuator_torque_limit")
            .description("actuator peak torque (command saturation)")
            .unit("N.m").min(0.1).max(1000.0),
        pub viscous_friction: f64 = 0.5 => 38, Fixed
            .named("actuator_viscous_friction")
            .description("viscous friction at the joint")
            .unit("N.m.s/rad").min(0.0).max(100.0),
        pub coulomb_friction: f64 = 2.6 => 39, Fixed
            .named("actuator_coulomb_friction")
            .description("Coulomb friction at the joint (tanh-regularised)")
            .unit("N.m").min(0.0).max(100.0),
        pub friction_velocity: f64 = 0.05 => 40, Fixed
            .named("actuator_friction_velocity")
            .description("regularisation speed of the Coulomb friction")
            .unit("rad/s").min(1e-4).max(10.0),
        pub reflected_inertia: f64 = 0.0 => 41, Fixed
            .description("motor and transmission inertia at the joint; 0 = rotor_inertia * transmission_ratio^2")
            .unit("kg.m2").min(0.0).max(2.0),
        pub motor: MotorParameters = MotorParameters::DEFAULT,
    }
}

legsim_model::parameters! {
    /// The Open-Source Leg's ankle drive ([`DcMotor`]; fmu-plant/README.md, *Reference device*,
    /// for the source of each number). Its rotor inertia is not published: an assumption that
    /// keeps the earlier 0.05 kg.m^2 at the joint. (The drive, the stops and the variability
    /// came with 0.3.0: their references follow every 0.2.0 variable.)
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct MotorParameters: DEFAULT {
        pub torque_constant: f64 = 0.14 => 69, Fixed
            .named("motor_torque_constant")
            .description("motor torque constant kt (= back-EMF constant); default: the Open-Source Leg's")
            .unit("N.m/A").min(1e-3).max(10.0),
        pub resistance: f64 = 0.376 => 70, Fixed
            .named("motor_resistance")
            .description("motor winding resistance")
            .unit("Ohm").min(1e-3).max(100.0),
        pub bus_voltage: f64 = 33.3 => 71, Fixed
            .description("supply voltage available to the motor: bounds the speed-torque envelope")
            .unit("V").min(1.0).max(1000.0),
        pub current_limit: f64 = 25.0 => 72, Fixed
            .named("motor_current_limit")
            .description("largest motor current the drive lets through")
            .unit("A").min(0.01).max(1000.0),
        pub ratio: f64 = 41.5 => 73, Fixed
            .named("transmission_ratio")
            .description("motor speed over joint speed")
            .min(1.0).max(1000.0),
        pub rotor_inertia: f64 = 0.05 / (41.5 * 41.5) => 74, Fixed
            .description("rotor inertia about the motor axis")
            .unit("kg.m2").min(0.0).max(0.1),
    }
}

legsim_model::parameters! {
    /// The ankle's range-of-motion stops ([`RangeOfMotion`]); the knee's share their stiffness
    /// and damping.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct StopParameters: DEFAULT {
        pub lower: f64 = -OSL_ANKLE_RANGE => 75, Fixed
            .named("ankle_plantarflexion_limit")
            .description("most plantarflexed ankle angle before the hard stop (negative)")
            .unit("rad").min(-1.5).max(0.0),
        pub upper: f64 = OSL_ANKLE_RANGE => 76, Fixed
            .named("ankle_dorsiflexion_limit")
            .description("most dorsiflexed ankle angle before the hard stop")
            .unit("rad").min(0.0).max(1.5),
        pub stiffness: f64 = 1e4 => 77, Fixed
            .named("stop_stiffness")
            .description("hard-stop stiffness past the range of motion")
            .unit("N.m/rad").min(0.0).max(1e6),
        pub damping: f64 = 1.0 => 78, Fixed
            .named("stop_damping")
            .description("hard-stop Hunt-Crossley damping (s/rad): relative torque increase per rad/s of penetration")
            .min(0.0).max(100.0),
    }
}

legsim_model::parameters! {
    /// The knee joint's mechanical range of motion (rad, flexion positive; 0.4.0, after every
    /// 0.3.0 variable).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct KneeRange: DEFAULT {
        /// Full extension: the extension stop.
        pub extension: f64 = 0.0 => 88, Fixed
            .named("knee_extension_limit")
            .description("knee angle at full extension: the knee's extension stop (flexion positive); its stops use stop_stiffness and stop_damping")
            .unit("rad").min(-0.5).max(0.5),
        /// The flexion stop.
        pub flexion: f64 = OSL_KNEE_FLEXION => 89, Fixed
            .named("knee_flexion_limit")
            .description("knee angle of the knee's flexion stop")
            .unit("rad").min(0.5).max(3.0),
    }
}

legsim_model::parameters! {
    /// The foot-belt contact ([`ContactLaw`], gait2d's).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct ContactParameters: DEFAULT {
        pub stiffness: f64 = 2.4e8 => 42, Fixed
            .named("contact_stiffness")
            .description("contact stiffness kc of gait2d's cubic law (N/m^3); default: a prosthetic hindfoot, 47.5 N/mm secant at body weight")
            .min(1e4).max(1e10),
        pub damping: f64 = 0.85 => 43, Fixed
            .named("contact_damping")
            .description("contact damping cc of gait2d's law (s/m)")
            .min(0.0).max(10.0),
        pub friction: f64 = 1.0 => 44, Fixed
            .named("friction_coefficient")
            .description("foot-belt friction coefficient mu")
            .min(0.0).max(5.0),
        pub slip_velocity: f64 = 0.01 => 45, Fixed
            .named("friction_velocity")
            .description("gait2d friction regularisation speed vs")
            .unit("m/s").min(1e-4).max(1.0),
    }
}

legsim_model::parameters! {
    /// The knee's PD controller ([`KneeController`]).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct KneeParameters: DEFAULT {
        pub stiffness: f64 = 1000.0 => 46, Fixed
            .named("knee_stiffness")
            .description("knee controller proportional gain")
            .unit("N.m/rad").min(0.0).max(1e5),
        pub damping: f64 = 15.0 => 47, Fixed
            .named("knee_damping")
            .description("knee controller derivative gain")
            .unit("N.m.s/rad").min(0.0).max(1e3),
        pub torque_limit: f64 = 150.0 => 48, Fixed
            .named("knee_torque_limit")
            .description("knee controller torque limit")
            .unit("N.m").min(0.1).max(1000.0),
    }
}

legsim_model::parameters! {
    /// The intact leg's spring ([`IntactLeg`]).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct IntactParameters: DEFAULT {
        pub stiffness: f64 = 19_000.0 => 49, Fixed
            .named("intact_stiffness")
            .description("intact leg spring stiffness (N/m), Geyer et al. 2006 range 10-20 kN/m")
            .min(0.0).max(1e6),
        pub damping: f64 = 1100.0 => 50, Fixed
            .named("intact_damping")
            .description("intact leg spring damping (N.s/m)")
            .min(0.0).max(1e5),
        pub standing_share: f64 = 0.5 => 51, Fixed
            .named("intact_standing_share")
            .description("share of body weight on the intact leg in quiet standing (rig 1)")
            .min(0.0).max(1.0),
    }
}

legsim_model::parameters! {
    /// The series socket/pylon compliance ([`Socket`]).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct SocketParameters: DEFAULT {
        pub stiffness: f64 = 100_000.0 => 52, Fixed
            .named("socket_stiffness")
            .description("series socket/pylon stiffness along the limb (N/m); 0 = rigid")
            .min(0.0).max(1e7),
        pub damping: f64 = 1000.0 => 53, Fixed
            .named("socket_damping")
            .description("series socket/pylon damping (N.s/m)")
            .min(0.0).max(1e5),
    }
}

legsim_model::parameters! {
    /// The seeded human variability ([`HumanVariability`]); `enabled` and `seed` are the
    /// Integer parameters `variability` and `seed`.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct VariabilityParameters: DEFAULT {
        pub enabled: bool = false,
        pub stride_time_cv: f64 = 0.03 => 67, Fixed
            .description("coefficient of variation of the stride time with variability on (young adults: below 0.03, higher when walking slowly; Beauchet et al. 2009)")
            .min(0.0).max(0.2),
        pub heel_force_noise: f64 = 2.0 => 68, Fixed
            .description("standard deviation of the heel load cell's noise with variability on")
            .unit("N").min(0.0).max(100.0),
        pub seed: u64 = 1,
    }
}

legsim_model::parameters! {
    /// The walker's hip impedance and handrail ([`Walker`]); `mode` is the Integer parameter
    /// `residual_limb`.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct WalkerParameters: DEFAULT {
        pub mode: ResidualLimb = ResidualLimb::Prescribed,
        pub hip_stiffness: f64 = 1000.0 => 57, Fixed
            .description("subject's hip impedance stiffness about the reference thigh angle (van der Kooij et al. 2022: 34-66 in swing)")
            .unit("N.m/rad").min(0.0).max(1e5),
        pub hip_damping: f64 = 40.0 => 58, Fixed
            .description("subject's hip impedance damping (van der Kooij et al. 2022: 1.9-4.6 in swing)")
            .unit("N.m.s/rad").min(0.0).max(1e4),
        pub handrail_stiffness: f64 = 2000.0 => 59, Fixed
            .description("horizontal stiffness of the handrail hold on the hip (N/m), an assumption")
            .min(0.0).max(1e6),
        pub handrail_damping: f64 = 700.0 => 60, Fixed
            .description("horizontal damping of the handrail hold on the hip (N.s/m), an assumption")
            .min(0.0).max(1e5),
        /// Not a parameter: always zero here (the physics' walker learns its own). Kept so
        /// that the FMU state keeps its shape.
        pub feedforward: Feedforward = Feedforward::ZERO,
    }
}

fn override_of(v: f64) -> Option<f64> {
    (v > 0.0).then_some(v)
}

impl Parameters {
    /// The segments' masses and inertias the parameters override (zero: Winter's table).
    pub(crate) fn segment_overrides(&self) -> SegmentOverrides {
        SegmentOverrides {
            shank_mass: override_of(self.shank_mass),
            shank_inertia: override_of(self.shank_inertia),
            foot_mass: override_of(self.foot_mass),
            foot_inertia: override_of(self.foot_inertia),
        }
    }

    /// The ankle drive of the parameters (the actuator block and its motor).
    pub fn actuator(&self) -> Actuator {
        let (a, m) = (&self.actuator, &self.actuator.motor);
        Actuator {
            time_constant: a.time_constant,
            torque_limit: a.torque_limit,
            viscous_friction: a.viscous_friction,
            coulomb_friction: a.coulomb_friction,
            friction_velocity: a.friction_velocity,
            reflected_inertia: a.reflected_inertia,
            motor: DcMotor {
                torque_constant: m.torque_constant,
                resistance: m.resistance,
                bus_voltage: m.bus_voltage,
                current_limit: m.current_limit,
                ratio: m.ratio,
                rotor_inertia: m.rotor_inertia,
            },
        }
    }

    /// The physics of the parameters: the one place that builds the physics structs and the
    /// derived constants from the blocks.
    pub(crate) fn physics(&self, start_time: f64) -> Physics {
        let overrides = self.segment_overrides();
        let leg_with =
            |offset: f64| leg_geometry(self.body_mass, self.body_height, offset, overrides);
        let s = &self.stops;
        let stops = RangeOfMotion {
            lower: s.lower,
            upper: s.upper,
            stiffness: s.stiffness,
            damping: s.damping,
        };
        let mut physics = Physics {
            rig: self.rig,
            leg: leg_with(0.0),
            actuator: self.actuator(),
            stops,
            knee_stops: RangeOfMotion {
                lower: self.knee_range.extension,
                upper: self.knee_range.flexion,
                ..stops
            },
            contact: ContactLaw {
                stiffness: self.contact.stiffness,
                damping: self.contact.damping,
                friction: self.contact.friction,
                slip_velocity: self.contact.slip_velocity,
            },
            knee: KneeController {
                stiffness: self.knee.stiffness,
                damping: self.knee.damping,
                torque_limit: self.knee.torque_limit,
            },
            intact: IntactLeg {
                stiffness: self.intact.stiffness,
                damping: self.intact.damping,
                standing_share: self.intact.standing_share,
            },
            socket: Socket {
                stiffness: self.socket.stiffness,
                damping: self.socket.damping,
            },
            gait: GaitScaling {
                stride_period: self.stride_period,
                thigh_excursion: 1.0,
                length_scale: 1.0,
                hip_offset: 0.0,
                pattern: self.pattern,
            },
            variability: HumanVariability {
                enabled: self.variability.enabled,
                stride_time_cv: self.variability.stride_time_cv,
                heel_force_noise: self.variability.heel_force_noise,
                seed: self.variability.seed,
            },
            belt_speed: self.belt_speed,
            intact_geometry: IntactGeometry::default(),
            body_weight: self.body_mass * GRAVITY,
            max_substep: self.max_substep,
            start_time,
            walker: Walker {
                mode: self.walker.mode,
                hip_stiffness: self.walker.hip_stiffness,
                hip_damping: self.walker.hip_damping,
                handrail_stiffness: self.walker.handrail_stiffness,
                handrail_damping: self.walker.handrail_damping,
                feedforward: self.walker.feedforward,
            },
        };
        // The hip reference belongs to the intact side: it is fitted to the nominal limb, and a
        // longer or shorter prosthesis then meets the belt early or late.
        physics.gait = gait_scaling(&physics, self.body_height);
        physics.intact_geometry = intact_geometry(&physics);
        physics.leg = leg_with(self.limb_length_offset);
        physics
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walker's parameters as the plant serialized them in an FMU state before the blocks
    /// (interface 0.5.0, the same GUID): they load, and serialize back byte for byte.
    const SAVED_BEFORE_THE_BLOCKS: &str = concat!(
        r#"{"belt_speed":0.8,"body_mass":75.0,"body_height":1.7,"stride_period":1.3,"limb_length_offset":0.0,"rig":"Walking","initial_ankle_angle":0.0,"shank_mass":0.0,"shank_inertia":0.0,"foot_mass":0.0,"foot_inertia":0.0,"#,
        r#""actuator":{"time_constant":0.01,"torque_limit":150.0,"viscous_friction":0.5,"coulomb_friction":2.6,"friction_velocity":0.05,"reflected_inertia":0.0,"motor":{"torque_constant":0.14,"resistance":0.4,"bus_voltage":33.3,"current_limit":25.0,"ratio":41.5,"rotor_inertia":0.00002903178980984178}},"#,
        r#""stops":{"lower":-0.5235987755982988,"upper":0.5235987755982988,"stiffness":10000.0,"damping":1.2},"#,
        r#""knee_range":{"extension":0.0,"flexion":2.0},"#,
        r#""contact":{"stiffness":240000000.0,"damping":0.9,"friction":1.0,"slip_velocity":0.01},"#,
        r#""knee":{"stiffness":1000.0,"damping":15.0,"torque_limit":150.0},"#,
        r#""intact":{"stiffness":19000.0,"damping":1000.0,"standing_share":0.5},"#,
        r#""socket":{"stiffness":90000.0,"damping":1000.0},"#,
        r#""variability":{"enabled":true,"stride_time_cv":0.04,"heel_force_noise":3.0,"seed":7},"#,
        r#""max_substep":0.0002,"#,
        r#""walker":{"mode":"Walker","hip_stiffness":900.0,"hip_damping":40.0,"handrail_stiffness":2000.0,"handrail_damping":700.0,"#,
        r#""feedforward":{"hip_torque":{"mean":0.0,"cos":[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0],"sin":[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]},"#,
        r#""horizontal_force":{"mean":0.0,"cos":[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0],"sin":[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]}}},"#,
        r#""pattern":"SchwartzSlow","neuromuscular":false,"subject_gains":null}"#,
    );

    #[test]
    fn an_fmu_state_saved_before_the_blocks_loads() {
        let p: Parameters = serde_json::from_str(SAVED_BEFORE_THE_BLOCKS).unwrap();
        assert_eq!(p.belt_speed, 0.8);
        assert_eq!(p.body_mass, 75.0);
        assert_eq!(p.actuator.time_constant, 0.01);
        assert_eq!(p.actuator.motor.resistance, 0.4);
        assert_eq!(p.stops.damping, 1.2);
        assert_eq!(p.knee_range.flexion, 2.0);
        assert_eq!(p.contact.damping, 0.9);
        assert_eq!(p.intact.damping, 1000.0);
        assert_eq!(p.socket.stiffness, 90_000.0);
        assert_eq!(p.variability.stride_time_cv, 0.04);
        assert_eq!(p.variability.heel_force_noise, 3.0);
        assert_eq!((p.variability.enabled, p.variability.seed), (true, 7));
        assert_eq!(p.walker.mode, ResidualLimb::Walker);
        assert_eq!(p.walker.hip_stiffness, 900.0);
        assert_eq!(p.pattern, Pattern::SchwartzSlow);
        assert_eq!(serde_json::to_string(&p).unwrap(), SAVED_BEFORE_THE_BLOCKS);
    }
}
