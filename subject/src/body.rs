//! The planar seven-segment body: head-arms-trunk (HAT), two thighs, two shanks, two feet.
//!
//! Generalised coordinates `q` (9), velocities `u = dq/dt`:
//!
//! | index | coordinate | unit | positive |
//! |---|---|---|---|
//! | 0, 1 | `x`, `y` of the hip joint (both thighs hinge there) | m | forward, up |
//! | 2 | trunk pitch | rad | leaning forward |
//! | 3 + 3s | hip of side `s` | rad | flexion (thigh forward of the trunk) |
//! | 4 + 3s | knee | rad | flexion |
//! | 5 + 3s | ankle | rad | dorsiflexion (0: sole perpendicular to the shank) |
//!
//! Segment angles are counter-clockwise from the walking direction, as in the plant and
//! Winter's data; each is linear in `q`:
//!
//! - HAT (hip to HAT centre of mass): `alpha = pi/2 - pitch`;
//! - thigh (knee to hip): `phi = pi/2 + hip - pitch`; knee = hip - L_t e(phi);
//! - shank (ankle to knee): `psi = phi - knee`; ankle = knee - L_s e(psi);
//! - foot (sole, heel to toe): `beta = psi - pi/2 + ankle`; a foot point (u along the sole,
//!   v up from it) sits at ankle + u e(beta) + v e_perp(beta).
//!
//! A point is the hip plus a sum of arms `a e(alpha_k) + b e_perp(alpha_k)`, so its velocity is
//! `(x', y') + sum alpha_k' rot90(arm_k)`, its Jacobian column `j` is `e_j` (for x, y) plus
//! `sum c_kj rot90(arm_k)` with `c_kj = d alpha_k / d q_j` constant, and its acceleration at
//! `u' = 0` is `a0 = -sum alpha_k'^2 arm_k`. The equations of motion (Lagrange, per segment
//! `b` with centre-of-mass Jacobian `J_b`, angular row `c_b` and `a0_b`):
//!
//! ```text
//! M(q) u' = Q + sum_b m_b J_b^T (g - a0_b),     M = sum_b (m_b J_b^T J_b + I_b c_b c_b^T)
//! ```
//!
//! where `Q` holds the joint torques (each acts on its own coordinate: a torque that increases
//! the coordinate is positive) and `J_p^T F_p` of every external point force.

use nalgebra::{SMatrix, SVector, Vector2};

/// Number of generalised coordinates.
pub const DOF: usize = 9;
/// A vector over the generalised coordinates.
pub type VecQ = SVector<f64, DOF>;
/// A matrix over the generalised coordinates.
pub type MatQ = SMatrix<f64, DOF, DOF>;
/// A point's Jacobian: rows x, y.
pub type Jacobian = SMatrix<f64, 2, DOF>;

/// Index of the hip's horizontal position.
pub const X: usize = 0;
/// Index of the hip's height.
pub const Y: usize = 1;
/// Index of the trunk pitch.
pub const PITCH: usize = 2;

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// A leg. `Right` carries the prosthesis in the amputee.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Side {
    /// The right leg (the prosthetic side of the amputee).
    Right = 0,
    /// The left leg (always biological).
    Left = 1,
}

impl Side {
    /// Both sides, right first.
    pub const BOTH: [Side; 2] = [Side::Right, Side::Left];

    /// The other leg.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
}

/// The three joints of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Joint {
    /// Hip: flexion positive.
    Hip = 0,
    /// Knee: flexion positive.
    Knee = 1,
    /// Ankle: dorsiflexion positive.
    Ankle = 2,
}

impl Joint {
    /// Hip, knee, ankle.
    pub const ALL: [Joint; 3] = [Joint::Hip, Joint::Knee, Joint::Ankle];

    /// The joint's coordinate index on `side`.
    pub fn index(self, side: Side) -> usize {
        3 + 3 * side as usize + self as usize
    }
}

/// The seven segments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// Head, arms and trunk.
    Hat,
    /// A thigh.
    Thigh(Side),
    /// A shank (for the amputee's right side: the prosthesis's pylon and knee-to-ankle parts).
    Shank(Side),
    /// A foot.
    Foot(Side),
}

