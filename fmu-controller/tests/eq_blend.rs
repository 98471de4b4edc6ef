//! `eq_blend`: the torque jumps of the paper's piecewise-constant equilibrium at the interior
//! section ends shrink, the rest of the torque curve is the paper's bit for bit, and
//! `eq_blend = 0` is the paper exactly.

mod common;

use common::{H, get, set, set_checked, step, with_set};
use legsim_model::{Status, VecLogger};

/// Width used here: 0.04 of the gait cycle (52 ms at the 1.3 s stride).
const BLEND: f64 = 0.04;

/// One stride from the start (no heel strike): `(phase, torque)` every `H`, with a smooth
/// ankle trajectory that is not at the equilibrium (so every theta_eq jump shows in the torque).
fn stride(set_name: &str, eq_blend: Option<f64>) -> Vec<(f64, f64)> {
    let mut c = with_set(set_name);
    if let Some(w) = eq_blend {
        set_checked(&mut c, "eq_blend", w).unwrap();
    }
    let mut log = VecLogger::default();
    let mut trace = Vec::new();
    for n in 0..1300 {
        let t = n as f64 * H;
        let w = std::f64::consts::TAU / 1.3;
        set(&mut c, "ankle_angle", 0.15 * (w * t).sin()).unwrap();
        set(&mut c, "ankle_velocity", 0.15 * w * (w * t).cos()).unwrap();
        set(&mut c, "heel_force", 0.0).unwrap();
        assert_ne!(
            legsim_model::Model::calculate_values(&mut c, &mut log),
            Status::Error
        );
        trace.push((get(&c, "phase"), get(&c, "ankle_torque")));
        step(&mut c, H, &mut log);
    }
    trace
}

/// Largest second difference of the torque (1 ms samples) with the phase within `half` of
/// `boundary`: a jump of size J shows as ~J, a smooth curve as O(h^2) (the trajectory's own
/// slope, ~0.3 N.m per sample here, cancels).
fn kink_at(trace: &[(f64, f64)], boundary: f64, half: f64) -> f64 {
    trace
        .windows(3)
        .filter(|w| w.iter().any(|(s, _)| (s - boundary).abs() <= half))
        .map(|w| (w[2].1 - 2.0 * w[1].1 + w[0].1).abs())
        .fold(0.0, f64::max)
}

/// Largest sample-to-sample torque change (1 ms) with the phase within `half` of `boundary`
/// (includes the trajectory's own slope).
fn step_at(trace: &[(f64, f64)], boundary: f64, half: f64) -> f64 {
    trace
        .windows(2)
        .filter(|w| w.iter().any(|(s, _)| (s - boundary).abs() <= half))
        .map(|w| (w[1].1 - w[0].1).abs())
        .fold(0.0, f64::max)
}

#[test]
fn torque_jumps_at_interior_section_ends_shrink() {
    for (name, boundaries) in [
        ("A_tuned", &[0.13, 0.40][..]),
        ("B_tuned", &[0.40][..]),
        ("A_optimized", &[0.13, 0.40][..]),
        ("B_optimized", &[0.40][..]),
    ] {
        let paper = stride(name, None);
        let smooth = stride(name, Some(BLEND));
        for &b in boundaries {
            let (before, after) = (kink_at(&paper, b, BLEND), kink_at(&smooth, b, BLEND));
            let (step_before, step_after) = (step_at(&paper, b, BLEND), step_at(&smooth, b, BLEND));
            eprintln!(
                "{name} at s = {b}: largest 1 ms torque change {step_before:.3} -> {step_after:.3} N.m \
                 (x{:.1}), largest 2nd difference {before:.3} -> {after:.4} N.m (x{:.0})",
                step_before / step_after,
                before / after
            );
            assert!(
                before > 0.5,
                "{name}: the paper's jump at {b} is visible ({before})"
            );
            assert!(before / after > 100.0, "{name} at {b}: {before} -> {after}");
            assert!(
                step_before / step_after > 4.0,
                "{name} at {b}: {step_before} -> {step_after}"
            );
        }
        // Outside the windows (and before stance_end's own jump in K) the torque is the
        // paper's bit for bit; inside, it stays between the two sections' torques.
        for (p, s) in paper.iter().zip(&smooth) {
            assert_eq!(p.0, s.0);
            let inside = boundaries
                .iter()
                .chain(&[0.63])
                .any(|&b| (p.0 - b).abs() < BLEND / 2.0 + 1e-9);
            if !inside {
                assert_eq!(p.1.to_bits(), s.1.to_bits(), "{name} at s = {}", p.0);
            }
        }
    }
}

#[test]
fn zero_blend_is_the_paper_bit_for_bit() {
    for set_name in ["A_tuned", "B_tuned", "C_optimized", "D_tuned"] {
        let paper = stride(set_name, None);
        let zero = stride(set_name, Some(0.0));
        assert!(
            paper
                .iter()
                .zip(&zero)
                .all(|(a, b)| a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits())
        );
    }
}
