//! The prosthetic limb as an OpenSim model (the prescribed limb and the held walker, `subject`
//! 0 and 1): its segments, masses, inertias, joints and contact points, the coordinates of a run
//! as OpenSim names and units them, and the ground reaction as external loads on the foot.
//!
//! Model (planar, in OpenSim's x-y plane: x the walking direction, y up, z out of the page):
//! - `ground_pelvis` (PlanarJoint: `pelvis_tilt`, `pelvis_tx`, `pelvis_ty`): the body (HAT and
//!   everything the plant moves with the hip) as a point mass at the hip joint. The plant holds
//!   the trunk upright, so `pelvis_tilt` is 0 in every exported motion.
//! - `socket_r` (SliderJoint along y: `socket_compression_r`): the socket/pylon compliance; the
//!   chain's top is `socket_compression` above the body (output `socket_compression`).
//! - `hip_r` (PinJoint: `hip_flexion_r` = `thigh_angle` - pi/2), `knee_r` (PinJoint about -z:
//!   `knee_angle_r` = `knee_angle`, flexion positive), `ankle_r` (PinJoint: `ankle_angle_r` =
//!   `ankle_angle`, dorsiflexion positive): with every coordinate 0 the thigh and shank hang
//!   vertically and the sole is horizontal, as in the plant's conventions.
//! - Markers `heel_contact_r` and `toe_contact_r` on the foot: the plant's two contact points.
//!
//! Left out, because OpenSim has no element for them here: the contact law, the knee's and the
//! subject's controllers, the intact leg (a spring between the body and the belt, not a
//! segment), the handrail, and the drive's reflected rotor inertia on the ankle (an inverse
//! dynamics of the exported motion therefore returns the joint moment less `J_r theta''`).
//! The plant's segment inertias are planar (about z); the model gives each body the same value
//! about x and y, which the planar motion never uses.

use std::f64::consts::FRAC_PI_2;

use super::xml::{self, Body, Joint, Marker, PointLoad};
use crate::pose::Configuration;
use crate::system::Physics;

/// The model's coordinates in the order [`coordinates`] returns them.
pub const COORDINATES: [&str; 7] = [
    "pelvis_tilt",
    "pelvis_tx",
    "pelvis_ty",
    "socket_compression_r",
    "hip_flexion_r",
    "knee_angle_r",
    "ankle_angle_r",
];

/// Which of [`COORDINATES`] are rotations (written in degrees in a motion file).
pub const ROTATIONAL: [bool; 7] = [true, false, false, false, true, true, true];

/// The coordinates of configuration `c` in OpenSim's units (degrees for rotations, metres).
pub fn coordinates(c: &Configuration) -> [f64; 7] {
    [
        0.0,
        c.hip_x,
        c.hip_height,
        c.socket_compression,
        (c.thigh_angle - FRAC_PI_2).to_degrees(),
        c.knee_angle.to_degrees(),
        c.ankle_angle.to_degrees(),
    ]
}

/// The limb's two point loads: the ground reaction on the foot's heel and toe.
const LOADS: [PointLoad; 2] = [
    PointLoad {
        prefix: "heel_r",
        body: "foot_r",
    },
    PointLoad {
        prefix: "toe_r",
        body: "foot_r",
    },
];

/// Column labels of the external-loads file, for the heel and then the toe: force (N, in
/// ground), point of application (m, in the foot frame), torque (N.m, zero).
pub fn ground_reaction_labels() -> Vec<String> {
    xml::load_labels(&LOADS)
}

/// The values for [`ground_reaction_labels`]: the vertical forces of the heel and toe points
/// (outputs `heel_force`, `toe_force`) at their foot-frame positions, and the total horizontal
/// ground reaction `grf_x` shared between them in proportion to their vertical forces
/// (`xml::shared_loads`).
pub fn ground_reaction(physics: &Physics, heel_force: f64, toe_force: f64, grf_x: f64) -> Vec<f64> {
    xml::shared_loads(
        [heel_force, toe_force],
        [physics.leg.heel, physics.leg.toe],
        grf_x,
    )
    .to_vec()
}

