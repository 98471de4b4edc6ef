//! The OpenSim 4 documents both models are written as: bodies, one-coordinate joints under a
//! planar ground joint, contact markers, and the external loads that put a ground reaction on
//! a foot's contact points.
//!
//! Every number is written in Rust's shortest round-trip form, so OpenSim reads back exactly
//! the plant's constants.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;

/// A body: mass, mass centre in its frame, planar inertia about the mass centre (the model gives
/// it the same value about x and y, which a planar motion never uses).
pub struct Body<'a> {
    pub name: &'a str,
    pub mass: f64,
    pub com: [f64; 2],
    pub inertia: f64,
}

/// A one-coordinate joint between `parent` and `child`: the joint frame at `at` in the parent
/// (the child's origin is the joint), rotated by `orientation` (x-y-z body-fixed, rad) in both.
pub struct Joint<'a> {
    pub kind: &'a str,
    pub name: &'a str,
    pub parent: &'a str,
    pub child: &'a str,
    pub at: [f64; 2],
    pub orientation: [f64; 3],
    pub coordinate: &'a str,
    pub range: (f64, f64),
}

/// A pin's orientation for a coordinate that turns the child clockwise against its parent
/// (about -z): a half turn about x.
pub const CLOCKWISE: [f64; 3] = [std::f64::consts::PI, 0.0, 0.0];
/// A pin's orientation for a counter-clockwise coordinate (about z).
pub const COUNTER_CLOCKWISE: [f64; 3] = [0.0; 3];

/// A marker fixed to a body: name, body, position in the body's frame.
pub struct Marker<'a> {
    pub name: &'a str,
    pub body: &'a str,
    pub at: [f64; 2],
}

/// One point load of an external-loads file: the force's and the point's column prefix
/// (`PREFIX_force_v{x,y,z}`, `PREFIX_force_p{x,y,z}`, `PREFIX_torque_{x,y,z}`) and the body it
/// acts on.
pub struct PointLoad<'a> {
    pub prefix: &'a str,
    pub body: &'a str,
}

/// The `.osim` document: `bodies`, the planar `ground_pelvis` joint (`pelvis_tilt`,
/// `pelvis_tx`, `pelvis_ty`) and `joints` below it, `markers`.
pub fn model(
    name: &str,
    credits: &str,
    bodies: &[Body],
    joints: &[Joint],
    markers: &[Marker],
) -> String {
    let body_xml: String = bodies.iter().map(body).collect();
    let mut joint_xml = ground_pelvis();
    for j in joints {
        joint_xml.push_str(&joint(j));
    }
    let marker_xml: String = markers
        .iter()
        .map(|m| {
            format!(
                r#"
        <Marker name="{}">
          <socket_parent_frame>/bodyset/{}</socket_parent_frame>
          <location>{} {} 0</location>
          <fixed>true</fixed>
        </Marker>"#,
                m.name,
                m.body,
                num(m.at[0]),
                num(m.at[1])
            )
        })
        .collect();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<!-- Written by legsim from the ProsthesisPlant's configuration (fmu-plant/src/opensim). -->
<OpenSimDocument Version="40000">
  <Model name="{name}">
    <credits>{credits}</credits>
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
      <objects>{marker_xml}
      </objects>
      <groups />
    </MarkerSet>
  </Model>
</OpenSimDocument>
"#,
        num(-crate::system::GRAVITY)
    )
}

/// Column labels of an external-loads file for `loads`, in order: per load its force (N, in
/// ground), point of application (m, in its body's frame) and torque (N.m, zero).
pub fn load_labels(loads: &[PointLoad]) -> Vec<String> {
    let mut labels = Vec::new();
    for load in loads {
        for quantity in ["force_v", "force_p", "torque_"] {
            for axis in ["x", "y", "z"] {
                labels.push(format!("{}_{quantity}{axis}", load.prefix));
            }
        }
    }
    labels
}

/// The values of one point load for [`load_labels`]: force `(x, y)` at `point` of its body.
pub fn load_values(force: [f64; 2], point: [f64; 2]) -> [f64; 9] {
    [
        force[0], force[1], 0.0, point[0], point[1], 0.0, 0.0, 0.0, 0.0,
    ]
}

/// Two contact points' loads from their vertical forces and the foot's total horizontal force
/// `horizontal`, shared between them in proportion to their vertical forces. The plant's
/// friction at each point is its vertical force times a slip function of its own velocity; both
/// points touch the belt at the same height within the contact's penetration, so the share moves
/// the moment about the ankle by at most `horizontal` times that penetration.
pub fn shared_loads(vertical: [f64; 2], points: [[f64; 2]; 2], horizontal: f64) -> [f64; 18] {
    let total = vertical[0] + vertical[1];
    let mut values = [0.0; 18];
    for k in 0..2 {
        let x = if total > 0.0 {
            horizontal * vertical[k] / total
        } else {
            0.0
        };
        values[9 * k..9 * k + 9].copy_from_slice(&load_values([x, vertical[k]], points[k]));
    }
    values
}

/// The external-loads document that applies `loads` of `datafile` (a storage file with
/// [`load_labels`]).
pub fn external_loads(datafile: &str, loads: &[PointLoad]) -> String {
    let mut forces = String::new();
    for load in loads {
        let _ = write!(
            forces,
            r#"
      <ExternalForce name="{prefix}">
        <applied_to_body>{body}</applied_to_body>
        <force_expressed_in_body>ground</force_expressed_in_body>
        <point_expressed_in_body>{body}</point_expressed_in_body>
        <force_identifier>{prefix}_force_v</force_identifier>
        <point_identifier>{prefix}_force_p</point_identifier>
        <torque_identifier>{prefix}_torque_</torque_identifier>
        <data_source_name>{datafile}</data_source_name>
      </ExternalForce>"#,
            prefix = load.prefix,
            body = load.body,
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
    // Frames named after the joint: a body may be the parent of several joints.
    let parent_frame = format!("{}_in_{}", j.name, j.parent);
    let child_frame = format!("{}_in_{}", j.name, j.child);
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

/// The coordinates an `.osim` document declares, in order, after checking that it is
/// well-formed XML (the models' tests).
#[cfg(test)]
pub fn declared_coordinates(xml: &str) -> Vec<&str> {
    let mut reader = quick_xml::Reader::from_str(xml);
    while !matches!(
        reader.read_event().expect("well-formed XML"),
        quick_xml::events::Event::Eof
    ) {}
    xml.split("<Coordinate name=\"")
        .skip(1)
        .map(|rest| &rest[..rest.find('"').unwrap()])
        .collect()
}