impl Segment {
    /// All seven: the HAT, then each leg (right, left) from the thigh down.
    pub const ALL: [Segment; 7] = [
        Segment::Hat,
        Segment::Thigh(Side::Right),
        Segment::Shank(Side::Right),
        Segment::Foot(Side::Right),
        Segment::Thigh(Side::Left),
        Segment::Shank(Side::Left),
        Segment::Foot(Side::Left),
    ];

    fn slot(self) -> usize {
        match self {
            Segment::Hat => 0,
            Segment::Thigh(s) => 1 + 3 * s as usize,
            Segment::Shank(s) => 2 + 3 * s as usize,
            Segment::Foot(s) => 3 + 3 * s as usize,
        }
    }

    /// `d alpha / d q`: the segment angle's constant row (see the module docs).
    fn angle_row(self) -> VecQ {
        let mut row = VecQ::zeros();
        row[PITCH] = -1.0;
        let (side, depth) = match self {
            Segment::Hat => return row,
            Segment::Thigh(s) => (s, 1),
            Segment::Shank(s) => (s, 2),
            Segment::Foot(s) => (s, 3),
        };
        row[Joint::Hip.index(side)] = 1.0;
        if depth >= 2 {
            row[Joint::Knee.index(side)] = -1.0;
        }
        if depth >= 3 {
            row[Joint::Ankle.index(side)] = 1.0;
        }
        row
    }

    /// The coordinates the segment's angle row is not zero on, with their coefficients (+-1):
    /// the trunk pitch, then the joints of its leg above it.
    fn angle_terms(self) -> ([(usize, f64); 4], usize) {
        let mut terms = [(PITCH, -1.0); 4];
        let (side, depth) = match self {
            Segment::Hat => return (terms, 1),
            Segment::Thigh(s) => (s, 1),
            Segment::Shank(s) => (s, 2),
            Segment::Foot(s) => (s, 3),
        };
        let joints = [(Joint::Hip, 1.0), (Joint::Knee, -1.0), (Joint::Ankle, 1.0)];
        for (k, (joint, sign)) in joints[..depth].iter().enumerate() {
            terms[1 + k] = (joint.index(side), *sign);
        }
        (terms, 1 + depth)
    }

    /// The coordinates a point fixed to the segment moves with: the hip's `x`, `y`, then those
    /// of [`Segment::angle_terms`] (the segments above it depend on a subset of them).
    fn moving_coordinates(self) -> ([usize; 6], usize) {
        let (terms, n) = self.angle_terms();
        let mut at = [X, Y, 0, 0, 0, 0];
        for (k, (j, _)) in terms[..n].iter().enumerate() {
            at[2 + k] = *j;
        }
        (at, 2 + n)
    }

    /// The segment angle's constant offset: `alpha = offset + row . q`.
    fn angle_offset(self) -> f64 {
        match self {
            Segment::Hat | Segment::Thigh(_) => std::f64::consts::FRAC_PI_2,
            Segment::Shank(_) => std::f64::consts::FRAC_PI_2,
            Segment::Foot(_) => 0.0,
        }
    }
}

/// Mass properties of one segment.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the centre of mass, normal to the plane (kg m^2).
    pub inertia: f64,
}

/// One leg's lengths and points.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LegGeometry {
    /// Hip to knee (m).
    pub thigh_length: f64,
    /// Thigh centre of mass, distance from the hip (m).
    pub thigh_com: f64,
    /// Knee to ankle (m).
    pub shank_length: f64,
    /// Shank centre of mass, distance from the knee (m).
    pub shank_com: f64,
    /// Foot centre of mass in the foot frame (u along the sole forward, v up; ankle at 0), m.
    pub foot_com: [f64; 2],
    /// Heel contact point in the foot frame (m).
    pub heel: [f64; 2],
    /// Ball (toe) contact point in the foot frame (m).
    pub ball: [f64; 2],
}

/// Mass properties of one leg.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LegInertia {
    /// Thigh.
    pub thigh: Inertia,
    /// Shank.
    pub shank: Inertia,
    /// Foot.
    pub foot: Inertia,
}

/// The body's constants: the HAT and two legs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Body {
    /// Head, arms and trunk.
    pub hat: Inertia,
    /// HAT centre of mass, distance above the hip (m).
    pub hat_com: f64,
    /// Right, left leg geometry.
    pub legs: [LegGeometry; 2],
    /// Right, left leg mass properties.
    pub leg_inertia: [LegInertia; 2],
}

