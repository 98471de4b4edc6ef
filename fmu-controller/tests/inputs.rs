//! NaN and infinite inputs: safe torque 0, Warning, a log line naming the input, and heel
//! strike detection neither triggered nor blocked.

mod common;

use common::*;
use legsim_model::{Model, Status, VecLogger};

#[test]
fn non_finite_angle_or_velocity_gives_zero_torque_and_warning() {
    for (name, bad) in [
        ("ankle_angle", f64::NAN),
        ("ankle_angle", f64::INFINITY),
        ("ankle_velocity", f64::NAN),
        ("ankle_velocity", f64::NEG_INFINITY),
        ("heel_force", f64::NAN),
        ("heel_force", f64::INFINITY),
    ] {
        let mut log = VecLogger::default();
        let mut c = initialized();
        sample(&mut c, 0.3, 1.0, 0.0, &mut log);
        assert!(get(&c, "ankle_torque").abs() > 1.0);
        set(&mut c, name, bad).unwrap();
        assert_eq!(
            c.calculate_values(&mut log),
            Status::Warning,
            "{name} = {bad}"
        );
        assert_eq!(get(&c, "ankle_torque"), 0.0);
        assert_eq!(get(&c, "torque_saturated"), 0.0);
        assert_eq!(count(&log, Status::Warning, name), 1, "{:?}", log.messages);
        // do_step with the held bad input keeps the safe torque and warns again
        assert_eq!(step(&mut c, H, &mut log), Status::Warning);
        assert_eq!(get(&c, "ankle_torque"), 0.0);
        assert!(get(&c, "phase") > 0.0, "the phase keeps running");
        assert!(get(&c, "stiffness").is_finite());
        for vr in 0..3 {
            assert_eq!(
                c.partial_derivative(impedance_controller::vr::ANKLE_TORQUE, vr),
                Some(0.0)
            );
        }
        // a good sample recovers at once
        set(&mut c, name, 0.0).unwrap();
        assert_eq!(c.calculate_values(&mut log), Status::Ok);
        assert!(get(&c, "ankle_torque") != 0.0);
    }
}

#[test]
fn non_finite_heel_force_neither_strikes_nor_blocks_detection() {
    let mut log = VecLogger::default();
    let mut c = initialized();
    run(&mut c, 1.0, |_| 0.0, &mut log);
    assert!(c.phase_state().armed);
    let phase_before = get(&c, "phase");
    for bad in [f64::NAN, f64::INFINITY, f64::NAN] {
        sample(&mut c, 0.0, 0.0, bad, &mut log);
        assert!(get(&c, "phase") >= phase_before, "no strike on {bad}");
        step(&mut c, H, &mut log);
    }
    assert!(c.phase_state().armed, "still armed after the bad samples");
    sample(&mut c, 0.0, 0.0, 60.0, &mut log);
    assert_eq!(get(&c, "phase"), 0.0, "the next finite sample strikes");
}

#[test]
fn non_finite_heel_force_does_not_rearm() {
    let mut log = VecLogger::default();
    let mut c = initialized();
    // stance: loaded heel, interrupted by NaN samples; the NaN must not count as "unloaded"
    let trace = run(
        &mut c,
        1.0,
        |t| {
            if (0.5..0.6).contains(&t) {
                f64::NAN
            } else {
                700.0
            }
        },
        &mut log,
    );
    assert!(!c.phase_state().armed);
    assert!(trace.windows(2).all(|w| w[1].1 >= w[0].1), "no reset");
}

#[test]
fn invalid_step_is_an_error() {
    let mut log = VecLogger::default();
    let mut c = initialized();
    assert_eq!(c.do_step(0.0, -1e-3, &mut log), Status::Error);
    assert_eq!(c.do_step(f64::NAN, 1e-3, &mut log), Status::Error);
    assert_eq!(c.time(), 0.0);
}

#[test]
fn fmu_state_with_non_finite_inputs_survives_serialization() {
    let mut log = VecLogger::default();
    let mut c = initialized();
    run(&mut c, 0.5, |_| 0.0, &mut log);
    for (name, bad) in [
        ("ankle_angle", f64::NAN),
        ("ankle_velocity", f64::INFINITY),
        ("heel_force", f64::NEG_INFINITY),
    ] {
        set(&mut c, name, bad).unwrap();
    }
    c.calculate_values(&mut log);
    let json = serde_json::to_vec(&c).unwrap();
    let back: impedance_controller::Controller = serde_json::from_slice(&json).unwrap();
    assert!(back.inputs.ankle_angle.is_nan());
    assert_eq!(back.inputs.ankle_velocity, f64::INFINITY);
    assert_eq!(back.inputs.heel_force, f64::NEG_INFINITY);
    assert_eq!(back.phase_state(), c.phase_state());
    assert_eq!(back.outputs(), c.outputs());
    assert_eq!(back.time(), c.time());
}
