//! The assembled plant: prescribed limb, intact leg, knee controller, ankle actuator and
//! contact, integrated with the semi-implicit Euler of [`crate::integrator`].

use crate::actuator::Actuator;
use crate::anthropometry::{LegGeometry, WINTER_SUBJECT_HEIGHT};
use crate::contact::{ContactForce, ContactLaw};
use crate::dynamics::{
    ANKLE, ChainGeometry, ChainInertia, ChainKinematics, HIP, HIP_X, KNEE, MatN, NDOF, THIGH, VecN,
    gravity_and_inertial_force, kinetic_energy, mass_matrix, point_damping, point_force,
    potential_energy,
};
use crate::gait_reference::{GaitScaling, Harmonics, LimbMotion, Sample};
use crate::integrator::{Coordinate, Linearised, semi_implicit_euler, substeps};
use crate::stops::RangeOfMotion;
use crate::support::{IntactGeometry, IntactLeg, KneeController, Socket};
use crate::variability::HumanVariability;
use crate::walker::{Learning, ResidualLimb, Walker, nominal_ankle_torque};

pub const GRAVITY: f64 = 9.81;

/// The heel's static contact force (N) when the reference hip is at phase 0 with a neutral
/// ankle: the reference hip sits as far below the height at which the neutral heel just touches
/// as this load compresses the heel, so the prosthesis reaches the usual 20 N gait-event
/// threshold at the reference heel strike instead of after the contact has compressed. A force,
/// not a depth, so a stiffer heel is not pressed harder at the strike.
pub const HEEL_PRELOAD: f64 = 20.0;

/// What holds the residual limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Rig {
    /// Treadmill walking with Winter's stride (the experiment).
    Walking,
    /// Quiet standing: thigh vertical, knee reference straight, belt stopped, the intact leg
    /// carrying a fixed share of the weight.
    Standing,
    /// Limb held in the air (hip and knee locked, thigh vertical): the foot hangs free.
    Hanging,
}

impl Rig {
    pub fn from_code(code: i64) -> Option<Rig> {
        match code {
            0 => Some(Rig::Walking),
            1 => Some(Rig::Standing),
            2 => Some(Rig::Hanging),
            _ => None,
        }
    }
    pub fn code(self) -> f64 {
        match self {
            Rig::Walking => 0.0,
            Rig::Standing => 1.0,
            Rig::Hanging => 2.0,
        }
    }
}

/// All constants of one configured plant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Physics {
    pub rig: Rig,
    pub leg: LegGeometry,
    pub actuator: Actuator,
    /// The ankle's range-of-motion stops.
    pub stops: RangeOfMotion,
    /// The knee's range-of-motion stops (extension and flexion).
    pub knee_stops: RangeOfMotion,
    pub contact: ContactLaw,
    pub knee: KneeController,
    pub intact: IntactLeg,
    /// Series compliance between the body and the prosthesis (stiffness 0: rigid).
    pub socket: Socket,
    pub gait: GaitScaling,
    /// Stride-to-stride timing and sensor noise of the human side.
    pub variability: HumanVariability,
    pub belt_speed: f64,
    /// The intact leg's spring-mass geometry.
    pub intact_geometry: IntactGeometry,
    pub body_weight: f64,
    pub max_substep: f64,
    pub start_time: f64,
    /// The subject's hip drive and handrail (used when the residual limb is a walker).
    pub walker: Walker,
}

