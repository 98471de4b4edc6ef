//! The neuromuscular subject wearing the prosthesis (`subject = 2`).
//!
//! The body, the intact leg's seven units, the residual thigh's GLU, HFL and hip-only HAM and
//! their reflexes are `neuromuscular-subject`'s transfemoral amputee (Geyer and Herr 2010,
//! amputated as in Thatte and Geyer 2016). The plant supplies what is below the socket: the
//! prosthetic shank and foot (Winter's masses, the plant's foot points and hindfoot contact),
//! the knee's own torque-limited PD and its range-of-motion stops, and the ankle's drive (the
//! commanded torque through the actuator lag and the Open-Source Leg's envelope), friction and
//! stops, each handed to the body's step with its velocity slope so that it is implicit there
//! as in the prescribed-limb plant.
//!
//! - **Socket**: rigid (Thatte and Geyer 2016); `socket_stiffness` does not apply.
//! - **Prosthetic length**: the pylon is set so that hip to sole is as long as the intact leg
//!   (GH2010's ankle sits on the sole line; the prosthetic foot's points are below its ankle),
//!   plus `limb_length_offset`.
//! - **Mass**: the HAT takes what the prosthesis's shank and foot differ from GH2010's, so the
//!   whole body weighs `body_mass`.
//! - **Gait phase** (`gait_phase`, the knee controller's phase): time since the last prosthetic
//!   heel strike (vertical GRF of the prosthetic foot rising through 20 N, the plant's event
//!   threshold) over the previous stride's duration, held below 1 when a stride runs long. The
//!   walk starts with the prosthetic leg in late swing: phase [`START_PHASE`] of a
//!   `stride_period` stride.

use neuromuscular_subject::body::{Inertia, Joint, Point, Segment, Side, X, Y};
use neuromuscular_subject::reflex::Gains;
use neuromuscular_subject::walker::{Drive, External, Prosthesis, Start, Subject, Walker};
use serde::{Deserialize, Serialize};

use crate::gait_reference::GaitScaling;
use crate::system::{AnkleTorques, EnergyLedger, Physics, Snapshot, book_ankle_energy};

/// The body's substep (s) every committed gains file was found with (their provenance's
/// `settings.walk.substep`): a run at another substep is not the walk its gains were scored on.
pub const GAINS_SUBSTEP: f64 = 2.5e-4;

/// The stride (s) of each paper set, and of each of the demo's variants beyond the paper, worn
/// by the subject adapted to it (the keys of `neuromuscular_subject::gains::ADAPTED_JSON`):
/// `legsim demo`'s synchronised stride of `<key>_adapted` (its warm-up: 6 strides at 1.58 s,
/// the mean of the strides after the first 2; `summary.json`, `walks.<key>_adapted.
/// stride_period_s`), measured on the committed gains and kept here so that treadmill.ssp runs
/// that walk in every master and the demo need not walk the warm-up again
/// (tests/python/test_master_crosscheck.py walks the sets' with `legsim run`, the demo's
/// `the_strides_on_record_are_the_warm_ups_of_the_variants` the variants').
pub const ADAPTED_STRIDES: [(&str, f64); 7] = [
    ("A", 1.7256666666666665),
    ("B", 1.5946666666666667),
    ("C", 1.5983333333333334),
    ("D", 1.5502500000000001),
    ("A_eq_blend", 1.6403333333333332),
    ("B_eq_blend", 1.6083333333333332),
    ("B_phase_mode", 1.54),
];

/// [`ADAPTED_STRIDES`] of `set`.
pub fn adapted_stride(set: &str) -> Option<f64> {
    ADAPTED_STRIDES
        .iter()
        .find(|(name, _)| *name == set)
        .map(|(_, stride)| *stride)
}

/// The plant's parameter values of the subject adapted to the paper's set `set` (A-D) as
/// treadmill.ssp binds them (`resources/subject/<set>_tuned.ssv`): `subject = 2`, the adapted
/// gains (`neuromuscular_subject::gains::adapted_to`), the substep they were found with
/// ([`GAINS_SUBSTEP`], `max_substep`), the seeded stride-to-stride variability the demo's
/// protocol walks with, and the subject's stride ([`ADAPTED_STRIDES`]). `None` for a set without
/// committed adapted gains.
pub fn adapted_subject_values(set: &str) -> Option<Vec<(String, f64)>> {
    let gains = neuromuscular_subject::gains::adapted_to(set)?;
    let mut values = vec![
        ("stride_period".to_owned(), adapted_stride(set)?),
        ("subject".to_owned(), 2.0),
        ("max_substep".to_owned(), GAINS_SUBSTEP),
        ("variability".to_owned(), 1.0),
    ];
    values.extend(
        Gains::PARAMETER_NAMES
            .iter()
            .zip(gains.values())
            .map(|(name, value)| ((*name).to_owned(), value)),
    );
    Some(values)
}

