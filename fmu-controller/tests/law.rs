//! The impedance law against hand-computed values, clamping and saturation.

mod common;

use common::*;
use impedance_controller::law;
use legsim_model::{Model, Status, VecLogger};

/// K = alpha (10 + 2 s) + gamma, D = beta (1 + 0.5 s) in stance (s < 0.5); two sections.
fn simple_controller() -> impedance_controller::Controller {
    let mut c = initialized();
    for i in 0..9 {
        set(&mut c, &format!("k[{i}]"), 0.0).unwrap();
        set(&mut c, &format!("d[{i}]"), 0.0).unwrap();
    }
    for (name, value) in [
        ("k[0]", 10.0),
        ("k[1]", 2.0),
        ("d[0]", 1.0),
        ("d[1]", 0.5),
        ("alpha", 2.0),
        ("beta", 3.0),
        ("gamma", 5.0),
        ("stance_end", 0.5),
        ("n_sections", 2.0),
        ("section_end[0]", 0.3),
        ("theta_eq[0]", 0.1),
        ("theta_eq[1]", -0.2),
        ("torque_limit", 100.0),
    ] {
        set_checked(&mut c, name, value).unwrap();
    }
    c
}

fn at_phase(c: &mut impedance_controller::Controller, s: f64, angle: f64, velocity: f64) {
    let mut log = VecLogger::default();
    c.setup_experiment(0.0, None);
    c.exit_initialization_mode(&mut log);
    sample(c, angle, velocity, 0.0, &mut log);
    step(c, s * 1.3, &mut log);
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

#[test]
fn stance_value_matches_hand_computation() {
    let mut c = simple_controller();
    at_phase(&mut c, 0.2, 0.3, -0.5);
    assert!(close(get(&c, "phase"), 0.2));
    // K = 2 (10 + 0.4) + 5 = 25.8, D = 3 (1 + 0.1) = 3.3, theta_eq = 0.1
    assert!(close(get(&c, "stiffness"), 25.8));
    assert!(close(get(&c, "damping"), 3.3));
    assert!(close(get(&c, "theta_eq"), 0.1));
    // tau = 25.8 * 0.2 + 3.3 * (-0.5) = 3.51
    assert!(close(get(&c, "ankle_torque"), 3.51));
    assert_eq!(get(&c, "torque_saturated"), 0.0);
}

#[test]
fn second_section_uses_second_equilibrium() {
    let mut c = simple_controller();
    at_phase(&mut c, 0.4, 0.3, 0.0);
    assert!(close(get(&c, "theta_eq"), -0.2));
    // K = 2 (10 + 0.8) + 5 = 26.6; tau = 26.6 * 0.5
    assert!(close(get(&c, "ankle_torque"), 13.3));
}

#[test]
fn swing_uses_constant_terms() {
    let mut c = simple_controller();
    at_phase(&mut c, 0.7, 0.3, -0.5);
    // K = 2 * 10 + 5 = 25, D = 3 * 1 = 3, theta_eq = -0.2: tau = 25 * 0.5 - 1.5 = 11
    assert!(close(get(&c, "stiffness"), 25.0));
    assert!(close(get(&c, "damping"), 3.0));
    assert!(close(get(&c, "ankle_torque"), 11.0));
}

#[test]
fn stance_end_itself_is_swing() {
    let p = impedance_controller::LawParameters::SET_B_TUNED;
    let imp = law::impedance(&p, 0.63);
    assert!(close(imp.stiffness, 0.5 * 0.32 + 20.0));
    assert!(close(imp.damping, 0.166 * 0.12));
    assert_eq!(imp.theta_eq, 0.0);
}

#[test]
fn set_b_tuned_matches_hand_computation() {
    let p = impedance_controller::LawParameters::SET_B_TUNED;
    let imp = law::impedance(&p, 0.2);
    // P_k(0.2) = 0.32 + 199.97*0.2 - 3424.51*0.04 + 17340.71*0.008 - 19977.92*0.0016
    let pk = 0.32 + 39.994 - 136.9804 + 138.72568 - 31.964672;
    let pd = 0.12 + 6.242 - 6.3384 + 2.0908 - 0.224336;
    assert!(close(imp.stiffness, 0.5 * pk + 20.0));
    assert!(close(imp.damping, 0.166 * pd));
    assert_eq!(imp.theta_eq, -0.1745);
    assert_eq!(law::impedance(&p, 0.45).theta_eq, -0.2617);
}

#[test]
fn torque_saturates_symmetrically() {
    let mut c = simple_controller();
    set_checked(&mut c, "torque_limit", 10.0).unwrap();
    at_phase(&mut c, 0.7, 0.3, -0.5);
    assert_eq!(get(&c, "ankle_torque"), 10.0);
    assert_eq!(get(&c, "torque_saturated"), 1.0);
    let mut log = VecLogger::default();
    assert_eq!(sample(&mut c, -0.8, 0.0, 0.0, &mut log), Status::Ok);
    // 25 * (-0.8 + 0.2) = -15 -> -10
    assert_eq!(get(&c, "ankle_torque"), -10.0);
    assert_eq!(get(&c, "torque_saturated"), 1.0);
    // The torque limit is the documented law: fmi2OK; reported in logConditions once per
    // stride (at_phase reported it already in this stride), flagged by torque_saturated.
    assert_eq!(count(&log, Status::Ok, "ankle_torque limited"), 0);
    assert!(log.messages.iter().all(|(s, _, _)| *s == Status::Ok));
}

#[test]
fn torque_limit_is_reported_once_per_stride_in_log_conditions() {
    let mut c = initialized();
    set_checked(&mut c, "torque_limit", 1.0).unwrap();
    let mut log = VecLogger::default();
    let mut statuses = Vec::new();
    let strike_every_stride = |t: f64| if (t % 1.3) < 0.8 { 700.0 } else { 0.0 };
    while c.time() < 3.0 * 1.3 - H / 2.0 {
        let t = c.time();
        statuses.push(sample(&mut c, 0.3, 0.0, strike_every_stride(t), &mut log));
        statuses.push(step(&mut c, H, &mut log));
    }
    assert!(statuses.iter().all(|&s| s == Status::Ok));
    let limited: Vec<_> = log
        .messages
        .iter()
        .filter(|(_, _, m)| m.contains("ankle_torque limited"))
        .collect();
    assert_eq!(limited.len(), 3, "{limited:?}");
    assert!(
        limited
            .iter()
            .all(|(s, cat, _)| *s == Status::Ok && *cat == impedance_controller::LOG_CONDITIONS)
    );
}

#[test]
fn positive_torque_resists_dorsiflexion() {
    let mut c = initialized();
    let mut log = VecLogger::default();
    sample(&mut c, 0.2, 0.0, 0.0, &mut log);
    // at s = 0, theta_eq[0] = -0.1745 rad: a dorsiflexed ankle gets a plantarflexor moment
    assert!(get(&c, "ankle_torque") > 0.0);
    sample(&mut c, -0.4, 0.0, 0.0, &mut log);
    assert!(get(&c, "ankle_torque") < 0.0);
}

/// The optimized Set B (alpha = 1, gamma = 0) has K(0.62) ~ -11.3: it must be clamped, and
/// reported once per stride however many samples clamp.
#[test]
fn published_stiffness_is_clamped_near_toe_off_once_per_stride() {
    let mut c = with_set("B_optimized");
    let raw = law::polynomial(&c.law.k, 0.62);
    assert!(raw < -10.0, "published K(0.62) = {raw}");
    let mut log = VecLogger::default();
    let strike_every_stride = |t: f64| if (t % 1.3) < 0.8 { 700.0 } else { 0.0 };
    let mut stiffness_clamped_samples = 0;
    let mut statuses = Vec::new();
    while c.time() < 3.0 * 1.3 - H / 2.0 {
        let t = c.time();
        statuses.push(sample(&mut c, 0.05, 0.1, strike_every_stride(t), &mut log));
        let s = get(&c, "phase");
        // Up to the snap distance before stance_end, where the swing constant takes over.
        if (0.617..0.63 - law::PHASE_SNAP).contains(&s) {
            assert_eq!(get(&c, "stiffness"), 0.0, "K at s = {s}");
            assert_eq!(get(&c, "clamping_active"), 1.0);
            stiffness_clamped_samples += 1;
        }
        if (0.1..0.5).contains(&s) {
            assert_eq!(get(&c, "clamping_active"), 0.0);
        }
        statuses.push(step(&mut c, H, &mut log));
    }
    assert!(
        stiffness_clamped_samples > 30,
        "{stiffness_clamped_samples}"
    );
    // Expected, documented conditions: fmi2OK, logged in logConditions once per stride.
    assert_eq!(count(&log, Status::Ok, "stiffness clamped"), 3);
    // the damping polynomial dips below zero near s ~ 0.52 too, also once per stride
    assert_eq!(count(&log, Status::Ok, "damping clamped"), 3);
    assert!(
        log.messages
            .iter()
            .filter(|(_, _, m)| m.contains("clamped"))
            .all(|(_, category, _)| *category == impedance_controller::LOG_CONDITIONS),
        "{:?}",
        log.messages
    );
    assert!(
        statuses.iter().all(|&s| s == Status::Ok),
        "clamping is the documented law, not a fault: every call returns Ok"
    );
}

#[test]
fn tuned_set_b_clamps_in_the_last_millisecond_of_stance() {
    let p = impedance_controller::LawParameters::SET_B_TUNED;
    let just_before = law::impedance(&p, 0.6295);
    assert!(just_before.stiffness_unclamped < 0.0);
    assert_eq!(just_before.stiffness, 0.0);
    assert!(law::impedance(&p, 0.62).stiffness > 0.0);
}