/// The continuous state.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct State {
    pub time: f64,
    /// `[y_hip, knee, ankle, phi, x_hip]`, see [`crate::dynamics`].
    pub q: VecN,
    pub u: VecN,
    /// Gait phase in [0, 1): integrates `dt / stride_period`, so it stays continuous when the
    /// (tunable) stride period changes during a run.
    pub phase: f64,
    /// Strides begun since the start (0 during the first).
    pub stride: u64,
    /// This stride's duration over the nominal `stride_period` (1 without variability).
    pub stride_scale: f64,
    /// The gait scaling in effect, `[thigh_excursion, hip_offset]`: follows the targets of
    /// [`Physics::gait`] with a first-order lag of one stride period when `stride_period` or
    /// `belt_speed` is changed during a run (equal to them otherwise).
    pub gait_shape: [f64; 2],
    /// Output of the actuator's torque lag (plantarflexor positive).
    pub motor_torque: f64,
    /// Height and vertical velocity of the body (hip joint) when the socket is compliant; the
    /// chain's top `q[HIP]` is then the socket. Unused with a rigid socket.
    pub body: [f64; 2],
    /// The drive's envelope cut the torque in some substep of the last step.
    pub drive_limited: bool,
    /// Energy flows integrated since the start.
    pub energy: EnergyLedger,
    /// Communication points reached since the start (indexes the heel sensor's noise).
    pub samples: u64,
}

/// Energy flows of the drive and the joint, integrated per substep since the start (J).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyLedger {
    /// Drawn from the bus, `integral v i dt` (negative: regenerated).
    pub electrical: f64,
    /// Lost in the winding, `integral R i^2 dt`.
    pub copper: f64,
    /// Done by the delivered motor torque on the joint, `integral tau (-ankle_velocity) dt`.
    pub motor: f64,
    /// Dissipated by the joint friction.
    pub friction: f64,
    /// Done by the range-of-motion stops on the foot (negative: they absorbed it).
    pub stops: f64,
}

/// Everything observable at one state.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    pub phase: f64,
    pub ankle_angle: f64,
    pub ankle_velocity: f64,
    pub applied_torque: f64,
    pub heel_force: f64,
    pub toe_force: f64,
    pub grf: [f64; 2],
    pub foot_clearance: f64,
    pub foot_angle: f64,
    pub foot_velocity_x: f64,
    pub knee_angle: f64,
    pub knee_velocity: f64,
    pub knee_torque: f64,
    pub knee_reference: f64,
    pub hip_height: f64,
    pub hip_velocity: f64,
    pub hip_reference: f64,
    pub thigh_angle: f64,
    pub thigh_velocity: f64,
    pub intact_force: f64,
    pub ankle_x: f64,
    /// Compressive force the socket carries (positive: it pushes the body up).
    pub socket_force: f64,
    /// Socket compression: how far the body has sunk relative to the prosthesis (m).
    pub socket_compression: f64,
    /// Torque of the range-of-motion stops on the foot, plantarflexor positive.
    pub stop_torque: f64,
    /// Torque of the knee's range-of-motion stops on the shank, extension positive.
    pub knee_stop_torque: f64,
    /// Motor current (A) and terminal voltage (V) for the delivered torque.
    pub motor_current: f64,
    pub motor_voltage: f64,
    /// The drive's envelope cuts the torque at this state.
    pub drive_limited: bool,
    /// Reference thigh angle (rad) and the subject's hip torque on the thigh (N·m, CCW).
    pub thigh_reference: f64,
    pub hip_torque: f64,
    /// Hip position along the walking direction (m) and the handrail's force on it (N).
    pub hip_x: f64,
    pub handrail_force: f64,
    /// The neuromuscular subject's intact (left) hip, knee and ankle torques, its muscles'
    /// and soft limits' (N·m, each increasing its coordinate:
    /// `neuromuscular_subject::walker::Walker::joint_torques`); zero for the other subjects.
    /// Kept here because they cost all the units' forces to compute: once per state, not per
    /// output read. (A state saved before this field reads zeros until its next step.)
    #[serde(default)]
    pub intact_joint_torques: [f64; 3],
}

fn add(a: &mut VecN, b: &VecN) {
    for i in 0..NDOF {
        a[i] += b[i];
    }
}

fn add_mat(a: &mut MatN, b: &MatN) {
    for i in 0..NDOF {
        for j in 0..NDOF {
            a[i][j] += b[i][j];
        }
    }
}

