//! The neuromuscular amputee wearing the prosthesis (`subject = 2`) as an OpenSim model: the
//! whole body, its motion and the ground reaction on both feet.
//!
//! Model (planar, in OpenSim's x-y plane: x the walking direction, y up, z out of the page; the
//! body's coordinates are `neuromuscular_subject::body`'s):
//! - `ground_pelvis` (PlanarJoint: `pelvis_tilt` = `-trunk_pitch`, `pelvis_tx` = `hip_x`,
//!   `pelvis_ty` = `hip_height`): the head-arms-trunk segment `pelvis`, its origin at the hip
//!   joint, its mass centre above it (the body's forward lean turns it clockwise).
//! - Each leg `s` (`r` the prosthetic side, `l` the intact one): `hip_s` (PinJoint on the pelvis
//!   at the hip, `hip_flexion_s` = hip flexion, thigh from the trunk), `knee_s` (about -z:
//!   `knee_angle_s` = knee flexion), `ankle_s` (`ankle_angle_s` = dorsiflexion, 0 with the sole
//!   perpendicular to the shank). Each segment's frame has its origin at its proximal joint and
//!   y along the segment (up when it hangs); the foot's frame is the body's sole frame (x along
//!   the sole forward, y up from it, the ankle at 0).
//! - Markers `heel_contact_r`, `toe_contact_r`, `heel_contact_l`, `ball_contact_l`: the feet's
//!   contact points.
//!
//! Masses, mass centres, inertias and lengths are the configured body's (GH2010 scaled, the
//! prosthesis's shank and foot from the plant, the HAT's mass trimmed so the model weighs
//! `body_mass`). Left out, because OpenSim has no element for them here: the muscles and
//! reflexes, the contact law, the prosthesis's controllers, and the ankle drive's reflected rotor
//! inertia (an inverse dynamics of the exported motion returns the prosthetic ankle's moment less
//! `J_r theta''`, as with the limb model).

use std::f64::consts::PI;

use neuromuscular_subject::body::{Body as Segments, Side};

use super::xml::{self, Body, Joint, Marker, PointLoad};
pub use crate::pose::Posture;

/// The model's coordinates in the order [`coordinates`] returns them.
pub const COORDINATES: [&str; 9] = [
    "pelvis_tilt",
    "pelvis_tx",
    "pelvis_ty",
    "hip_flexion_r",
    "knee_angle_r",
    "ankle_angle_r",
    "hip_flexion_l",
    "knee_angle_l",
    "ankle_angle_l",
];

/// Which of [`COORDINATES`] are rotations (written in degrees in a motion file).
pub const ROTATIONAL: [bool; 9] = [true, false, false, true, true, true, true, true, true];

/// The coordinates of `p` in OpenSim's units (degrees for rotations, metres).
pub fn coordinates(p: &Posture) -> [f64; 9] {
    let [r, l] = p.legs;
    [
        -p.trunk_pitch.to_degrees(),
        p.hip_x,
        p.hip_height,
        r[0].to_degrees(),
        r[1].to_degrees(),
        r[2].to_degrees(),
        l[0].to_degrees(),
        l[1].to_degrees(),
        l[2].to_degrees(),
    ]
}

/// The four point loads: the prosthetic foot's heel and toe, the intact foot's heel and ball.
const LOADS: [PointLoad; 4] = [
    PointLoad {
        prefix: "heel_r",
        body: "foot_r",
    },
    PointLoad {
        prefix: "toe_r",
        body: "foot_r",
    },
    PointLoad {
        prefix: "heel_l",
        body: "foot_l",
    },
    PointLoad {
        prefix: "ball_l",
        body: "foot_l",
    },
];

/// One foot's ground reaction as the plant's outputs give it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootLoad {
    /// Vertical forces of its heel and its toe (ball) point (N): `grf_y - toe_force` and
    /// `toe_force`; `intact_heel_force` and `intact_ball_force`.
    pub vertical: [f64; 2],
    /// Its total horizontal force (N): `grf_x`; `intact_grf_x`.
    pub horizontal: f64,
}

