//! The plant as an OpenSim model: its segments, masses, inertias, joints and contact points in
//! an `.osim` document (OpenSim 4), the coordinates of a run as OpenSim names and units them,
//! and the ground reaction as external loads on the foot.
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
use std::fmt::Write as _;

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

/// Column labels of the external-loads file, for the heel and then the toe: force (N, in
/// ground), point of application (m, in the foot frame), torque (N.m, zero).
pub fn ground_reaction_labels() -> Vec<String> {
    let mut labels = Vec::new();
    for point in ["heel_r", "toe_r"] {
        for quantity in ["force_v", "force_p", "torque_"] {
            for axis in ["x", "y", "z"] {
                labels.push(format!("{point}_{quantity}{axis}"));
            }
        }
    }
    labels
}

/// The values for [`ground_reaction_labels`]: the vertical forces of the heel and toe points
/// (outputs `heel_force`, `toe_force`) at their foot-frame positions, and the total horizontal
/// ground reaction `grf_x` shared between them in proportion to their vertical forces. The
/// plant's friction at each point is its vertical force times a slip function of its own
/// velocity; both points touch the belt at the same height within the contact's penetration, so
/// the share moves the moment about the ankle by at most `grf_x` times that penetration.
pub fn ground_reaction(physics: &Physics, heel_force: f64, toe_force: f64, grf_x: f64) -> Vec<f64> {
    let total = heel_force + toe_force;
    let mut values = Vec::with_capacity(18);
    for (vertical, point) in [(heel_force, physics.leg.heel), (toe_force, physics.leg.toe)] {
        let horizontal = if total > 0.0 {
            grf_x * vertical / total
        } else {
            0.0
        };
        values.extend([
            horizontal, vertical, 0.0, point[0], point[1], 0.0, 0.0, 0.0, 0.0,
        ]);
    }
    values
}

/// The external-loads document that applies the ground reaction of `datafile` (a storage file
/// with [`ground_reaction_labels`]) to the foot.
pub fn external_loads_xml(datafile: &str) -> String {
    let mut forces = String::new();
    for point in ["heel_r", "toe_r"] {
        let _ = write!(
            forces,
            r#"
      <ExternalForce name="{point}">
        <applied_to_body>foot_r</applied_to_body>
        <force_expressed_in_body>ground</force_expressed_in_body>
        <point_expressed_in_body>foot_r</point_expressed_in_body>
        <force_identifier>{point}_force_v</force_identifier>
        <point_identifier>{point}_force_p</point_identifier>
        <torque_identifier>{point}_torque_</torque_identifier>
        <data_source_name>{datafile}</data_source_name>
      </ExternalForce>"#
        );
    }
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads name="ground_reaction">
    <objects>{forces}
    </objects>
    <groups />
    <datafile>{datafile}</datafile>
  </ExternalLoads>
</OpenSimDocument>
"#
    )
}

/// A body: mass, mass centre in its frame, planar inertia about the mass centre.
struct Body<'a> {
    name: &'a str,
    mass: f64,
    com: [f64; 2],
    inertia: f64,
}

/// A one-coordinate joint between `parent` and `child`: the joint frame at `at` in the parent
/// (the child's origin is the joint), rotated by `orientation` (x-y-z body-fixed, rad) in both.
struct Joint<'a> {
    kind: &'a str,
    name: &'a str,
    parent: &'a str,
    child: &'a str,
    at: [f64; 2],
    orientation: [f64; 3],
    coordinate: &'a str,
    range: (f64, f64),
}

/// The `.osim` document of the plant configured as `physics`.
pub fn model_xml(physics: &Physics, name: &str) -> String {
    let leg = &physics.leg;
    let half_turn_about_x = [std::f64::consts::PI, 0.0, 0.0];
    let quarter_turn_about_z = [0.0, 0.0, FRAC_PI_2];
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
            orientation: quarter_turn_about_z,
            coordinate: "socket_compression_r",
            range: (-0.1, 0.1),
        },
        Joint {
            kind: "PinJoint",
            name: "hip_r",
            parent: "socket_r",
            child: "thigh_r",
            at: [0.0, 0.0],
            orientation: [0.0; 3],
            coordinate: "hip_flexion_r",
            range: (-2.0, 2.0),
        },
        Joint {
            kind: "PinJoint",
            name: "knee_r",
            parent: "thigh_r",
            child: "shank_r",
            at: [0.0, -leg.thigh_length],
            // About -z: flexion (the shank turning clockwise against the thigh) positive.
            orientation: half_turn_about_x,
            coordinate: "knee_angle_r",
            range: (physics.knee_stops.lower, physics.knee_stops.upper),
        },
        Joint {
            kind: "PinJoint",
            name: "ankle_r",
            parent: "shank_r",
            child: "foot_r",
            at: [0.0, -leg.shank_length],
            orientation: [0.0; 3],
            coordinate: "ankle_angle_r",
            range: (physics.stops.lower, physics.stops.upper),
        },
    ];
    let mut body_xml = String::new();
    for b in &bodies {
        body_xml.push_str(&body(b));
    }
    let mut joint_xml = ground_pelvis();
    for j in &joints {
        joint_xml.push_str(&joint(j));
    }
    let markers = [("heel_contact_r", leg.heel), ("toe_contact_r", leg.toe)]
        .iter()
        .map(|(marker, at)| {
            format!(
                r#"
        <Marker name="{marker}">
          <socket_parent_frame>/bodyset/foot_r</socket_parent_frame>
          <location>{} {} 0</location>
          <fixed>true</fixed>
        </Marker>"#,
                num(at[0]),
                num(at[1])
            )
        })
        .collect::<String>();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- Written by legsim from the ProsthesisPlant's configuration (fmu-plant/src/opensim.rs). -->
