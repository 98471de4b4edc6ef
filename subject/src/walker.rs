//! The step assembled: body, units, limits, contact and reflexes advanced together.
//!
//! One substep of `h` from time `t`:
//! 1. every unit's length from the joint angles, its force from the tendon at the current fibre
//!    length, the joint torques ([`crate::geometry`]);
//! 2. the soft limits, the four contact points on the belt (running at `-belt_speed`), the
//!    body's mass matrix and bias; one linearly implicit step of the body
//!    ([`crate::integrator`]);
//! 3. the sensor snapshot of time `t` recorded; the reflexes read it back at their delays
//!    ([`crate::delay`], [`crate::reflex`]) and set the stimulations;
//! 4. every unit's activation and fibre stepped to the lengths at `t + h` ([`crate::muscle`]).
//!
//! The walker also keeps the work done on the body by the muscles, the limits and the contact
//! (each force's effective value over the step, `f + C du`, against the mid-step velocity), so
//! that the change of mechanical energy can be checked against it.

use crate::anthropometry::{self, MUSCLES, Muscle, Scale, UnitSpec};
use crate::body::{Body, DOF, GRAVITY, Inertia, Joint, PITCH, Point, Pose, Side, VecQ, X, Y};
use crate::contact::ContactLaw;
use crate::delay::DelayLine;
use crate::geometry::coordinates_of;
use crate::integrator::{self, Forces, StepError};
use crate::limits::SoftLimit;
use crate::muscle::{MIN_STIMULATION, MuscleState};
use crate::reflex::{self, BodySignals, Gains, LegSignals};

/// Delays of the reflex pathways (s, GH2010).
pub const LONG_DELAY: f64 = 0.020;
/// Knee pathways.
pub const MID_DELAY: f64 = 0.010;
/// Hip and trunk pathways.
pub const SHORT_DELAY: f64 = 0.005;
/// Time constant of the leg-load signal's low-pass (s; the lab's thigh load sensor).
pub const LOAD_FILTER: f64 = 0.02;
/// The shortest substep the delay record is sized for (s).
pub const MIN_SUBSTEP: f64 = 5e-5;
/// Distance of the hip from the belt's middle at which the subject has stepped off the belt
/// (m): an assumption, about half a treadmill belt's length. It ends a walk as a fall does.
pub const OFF_THE_BELT: f64 = 1.0;

/// Per leg in the sensor snapshot: 7 forces, 7 fibre lengths, knee, knee rate, stance, load.
const LEG_SIGNALS: usize = 18;
/// Snapshot: both legs, then pitch and pitch rate.
const SIGNALS: usize = 2 * LEG_SIGNALS + 2;

/// The subject's constants.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Subject {
    /// The body.
    pub body: Body,
    /// Both legs' units (right, left), scaled.
    pub units: [[UnitSpec; 7]; 2],
    /// Which of a leg's units exist (the amputated side keeps GLU, HFL and a hip-only HAM).
    pub present: [[bool; 7]; 2],
    /// Soft limits `[side][hip, knee, ankle]`, scaled (open on a prosthetic knee and ankle:
    /// the prosthesis has its own stops).
    pub limits: [[SoftLimit; 3]; 2],
    /// The foot-belt contact of each foot.
    pub contact: [ContactLaw; 2],
    /// Inertia added to the diagonal of the mass matrix (kg m^2 on a joint): the prosthetic
    /// ankle's reflected rotor inertia.
    pub added_inertia: [f64; DOF],
    /// The prosthetic side, if any.
    pub prosthetic: Option<Side>,
    /// Reflex and supraspinal gains.
    pub gains: Gains,
}

/// gait2d's contact (Ackermann and van den Bogert 2010: `kc = 5e7 N/m^3`, `cc = 0.85 s/m`,
/// `mu = 1`, `vs = 0.01 m/s`) for the biological foot: the plant's law, so that both feet meet
/// the belt alike (GH2010's linear spring with stiction anchors is left out; see `README.md`).
pub const HUMAN_FOOT: ContactLaw = ContactLaw {
    stiffness: 5e7,
    damping: 0.85,
    friction: 1.0,
    slip_velocity: 0.01,
};