/// A point of the body: which segment it is fixed to and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Point {
    /// The hip joint.
    Hip,
    /// A segment's centre of mass.
    CentreOfMass(Segment),
    /// A knee.
    Knee(Side),
    /// An ankle.
    Ankle(Side),
    /// A heel contact point.
    Heel(Side),
    /// A ball contact point.
    Ball(Side),
}

/// Position, velocity, Jacobian and zero-acceleration bias of one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMotion {
    /// Lab position (m).
    pub position: Vector2<f64>,
    /// Lab velocity (m/s).
    pub velocity: Vector2<f64>,
    /// `d velocity / d u`.
    pub jacobian: Jacobian,
    /// Acceleration when `u' = 0` (m/s^2).
    pub bias: Vector2<f64>,
}

/// Segment angles and rates at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    q: VecQ,
    u: VecQ,
    angle: [f64; 7],
    rate: [f64; 7],
    /// `angle.sin_cos()` of each segment, once: every point's arms use them (a substep
    /// evaluates some 20 points; their trigonometry was a third of a walk's time).
    sin_cos: [(f64, f64); 7],
}

/// An arm `a e(alpha) + b e_perp(alpha)` on a segment.
#[derive(Debug, Clone, Copy)]
struct Arm {
    segment: Segment,
    along: f64,
    across: f64,
}

impl Pose {
    /// Angles and rates of every segment at `(q, u)`.
    pub fn new(q: &VecQ, u: &VecQ) -> Pose {
        let mut angle = [0.0; 7];
        let mut rate = [0.0; 7];
        for seg in Segment::ALL {
            let row = seg.angle_row();
            angle[seg.slot()] = seg.angle_offset() + row.dot(q);
            rate[seg.slot()] = row.dot(u);
        }
        Pose {
            q: *q,
            u: *u,
            angle,
            rate,
            sin_cos: angle.map(f64::sin_cos),
        }
    }

    /// A segment's angle (rad, counter-clockwise from the walking direction; see the module docs).
    pub fn angle(&self, segment: Segment) -> f64 {
        self.angle[segment.slot()]
    }

    /// A segment's angular velocity (rad/s).
    pub fn rate(&self, segment: Segment) -> f64 {
        self.rate[segment.slot()]
    }

    /// The coordinates.
    pub fn q(&self) -> &VecQ {
        &self.q
    }

    /// The velocities.
    pub fn u(&self) -> &VecQ {
        &self.u
    }
}