<OpenSimDocument Version="40000">
  <Model name="{name}">
    <credits>legsim ProsthesisPlant: planar transfemoral prosthesis on a treadmill</credits>
    <gravity>0 {} 0</gravity>
    <length_units>meters</length_units>
    <force_units>N</force_units>
    <BodySet name="bodyset">
      <objects>{body_xml}
      </objects>
      <groups />
    </BodySet>
    <JointSet name="jointset">
      <objects>{joint_xml}
      </objects>
      <groups />
    </JointSet>
    <MarkerSet name="markerset">
      <objects>{markers}
      </objects>
      <groups />
    </MarkerSet>
  </Model>
</OpenSimDocument>
"#,
        num(-crate::system::GRAVITY)
    )
}

/// A number as OpenSim reads it back exactly (Rust's shortest round-trip form).
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn body(b: &Body) -> String {
    let i = num(b.inertia);
    format!(
        r#"
        <Body name="{}">
          <mass>{}</mass>
          <mass_center>{} {} 0</mass_center>
          <inertia>{i} {i} {i} 0 0 0</inertia>
        </Body>"#,
        b.name,
        num(b.mass),
        num(b.com[0]),
        num(b.com[1])
    )
}

fn offset_frame(name: &str, body_path: &str, at: [f64; 2], orientation: [f64; 3]) -> String {
    format!(
        r#"
            <PhysicalOffsetFrame name="{name}">
              <socket_parent>{body_path}</socket_parent>
              <translation>{} {} 0</translation>
              <orientation>{} {} {}</orientation>
            </PhysicalOffsetFrame>"#,
        num(at[0]),
        num(at[1]),
        num(orientation[0]),
        num(orientation[1]),
        num(orientation[2])
    )
}

fn coordinate(name: &str, range: (f64, f64)) -> String {
    format!(
        r#"
            <Coordinate name="{name}">
              <default_value>0</default_value>
              <range>{} {}</range>
              <clamped>false</clamped>
              <locked>false</locked>
            </Coordinate>"#,
        num(range.0),
        num(range.1)
    )
}

fn joint(j: &Joint) -> String {
    let parent_frame = format!("{}_offset", j.parent);
    let child_frame = format!("{}_offset", j.child);
    format!(
        r#"
        <{kind} name="{name}">
          <socket_parent_frame>{parent_frame}</socket_parent_frame>
          <socket_child_frame>{child_frame}</socket_child_frame>
          <coordinates>{coordinate}
          </coordinates>
          <frames>{parent}{child}
          </frames>
        </{kind}>"#,
        kind = j.kind,
        name = j.name,
        coordinate = coordinate(j.coordinate, j.range),
        parent = offset_frame(
            &parent_frame,
            &format!("/bodyset/{}", j.parent),
            j.at,
            j.orientation
        ),
        child = offset_frame(
            &child_frame,
            &format!("/bodyset/{}", j.child),
            [0.0, 0.0],
            j.orientation
        ),
    )
}

fn ground_pelvis() -> String {
    let coordinates = [
        coordinate("pelvis_tilt", (-FRAC_PI_2, FRAC_PI_2)),
        coordinate("pelvis_tx", (-10.0, 10.0)),
        coordinate("pelvis_ty", (-1.0, 3.0)),
    ]
    .concat();
    format!(
        r#"
        <PlanarJoint name="ground_pelvis">
          <socket_parent_frame>ground_offset</socket_parent_frame>
          <socket_child_frame>pelvis_offset</socket_child_frame>
          <coordinates>{coordinates}
          </coordinates>
          <frames>{}{}
          </frames>
        </PlanarJoint>"#,
        offset_frame("ground_offset", "/ground", [0.0, 0.0], [0.0; 3]),
        offset_frame("pelvis_offset", "/bodyset/pelvis", [0.0, 0.0], [0.0; 3]),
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
        let mut reader = quick_xml::Reader::from_str(&xml);
        while !matches!(
            reader.read_event().expect("well-formed XML"),
            quick_xml::events::Event::Eof
        ) {}
        let names: Vec<&str> = xml
            .split("<Coordinate name=\"")
            .skip(1)
            .map(|rest| &rest[..rest.find('"').unwrap()])
            .collect();
        assert_eq!(names, COORDINATES);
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