impl Physics {
    pub fn chain(&self) -> ChainGeometry {
        ChainGeometry {
            thigh_length: self.leg.thigh_length,
            thigh_com: self.leg.thigh_com,
            shank_length: self.leg.shank_length,
            shank_com: self.leg.shank_com,
            foot_com: self.leg.foot_com,
            heel: self.leg.heel,
            toe: self.leg.toe,
        }
    }

    /// True when the thigh and the hip's horizontal position are DOFs ([`crate::walker`]).
    pub fn is_walker(&self) -> bool {
        self.rig == Rig::Walking && self.walker.mode == ResidualLimb::Walker
    }

    /// True when the thigh angle is a DOF: the walker, and the hanging rig with
    /// `residual_limb = 1` (the thigh swings from a fixed hip, a free multiple pendulum).
    pub fn thigh_is_free(&self) -> bool {
        self.walker.mode == ResidualLimb::Walker && matches!(self.rig, Rig::Walking | Rig::Hanging)
    }

    /// The body's mass on the hip: everything but the prosthetic shank and foot, and but the
    /// residual thigh when that is a segment of its own (a free thigh).
    pub fn body_mass_on_hip(&self) -> f64 {
        if self.thigh_is_free() {
            self.leg.hip_mass - self.leg.thigh.mass
        } else {
            self.leg.hip_mass
        }
    }

    pub fn inertia(&self) -> ChainInertia {
        let walker = self.is_walker();
        let thigh = self.thigh_is_free();
        ChainInertia {
            // With a compliant socket the body is its own DOF and the chain's top is massless.
            hip_mass: if self.socket.is_rigid() {
                self.body_mass_on_hip()
            } else {
                0.0
            },
            body_x_mass: if walker { self.body_mass_on_hip() } else { 0.0 },
            thigh_mass: if thigh { self.leg.thigh.mass } else { 0.0 },
            thigh_inertia: if thigh { self.leg.thigh.inertia } else { 0.0 },
            shank_mass: self.leg.shank.mass,
            shank_inertia: self.leg.shank.inertia,
            foot_mass: self.leg.foot.mass,
            foot_inertia: self.leg.foot.inertia,
            reflected_inertia: self.actuator.reflected_inertia(),
        }
    }

    /// The gait scaling in effect at `s` (the targets' stride period, the state's shape).
    pub fn gait_in_effect(&self, s: &State) -> GaitScaling {
        GaitScaling {
            thigh_excursion: s.gait_shape[0],
            hip_offset: s.gait_shape[1],
            stride_period: self.stride_period(s),
            ..self.gait
        }
    }

    /// The duration of the stride under way: the nominal period, scaled by this stride's draw.
    pub fn stride_period(&self, s: &State) -> f64 {
        self.gait.stride_period * s.stride_scale
    }

    /// The limb's prescribed motion and references; static rigs hold the thigh vertical.
    pub fn limb_motion(&self, s: &State) -> LimbMotion {
        self.limb_motion_with(&self.gait_in_effect(s), s.phase)
    }

    fn limb_motion_with(&self, gait: &GaitScaling, phase: f64) -> LimbMotion {
        match self.rig {
            Rig::Walking => gait.motion_at(phase),
            Rig::Standing | Rig::Hanging => LimbMotion {
                phase,
                thigh: Sample {
                    value: std::f64::consts::FRAC_PI_2,
                    ..Sample::default()
                },
                ..LimbMotion::default()
            },
        }
    }

    fn belt_velocity(&self) -> f64 {
        match self.rig {
            Rig::Walking => -self.belt_speed,
            Rig::Standing | Rig::Hanging => 0.0,
        }
    }

    /// How each coordinate moves; `thigh_velocity` is the prescribed thigh's velocity at the
    /// end of the substep.
    fn coordinates(&self, thigh_velocity: f64) -> [Coordinate; NDOF] {
        use Coordinate::{Free, Locked, Prescribed};
        let mut c = [Free; NDOF];
        match self.rig {
            Rig::Hanging => {
                c[HIP] = Locked;
                c[KNEE] = Locked;
                if !self.thigh_is_free() {
                    c[THIGH] = Locked;
                }
                c[HIP_X] = Locked;
            }
            Rig::Standing => {
                c[THIGH] = Locked;
                c[HIP_X] = Locked;
            }
            Rig::Walking if self.is_walker() => {}
            Rig::Walking => {
                c[THIGH] = Prescribed {
                    velocity: thigh_velocity,
                };
                c[HIP_X] = Locked;
            }
        }
        c
    }

