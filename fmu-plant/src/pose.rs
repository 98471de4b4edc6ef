//! Where the plant's segments are, from its outputs: what an exporter or an animation draws.
//!
//! The outputs `hip_x`, `hip_height`, `socket_compression`, `thigh_angle`, `knee_angle` and
//! `ankle_angle` fix the planar chain ([`crate::dynamics`]); [`Pose::of`] evaluates it with the
//! plant's own kinematics, so a drawing or an exported model sees the points the contact law saw.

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
}