/// Vertical force of the prosthetic foot at which a heel strike is counted (N).
pub const STRIKE_THRESHOLD: f64 = 20.0;
/// The prosthetic leg's phase at the start: late swing (the start posture has its hip flexed 30
/// deg ahead of the stance leg).
pub const START_PHASE: f64 = 0.85;
/// A heel strike counts only once the phase has reached this: a stance lasts about 60 % of a
/// stride (Winter 2009, table A.1: toe-off at 60 %), so a foot that leaves the belt and lands
/// again before half the stride has bounced in stance. Without it, a bounce 0.12 s after a
/// strike was taken for a 0.12 s stride and the knee's reference ran through a stride in that
/// time (measured with the paper's set B; the walker fell 0.4 s later). Assumption; any value
/// between the longest bounce (0.1 of a stride) and the shortest swing start (0.55) behaves the
/// same on the committed walks.
pub const STRIKE_ARMING_PHASE: f64 = 0.5;
/// Phases are held below this when a stride lasts longer than the previous one.
const PHASE_CEILING: f64 = 0.999;

/// The prosthesis's torques at one state.
struct Torques {
    /// As the body's step takes them.
    external: External,
    /// The ankle's parts, for the energy ledger and the outputs.
    ankle: AnkleTorques,
    /// The knee controller's flexion torque, its stops' torque (extension positive) and its
    /// reference angle (rad).
    knee: f64,
    knee_stop: f64,
    knee_reference: f64,
}

/// The amputee and the prosthesis's own states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Amputee {
    walker: Walker,
    /// Output of the actuator's torque lag (plantarflexor positive).
    motor_torque: f64,
    /// Time of the last prosthetic heel strike (s) and the previous stride's duration (s).
    last_strike: f64,
    stride: f64,
    /// The prosthetic foot carried more than the threshold at the last substep.
    loaded: bool,
    /// Prosthetic heel strikes since the start.
    strikes: u64,
    /// Time (s).
    time: f64,
    /// Energy flows of the drive and the ankle.
    energy: EnergyLedger,
    drive_limited: bool,
}

/// The prosthesis below the socket, from the plant's physics.
/// `intact_shank` is the intact knee-to-sole length (GH2010's ankle is on the sole line), `offset`
/// the plant's `limb_length_offset`.
pub fn prosthesis(physics: &Physics, intact_shank: f64, offset: f64) -> Prosthesis {
    let leg = &physics.leg;
    let depth = -leg.heel[1].min(leg.toe[1]);
    let shank_length = intact_shank - depth + offset;
    Prosthesis {
        shank_length,
        shank_com: crate::anthropometry::SHANK_COM_FRACTION * shank_length,
        shank: Inertia {
            mass: leg.shank.mass,
            inertia: leg.shank.inertia,
        },
        foot: Inertia {
            mass: leg.foot.mass,
            inertia: leg.foot.inertia,
        },
        foot_com: leg.foot_com,
        heel: leg.heel,
        toe: leg.toe,
        contact: physics.contact,
        reflected_inertia: physics.actuator.reflected_inertia(),
    }
}

/// The amputee subject of `physics` with `gains`: GH2010 scaled to the body, the prosthesis on
/// the right, the HAT's mass trimmed so that the body weighs `body_mass`.
pub fn subject(physics: &Physics, body: (f64, f64), offset: f64, gains: Gains) -> Subject {
    let (body_mass, body_height) = body;
    let able = Subject::scaled(body_mass, body_height, gains);
    let intact = able.body.legs[Side::Left as usize];
    let p = prosthesis(physics, intact.shank_length, offset);
    let mut s = Subject::amputee(body_mass, body_height, gains, &p);
    s.body.hat.mass += body_mass - s.body.mass();
    s
}