    /// The body's height and velocity: its own DOF with a compliant socket, else the chain's top.
    fn body_state(&self, s: &State) -> (f64, f64) {
        if self.socket.is_rigid() {
            (s.q[HIP], s.u[HIP])
        } else {
            (s.body[0], s.body[1])
        }
    }

    fn intact_force(&self, motion: &LimbMotion, hip: (f64, f64)) -> (f64, f64) {
        match self.rig {
            Rig::Walking => self.intact.walking_force(
                &self.intact_geometry,
                (motion.phase + 0.5).rem_euclid(1.0),
                hip,
                &motion.hip_height,
            ),
            Rig::Standing => (self.intact.standing_share * self.body_weight, 0.0),
            Rig::Hanging => (0.0, 0.0),
        }
    }

    /// Equations of motion linearised in the velocities, and the observables, at one state.
    pub fn evaluate(&self, s: &State) -> (Linearised, Snapshot) {
        let (sys, snapshot, _, _) = self.evaluate_with(s, s.u[THIGH]);
        (sys, snapshot)
    }

    /// As [`Physics::evaluate`], with the prescribed thigh's velocity at the substep's end, and
    /// the ankle's torques as applied (for the substep's energy ledger).
    fn evaluate_with(
        &self,
        s: &State,
        thigh_velocity: f64,
    ) -> (Linearised, Snapshot, AnkleTorques, LimbMotion) {
        let motion = self.limb_motion(s);
        let inertia = self.inertia();
        let kin = ChainKinematics::new(&self.chain(), &s.q, &s.u);
        let mut force = gravity_and_inertial_force(&kin, &inertia, GRAVITY);
        let mut damping = [[0.0; NDOF]; NDOF];

        let (mut hip_torque, mut handrail_force) = (0.0, 0.0);
        if self.is_walker() {
            let h = Harmonics::at(motion.phase);
            let (tau, d_tau) = self
                .walker
                .hip_torque(&h, &motion.thigh, s.q[THIGH], s.u[THIGH]);
            force[THIGH] += tau;
            damping[THIGH][THIGH] += d_tau;
            let (f, d_f) = self.walker.handrail_force(&h, s.q[HIP_X], s.u[HIP_X]);
            force[HIP_X] += f;
            damping[HIP_X][HIP_X] += d_f;
            (hip_torque, handrail_force) = (tau, f);
        }

        let (knee_torque, d_knee) = self.knee.torque(&motion.knee, s.q[KNEE], s.u[KNEE]);
        force[KNEE] += knee_torque;
        damping[KNEE][KNEE] += d_knee;
        let knee_stop = self.knee_stops.torque(s.q[KNEE], s.u[KNEE]);
        force[KNEE] -= knee_stop.torque;
        damping[KNEE][KNEE] -= knee_stop.d_torque;

        let drive = self.actuator.motor.deliver(s.motor_torque, s.u[ANKLE]);
        let (friction, d_friction) = self.actuator.friction(s.u[ANKLE]);
        let applied = drive.torque + friction;
        let stop = self.stops.torque(s.q[ANKLE], s.u[ANKLE]);
        force[ANKLE] -= applied + stop.torque;
        damping[ANKLE][ANKLE] -= drive.d_torque + d_friction + stop.d_torque;

        let belt = self.belt_velocity();
        let contact = |p: &crate::dynamics::PointMotion| -> ContactForce {
            self.contact.force(p.position[1], p.velocity, belt)
        };
        let heel = contact(&kin.heel);
        let toe = contact(&kin.toe);
        let body = self.body_state(s);
        let (intact, d_intact) = self.intact_force(&motion, body);
        let (socket_force, socket_compression) = if self.socket.is_rigid() {
            force[HIP] += intact;
            damping[HIP][HIP] += d_intact;
            (0.0, 0.0)
        } else {
            let f = self.socket.force(body, (s.q[HIP], s.u[HIP]));
            force[HIP] -= f;
            damping[HIP][HIP] -= self.socket.damping;
            (f, s.q[HIP] - body.0)
        };
        for (p, c) in [(&kin.heel, &heel), (&kin.toe, &toe)] {
            add(&mut force, &point_force(p, c.force));
            add_mat(&mut damping, &point_damping(p, &c.d_force));
        }

        let snapshot = Snapshot {
            phase: motion.phase,
            ankle_angle: s.q[ANKLE],
            ankle_velocity: s.u[ANKLE],
            applied_torque: applied,
            heel_force: heel.force[1],
            toe_force: toe.force[1],
            grf: [heel.force[0] + toe.force[0], heel.force[1] + toe.force[1]],
            foot_clearance: kin.heel.position[1].min(kin.toe.position[1]),
            foot_angle: kin.foot_angle,
            foot_velocity_x: 0.5 * (kin.heel.velocity[0] + kin.toe.velocity[0]),
            knee_angle: s.q[KNEE],
            knee_velocity: s.u[KNEE],
            knee_torque,
            knee_reference: motion.knee.value,
            hip_height: body.0,
            hip_velocity: body.1,
            hip_reference: motion.hip_height.value,
            thigh_angle: s.q[THIGH],
            thigh_velocity: s.u[THIGH],
            intact_force: intact,
            ankle_x: kin.ankle.position[0],
            socket_force,
            socket_compression,
            stop_torque: stop.torque,
            knee_stop_torque: knee_stop.torque,
            motor_current: self.actuator.motor.current(drive.torque),
            motor_voltage: self.actuator.motor.voltage(drive.torque, s.u[ANKLE]),
            drive_limited: drive.limited,
            thigh_reference: motion.thigh.value,
            hip_torque,
            hip_x: s.q[HIP_X],
            handrail_force,
            intact_joint_torques: [0.0; 3],
        };
        let sys = Linearised {
            mass: mass_matrix(&kin, &inertia),
            damping,
            force,
            coordinates: self.coordinates(thigh_velocity),
        };
        let ankle = AnkleTorques {
            drive,
            friction: (friction, d_friction),
            stop,
        };
        (sys, snapshot, ankle, motion)
    }

