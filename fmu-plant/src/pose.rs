//! Where the plant's segments are, from its outputs: what an exporter or an animation draws.
//!
//! The outputs `hip_x`, `hip_height`, `socket_compression`, `thigh_angle`, `knee_angle` and
//! `ankle_angle` fix the planar chain ([`crate::dynamics`]); [`Pose::of`] evaluates it with the
//! plant's own kinematics, so a drawing or an exported model sees the points the contact law saw.
//! With the neuromuscular amputee (`subject = 2`) the body's posture outputs ([`Posture`]) fix
//! the whole body, and [`BodyPose::of`] evaluates it with the body's own kinematics.

use neuromuscular_subject::body::{
    Body as Segments, Joint, PITCH, Point, Pose as BodyState, Segment, Side, VecQ, X, Y,
};

use crate::dynamics::{ANKLE, ChainGeometry, ChainKinematics, HIP, HIP_X, KNEE, NDOF, THIGH};

/// The outputs that fix the chain's configuration (SI units, the plant's conventions).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Configuration {
    /// `hip_x` (m).
    pub hip_x: f64,
    /// `hip_height`: the body's height (m).
    pub hip_height: f64,
    /// `socket_compression`: the chain's top minus the body's height (m).
    pub socket_compression: f64,
    /// `thigh_angle` (rad, counter-clockwise from the walking direction, pi/2 vertical).
    pub thigh_angle: f64,
    /// `knee_angle` (rad, flexion positive).
    pub knee_angle: f64,
    /// `ankle_angle` (rad, dorsiflexion positive).
    pub ankle_angle: f64,
}

/// Lab positions (m; x walking direction, y up, belt at y = 0) of the chain's points.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pose {
    /// The body (hip joint of the HAT).
    pub body: [f64; 2],
    /// The chain's top (socket end), where the thigh hangs.
    pub hip: [f64; 2],
    pub knee: [f64; 2],
    pub ankle: [f64; 2],
    pub heel: [f64; 2],
    pub toe: [f64; 2],
}

impl Pose {
    /// The pose of `chain` in configuration `c`.
    pub fn of(chain: &ChainGeometry, c: &Configuration) -> Pose {
        let top = c.hip_height + c.socket_compression;
        let mut q = [0.0; NDOF];
        q[HIP] = top;
        q[KNEE] = c.knee_angle;
        q[ANKLE] = c.ankle_angle;
        q[THIGH] = c.thigh_angle;
        q[HIP_X] = c.hip_x;
        let k = ChainKinematics::new(chain, &q, &[0.0; NDOF]);
        Pose {
            body: [c.hip_x, c.hip_height],
            hip: [c.hip_x, top],
            knee: k.knee_position,
            ankle: k.ankle.position,
            heel: k.heel.position,
            toe: k.toe.position,
        }
    }
}

/// The neuromuscular amputee's posture as the plant's outputs give it (`subject = 2`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Posture {
    /// `hip_x` (m).
    pub hip_x: f64,
    /// `hip_height` (m).
    pub hip_height: f64,
    /// `trunk_pitch`, forward lean positive (rad).
    pub trunk_pitch: f64,
    /// `[prosthetic, intact]` legs' `[hip, knee, ankle]` (rad): `hip_angle`, `knee_angle`,
    /// `ankle_angle` and `intact_hip_angle`, `intact_knee_angle`, `intact_ankle_angle`.
    pub legs: [[f64; 3]; 2],
}

impl Posture {
    /// The plant outputs that give a posture, in the order [`Posture::from_outputs`] takes them.
    pub const OUTPUTS: [&'static str; 9] = [
        "hip_x",
        "hip_height",
        "trunk_pitch",
        "hip_angle",
        "knee_angle",
        "ankle_angle",
        "intact_hip_angle",
        "intact_knee_angle",
        "intact_ankle_angle",
    ];

    /// The posture from the values of [`Posture::OUTPUTS`], in that order.
    pub fn from_outputs(v: &[f64]) -> Posture {
        Posture {
            hip_x: v[0],
            hip_height: v[1],
            trunk_pitch: v[2],
            legs: [[v[3], v[4], v[5]], [v[6], v[7], v[8]]],
        }
    }

    /// The body's generalised coordinates (`neuromuscular_subject::body`'s order).
    pub fn q(&self) -> VecQ {
        let mut q = VecQ::zeros();
        q[X] = self.hip_x;
        q[Y] = self.hip_height;
        q[PITCH] = self.trunk_pitch;
        for side in Side::BOTH {
            for joint in Joint::ALL {
                q[joint.index(side)] = self.legs[side as usize][joint as usize];
            }
        }
        q
    }
}