/// Column labels of the external-loads file: per point (heel_r, toe_r, heel_l, ball_l) its force
/// (N, in ground), point of application (m, in its foot's frame) and torque (N.m, zero).
pub fn ground_reaction_labels() -> Vec<String> {
    xml::load_labels(&LOADS)
}

/// The values for [`ground_reaction_labels`] of the feet's loads `[prosthetic, intact]`, each
/// foot's horizontal force shared between its points in proportion to their vertical forces
/// (`xml::shared_loads`).
pub fn ground_reaction(body: &Segments, feet: [FootLoad; 2]) -> Vec<f64> {
    let mut values = Vec::with_capacity(36);
    for side in Side::BOTH {
        let leg = &body.legs[side as usize];
        let foot = feet[side as usize];
        values.extend(xml::shared_loads(
            foot.vertical,
            [leg.heel, leg.ball],
            foot.horizontal,
        ));
    }
    values
}

/// The external-loads document that applies the ground reaction of `datafile` (a storage file
/// with [`ground_reaction_labels`]) to both feet.
pub fn external_loads_xml(datafile: &str) -> String {
    xml::external_loads(datafile, &LOADS)
}

/// The `.osim` document of the configured body `body`.
pub fn model_xml(body: &Segments, name: &str) -> String {
    const THIGH: [&str; 2] = ["thigh_r", "thigh_l"];
    const SHANK: [&str; 2] = ["shank_r", "shank_l"];
    const FOOT: [&str; 2] = ["foot_r", "foot_l"];
    const HIP: [&str; 2] = ["hip_flexion_r", "hip_flexion_l"];
    const KNEE: [&str; 2] = ["knee_angle_r", "knee_angle_l"];
    const ANKLE: [&str; 2] = ["ankle_angle_r", "ankle_angle_l"];
    const JOINTS: [[&str; 3]; 2] = [
        ["hip_r", "knee_r", "ankle_r"],
        ["hip_l", "knee_l", "ankle_l"],
    ];
    let mut bodies = vec![Body {
        name: "pelvis",
        mass: body.hat.mass,
        com: [0.0, body.hat_com],
        inertia: body.hat.inertia,
    }];
    let mut joints = Vec::new();
    for side in Side::BOTH {
        let s = side as usize;
        let (leg, mass) = (&body.legs[s], &body.leg_inertia[s]);
        bodies.extend([
            Body {
                name: THIGH[s],
                mass: mass.thigh.mass,
                com: [0.0, -leg.thigh_com],
                inertia: mass.thigh.inertia,
            },
            Body {
                name: SHANK[s],
                mass: mass.shank.mass,
                com: [0.0, -leg.shank_com],
                inertia: mass.shank.inertia,
            },
            Body {
                name: FOOT[s],
                mass: mass.foot.mass,
                com: leg.foot_com,
                inertia: mass.foot.inertia,
            },
        ]);
        let pin = |name, parent, child, at, orientation, coordinate| Joint {
            kind: "PinJoint",
            name,
            parent,
            child,
            at,
            orientation,
            coordinate,
            range: (-PI, PI),
        };
        joints.extend([
            pin(
                JOINTS[s][0],
                "pelvis",
                THIGH[s],
                [0.0, 0.0],
                xml::COUNTER_CLOCKWISE,
                HIP[s],
            ),
            // Flexion turns the shank clockwise against the thigh.
            pin(
                JOINTS[s][1],
                THIGH[s],
                SHANK[s],
                [0.0, -leg.thigh_length],
                xml::CLOCKWISE,
                KNEE[s],
            ),
            pin(
                JOINTS[s][2],
                SHANK[s],
                FOOT[s],
                [0.0, -leg.shank_length],
                xml::COUNTER_CLOCKWISE,
                ANKLE[s],
            ),
        ]);
    }
    let [right, left] = body.legs;
    let markers = [
        Marker {
            name: "heel_contact_r",
            body: "foot_r",
            at: right.heel,
        },
        Marker {
            name: "toe_contact_r",
            body: "foot_r",
            at: right.ball,
        },
        Marker {
            name: "heel_contact_l",
            body: "foot_l",
            at: left.heel,
        },
        Marker {
            name: "ball_contact_l",
            body: "foot_l",
            at: left.ball,
        },
    ];
    xml::model(
        name,
        "legsim ProsthesisPlant: Geyer and Herr 2010's planar body, amputated above the right knee, wearing the powered prosthesis on a treadmill",
        &bodies,
        &joints,
        &markers,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use neuromuscular_subject::body::{Joint as BodyJoint, Point, Pose, VecQ};

    fn amputee_body() -> Segments {
        let physics = crate::parameters::Parameters::DEFAULT.physics(0.0);
        crate::amputee::subject(
            &physics,
            (68.0, 1.7),
            0.0,
            neuromuscular_subject::gains::amputee(),
        )
        .body
    }

    #[test]
    fn the_model_weighs_the_body_and_names_every_coordinate_once() {
        let body = amputee_body();
        let xml = model_xml(&body, "amputee");
        assert_eq!(xml::declared_coordinates(&xml), COORDINATES);
        let total: f64 = xml
            .split("<mass>")
            .skip(1)
            .map(|r| r[..r.find('<').unwrap()].parse::<f64>().unwrap())
            .sum();
        assert!((total - 68.0).abs() < 1e-9, "{total}");
    }

    #[test]
    fn the_coordinates_follow_the_body_conventions() {
        // The sole's angle in OpenSim's terms (the sum of the chain's rotations, the knee's
        // clockwise) equals the body's foot angle; pelvis_tilt turns the trunk backwards.
        let (pitch, legs) = (0.1, [[0.3, 0.5, -0.2], [-0.2, 0.1, 0.15]]);
        let c = coordinates(&Posture {
            hip_x: 0.2,
            hip_height: 0.9,
            trunk_pitch: pitch,
            legs,
        });
        let mut q = VecQ::zeros();
        q[2] = pitch;
        for side in Side::BOTH {
            for j in BodyJoint::ALL {
                q[j.index(side)] = legs[side as usize][j as usize];
            }
        }
        let pose = Pose::new(&q, &VecQ::zeros());
        let body = amputee_body();
        for (side, first) in [(Side::Right, 3), (Side::Left, 6)] {
            let sole = (c[0] + c[first] - c[first + 1] + c[first + 2]).to_radians();
            let heel = body.point(&pose, Point::Heel(side)).position;
            let toe = body.point(&pose, Point::Ball(side)).position;
            let body_sole = (toe.y - heel.y).atan2(toe.x - heel.x);
            assert!(
                (sole - body_sole).abs() < 1e-12,
                "{side:?}: {sole} vs {body_sole}"
            );
        }
    }

    #[test]
    fn each_foot_carries_its_own_loads() {
        let body = amputee_body();
        let v = ground_reaction(
            &body,
            [
                FootLoad {
                    vertical: [300.0, 100.0],
                    horizontal: -40.0,
                },
                FootLoad {
                    vertical: [0.0, 200.0],
                    horizontal: 20.0,
                },
            ],
        );
        assert_eq!(v.len(), ground_reaction_labels().len());
        assert_eq!((v[0], v[1]), (-30.0, 300.0));
        assert_eq!((v[9], v[10]), (-10.0, 100.0));
        assert_eq!((v[18], v[19]), (0.0, 0.0));
        assert_eq!((v[27], v[28]), (20.0, 200.0));
        assert_eq!([v[30], v[31]], body.legs[Side::Left as usize].ball);
    }
}