    /// Advances `state` by `step` with the command held; false if the solve failed.
    pub fn advance(&self, state: &mut State, command: f64, step: f64) -> bool {
        self.advance_observed(state, command, step, |_, _| {})
    }

    /// As [`Physics::advance`], calling `observe(phase, reaction)` after each substep with the
    /// phase at its start and the drive reactions of the held or prescribed coordinates.
    pub fn advance_observed(
        &self,
        state: &mut State,
        command: f64,
        step: f64,
        mut observe: impl FnMut(f64, &VecN),
    ) -> bool {
        let n = substeps(step, self.max_substep);
        let h = step / n as f64;
        let t0 = state.time;
        state.drive_limited = false;
        let prescribed = self.rig == Rig::Walking && !self.is_walker();
        for i in 0..n {
            let phase = state.phase;
            // The prescribed thigh's motion at the end of the substep.
            let next = if prescribed {
                let gait = self.gait_in_effect(state);
                let s1 = (phase + h / self.stride_period(state)).rem_euclid(1.0);
                Some(gait.thigh_motion_at(s1))
            } else {
                None
            };
            let (sys, _, ankle, motion) = self.evaluate_with(state, next.map_or(0.0, |t| t.d1));
            let w0 = state.u[ANKLE];
            let Some(reaction) = semi_implicit_euler(&mut state.q, &mut state.u, h, &sys) else {
                return false;
            };
            if let Some(t) = next {
                state.q[THIGH] = t.value;
                state.u[THIGH] = t.d1;
            }
            self.book_energy(state, &ankle, w0, h);
            observe(phase, &reaction);
            self.advance_body(state, &motion, h);
            state.motor_torque = self.actuator.lag(state.motor_torque, command, h);
            state.time = t0 + (i + 1) as f64 * h;
            self.advance_phase(state, h);
        }
        state.time = t0 + step;
        state
            .q
            .iter()
            .chain(state.u.iter())
            .chain(state.body.iter())
            .all(|x| x.is_finite())
    }