impl Amputee {
    /// The amputee standing on the intact leg at the lab's start posture, moving at the belt
    /// speed over it.
    pub fn new(physics: &Physics, subject: Subject) -> Amputee {
        let walker = Walker::new(
            subject,
            &Start::published(physics.belt_speed),
            physics.belt_speed,
        );
        let stride = physics.gait.stride_period;
        Amputee {
            walker,
            motor_torque: 0.0,
            last_strike: physics.start_time - START_PHASE * stride,
            stride,
            loaded: false,
            strikes: 0,
            time: physics.start_time,
            energy: EnergyLedger::default(),
            drive_limited: false,
        }
    }

    /// How the experiment ended, if it did: the subject fell (the walker's rule) or stepped off
    /// the belt (its hip more than `OFF_THE_BELT` from the belt's middle).
    pub fn ended(&self) -> Option<&'static str> {
        if self.walker.fallen() {
            Some("fell")
        } else if self.walker.off_the_belt() {
            Some("stepped off the belt")
        } else {
            None
        }
    }

    /// The gait phase now.
    pub fn phase(&self) -> f64 {
        ((self.time - self.last_strike) / self.stride).clamp(0.0, PHASE_CEILING)
    }

    /// A new belt speed (the tunable parameter changed while stepping).
    pub fn set_belt_speed(&mut self, speed: f64) {
        self.walker.belt_speed = speed;
    }

    /// The walker.
    pub fn walker(&self) -> &Walker {
        &self.walker
    }

    /// Energy flows of the drive since the start.
    pub fn energy(&self) -> &EnergyLedger {
        &self.energy
    }

    /// The drive's envelope cut the torque in some substep of the last step.
    pub fn drive_limited(&self) -> bool {
        self.drive_limited
    }

    /// The knee controller's reference at the current phase and stride.
    fn knee_reference(&self, physics: &Physics) -> crate::gait_reference::Sample {
        let gait = GaitScaling {
            stride_period: self.stride,
            ..physics.gait
        };
        gait.motion_at(self.phase()).knee
    }

    /// The prosthesis's torques at the walker's state.
    fn torques(&self, physics: &Physics) -> Torques {
        let q = self.walker.q();
        let u = self.walker.u();
        let (k, a) = (
            Joint::Knee.index(Side::Right),
            Joint::Ankle.index(Side::Right),
        );
        let reference = self.knee_reference(physics);
        let (knee, d_knee) = physics.knee.torque(&reference, q[k], u[k]);
        let knee_stop = physics.knee_stops.torque(q[k], u[k]);
        let drive = physics.actuator.motor.deliver(self.motor_torque, u[a]);
        let friction = physics.actuator.friction(u[a]);
        let stop = physics.stops.torque(q[a], u[a]);
        Torques {
            external: External {
                knee: Drive {
                    torque: knee - knee_stop.torque,
                    slope: d_knee - knee_stop.d_torque,
                },
                ankle: Drive {
                    torque: -(drive.torque + friction.0 + stop.torque),
                    slope: -(drive.d_torque + friction.1 + stop.d_torque),
                },
            },
            ankle: AnkleTorques {
                drive,
                friction,
                stop,
            },
            knee,
            knee_stop: knee_stop.torque,
            knee_reference: reference.value,
        }
    }

    /// Advances by `step` with the command held; false if the body's solve failed or the state
    /// left the finite numbers.
    pub fn advance(&mut self, physics: &Physics, command: f64, step: f64) -> bool {
        let n = crate::integrator::substeps(step, physics.max_substep);
        let h = step / n as f64;
        let t0 = self.time;
        self.drive_limited = false;
        let a = Joint::Ankle.index(Side::Right);
        for i in 0..n {
            let Torques {
                external, ankle, ..
            } = self.torques(physics);
            let w0 = self.walker.u()[a];
            if self.walker.step_with(h, &external).is_err() {
                return false;
            }
            let w = self.walker.u()[a];
            book_ankle_energy(
                &physics.actuator.motor,
                &mut self.energy,
                &mut self.drive_limited,
                &ankle,
                (w0, w),
                h,
            );
            self.motor_torque = physics.actuator.lag(self.motor_torque, command, h);
            self.time = t0 + (i + 1) as f64 * h;
            self.count_strike();
        }
        self.time = t0 + step;
        self.walker
            .q()
            .iter()
            .chain(self.walker.u().iter())
            .all(|x| x.is_finite())
    }

    /// A prosthetic heel strike ends the stride: the phase restarts and the next stride is
    /// expected to last as long as this one. A reloading before [`STRIKE_ARMING_PHASE`] is the
    /// foot bouncing in stance, not a new stride.
    fn count_strike(&mut self) {
        let loaded = self.walker.grf()[Side::Right as usize][1] >= STRIKE_THRESHOLD;
        self.register_load(loaded);
    }

    /// The strike rule on the prosthetic foot's load at `self.time`.
    fn register_load(&mut self, loaded: bool) {
        if loaded && !self.loaded && self.phase() >= STRIKE_ARMING_PHASE {
            if self.strikes > 0 {
                self.stride = self.time - self.last_strike;
            }
            self.last_strike = self.time;
            self.strikes += 1;
        }
        self.loaded = loaded;
    }

    /// Everything observable now in the plant's terms (the prosthetic side's outputs).
    pub fn snapshot(&self, physics: &Physics) -> Snapshot {
        let w = &self.walker;
        let body = &w.subject.body;
        let pose = w.pose();
        let (q, u) = (w.q(), w.u());
        let (k, a) = (
            Joint::Knee.index(Side::Right),
            Joint::Ankle.index(Side::Right),
        );
        let torques = self.torques(physics);
        let ankle = &torques.ankle;
        let heel = body.point(&pose, Point::Heel(Side::Right));
        let toe = body.point(&pose, Point::Ball(Side::Right));
        let forces = w.point_forces()[Side::Right as usize];
        let applied = ankle.drive.torque + ankle.friction.0;
        let thigh = Segment::Thigh(Side::Right);
        let joint_torques = w.joint_torques();
        Snapshot {
            phase: self.phase(),
            ankle_angle: q[a],
            ankle_velocity: u[a],
            applied_torque: applied,
            heel_force: forces[0][1],
            toe_force: forces[1][1],
            grf: w.grf()[Side::Right as usize],
            foot_clearance: heel.position.y.min(toe.position.y),
            foot_angle: pose.angle(Segment::Foot(Side::Right)),
            foot_velocity_x: 0.5 * (heel.velocity.x + toe.velocity.x),
            knee_angle: q[k],
            knee_velocity: u[k],
            knee_torque: torques.knee,
            knee_reference: torques.knee_reference,
            hip_height: q[Y],
            hip_velocity: u[Y],
            hip_reference: 0.0,
            thigh_angle: pose.angle(thigh),
            thigh_velocity: pose.rate(thigh),
            intact_force: w.grf()[Side::Left as usize][1],
            ankle_x: body.point(&pose, Point::Ankle(Side::Right)).position.x,
            socket_force: 0.0,
            socket_compression: 0.0,
            stop_torque: ankle.stop.torque,
            knee_stop_torque: torques.knee_stop,
            motor_current: physics.actuator.motor.current(ankle.drive.torque),
            motor_voltage: physics.actuator.motor.voltage(ankle.drive.torque, u[a]),
            drive_limited: ankle.drive.limited,
            thigh_reference: 0.0,
            hip_torque: joint_torques[Side::Right as usize][Joint::Hip as usize],
            hip_x: q[X],
            handrail_force: 0.0,
            intact_joint_torques: joint_torques[Side::Left as usize],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn amputee() -> Amputee {
        let physics = crate::parameters::Parameters::DEFAULT.physics(0.0);
        let subject = subject(
            &physics,
            (68.0, 1.7),
            0.0,
            neuromuscular_subject::gains::amputee(),
        );
        Amputee::new(&physics, subject)
    }

    /// Loads at the given times (s), each 10 ms long, from the start posture.
    fn load_at(a: &mut Amputee, times: &[f64]) {
        for k in 0..3000 {
            a.time = k as f64 * 1e-3;
            let loaded = times.iter().any(|&t| a.time >= t && a.time < t + 0.01);
            a.register_load(loaded);
        }
    }

    #[test]
    fn a_bounce_in_stance_is_not_a_stride() {
        // Strikes at 0.2 and 1.5 s (a 1.3 s stride), the foot bouncing 0.12 s after the second.
        let mut a = amputee();
        load_at(&mut a, &[0.2, 1.5, 1.62]);
        assert_eq!(a.strikes, 2);
        assert!((a.stride - 1.3).abs() < 1e-9, "stride {}", a.stride);
        assert!((a.last_strike - 1.5).abs() < 1e-9);
    }

    #[test]
    fn a_strike_after_half_a_stride_counts() {
        let mut a = amputee();
        load_at(&mut a, &[0.2, 1.5, 2.2]);
        assert_eq!(a.strikes, 3);
        assert!((a.stride - 0.7).abs() < 1e-9, "stride {}", a.stride);
    }
}
