//! Shared helpers: drive the controller through the `Model` trait like the FMI layer does.
#![allow(dead_code)]

use impedance_controller::{Controller, paper_set};
use legsim_model::{Model, Status, VecLogger};

pub const H: f64 = 0.001;

/// A controller with every declared start value applied through its setter, initialized at
/// `start_time` (what the layer does between instantiate and exit initialization mode).
pub fn initialized_at(start_time: f64, log: &mut VecLogger) -> Controller {
    let mut c = legsim_model::rules::model_with_start_values::<Controller>(None)
        .unwrap_or_else(|e| panic!("{e}"));
    c.check_parameters().expect("start values are consistent");
    c.setup_experiment(start_time, None);
    assert_ne!(c.exit_initialization_mode(log), Status::Error);
    c
}

pub fn initialized() -> Controller {
    initialized_at(0.0, &mut VecLogger::default())
}

pub fn with_set(name: &str) -> Controller {
    let mut c = Controller::new(None);
    paper_set(name).unwrap().apply_to(&mut c).unwrap();
    c.setup_experiment(0.0, None);
    c.exit_initialization_mode(&mut VecLogger::default());
    c
}

pub fn vr(name: &str) -> u32 {
    Controller::info()
        .value_reference(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

pub fn get(c: &Controller, name: &str) -> f64 {
    (Controller::info().variables[vr(name) as usize].get)(c)
}

/// Sets one value as the layer does: checked against the declaration, then the setter.
pub fn set(c: &mut Controller, name: &str, value: f64) -> Result<(), String> {
    let var = &Controller::info().variables[vr(name) as usize];
    assert!(var.set.is_some(), "{name} has no setter");
    var.write(c, value)
}

/// Set a tunable parameter the way the layer does in step mode: single check, cross check,
/// roll back on failure.
pub fn set_checked(c: &mut Controller, name: &str, value: f64) -> Result<(), String> {
    let mut candidate = c.clone();
    set(&mut candidate, name, value)?;
    candidate.check_parameters()?;
    *c = candidate;
    Ok(())
}

/// One communication point at `c.time()`: set the inputs, calculate values (heel strike
/// detection), and return the status; read outputs afterwards with `get`.
pub fn sample(
    c: &mut Controller,
    angle: f64,
    velocity: f64,
    heel_force: f64,
    log: &mut VecLogger,
) -> Status {
    set(c, "ankle_angle", angle).unwrap();
    set(c, "ankle_velocity", velocity).unwrap();
    set(c, "heel_force", heel_force).unwrap();
    c.calculate_values(log)
}

pub fn step(c: &mut Controller, h: f64, log: &mut VecLogger) -> Status {
    let t = c.time();
    c.do_step(t, h, log)
}

/// Run from the current time to `until` with step `H`, the heel force given as a function of
/// the nominal time `n H` (so tests do not depend on the rounding of accumulated time);
/// returns `(nominal time, phase)` read at every communication point.
pub fn run(
    c: &mut Controller,
    until: f64,
    heel_force: impl Fn(f64) -> f64,
    log: &mut VecLogger,
) -> Vec<(f64, f64)> {
    let mut trace = Vec::new();
    while c.time() < until - H / 2.0 {
        let t = nominal(c.time());
        sample(c, 0.05, 0.1, heel_force(t), log);
        trace.push((t, get(c, "phase")));
        step(c, H, log);
    }
    trace
}

pub fn count(log: &VecLogger, status: Status, needle: &str) -> usize {
    log.messages
        .iter()
        .filter(|(s, _, m)| *s == status && m.contains(needle))
        .count()
}

/// The time rounded to the millisecond grid of `H`.
pub fn nominal(t: f64) -> f64 {
    (t / H).round() / (1.0 / H)
}
