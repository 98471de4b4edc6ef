//! Every single-value range check and every cross-variable rule, and the declaration itself.

mod common;

use std::collections::HashSet;

use common::*;
use impedance_controller::{Controller, paper_set, vr};
use legsim_model::{Causality, Model, VarType, Variability};

fn rejects(name: &str, value: f64) {
    let mut c = initialized();
    let before = c.clone();
    let err = set(&mut c, name, value).expect_err(&format!("{name} = {value} must be refused"));
    assert!(err.contains(name), "error names the variable: {err}");
    assert_eq!(c, before, "a refused value leaves the model unchanged");
}

fn rejects_with_limit(name: &str, value: f64, limit: &str) {
    rejects(name, value);
    let err = set(&mut initialized(), name, value).unwrap_err();
    assert!(err.contains(limit), "error names the limit {limit}: {err}");
}

fn accepts(name: &str, value: f64) {
    let mut c = initialized();
    set(&mut c, name, value).unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
    assert_eq!(get(&c, name), value);
}

#[test]
fn every_parameter_refuses_non_finite_values() {
    for var in &Controller::info().variables {
        if var.causality == Causality::Parameter {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                rejects(var.name, bad);
            }
        }
    }
}

#[test]
fn single_value_ranges() {
    rejects_with_limit("alpha", -0.1, "0");
    accepts("alpha", 0.0);
    rejects_with_limit("beta", -1e-9, "0");
    accepts("beta", 0.0);
    accepts("gamma", -5.0);
    rejects_with_limit("stride_period", 0.0, "> 0");
    rejects("stride_period", -1.3);
    rejects_with_limit("heel_strike_threshold", 0.0, "> 0");
    rejects_with_limit("torque_limit", 0.0, "> 0");
    rejects("torque_limit", -150.0);
    rejects_with_limit("stance_end", 0.0, "(0, 1]");
    rejects("stance_end", 1.01);
    accepts("stance_end", 1.0);
    rejects_with_limit("n_sections", 0.0, "[1, 4]");
    rejects("n_sections", 5.0);
    rejects_with_limit("n_sections", 2.5, "integer");
    accepts("n_sections", 4.0);
    for j in 0..3 {
        let name = format!("section_end[{j}]");
        rejects_with_limit(&name, 0.0, "(0, 1]");
        rejects(&name, -0.2);
        rejects(&name, 1.2);
        accepts(&name, 1.0);
    }
    for j in 0..4 {
        let name = format!("theta_eq[{j}]");
        rejects(&name, 2.0);
        rejects(&name, -2.0);
        accepts(&name, -0.5);
    }
    for i in 0..9 {
        accepts(&format!("k[{i}]"), -1e5);
        accepts(&format!("d[{i}]"), 1e3);
    }
    rejects_with_limit("heel_strike_hysteresis", -1.0, ">= 0");
    accepts("heel_strike_hysteresis", 0.0);
    rejects_with_limit("refractory_time", -0.1, ">= 0");
    accepts("refractory_time", 0.0);
    rejects_with_limit("missed_strike_margin", 1.5, "[0, 1]");
    rejects("missed_strike_margin", -0.1);
}

fn cross_check_fails(changes: &[(&str, f64)], named: &str) {
    let mut c = initialized();
    for (name, value) in changes {
        set(&mut c, name, *value).unwrap();
    }
    let err = c
        .check_parameters()
        .expect_err(&format!("{changes:?} must fail"));
    assert!(err.contains(named), "names {named}: {err}");
}

fn cross_check_passes(changes: &[(&str, f64)]) {
    let mut c = initialized();
    for (name, value) in changes {
        set(&mut c, name, *value).unwrap();
    }
    c.check_parameters()
        .unwrap_or_else(|e| panic!("{changes:?}: {e}"));
}