    /// Adds one substep's energy flows. Each torque is the one the integrator applied: its
    /// value at the substep's start (`ankle`, from the same evaluation as the solve), with its
    /// velocity-dependent part linearised from the start velocity `w0` to the end velocity `w`
    /// (implicit, as in the solve), times the end velocity the position advanced with.
    fn book_energy(&self, state: &mut State, ankle: &AnkleTorques, w0: f64, h: f64) {
        let w = state.u[ANKLE];
        let motor = &self.actuator.motor;
        book_ankle_energy(
            motor,
            &mut state.energy,
            &mut state.drive_limited,
            ankle,
            (w0, w),
            h,
        );
    }

    /// The phase's substep, `ds = h / stride_period`, and the gait shape's lag towards the
    /// targets (exact for the substep; skipped once they agree, the usual case).
    fn advance_phase(&self, state: &mut State, h: f64) {
        state.phase += h / self.stride_period(state);
        if state.phase >= 1.0 {
            state.phase = (state.phase - 1.0).rem_euclid(1.0);
            state.stride += 1;
            state.stride_scale = self.variability.stride_period(1.0, state.stride);
        }
        let target = [self.gait.thigh_excursion, self.gait.hip_offset];
        if state.gait_shape != target {
            let f = 1.0 - (-h / self.gait.stride_period).exp();
            for i in 0..2 {
                let gap = target[i] - state.gait_shape[i];
                state.gait_shape[i] = if gap.abs() < 1e-12 {
                    target[i]
                } else {
                    state.gait_shape[i] + f * gap
                };
            }
        }
    }

    /// The body's substep with a compliant socket, after the chain's (Gauss-Seidel): semi-implicit
    /// Euler on `m_hip y'' = -m_hip g + F_intact + F_socket`, both dampers implicit in its own
    /// velocity, the socket's end at the chain's updated state. `motion` is the substep's limb
    /// motion (the phase advances after the body).
    fn advance_body(&self, state: &mut State, motion: &LimbMotion, h: f64) {
        if self.socket.is_rigid() || self.rig == Rig::Hanging {
            return;
        }
        let body = (state.body[0], state.body[1]);
        let (intact, d_intact) = self.intact_force(motion, body);
        let socket = self.socket.force(body, (state.q[HIP], state.u[HIP]));
        let m = self.body_mass_on_hip();
        let f = -m * GRAVITY + intact + socket;
        let dv = h * f / (m + h * (self.socket.damping - d_intact));
        state.body[1] += dv;
        state.body[0] += h * state.body[1];
    }

    /// Kinetic and gravitational energy of the chain and the body, plus the springs of the
    /// passive mechanics (handrail, knee stops, socket). The ankle's stops are left out: their
    /// work is booked in the ankle's energy ledger (`stop_work`).
    pub fn mechanical_energy(&self, s: &State) -> f64 {
        let inertia = self.inertia();
        let kin = ChainKinematics::new(&self.chain(), &s.q, &s.u);
        let mut chain =
            kinetic_energy(&kin, &inertia, &s.u) + potential_energy(&kin, &inertia, &s.q, GRAVITY);
        if self.is_walker() {
            chain += 0.5 * self.walker.handrail_stiffness * s.q[HIP_X] * s.q[HIP_X];
        }
        chain += self.knee_stops.stored_energy(s.q[KNEE]);
        if self.socket.is_rigid() {
            return chain;
        }
        let m = self.body_mass_on_hip();
        let stretch = s.body[0] - s.q[HIP];
        chain
            + 0.5 * m * s.body[1] * s.body[1]
            + m * GRAVITY * s.body[0]
            + 0.5 * self.socket.stiffness * stretch * stretch
    }