/// The prosthesis a transfemoral amputee wears on the right: its shank (pylon and knee-to-ankle
/// parts) and foot, their points and contact, and the ankle drive's reflected inertia.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prosthesis {
    /// Knee to ankle (m).
    pub shank_length: f64,
    /// Shank centre of mass from the knee (m).
    pub shank_com: f64,
    /// Shank mass properties.
    pub shank: Inertia,
    /// Foot mass properties.
    pub foot: Inertia,
    /// Foot centre of mass in the foot frame (m).
    pub foot_com: [f64; 2],
    /// Heel point (m).
    pub heel: [f64; 2],
    /// Toe point (m).
    pub toe: [f64; 2],
    /// The prosthetic foot's contact law.
    pub contact: ContactLaw,
    /// Reflected rotor inertia at the ankle (kg m^2).
    pub reflected_inertia: f64,
}

/// A torque on a coordinate and its slope in the coordinate's velocity.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Drive {
    /// Torque, positive increasing the coordinate (N m).
    pub torque: f64,
    /// `d torque / d rate` (N m s / rad, at most 0).
    pub slope: f64,
}

/// The prosthesis's joint torques for one substep (the knee's controller and stops, the ankle's
/// drive, friction and stops), on the body's coordinates (knee flexion, ankle dorsiflexion).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct External {
    /// On the prosthetic knee.
    pub knee: Drive,
    /// On the prosthetic ankle.
    pub ankle: Drive,
}

impl Subject {
    /// GH2010's subject scaled to `mass` (kg) and `height` (m), with `gains`.
    pub fn scaled(mass: f64, height: f64, gains: Gains) -> Subject {
        let s = Scale::of(mass, height);
        let units = MUSCLES.map(|u| s.unit(&u));
        let limits = anthropometry::reference_limits().map(|l| s.limit(&l));
        Subject {
            body: s.body(&anthropometry::reference_body()),
            units: [units, units],
            present: [[true; 7]; 2],
            limits: [limits, limits],
            contact: [HUMAN_FOOT; 2],
            added_inertia: [0.0; DOF],
            prosthetic: None,
            gains,
        }
    }

    /// The transfemoral amputee of Thatte and Geyer 2016: the right thigh kept (as GH2010's,
    /// the socket rigid on it), with GLU, HFL and the hip-only [`anthropometry::residual_hamstring`];
    /// `prosthesis` from the knee down. Its shank's length is what it is given: the caller sets
    /// it so that the limb is as long as the intact one.
    pub fn amputee(mass: f64, height: f64, gains: Gains, prosthesis: &Prosthesis) -> Subject {
        let mut s = Subject::scaled(mass, height, gains);
        let r = Side::Right as usize;
        let scale = Scale::of(mass, height);
        s.units[r][Muscle::Ham as usize] = scale.unit(&anthropometry::residual_hamstring());
        s.present[r] = [false, false, false, false, true, true, true];
        let open = SoftLimit {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            ..s.limits[r][1]
        };
        s.limits[r][Joint::Knee as usize] = open;
        s.limits[r][Joint::Ankle as usize] = open;
        let leg = &mut s.body.legs[r];
        leg.shank_length = prosthesis.shank_length;
        leg.shank_com = prosthesis.shank_com;
        leg.foot_com = prosthesis.foot_com;
        leg.heel = prosthesis.heel;
        leg.ball = prosthesis.toe;
        s.body.leg_inertia[r].shank = prosthesis.shank;
        s.body.leg_inertia[r].foot = prosthesis.foot;
        s.contact[r] = prosthesis.contact;
        s.added_inertia[Joint::Ankle.index(Side::Right)] = prosthesis.reflected_inertia;
        s.prosthetic = Some(Side::Right);
        s
    }

    /// The rest length `lopt + lslack` of a unit.
    fn rest_length(&self, side: Side, m: usize) -> f64 {
        let p = self.units[side as usize][m].muscle;
        p.lopt + p.lslack
    }

    /// A unit's length at the coordinates `q`.
    pub fn unit_length(&self, side: Side, m: usize, q: &VecQ) -> f64 {
        self.units[side as usize][m]
            .path
            .length(self.rest_length(side, m), coordinates_of(side, q))
    }
}

/// The initial posture and speed of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// Forward speed over the belt (m/s).
    pub speed: f64,
    /// Trunk pitch (rad).
    pub pitch: f64,
    /// Stance leg `[hip, knee, ankle]` (rad; the body's coordinates).
    pub stance: [f64; 3],
    /// Swing leg `[hip, knee, ankle]`.
    pub swing: [f64; 3],
    /// Which leg starts in stance.
    pub stance_side: Side,
}