#[test]
fn cross_variable_rules() {
    cross_check_passes(&[]);
    // active section ends rise strictly
    cross_check_fails(
        &[("section_end[0]", 0.63), ("section_end[1]", 0.4)],
        "section_end[1]",
    );
    cross_check_fails(
        &[("section_end[0]", 0.4), ("section_end[1]", 0.4)],
        "section_end[1]",
    );
    // and stay below 1 (the last section ends at 1)
    cross_check_fails(&[("n_sections", 4.0)], "section_end[2]");
    cross_check_passes(&[
        ("n_sections", 4.0),
        ("section_end[0]", 0.13),
        ("section_end[1]", 0.4),
        ("section_end[2]", 0.63),
    ]);
    // unused ends are not checked
    cross_check_passes(&[
        ("n_sections", 2.0),
        ("section_end[1]", 0.2),
        ("section_end[2]", 0.1),
    ]);
    cross_check_passes(&[("n_sections", 1.0), ("section_end[0]", 1.0)]);
    // section ends may lie past stance_end
    cross_check_passes(&[("section_end[1]", 0.8)]);
    cross_check_fails(
        &[("heel_strike_hysteresis", 50.0)],
        "heel_strike_hysteresis",
    );
    cross_check_fails(&[("heel_strike_threshold", 10.0)], "heel_strike_hysteresis");
    cross_check_fails(&[("refractory_time", 1.3)], "refractory_time");
    cross_check_fails(&[("stride_period", 0.2)], "refractory_time");
}

#[test]
fn step_mode_set_rolls_back_on_cross_check_failure() {
    let mut c = initialized();
    let before = c.clone();
    assert!(set_checked(&mut c, "section_end[0]", 0.7).is_err());
    assert_eq!(c, before);
}

#[test]
fn declaration_matches_the_contract() {
    let info = Controller::info();
    let names: HashSet<_> = info.variables.iter().map(|v| v.name).collect();
    assert_eq!(names.len(), info.variables.len(), "unique names");
    let expect = |name: &str, causality, var_type, unit: Option<&str>| {
        let v = &info.variables[vr(name) as usize];
        assert_eq!(v.causality, causality, "{name}");
        assert_eq!(v.var_type, var_type, "{name}");
        assert_eq!(v.unit, unit, "{name}");
        assert!(!v.description.is_empty(), "{name}");
        if causality == Causality::Parameter {
            assert_eq!(v.variability, Variability::Tunable, "{name}");
            assert!(v.start.is_some() && v.set.is_some(), "{name}");
        }
        if causality == Causality::Output {
            assert!(v.start.is_none() && v.set.is_none(), "{name}");
        }
    };
    use Causality::{Input, Output, Parameter};
    use VarType::{Boolean, Integer, Real};
    expect("ankle_angle", Input, Real, Some("rad"));
    expect("ankle_velocity", Input, Real, Some("rad/s"));
    expect("heel_force", Input, Real, Some("N"));
    expect("ankle_torque", Output, Real, Some("N.m"));
    expect("phase", Output, Real, None);
    expect("stiffness", Output, Real, Some("N.m/rad"));
    expect("damping", Output, Real, Some("N.m.s/rad"));
    expect("theta_eq", Output, Real, Some("rad"));
    expect("missed_strikes", Output, Integer, None);
    expect("clamping_active", Output, Boolean, None);
    expect("torque_saturated", Output, Boolean, None);
    for i in 0..9 {
        expect(&format!("k[{i}]"), Parameter, Real, Some("N.m/rad"));
        expect(&format!("d[{i}]"), Parameter, Real, Some("N.m.s/rad"));
    }
    expect("stance_end", Parameter, Real, None);
    expect("n_sections", Parameter, Integer, None);
    for j in 0..3 {
        expect(&format!("section_end[{j}]"), Parameter, Real, None);
    }
    for j in 0..4 {
        expect(&format!("theta_eq[{j}]"), Parameter, Real, Some("rad"));
    }
    expect("gamma", Parameter, Real, Some("N.m/rad"));
    for name in ["alpha", "beta", "missed_strike_margin"] {
        expect(name, Parameter, Real, None);
    }
    expect("stride_period", Parameter, Real, Some("s"));
    expect("heel_strike_threshold", Parameter, Real, Some("N"));
    expect("heel_strike_hysteresis", Parameter, Real, Some("N"));
    expect("refractory_time", Parameter, Real, Some("s"));
    expect("torque_limit", Parameter, Real, Some("N.m"));

    // beyond the paper: fixed (set before initialization) except eq_blend
    expect("eq_blend", Parameter, Real, None);
    expect("thigh_angle", Input, Real, Some("rad"));
    for name in [
        "phase_mode",
        "thigh_center",
        "thigh_amplitude",
        "thigh_mean",
    ] {
        let v = &info.variables[vr(name) as usize];
        assert_eq!(v.causality, Causality::Parameter, "{name}");
        assert_eq!(v.variability, Variability::Fixed, "{name}");
        assert!(v.start.is_some() && v.set.is_some(), "{name}");
    }

    // thigh_angle acts on the phase-driven outputs only with phase_mode = 1; declared always
    let all = ["ankle_angle", "ankle_velocity", "heel_force", "thigh_angle"];
    let phase_inputs = ["heel_force", "thigh_angle"];
    for (name, deps) in [
        ("ankle_torque", &all[..]),
        ("torque_saturated", &all[..]),
        ("phase", &phase_inputs[..]),
        ("stiffness", &phase_inputs[..]),
        ("damping", &phase_inputs[..]),
        ("theta_eq", &phase_inputs[..]),
        ("clamping_active", &phase_inputs[..]),
        // A strike is detected from the heel force of the step's communication point.
        ("missed_strikes", &["heel_force"][..]),
    ] {
        assert_eq!(info.variables[vr(name) as usize].depends_on, deps, "{name}");
    }
    assert!(info.provides_directional_derivative);
    assert!(info.can_handle_variable_communication_step_size);
    assert_eq!(info.model_identifier, "ImpedanceController");
    assert!(info.default_experiment.stop_time > info.default_experiment.start_time);
}