impl Body {
    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        Segment::ALL.iter().map(|&s| self.inertia(s).mass).sum()
    }

    /// A segment's mass properties.
    pub fn inertia(&self, segment: Segment) -> Inertia {
        match segment {
            Segment::Hat => self.hat,
            Segment::Thigh(s) => self.leg_inertia[s as usize].thigh,
            Segment::Shank(s) => self.leg_inertia[s as usize].shank,
            Segment::Foot(s) => self.leg_inertia[s as usize].foot,
        }
    }

    /// The arms from the hip to `point` (at most three): every whole segment above the one
    /// the point is fixed to, then the point's own arm on it.
    fn arms(&self, point: Point) -> ([Arm; 3], usize) {
        let on = |segment, along, across| Arm {
            segment,
            along,
            across,
        };
        let mut arms = [on(Segment::Hat, 0.0, 0.0); 3];
        let leg = |s: Side| &self.legs[s as usize];
        let at = |segment, p: [f64; 2]| on(segment, p[0], p[1]);
        let local = match point {
            Point::Hip => return (arms, 0),
            Point::CentreOfMass(Segment::Hat) => on(Segment::Hat, self.hat_com, 0.0),
            Point::CentreOfMass(Segment::Thigh(s)) => on(Segment::Thigh(s), -leg(s).thigh_com, 0.0),
            Point::Knee(s) => on(Segment::Thigh(s), -leg(s).thigh_length, 0.0),
            Point::CentreOfMass(Segment::Shank(s)) => on(Segment::Shank(s), -leg(s).shank_com, 0.0),
            Point::Ankle(s) => on(Segment::Shank(s), -leg(s).shank_length, 0.0),
            Point::CentreOfMass(Segment::Foot(s)) => at(Segment::Foot(s), leg(s).foot_com),
            Point::Heel(s) => at(Segment::Foot(s), leg(s).heel),
            Point::Ball(s) => at(Segment::Foot(s), leg(s).ball),
        };
        let mut n = 0;
        if let Segment::Shank(s) | Segment::Foot(s) = local.segment {
            arms[n] = on(Segment::Thigh(s), -leg(s).thigh_length, 0.0);
            n += 1;
        }
        if let Segment::Foot(s) = local.segment {
            arms[n] = on(Segment::Shank(s), -leg(s).shank_length, 0.0);
            n += 1;
        }
        arms[n] = local;
        (arms, n + 1)
    }

    /// Position, velocity, Jacobian and bias of `point` at `pose`.
    pub fn point(&self, pose: &Pose, point: Point) -> PointMotion {
        let mut position = Vector2::new(pose.q[X], pose.q[Y]);
        let mut velocity = Vector2::new(pose.u[X], pose.u[Y]);
        let mut jacobian = Jacobian::zeros();
        jacobian[(0, X)] = 1.0;
        jacobian[(1, Y)] = 1.0;
        let mut bias = Vector2::zeros();
        let (arms, n) = self.arms(point);
        for arm in &arms[..n] {
            let (s, c) = pose.sin_cos[arm.segment.slot()];
            let r = Vector2::new(
                arm.along * c - arm.across * s,
                arm.along * s + arm.across * c,
            );
            let r_perp = Vector2::new(-r.y, r.x);
            let w = pose.rate(arm.segment);
            position += r;
            velocity += w * r_perp;
            bias -= w * w * r;
            let (terms, n) = arm.segment.angle_terms();
            for &(j, c) in &terms[..n] {
                jacobian[(0, j)] += c * r_perp.x;
                jacobian[(1, j)] += c * r_perp.y;
            }
        }
        PointMotion {
            position,
            velocity,
            jacobian,
            bias,
        }
    }

    /// The mass matrix `M(q)` and the generalised force of gravity and the velocity products,
    /// `sum_b m_b J_b^T (g - a0_b)`.
    ///
    /// Each segment's terms are summed over the coordinates it moves with only (3 to 6 of the
    /// 9; elsewhere its Jacobian column and angle row are exact zeros, whose products add
    /// nothing): the same products in the same order as the dense
    /// `m_b J^T J + I_b c c^T`, so the same bits (`sparse_sums_equal_the_dense_ones_bit_for_bit`).
    pub fn mass_matrix_and_bias(&self, pose: &Pose) -> (MatQ, VecQ) {
        let mut m = MatQ::zeros();
        let mut f = VecQ::zeros();
        let g = Vector2::new(0.0, -GRAVITY);
        for seg in Segment::ALL {
            let inertia = self.inertia(seg);
            let c = self.point(pose, Point::CentreOfMass(seg));
            let (at, n) = seg.moving_coordinates();
            let at = &at[..n];
            let j = &c.jacobian;
            let load = g - c.bias;
            for &a in at {
                let (ma0, ma1) = (inertia.mass * j[(0, a)], inertia.mass * j[(1, a)]);
                for &b in at {
                    m[(a, b)] += ma0 * j[(0, b)] + ma1 * j[(1, b)];
                }
                f[a] += ma0 * load.x + ma1 * load.y;
            }
            let (terms, n) = seg.angle_terms();
            for &(a, ca) in &terms[..n] {
                for &(b, cb) in &terms[..n] {
                    m[(a, b)] += inertia.inertia * ca * cb;
                }
            }
        }
        (m, f)
    }

    /// Kinetic energy `u^T M u / 2` from the segments' velocities (J).
    pub fn kinetic_energy(&self, pose: &Pose) -> f64 {
        Segment::ALL
            .iter()
            .map(|&seg| {
                let i = self.inertia(seg);
                let c = self.point(pose, Point::CentreOfMass(seg));
                0.5 * i.mass * c.velocity.norm_squared() + 0.5 * i.inertia * pose.rate(seg).powi(2)
            })
            .sum()
    }

    /// Gravitational potential energy above the belt (J).
    pub fn potential_energy(&self, pose: &Pose) -> f64 {
        Segment::ALL
            .iter()
            .map(|&seg| {
                self.inertia(seg).mass
                    * GRAVITY
                    * self.point(pose, Point::CentreOfMass(seg)).position.y
            })
            .sum()
    }

    /// The whole body's centre of mass (m) and its velocity (m/s).
    pub fn centre_of_mass(&self, pose: &Pose) -> (Vector2<f64>, Vector2<f64>) {
        let mut p = Vector2::zeros();
        let mut v = Vector2::zeros();
        for seg in Segment::ALL {
            let m = self.inertia(seg).mass;
            let c = self.point(pose, Point::CentreOfMass(seg));
            p += m * c.position;
            v += m * c.velocity;
        }
        let total = self.mass();
        (p / total, v / total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GH2010's 80 kg body: the tests' numbers (masses, 0.5 m segments) are its.
    fn test_body() -> Body {
        crate::anthropometry::reference_body()
    }

    fn state() -> (VecQ, VecQ) {
        let q = VecQ::from_column_slice(&[0.1, 0.95, 0.1, 0.3, 0.2, -0.1, -0.2, 0.6, 0.15]);
        let u = VecQ::from_column_slice(&[1.2, -0.1, 0.4, -1.5, 2.0, 0.7, 1.1, -3.0, -0.5]);
        (q, u)
    }

    const POINTS: [Point; 9] = [
        Point::Hip,
        Point::CentreOfMass(Segment::Hat),
        Point::CentreOfMass(Segment::Thigh(Side::Left)),
        Point::Knee(Side::Right),
        Point::CentreOfMass(Segment::Shank(Side::Right)),
        Point::Ankle(Side::Left),
        Point::CentreOfMass(Segment::Foot(Side::Right)),
        Point::Heel(Side::Left),
        Point::Ball(Side::Right),
    ];

    #[test]
    fn upright_pose_puts_the_points_where_the_lengths_say() {
        let body = test_body();
        let q = VecQ::from_column_slice(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let pose = Pose::new(&q, &VecQ::zeros());
        let at = |p| body.point(&pose, p).position;
        assert!((at(Point::Knee(Side::Right)) - Vector2::new(0.0, 0.5)).norm() < 1e-12);
        assert!((at(Point::Ankle(Side::Left)) - Vector2::new(0.0, 0.0)).norm() < 1e-12);
        assert!((at(Point::Heel(Side::Left)) - Vector2::new(-0.04, 0.0)).norm() < 1e-12);
        assert!((at(Point::Ball(Side::Right)) - Vector2::new(0.16, 0.0)).norm() < 1e-12);
        assert!((at(Point::CentreOfMass(Segment::Hat)) - Vector2::new(0.0, 1.35)).norm() < 1e-12);
        // Leaning the trunk forward moves its centre of mass forward; flexing the hip moves the
        // knee forward; dorsiflexing the ankle raises the ball relative to the shank.
        let mut q2 = q;
        q2[PITCH] = 0.1;
        q2[Joint::Hip.index(Side::Right)] = 0.2;
        let pose2 = Pose::new(&q2, &VecQ::zeros());
        assert!(
            body.point(&pose2, Point::CentreOfMass(Segment::Hat))
                .position
                .x
                > 0.0
        );
        assert!(body.point(&pose2, Point::Knee(Side::Right)).position.x > 0.0);
        let mut q3 = q;
        q3[Joint::Ankle.index(Side::Right)] = 0.2;
        let pose3 = Pose::new(&q3, &VecQ::zeros());
        assert!(body.point(&pose3, Point::Ball(Side::Right)).position.y > 0.0);
    }

    #[test]
    fn velocities_jacobians_and_biases_match_finite_differences() {
        let body = test_body();
        let (q, u) = state();
        let h = 1e-6;
        for p in POINTS {
            let m = body.point(&Pose::new(&q, &u), p);
            // velocity = d position / dt along u
            let fwd = body.point(&Pose::new(&(q + h * u), &u), p);
            let back = body.point(&Pose::new(&(q - h * u), &u), p);
            let v_fd = (fwd.position - back.position) / (2.0 * h);
            assert!((v_fd - m.velocity).norm() < 1e-7, "{p:?} velocity");
            assert!((m.jacobian * u - m.velocity).norm() < 1e-12, "{p:?} J u");
            // bias = d velocity / dt at u' = 0
            let a_fd = (fwd.velocity - back.velocity) / (2.0 * h);
            assert!(
                (a_fd - m.bias).norm() < 1e-6,
                "{p:?} bias {a_fd} {}",
                m.bias
            );
        }
    }

    /// The dense sums [`Body::mass_matrix_and_bias`] stands for.
    fn dense_mass_matrix_and_bias(body: &Body, pose: &Pose) -> (MatQ, VecQ) {
        let mut m = MatQ::zeros();
        let mut f = VecQ::zeros();
        let g = Vector2::new(0.0, -GRAVITY);
        for seg in Segment::ALL {
            let inertia = body.inertia(seg);
            let c = body.point(pose, Point::CentreOfMass(seg));
            m += inertia.mass * c.jacobian.transpose() * c.jacobian;
            let row = seg.angle_row();
            m += inertia.inertia * row * row.transpose();
            f += inertia.mass * c.jacobian.transpose() * (g - c.bias);
        }
        (m, f)
    }

    #[test]
    fn sparse_sums_equal_the_dense_ones_bit_for_bit() {
        let body = test_body();
        // A fixed LCG over wide angles and rates, so that every sign and magnitude occurs.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = |scale: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        };
        for _ in 0..20_000 {
            let q = VecQ::from_fn(|_, _| uniform(3.0));
            let u = VecQ::from_fn(|_, _| uniform(20.0));
            let pose = Pose::new(&q, &u);
            let (m, f) = body.mass_matrix_and_bias(&pose);
            let (dm, df) = dense_mass_matrix_and_bias(&body, &pose);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(m.as_slice()), bits(dm.as_slice()), "M at q = {q}");
            assert_eq!(bits(f.as_slice()), bits(df.as_slice()), "f at q = {q}");
            // The angle rows the Jacobians are built from are the dense rows.
            for seg in Segment::ALL {
                let (terms, n) = seg.angle_terms();
                let mut row = VecQ::zeros();
                for &(j, c) in &terms[..n] {
                    row[j] = c;
                }
                assert_eq!(row, seg.angle_row(), "{seg:?}");
            }
        }
    }

    #[test]
    fn mass_matrix_is_the_kinetic_energy_form_and_positive_definite() {
        let body = test_body();
        let (q, u) = state();
        let pose = Pose::new(&q, &u);
        let (m, _) = body.mass_matrix_and_bias(&pose);
        let t = 0.5 * (u.transpose() * m * u)[0];
        assert!((t - body.kinetic_energy(&pose)).abs() < 1e-10 * t);
        assert!((m - m.transpose()).norm() < 1e-12);
        assert!(m.cholesky().is_some());
        assert!((body.mass() - 80.0).abs() < 1e-12);
        // The translational block is the total mass.
        assert!((m[(X, X)] - 80.0).abs() < 1e-12 && (m[(Y, Y)] - 80.0).abs() < 1e-12);
    }

    #[test]
    fn bias_is_lagranges_velocity_terms() {
        // d/dt (M u) - dT/dq = Q_gravity + Q_bias holds along the free motion: check
        // M u' = f by comparing with the Lagrangian computed by finite differences of T and V.
        let body = test_body();
        let (q, u) = state();
        let h = 1e-6;
        let pose = Pose::new(&q, &u);
        let (m, f) = body.mass_matrix_and_bias(&pose);
        let m_dot = {
            let (mp, _) = body.mass_matrix_and_bias(&Pose::new(&(q + h * u), &u));
            let (mm, _) = body.mass_matrix_and_bias(&Pose::new(&(q - h * u), &u));
            (mp - mm) / (2.0 * h)
        };
        let mut lagrange = VecQ::zeros();
        for j in 0..DOF {
            let mut dq = VecQ::zeros();
            dq[j] = h;
            let l = |qq: VecQ| {
                let p = Pose::new(&qq, &u);
                body.kinetic_energy(&p) - body.potential_energy(&p)
            };
            lagrange[j] = (l(q + dq) - l(q - dq)) / (2.0 * h);
        }
        // M u' + M' u - dL/dq = 0  =>  M u' = dL/dq - M' u, which must equal f.
        let rhs = lagrange - m_dot * u;
        assert!((rhs - f).norm() < 1e-5 * (1.0 + f.norm()), "{rhs} vs {f}");
        let _ = m;
    }
}