/// The external-loads document that applies the ground reaction of `datafile` (a storage file
/// with [`ground_reaction_labels`]) to the foot.
pub fn external_loads_xml(datafile: &str) -> String {
    xml::external_loads(datafile, &LOADS)
}

/// The `.osim` document of the plant configured as `physics`.
pub fn model_xml(physics: &Physics, name: &str) -> String {
    let leg = &physics.leg;
    let bodies = [
        Body {
            name: "pelvis",
            mass: leg.hip_mass - leg.thigh.mass,
            com: [0.0, 0.0],
            inertia: 0.0,
        },
        Body {
            name: "socket_r",
            mass: 0.0,
            com: [0.0, 0.0],
            inertia: 0.0,
        },
        Body {
            name: "thigh_r",
            mass: leg.thigh.mass,
            com: [0.0, -leg.thigh_com],
            inertia: leg.thigh.inertia,
        },
        Body {
            name: "shank_r",
            mass: leg.shank.mass,
            com: [0.0, -leg.shank_com],
            inertia: leg.shank.inertia,
        },
        Body {
            name: "foot_r",
            mass: leg.foot.mass,
            com: leg.foot_com,
            inertia: leg.foot.inertia,
        },
    ];
    let joints = [
        Joint {
            kind: "SliderJoint",
            name: "socket_r",
            parent: "pelvis",
            child: "socket_r",
            at: [0.0, 0.0],
            // The slider moves along x: a quarter turn about z puts it along y.
            orientation: [0.0, 0.0, FRAC_PI_2],
            coordinate: "socket_compression_r",
            range: (-0.1, 0.1),
        },
        Joint {
            kind: "PinJoint",
            name: "hip_r",
            parent: "socket_r",
            child: "thigh_r",
            at: [0.0, 0.0],
            orientation: xml::COUNTER_CLOCKWISE,
            coordinate: "hip_flexion_r",
            range: (-2.0, 2.0),
        },
        Joint {
            kind: "PinJoint",
            name: "knee_r",
            parent: "thigh_r",
            child: "shank_r",
            at: [0.0, -leg.thigh_length],
            // Flexion turns the shank clockwise against the thigh.
            orientation: xml::CLOCKWISE,
            coordinate: "knee_angle_r",
            range: (physics.knee_stops.lower, physics.knee_stops.upper),
        },
        Joint {
            kind: "PinJoint",
            name: "ankle_r",
            parent: "shank_r",
            child: "foot_r",
            at: [0.0, -leg.shank_length],
            orientation: xml::COUNTER_CLOCKWISE,
            coordinate: "ankle_angle_r",
            range: (physics.stops.lower, physics.stops.upper),
        },
    ];
    let markers = [
        Marker {
            name: "heel_contact_r",
            body: "foot_r",
            at: leg.heel,
        },
        Marker {
            name: "toe_contact_r",
            body: "foot_r",
            at: leg.toe,
        },
    ];
    xml::model(
        name,
        "legsim ProsthesisPlant: planar transfemoral prosthesis on a treadmill",
        &bodies,
        &joints,
        &markers,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plant;
    use legsim_model::Model;

    #[test]
    fn the_model_is_well_formed_and_names_every_coordinate_once() {
        let plant = Plant::new(None);
        let xml = model_xml(plant.physics(), "prosthesis");
        assert_eq!(xml::declared_coordinates(&xml), COORDINATES);
    }

    #[test]
    fn the_ground_reaction_shares_the_horizontal_force_by_the_vertical() {
        let plant = Plant::new(None);
        let v = ground_reaction(plant.physics(), 300.0, 100.0, -40.0);
        assert_eq!(v.len(), ground_reaction_labels().len());
        assert_eq!((v[0], v[1]), (-30.0, 300.0));
        assert_eq!((v[9], v[10]), (-10.0, 100.0));
        assert_eq!(v[3], plant.physics().leg.heel[0]);
        assert!(
            ground_reaction(plant.physics(), 0.0, 0.0, 0.0)
                .iter()
                .step_by(9)
                .all(|f| *f == 0.0)
        );
    }
}