#[test]
fn value_reference_constants_match_the_declaration() {
    for (constant, name) in [
        (vr::ANKLE_ANGLE, "ankle_angle"),
        (vr::ANKLE_VELOCITY, "ankle_velocity"),
        (vr::HEEL_FORCE, "heel_force"),
        (vr::ANKLE_TORQUE, "ankle_torque"),
        (vr::PHASE, "phase"),
        (vr::STIFFNESS, "stiffness"),
        (vr::DAMPING, "damping"),
        (vr::THETA_EQ, "theta_eq"),
        (vr::MISSED_STRIKES, "missed_strikes"),
        (vr::CLAMPING_ACTIVE, "clamping_active"),
        (vr::TORQUE_SATURATED, "torque_saturated"),
        (vr::PHASE_MODE, "phase_mode"),
        (vr::THIGH_ANGLE, "thigh_angle"),
    ] {
        assert_eq!(common::vr(name), constant, "{name}");
    }
    let info = Controller::info();
    for (i, v) in info.variables.iter().enumerate() {
        let i = i as u32;
        assert_eq!(
            vr::is_input(i),
            v.causality == Causality::Input,
            "{}",
            v.name
        );
        assert_eq!(
            vr::is_output(i),
            v.causality == Causality::Output,
            "{}",
            v.name
        );
    }
}

#[test]
fn start_values_are_the_tuned_set_b() {
    let c = initialized();
    let b = paper_set("B_tuned").unwrap();
    for (name, value) in &b.values {
        assert_eq!(get(&c, name), *value, "{name}");
    }
    assert_eq!(get(&c, "k[4]"), -19977.92);
    assert_eq!(get(&c, "k[0]"), 0.32);
    assert_eq!(get(&c, "stride_period"), 1.3);
    for v in &Controller::info().variables {
        if let (Some(start), Some(min)) = (v.start, v.min) {
            assert!(start >= min, "{}", v.name);
        }
        if let (Some(start), Some(max)) = (v.start, v.max) {
            assert!(start <= max, "{}", v.name);
        }
    }
}

#[test]
fn documentation_covers_the_rules() {
    let html = Controller::info().documentation_html;
    for needle in [
        "positive = plantarflexor",
        "dorsiflexion positive",
        "max(alpha P_k(s) + gamma, 0)",
        "refractory_time",
        "heel_strike_hysteresis",
        "counts as a heel strike",
        "Anil Kumar",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
}