    /// Hip height at which the heel touches the belt, for the limb at `motion` and ankle angle.
    fn heel_touch_height(&self, motion: &LimbMotion, ankle: f64) -> f64 {
        let q = [0.0, motion.knee.value, ankle, motion.thigh.value, 0.0];
        let kin = ChainKinematics::new(&self.chain(), &q, &[0.0; NDOF]);
        -kin.heel.position[1].min(kin.toe.position[1])
    }

    /// The hanging foot's equilibrium: its mass centre straight below the ankle.
    pub fn hanging_equilibrium(&self) -> f64 {
        let c = self.leg.foot_com;
        -std::f64::consts::FRAC_PI_2 - c[1].atan2(c[0])
    }

    /// A state consistent with the rig at the start: heel strike for walking.
    pub fn initial_state(&self, ankle_angle: f64) -> State {
        let motion = self.limb_motion_with(&self.gait, 0.0);
        let mut s = State {
            time: self.start_time,
            phase: 0.0,
            stride: 0,
            stride_scale: 1.0,
            gait_shape: [self.gait.thigh_excursion, self.gait.hip_offset],
            ..State::default()
        };
        match self.rig {
            Rig::Walking => {
                s.q = [0.0, motion.knee.value, ankle_angle, motion.thigh.value, 0.0];
                s.u = [
                    motion.hip_height.d1,
                    motion.knee.d1,
                    0.0,
                    motion.thigh.d1,
                    0.0,
                ];
                s.q[HIP] = motion
                    .hip_height
                    .value
                    .max(self.heel_touch_height(&motion, ankle_angle));
                s.body = [s.q[HIP], s.u[HIP]];
            }
            Rig::Standing => {
                let load = (1.0 - self.intact.standing_share) * self.body_weight;
                let sink = (0.5 * load / self.contact.stiffness).cbrt();
                s.q = [
                    self.heel_touch_height(&motion, 0.0) - sink,
                    0.0,
                    ankle_angle,
                    motion.thigh.value,
                    0.0,
                ];
                s.body = [s.q[HIP] - self.socket.static_compression(load), 0.0];
            }
            Rig::Hanging => {
                s.q = [
                    self.heel_touch_height(&motion, 0.0) + 0.3,
                    0.0,
                    self.hanging_equilibrium() + ankle_angle,
                    motion.thigh.value,
                    0.0,
                ];
                s.body = [s.q[HIP], 0.0];
            }
        }
        s
    }
}

/// Scales Winter's stride to the subject, belt and period: the thigh's stance excursion so the
/// stance foot moves with the belt over Winter's foot-flat window; the hip reference as Winter's
/// hip-marker height scaled by body height, shifted so the prosthetic heel meets the belt at
/// phase 0 with a neutral ankle. `nominal` must have zero limb-length offset.
pub fn gait_scaling(nominal: &Physics, body_height: f64) -> GaitScaling {
    let mut p = *nominal;
    p.rig = Rig::Walking;
    p.gait.length_scale = body_height / WINTER_SUBJECT_HEIGHT;
    p.gait.thigh_excursion = thigh_excursion_for_belt(&p);
    p.gait.hip_offset = 0.0;
    let at_strike = p.gait.motion_at(0.0);
    p.gait.hip_offset = p.heel_touch_height(&at_strike, 0.0)
        - at_strike.hip_height.value
        - p.contact.depth_at(HEEL_PRELOAD);
    p.gait
}

/// The intact leg's timing (Winter's stance and double support) and its static compression
/// under the body weight.
pub fn intact_geometry(p: &Physics) -> IntactGeometry {
    let preload = if p.intact.stiffness > 0.0 {
        p.body_weight / p.intact.stiffness
    } else {
        0.0
    };
    IntactGeometry {
        preload,
        toe_off: p.gait.pattern.stance_fraction(),
        double_support: p.gait.pattern.stance_fraction() - 0.5,
        stride_period: p.gait.stride_period,
    }
}

