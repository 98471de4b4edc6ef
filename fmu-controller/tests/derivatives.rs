//! partial_derivative against central finite differences through the model.

mod common;

use common::*;
use impedance_controller::{Controller, vr};
use legsim_model::{Model, VecLogger};

/// The torque after changing one input at the current point (on a copy).
fn torque_with(c: &Controller, input: &str, value: f64) -> f64 {
    let mut copy = c.clone();
    set(&mut copy, input, value).unwrap();
    copy.calculate_values(&mut VecLogger::default());
    get(&copy, "ankle_torque")
}

fn finite_difference(c: &Controller, input: &str, delta: f64) -> f64 {
    let x = get(c, input);
    (torque_with(c, input, x + delta) - torque_with(c, input, x - delta)) / (2.0 * delta)
}

fn controller_at(s: f64, angle: f64, velocity: f64) -> Controller {
    let mut log = VecLogger::default();
    let mut c = initialized();
    sample(&mut c, angle, velocity, 0.0, &mut log);
    step(&mut c, s * 1.3, &mut log);
    c
}

#[test]
fn torque_derivatives_match_finite_differences() {
    for s in [0.05, 0.2, 0.45, 0.55, 0.62, 0.8, 0.99] {
        for (angle, velocity) in [(0.1, 0.5), (-0.2, -1.0), (0.0, 2.0)] {
            let mut c = controller_at(s, angle, velocity);
            let d_angle = c
                .partial_derivative(vr::ANKLE_TORQUE, vr::ANKLE_ANGLE)
                .unwrap();
            let d_velocity = c
                .partial_derivative(vr::ANKLE_TORQUE, vr::ANKLE_VELOCITY)
                .unwrap();
            assert_eq!(d_angle, get(&c, "stiffness"));
            assert_eq!(d_velocity, get(&c, "damping"));
            let fd_angle = finite_difference(&c, "ankle_angle", 1e-6);
            let fd_velocity = finite_difference(&c, "ankle_velocity", 1e-6);
            assert!(
                (d_angle - fd_angle).abs() < 1e-5 * (1.0 + d_angle),
                "s {s}: {d_angle} vs {fd_angle}"
            );
            assert!(
                (d_velocity - fd_velocity).abs() < 1e-5 * (1.0 + d_velocity),
                "s {s}: {d_velocity} vs {fd_velocity}"
            );
            // heel_force is piecewise constant: a small change far from the threshold does nothing
            assert_eq!(
                c.partial_derivative(vr::ANKLE_TORQUE, vr::HEEL_FORCE),
                Some(0.0)
            );
            assert_eq!(finite_difference(&c, "heel_force", 1.0), 0.0);
        }
    }
}

#[test]
fn saturated_torque_has_zero_derivatives() {
    let mut c = controller_at(0.3, 1.5, 3.0);
    set(&mut c, "torque_limit", 30.0).unwrap();
    c.calculate_values(&mut VecLogger::default());
    assert_eq!(get(&c, "torque_saturated"), 1.0);
    assert_eq!(
        c.partial_derivative(vr::ANKLE_TORQUE, vr::ANKLE_ANGLE),
        Some(0.0)
    );
    assert_eq!(
        c.partial_derivative(vr::ANKLE_TORQUE, vr::ANKLE_VELOCITY),
        Some(0.0)
    );
    assert_eq!(finite_difference(&c, "ankle_angle", 1e-6), 0.0);
}

#[test]
fn other_outputs_have_zero_derivatives() {
    let mut c = controller_at(0.3, 0.1, 0.2);
    for unknown in [
        vr::PHASE,
        vr::STIFFNESS,
        vr::DAMPING,
        vr::THETA_EQ,
        vr::MISSED_STRIKES,
        vr::CLAMPING_ACTIVE,
        vr::TORQUE_SATURATED,
    ] {
        for known in [vr::ANKLE_ANGLE, vr::ANKLE_VELOCITY, vr::HEEL_FORCE] {
            assert_eq!(c.partial_derivative(unknown, known), Some(0.0));
        }
    }
}

#[test]
fn derivatives_only_with_respect_to_inputs_of_outputs() {
    let mut c = controller_at(0.3, 0.1, 0.2);
    let alpha = common::vr("alpha");
    assert_eq!(c.partial_derivative(vr::ANKLE_TORQUE, alpha), None);
    assert_eq!(c.partial_derivative(vr::ANKLE_ANGLE, vr::HEEL_FORCE), None);
    assert_eq!(c.partial_derivative(alpha, vr::ANKLE_ANGLE), None);
    assert_eq!(c.partial_derivative(10_000, vr::ANKLE_ANGLE), None);
}
