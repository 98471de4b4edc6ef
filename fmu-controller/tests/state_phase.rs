//! phase_mode = 1 through the Model trait: Winter's defaults come from the data, a synthetic
//! thigh trajectory with heel strikes is tracked across a stride-period change, the paper's
//! mode ignores thigh_angle, and a non-finite thigh angle faults only the state-based mode.

mod common;

use common::*;
use impedance_controller::state_phase::{
    WINTER_THIGH_AMPLITUDE, WINTER_THIGH_AT_STRIKE, WINTER_THIGH_CENTER, WINTER_THIGH_MEAN,
};
use impedance_controller::{Controller, vr};
use legsim_model::{Model, Status, VecLogger};

/// Winter's thigh segment angle (rad), frames 28 (heel contact) to 96.
fn winter_thigh() -> Vec<f64> {
    let csv = include_str!("../../data/winter2009_stride_kinematics.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "thigh_deg").unwrap();
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| (28..=96).contains(&f[0].parse::<u32>().unwrap()))
        .map(|f| f[col].parse::<f64>().unwrap().to_radians())
        .collect()
}

#[test]
fn defaults_are_winters_stride() {
    let th = winter_thigh();
    assert_eq!(th.len(), 69);
    let max = th.iter().copied().fold(f64::MIN, f64::max);
    let min = th.iter().copied().fold(f64::MAX, f64::min);
    let mean = th.iter().sum::<f64>() / th.len() as f64;
    // the constants were taken from a Fourier resampling of the same frames
    assert!((WINTER_THIGH_CENTER - 0.5 * (max + min)).abs() < 2e-3);
    assert!((WINTER_THIGH_AMPLITUDE - 0.5 * (max - min)).abs() < 2e-3);
    assert!((WINTER_THIGH_MEAN - mean).abs() < 1e-3);
    assert!((WINTER_THIGH_AT_STRIKE - th[0]).abs() < 1e-6);
}

/// Winter's thigh, periodic over `period`, at time `t` into a stride (linear interpolation).
fn thigh_at(th: &[f64], fraction: f64) -> f64 {
    let x = fraction * th.len() as f64;
    let i = x.floor() as usize % th.len();
    let f = x - x.floor();
    th[i] + f * (th[(i + 1) % th.len()] - th[i])
}

/// Strides of the given periods with a heel load for 60 % of each; returns (true fraction,
/// phase) at every sample and the controller.
fn walk(
    mode: f64,
    periods: &[f64],
    thigh_fault_at: Option<usize>,
    stop_after: usize,
) -> (Vec<(f64, f64)>, Controller, VecLogger) {
    let th = winter_thigh();
    let mut log = VecLogger::default();
    let mut c = legsim_model::rules::model_with_start_values::<Controller>(None).unwrap();
    set(&mut c, "phase_mode", mode).unwrap();
    c.setup_experiment(0.0, None);
    c.exit_initialization_mode(&mut log);
    let mut trace = Vec::new();
    let mut n = 0;
    for &period in periods {
        let samples = (period / H).round() as usize;
        for i in 0..samples {
            if n == stop_after {
                return (trace, c, log);
            }
            let fraction = i as f64 / samples as f64;
            let heel = if (0.01..0.6).contains(&fraction) {
                650.0
            } else {
                0.0
            };
            let thigh = if Some(n) == thigh_fault_at {
                f64::NAN
            } else {
                thigh_at(&th, fraction)
            };
            set(&mut c, "thigh_angle", thigh).unwrap();
            sample(&mut c, 0.05, 0.1, heel, &mut log);
            trace.push((fraction, get(&c, "phase")));
            step(&mut c, H, &mut log);
            n += 1;
        }
    }
    (trace, c, log)
}

fn rms(trace: &[(f64, f64)]) -> f64 {
    let e2: f64 = trace
        .iter()
        .map(|(s, p)| {
            let e = p - s;
            (e - e.round()).powi(2)
        })
        .sum();
    (e2 / trace.len() as f64).sqrt()
}

#[test]
fn state_based_phase_follows_the_thigh_across_a_speed_change() {
    let periods = [1.3, 1.3, 1.3, 1.0, 1.0, 1.0];
    let (state, ..) = walk(1.0, &periods, None, usize::MAX);
    let (time, ..) = walk(0.0, &periods, None, usize::MAX);
    let slow = 1300..3900; // strides 2 and 3 (after one stride of adaptation)
    let fast = 5200..6900; // strides 5 and 6
    let (state_slow, state_fast) = (rms(&state[slow.clone()]), rms(&state[fast.clone()]));
    let (time_slow, time_fast) = (rms(&time[slow]), rms(&time[fast]));
    eprintln!(
        "RMS phase error, 1.3 s | 1.0 s strides: state-based {state_slow:.4} | {state_fast:.4}, \
         time-based {time_slow:.4} | {time_fast:.4}"
    );
    assert!(state_slow < 0.02 && state_fast < 0.02);
    assert!(time_fast > 0.1);
}

#[test]
fn the_paper_mode_ignores_thigh_angle() {
    let mut a = initialized();
    let mut b = initialized();
    let mut log = VecLogger::default();
    set(&mut b, "thigh_angle", f64::NAN).unwrap();
    for n in 0..2000 {
        let heel = if n % 1300 < 700 { 650.0 } else { 0.0 };
        set(&mut b, "thigh_angle", (n as f64).sin()).unwrap();
        assert_eq!(
            sample(&mut a, 0.1, 0.2, heel, &mut log),
            sample(&mut b, 0.1, 0.2, heel, &mut log)
        );
        for name in ["ankle_torque", "phase", "stiffness", "damping", "theta_eq"] {
            assert_eq!(get(&a, name).to_bits(), get(&b, name).to_bits(), "{name}");
        }
        assert_eq!(
            b.partial_derivative(vr::ANKLE_TORQUE, vr::THIGH_ANGLE),
            Some(0.0)
        );
        step(&mut a, H, &mut log);
        step(&mut b, H, &mut log);
    }
}

#[test]
fn non_finite_thigh_faults_the_state_based_mode_only() {
    let (_, c, log) = walk(1.0, &[1.3, 1.3], Some(1500), usize::MAX);
    // like any faulty input: once at the sample, once in the step that holds it
    assert_eq!(count(&log, Status::Warning, "input thigh_angle = NaN"), 2);
    assert!(get(&c, "ankle_torque").is_finite());
    let (_, _, log) = walk(0.0, &[1.3, 1.3], Some(1500), usize::MAX);
    assert_eq!(count(&log, Status::Warning, "thigh_angle"), 0);
}

#[test]
fn thigh_derivative_matches_a_finite_difference() {
    let (_, mut c, _) = walk(1.0, &[1.3, 1.3, 1.3], None, 3100);
    let d = c.partial_derivative(vr::PHASE, vr::THIGH_ANGLE).unwrap();
    let x = get(&c, "thigh_angle");
    let at = |v: f64| {
        let mut copy = c.clone();
        set(&mut copy, "thigh_angle", v).unwrap();
        copy.calculate_values(&mut VecLogger::default());
        get(&copy, "phase")
    };
    let fd = (at(x + 1e-6) - at(x - 1e-6)) / 2e-6;
    assert!(
        d != 0.0 && (d - fd).abs() < 1e-4 * d.abs().max(1.0),
        "{d} vs {fd}"
    );
}