impl Start {
    /// The lab's starting posture (`IntactModel/ControlParams.m`, in the body's coordinates:
    /// stance hip 5 deg flexion, knee 5 deg, ankle 5 deg dorsiflexion; swing hip 30 deg flexion,
    /// knee 5 deg, ankle 0), left leg in stance, at `speed`, trunk at GH2010's 6 deg lean.
    pub fn published(speed: f64) -> Start {
        let d = std::f64::consts::PI / 180.0;
        Start {
            speed,
            pitch: 6.0 * d,
            stance: [5.0 * d, 5.0 * d, 5.0 * d],
            swing: [30.0 * d, 5.0 * d, 0.0],
            stance_side: Side::Left,
        }
    }
}

/// Work done on the body since the start (J).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Work {
    /// By the muscles' joint torques.
    pub muscles: f64,
    /// By the soft limits.
    pub limits: f64,
    /// By the belt's contact forces.
    pub contact: f64,
    /// By the prosthesis's joint torques.
    pub prosthesis: f64,
}

/// The walker's state and its latest outputs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Walker {
    /// The constants.
    pub subject: Subject,
    /// Belt speed (m/s; the surface runs at `-belt_speed`).
    pub belt_speed: f64,
    q: VecQ,
    u: VecQ,
    muscles: [[MuscleState; 7]; 2],
    time: f64,
    record: DelayLine<SIGNALS>,
    load: [f64; 2],
    leading: [bool; 2],
    was_stance: [bool; 2],
    stimulation: [[f64; 7]; 2],
    grf: [[f64; 2]; 2],
    /// `[side][heel, ball][x, y]` contact forces (N).
    point_forces: [[[f64; 2]; 2]; 2],
    work: Work,
}

/// A snapshot index of one leg's signal.
fn at(side: Side, k: usize) -> usize {
    side as usize * LEG_SIGNALS + k
}

impl Walker {
    /// A walker standing on its stance leg at `start`, the belt at `belt_speed`.
    pub fn new(subject: Subject, start: &Start, belt_speed: f64) -> Walker {
        let capacity = DelayLine::<SIGNALS>::capacity_for(LONG_DELAY, MIN_SUBSTEP);
        let mut w = Walker {
            subject,
            belt_speed,
            q: VecQ::zeros(),
            u: VecQ::zeros(),
            muscles: [[MuscleState {
                activation: MIN_STIMULATION,
                fibre_length: 0.0,
            }; 7]; 2],
            time: 0.0,
            record: DelayLine::new(capacity),
            load: [0.0; 2],
            leading: [false; 2],
            was_stance: [false; 2],
            stimulation: [[MIN_STIMULATION; 7]; 2],
            grf: [[0.0; 2]; 2],
            point_forces: [[[0.0; 2]; 2]; 2],
            work: Work::default(),
        };
        w.place(start);
        w
    }

    /// Puts the body in the start posture: the stance foot flat on the belt at the static
    /// contact depth of the body weight, the hip moving at `speed` over the belt (standing in
    /// the lab while the stance foot runs back with the belt), muscles at rest.
    fn place(&mut self, start: &Start) {
        let st = start.stance_side;
        let mut q = VecQ::zeros();
        q[PITCH] = start.pitch;
        for (j, joint) in Joint::ALL.iter().enumerate() {
            q[joint.index(st)] = start.stance[j];
            q[joint.index(st.other())] = start.swing[j];
        }
        let body = &self.subject.body;
        // The stance foot's lower point at the depth that carries half the weight on each point.
        let depth = self.subject.contact[st as usize].depth_at(0.5 * body.mass() * GRAVITY);
        let pose = Pose::new(&q, &VecQ::zeros());
        let low = [Point::Heel(st), Point::Ball(st)]
            .map(|p| body.point(&pose, p).position.y)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        q[Y] = -low - depth;
        // Velocities: the hip still in the lab, the stance foot's points with the belt.
        let mut u = VecQ::zeros();
        let pose = Pose::new(&q, &u);
        let heel = body.point(&pose, Point::Heel(st)).jacobian;
        let ball = body.point(&pose, Point::Ball(st)).jacobian;
        let idx = Joint::ALL.map(|j| j.index(st));
        let mut a = nalgebra::SMatrix::<f64, 4, 3>::zeros();
        for (c, &i) in idx.iter().enumerate() {
            a[(0, c)] = heel[(0, i)];
            a[(1, c)] = heel[(1, i)];
            a[(2, c)] = ball[(0, i)];
            a[(3, c)] = ball[(1, i)];
        }
        let target = nalgebra::Vector4::new(-start.speed, 0.0, -start.speed, 0.0);
        if let Ok(rates) = a.svd(true, true).solve(&target, 1e-12) {
            for (c, &i) in idx.iter().enumerate() {
                u[i] = rates[c];
            }
        }
        self.q = q;
        self.u = u;
        for side in Side::BOTH {
            for m in 0..7 {
                let l = self.subject.unit_length(side, m, &q);
                let p = &self.subject.units[side as usize][m].muscle;
                self.muscles[side as usize][m] = MuscleState {
                    activation: MIN_STIMULATION,
                    fibre_length: p.equilibrium_fibre_length(MIN_STIMULATION, l),
                };
            }
        }
        self.time = 0.0;
        self.record.clear();
        self.load = [0.0; 2];
        self.leading = [false; 2];
        self.was_stance = [false; 2];
        self.work = Work::default();
    }