/// One leg's points below the hip (lab m).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegPoints {
    pub knee: [f64; 2],
    pub ankle: [f64; 2],
    pub heel: [f64; 2],
    /// The toe (ball) contact point.
    pub toe: [f64; 2],
}

/// Lab positions (m) of the whole body's points: the hip, the trunk, both legs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyPose {
    pub hip: [f64; 2],
    /// The head-arms-trunk segment's mass centre.
    pub trunk_centre: [f64; 2],
    /// The trunk's top as drawn: twice the mass centre's distance above the hip (a drawing's
    /// choice: the body model has a mass centre, not a length, for its HAT).
    pub trunk_top: [f64; 2],
    /// `[prosthetic, intact]`.
    pub legs: [LegPoints; 2],
}

impl BodyPose {
    /// The pose of the body `body` in posture `p`, with the body's own kinematics.
    pub fn of(body: &Segments, p: &Posture) -> BodyPose {
        let pose = BodyState::new(&p.q(), &VecQ::zeros());
        let at = |point| {
            let v = body.point(&pose, point).position;
            [v.x, v.y]
        };
        let hip = at(Point::Hip);
        let centre = at(Point::CentreOfMass(Segment::Hat));
        BodyPose {
            hip,
            trunk_centre: centre,
            trunk_top: [2.0 * centre[0] - hip[0], 2.0 * centre[1] - hip[1]],
            legs: Side::BOTH.map(|side| LegPoints {
                knee: at(Point::Knee(side)),
                ankle: at(Point::Ankle(side)),
                heel: at(Point::Heel(side)),
                toe: at(Point::Ball(side)),
            }),
        }
    }

    /// The prosthetic side as the limb's [`Pose`] (the body and the chain's top at the hip).
    pub fn prosthetic(&self) -> Pose {
        let leg = self.legs[Side::Right as usize];
        Pose {
            body: self.hip,
            hip: self.hip,
            knee: leg.knee,
            ankle: leg.ankle,
            heel: leg.heel,
            toe: leg.toe,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plant;
    use legsim_model::Model;

    #[test]
    fn a_standing_chain_hangs_straight_below_the_hip() {
        let plant = Plant::new(None);
        let chain = plant.physics().chain();
        let c = Configuration {
            hip_height: 0.9,
            thigh_angle: std::f64::consts::FRAC_PI_2,
            ..Configuration::default()
        };
        let p = Pose::of(&chain, &c);
        assert!((p.knee[0]).abs() < 1e-12);
        assert!((p.knee[1] - (0.9 - chain.thigh_length)).abs() < 1e-12);
        assert!((p.ankle[1] - (0.9 - chain.thigh_length - chain.shank_length)).abs() < 1e-12);
        // Ankle 0 with a vertical shank: the foot's axes are the lab's, so the contact points
        // sit at their foot-frame offsets from the ankle.
        for (point, offset) in [(p.heel, chain.heel), (p.toe, chain.toe)] {
            assert!((point[0] - (p.ankle[0] + offset[0])).abs() < 1e-12);
            assert!((point[1] - (p.ankle[1] + offset[1])).abs() < 1e-12);
        }
        assert!(p.heel[0] < p.toe[0]);
    }

    #[test]
    fn the_amputee_stands_on_two_legs_of_one_length() {
        // Every coordinate 0: both legs hang below the hip, the trunk upright above it, and the
        // prosthetic limb reaches the sole line as the intact leg does (amputee::prosthesis).
        let physics = crate::parameters::Parameters::DEFAULT.physics(0.0);
        let body = crate::amputee::subject(
            &physics,
            (68.0, 1.7),
            0.0,
            neuromuscular_subject::gains::amputee(),
        )
        .body;
        let p = BodyPose::of(
            &body,
            &Posture {
                hip_height: 0.9,
                ..Posture::default()
            },
        );
        assert_eq!(p.hip, [0.0, 0.9]);
        assert!(p.trunk_top[0].abs() < 1e-12 && p.trunk_top[1] > p.trunk_centre[1]);
        let sole = |leg: &LegPoints| leg.heel[1].min(leg.toe[1]);
        for leg in &p.legs {
            assert!(leg.knee[0].abs() < 1e-12 && leg.ankle[0].abs() < 1e-12);
        }
        let [prosthetic, intact] = p.legs;
        assert!((sole(&prosthetic) - sole(&intact)).abs() < 1e-12);
        assert_eq!(p.prosthetic().toe, prosthetic.toe);
    }
}