/// Secant solve of: ankle travel relative to the hip over Winter's foot-flat window = belt
/// travel in the same time.
fn thigh_excursion_for_belt(p: &Physics) -> f64 {
    let foot_flat = p.gait.pattern.foot_flat();
    let target = p.belt_speed * p.gait.stride_period * (foot_flat.1 - foot_flat.0);
    let travel = |a: f64| {
        let mut g = p.gait;
        g.thigh_excursion = a;
        let x = |phase: f64| {
            let m = g.motion_at(phase);
            let q = [0.0, m.knee.value, 0.0, m.thigh.value, 0.0];
            ChainKinematics::new(&p.chain(), &q, &[0.0; NDOF])
                .ankle
                .position[0]
        };
        x(foot_flat.0) - x(foot_flat.1) - target
    };
    let (mut a0, mut a1) = (0.0, 1.0);
    let (mut f0, mut f1) = (travel(a0), travel(a1));
    for _ in 0..8 {
        if (f1 - f0).abs() < 1e-14 {
            break;
        }
        let a2 = (a1 - f1 * (a1 - a0) / (f1 - f0)).clamp(0.0, 2.0);
        (a0, f0) = (a1, f1);
        a1 = a2;
        f1 = travel(a1);
    }
    a1
}

/// The ankle's torques of one evaluation, with their derivatives in the ankle velocity.
pub(crate) struct AnkleTorques {
    pub(crate) drive: crate::drive::Delivery,
    /// Friction torque and its derivative.
    pub(crate) friction: (f64, f64),
    pub(crate) stop: crate::stops::StopTorque,
}

/// Adds one substep's energy flows of the ankle. Each torque is the one the integrator applied:
/// its value at the substep's start (`ankle`, from the same evaluation as the solve), with its
/// velocity-dependent part linearised from the start velocity to the end velocity (`w`, as in
/// the solve), times the end velocity the position advanced with.
pub(crate) fn book_ankle_energy(
    motor: &crate::drive::DcMotor,
    energy: &mut EnergyLedger,
    limited: &mut bool,
    ankle: &AnkleTorques,
    (w0, w): (f64, f64),
    h: f64,
) {
    let delivered = ankle.drive.torque + ankle.drive.d_torque * (w - w0);
    let friction = ankle.friction.0 + ankle.friction.1 * (w - w0);
    let stop = ankle.stop.torque + ankle.stop.d_torque * (w - w0);
    let i = motor.current(delivered);
    energy.electrical += h * motor.voltage(delivered, w) * i;
    energy.copper += h * motor.resistance * i * i;
    energy.motor -= h * delivered * w;
    energy.friction += h * friction * w;
    energy.stops -= h * stop * w;
    *limited |= ankle.drive.limited;
}

/// Learns the walker's feedforward ([`crate::walker`]): walks `p` on the prescribed limb with
/// the nominal ankle for four strides and fits the thigh drive's and the horizontal hold's
/// reactions over strides 3-4. Heap-free; about 26 000 substeps at the defaults.
pub fn learn_feedforward(p: &Physics) -> crate::walker::Feedforward {
    let mut nominal = *p;
    nominal.walker.mode = ResidualLimb::Prescribed;
    let mut state = nominal.initial_state(0.0);
    let step = 1e-3;
    let mut learning = Learning::default();
    let strides = 4.0;
    let n = (strides * p.gait.stride_period / step).round() as usize;
    let record_from = 2.0 * p.gait.stride_period;
    for _ in 0..n {
        let torque = nominal_ankle_torque(
            p.gait.pattern,
            p.body_weight / GRAVITY,
            state.phase,
            state.q[ANKLE],
            state.u[ANKLE],
        );
        let t = state.time - p.start_time;
        let ok = nominal.advance_observed(&mut state, torque, step, |phase, reaction| {
            if t >= record_from {
                learning.record(phase, reaction);
            }
        });
        if !ok {
            break;
        }
    }
    learning.fit()
}