    /// Coordinates.
    pub fn q(&self) -> &VecQ {
        &self.q
    }

    /// Velocities.
    pub fn u(&self) -> &VecQ {
        &self.u
    }

    /// Time since the start (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The latest ground reaction on each foot `[right, left]`, `[x, y]` (N).
    pub fn grf(&self) -> [[f64; 2]; 2] {
        self.grf
    }

    /// The latest contact forces `[side][heel, ball][x, y]` (N).
    pub fn point_forces(&self) -> [[[f64; 2]; 2]; 2] {
        self.point_forces
    }

    /// The stimulations of the last substep, `[side][muscle]`.
    pub fn stimulation(&self) -> [[f64; 7]; 2] {
        self.stimulation
    }

    /// The units' states.
    pub fn muscles(&self) -> &[[MuscleState; 7]; 2] {
        &self.muscles
    }

    /// Work done on the body since the start.
    pub fn work(&self) -> Work {
        self.work
    }

    /// The body's mechanical energy (J): kinetic plus gravitational.
    pub fn energy(&self) -> f64 {
        let pose = Pose::new(&self.q, &self.u);
        let rotors: f64 = self
            .subject
            .added_inertia
            .iter()
            .zip(self.u.iter())
            .map(|(j, w)| 0.5 * j * w * w)
            .sum();
        self.subject.body.kinetic_energy(&pose) + self.subject.body.potential_energy(&pose) + rotors
    }

    /// The pose now.
    pub fn pose(&self) -> Pose {
        Pose::new(&self.q, &self.u)
    }

    /// Whether the body has fallen: the hip below half the leg's length, or the trunk pitched
    /// past 60 deg.
    pub fn fallen(&self) -> bool {
        let leg = self.subject.body.legs[0];
        self.q[Y] < 0.5 * (leg.thigh_length + leg.shank_length)
            || self.q[PITCH].abs() > std::f64::consts::FRAC_PI_3
    }

    /// Whether the hip is farther than [`OFF_THE_BELT`] from the belt's middle.
    pub fn off_the_belt(&self) -> bool {
        self.q[X].abs() > OFF_THE_BELT
    }

    /// Every present unit's force (N) at the current fibre lengths and the joint torques they
    /// make, `[side][hip, knee, ankle]` (positive: increasing the coordinate).
    pub fn unit_forces_and_torques(&self) -> ([[f64; 7]; 2], [[f64; 3]; 2]) {
        let s = &self.subject;
        let mut forces = [[0.0; 7]; 2];
        let mut torques = [[0.0; 3]; 2];
        for side in Side::BOTH {
            let coords = coordinates_of(side, &self.q);
            for m in 0..7 {
                if !s.present[side as usize][m] {
                    continue;
                }
                let unit = &s.units[side as usize][m];
                let f = unit.muscle.force(
                    self.muscles[side as usize][m].fibre_length,
                    s.unit_length(side, m, &self.q),
                );
                forces[side as usize][m] = f;
                unit.path
                    .add_torques(f, coords, &mut torques[side as usize]);
            }
        }
        (forces, torques)
    }

    /// The body's own torque on each joint now, `[side][hip, knee, ankle]` (positive:
    /// increasing the coordinate): its units' and its soft limits', what an inverse dynamics of
    /// the motion returns on the biological joints. The prosthesis's torques are not in it.
    pub fn joint_torques(&self) -> [[f64; 3]; 2] {
        let (_, mut torques) = self.unit_forces_and_torques();
        for side in Side::BOTH {
            for joint in Joint::ALL {
                let i = joint.index(side);
                let limit = self.subject.limits[side as usize][joint as usize];
                torques[side as usize][joint as usize] += limit.torque(self.q[i], self.u[i]).torque;
            }
        }
        torques
    }

    /// The mean squared activation of the units the body has (the effort measure of Wang et
    /// al. 2012, without their volume weights).
    pub fn mean_squared_activation(&self) -> f64 {
        let present = self.subject.present.iter().flatten();
        let (sum, n) = self
            .muscles
            .iter()
            .flatten()
            .zip(present)
            .filter(|(_, p)| **p)
            .fold((0.0, 0usize), |(s, n), (m, _)| {
                (s + m.activation * m.activation, n + 1)
            });
        sum / n.max(1) as f64
    }

    /// Advances one substep of `h` (s) with no prosthesis torques.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        self.step_with(h, &External::default())
    }

    /// Advances one substep of `h` (s), the prosthesis (if any) applying `external`.
    pub fn step_with(&mut self, h: f64, external: &External) -> Result<(), StepError> {
        let s = &self.subject;
        let pose = Pose::new(&self.q, &self.u);
        // 1. units on their joints
        let (forces_now, muscle_torque) = self.unit_forces_and_torques();
        // 2. forces by kind, so that each one's work is kept
        let mut muscles = Forces::default();
        let mut limits = Forces::default();
        let mut contact = Forces::default();
        for side in Side::BOTH {
            for joint in Joint::ALL {
                let i = joint.index(side);
                integrator::add_joint_torque(
                    &mut muscles,
                    i,
                    muscle_torque[side as usize][joint as usize],
                    0.0,
                );
                let lt = s.limits[side as usize][joint as usize].torque(self.q[i], self.u[i]);
                integrator::add_joint_torque(&mut limits, i, lt.torque, lt.slope);
            }
        }
        let mut prosthesis = Forces::default();
        if let Some(side) = s.prosthetic {
            let (k, a) = (Joint::Knee.index(side), Joint::Ankle.index(side));
            integrator::add_joint_torque(
                &mut prosthesis,
                k,
                external.knee.torque,
                external.knee.slope,
            );
            integrator::add_joint_torque(
                &mut prosthesis,
                a,
                external.ankle.torque,
                external.ankle.slope,
            );
        }
        let mut grf = [[0.0; 2]; 2];
        let mut touching = [false; 2];
        for side in Side::BOTH {
            for (p, point) in [Point::Heel(side), Point::Ball(side)]
                .into_iter()
                .enumerate()
            {
                let pm = s.body.point(&pose, point);
                let law = &s.contact[side as usize];
                let cf = law.force(
                    pm.position.y,
                    [pm.velocity.x, pm.velocity.y],
                    -self.belt_speed,
                );
                integrator::add_point_force(&mut contact, &pm.jacobian, cf.force, cf.d_force);
                grf[side as usize][0] += cf.force[0];
                grf[side as usize][1] += cf.force[1];
                self.point_forces[side as usize][p] = cf.force;
                touching[side as usize] |= pm.position.y < 0.0;
            }
        }
        let (mut mass, bias) = s.body.mass_matrix_and_bias(&pose);
        for (i, j) in s.added_inertia.iter().enumerate() {
            mass[(i, i)] += j;
        }
        let total = Forces {
            force: bias + muscles.force + limits.force + contact.force + prosthesis.force,
            damping: muscles.damping + limits.damping + contact.damping + prosthesis.damping,
        };
        let u0 = self.u;
        integrator::step(&mut self.q, &mut self.u, h, &mass, &total)?;
        let du = self.u - u0;
        let mid = 0.5 * (u0 + self.u);
        let work = |f: &Forces| h * (f.force + f.damping * du).dot(&mid);
        self.work.muscles += work(&muscles);
        self.work.limits += work(&limits);
        self.work.contact += work(&contact);
        self.work.prosthesis += work(&prosthesis);
        self.grf = grf;
        // 3. sensors and reflexes
        let hat_weight = s.body.hat.mass * GRAVITY;
        let blend = 1.0 - (-h / LOAD_FILTER).exp();
        for side in Side::BOTH {
            let target = (grf[side as usize][1] / hat_weight).clamp(0.0, 1.0);
            self.load[side as usize] += (target - self.load[side as usize]) * blend;
        }
        let snapshot = self.snapshot(&forces_now, &touching);
        self.record.push(self.time, snapshot);
        self.stimulation = self.reflexes(&pose);
        // 4. muscles to t + h
        let q_new = self.q;
        for side in Side::BOTH {
            for m in 0..7 {
                if !self.subject.present[side as usize][m] {
                    continue;
                }
                let l = self.subject.unit_length(side, m, &q_new);
                let p = self.subject.units[side as usize][m].muscle;
                self.muscles[side as usize][m].step(&p, self.stimulation[side as usize][m], l, h);
            }
        }
        self.time += h;
        Ok(())
    }

    /// The sensor snapshot of this instant.
    fn snapshot(&self, forces: &[[f64; 7]; 2], touching: &[bool; 2]) -> [f64; SIGNALS] {
        let mut v = [0.0; SIGNALS];
        for side in Side::BOTH {
            let si = side as usize;
            for m in 0..7 {
                let p = &self.subject.units[si][m].muscle;
                v[at(side, m)] = forces[si][m] / p.fmax;
                v[at(side, 7 + m)] = self.muscles[si][m].fibre_length / p.lopt;
            }
            let knee = Joint::Knee.index(side);
            v[at(side, 14)] = self.q[knee];
            v[at(side, 15)] = self.u[knee];
            v[at(side, 16)] = if touching[si] { 1.0 } else { 0.0 };
            v[at(side, 17)] = self.load[si];
        }
        v[2 * LEG_SIGNALS] = self.q[PITCH];
        v[2 * LEG_SIGNALS + 1] = self.u[PITCH];
        v
    }

    /// The stimulations of both legs at this instant, from the delayed record.
    fn reflexes(&mut self, pose: &Pose) -> [[f64; 7]; 2] {
        let t = self.time;
        let (long, mid, short) = match (
            self.record.at(t - LONG_DELAY),
            self.record.at(t - MID_DELAY),
            self.record.at(t - SHORT_DELAY),
        ) {
            (Some(l), Some(m), Some(s)) => (l, m, s),
            _ => return self.stimulation,
        };
        let g = self.subject.gains;
        let body = BodySignals {
            pitch: short[2 * LEG_SIGNALS],
            pitch_rate: short[2 * LEG_SIGNALS + 1],
            speed: self.u[X] + self.belt_speed,
            position: self.q[X],
            lab_speed: self.u[X],
        };
        let stance = Side::BOTH.map(|side| mid[at(side, 16)] > 0.5);
        // The leading leg: the one that touched down while its partner was on the belt.
        for side in Side::BOTH {
            let (me, other) = (side as usize, side.other() as usize);
            if stance[me] && !self.was_stance[me] && stance[other] {
                self.leading[me] = true;
            }
            if !(stance[me] && stance[other]) {
                self.leading[me] = false;
            }
        }
        self.was_stance = stance;
        let theta_ref = reflex::lean_target(&g, &body);
        let hip = self.subject.body.point(pose, Point::Hip);
        let mut out = [[MIN_STIMULATION; 7]; 2];
        for side in Side::BOTH {
            let me = side as usize;
            let mut leg = LegSignals::default();
            for m in Muscle::ALL {
                let k = m as usize;
                let pick = match m {
                    Muscle::Sol | Muscle::Gas | Muscle::Ta => &long,
                    Muscle::Vas => &mid,
                    Muscle::Ham | Muscle::Glu | Muscle::Hfl => &short,
                };
                leg.force[k] = pick[at(side, k)];
                leg.fibre[k] = pick[at(side, 7 + k)];
            }
            leg.knee = mid[at(side, 14)];
            leg.knee_rate = mid[at(side, 15)];
            leg.stance = stance[me];
            leg.load = short[at(side, 17)];
            let ankle = self.subject.body.point(pose, Point::Ankle(side));
            let d = hip.position - ankle.position;
            let dv = hip.velocity - ankle.velocity;
            leg.leg_angle = std::f64::consts::PI - d.y.atan2(d.x);
            leg.leg_angle_rate = -(d.x * dv.y - d.y * dv.x) / d.norm_squared();
            let other_ankle = self.subject.body.point(pose, Point::Ankle(side.other()));
            let lead = hip.position.x - other_ankle.position.x;
            let alpha_tgt = reflex::leg_angle_target(&g, &body, lead);
            let st = reflex::stance(&g, &leg, &body, theta_ref);
            let sw = reflex::swing(&g, &leg, &body, theta_ref, alpha_tgt);
            let trailing = self.leading[side.other() as usize];
            out[me] = reflex::mix(&st, &sw, leg.stance, trailing, leg.load);
        }
        out
    }
}
