//! The phase rules: start, strike at the first sample over threshold, refractory time,
//! hysteresis, phase held at 1 and the missed-strike counter, no detection in do_step.

mod common;

use common::*;
use legsim_model::{Model, Status, VecLogger};

fn phase_at(trace: &[(f64, f64)], t: f64) -> f64 {
    trace
        .iter()
        .find(|(ti, _)| (ti - t).abs() < H / 2.0)
        .unwrap_or_else(|| panic!("no sample at {t}"))
        .1
}

/// Heel strikes: the times at which the phase was reset (phase 0 after the start).
fn resets(trace: &[(f64, f64)]) -> Vec<f64> {
    trace
        .windows(2)
        .filter(|w| w[1].1 < w[0].1)
        .map(|w| w[1].0)
        .collect()
}

#[test]
fn start_counts_as_heel_strike_even_in_stance() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(2.0, &mut log);
    assert_eq!(count(&log, Status::Ok, "counts as a heel strike"), 1);
    assert_eq!(get(&c, "phase"), 0.0);
    // loaded heel at the start, and a rise right after it: the same contact, no new strike
    let trace = run(
        &mut c,
        2.65,
        |t| if t < 2.01 { 100.0 } else { 700.0 },
        &mut log,
    );
    assert!(resets(&trace).is_empty());
    assert!((phase_at(&trace, 2.65 - H) - 0.649 / 1.3).abs() < 1e-9);
    assert!(!c.phase_state().armed);
}

#[test]
fn strike_at_first_sample_reaching_threshold() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    let ramp = |t: f64| match (t * 1000.0).round() as i64 {
        ..1300 => 0.0,
        1300 => 30.0,
        1301 => 49.9,
        _ => 50.0, // reaches the threshold (50 N) exactly at t = 1.302
    };
    let trace = run(&mut c, 1.4, ramp, &mut log);
    assert_eq!(phase_at(&trace, 1.301), 1.0, "held at 1 while late");
    assert_eq!(
        phase_at(&trace, 1.302),
        0.0,
        "outputs at the strike already use s = 0"
    );
    assert!((phase_at(&trace, 1.303) - H / 1.3).abs() < 1e-9);
    assert_eq!(resets(&trace), vec![1.302]);
    assert_eq!(count(&log, Status::Ok, "heel strike at t = 1.302000"), 1);
    assert_eq!(
        get(&c, "missed_strikes"),
        0.0,
        "2 ms late is within the margin"
    );
}

#[test]
fn bounce_within_refractory_time_is_ignored() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    // swing, strike at 1.3, bounce off (1.32..1.34) and on again, stance until 2.1
    let bouncing = |t: f64| {
        if (1.3..1.32).contains(&t) || (1.34..2.1).contains(&t) {
            700.0
        } else {
            0.0
        }
    };
    let trace = run(&mut c, 2.5, bouncing, &mut log);
    assert_eq!(resets(&trace), vec![1.3]);
}

#[test]
fn refractory_time_delays_rearming_only() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    // strike at 1.3; force gone at 1.4 (within 0.3 s), back at 1.65 (after it)
    let early_lift = |t: f64| {
        if (1.3..1.4).contains(&t) || t >= 1.65 {
            700.0
        } else {
            0.0
        }
    };
    let trace = run(&mut c, 1.7, early_lift, &mut log);
    // re-armed at the first low sample 0.3 s after the strike (1.6), so 1.65 strikes
    assert_eq!(resets(&trace), vec![1.3, 1.65]);
}

#[test]
fn rearming_needs_the_force_below_threshold_minus_hysteresis() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    // after the strike at 1.3 the force sags to 35 N (above 50 - 20 = 30 N) and rises again:
    // no re-arming, no strike; only after it dips to 29 N does 50 N strike again
    let sagging = |t: f64| match t {
        t if t < 1.3 => 0.0,
        t if t < 1.7 => 700.0,
        t if t < 1.8 => 35.0,
        t if t < 1.9 => 60.0,
        t if t < 2.0 => 29.0,
        _ => 50.0,
    };
    let trace = run(&mut c, 2.1, sagging, &mut log);
    assert_eq!(resets(&trace), vec![1.3, 2.0]);
}

#[test]
fn phase_is_held_at_one_and_missed_strides_counted_once_each() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    let mut phase = Vec::new();
    let mut rises = Vec::new();
    let mut last_missed = 0.0;
    while c.time() < 3.0 * 1.3 + 0.2 - H / 2.0 {
        sample(&mut c, 0.0, 0.0, 0.0, &mut log);
        phase.push((nominal(c.time()), get(&c, "phase")));
        let missed = get(&c, "missed_strikes");
        if missed != last_missed {
            rises.push((nominal(c.time()), missed));
            last_missed = missed;
        }
        step(&mut c, H, &mut log);
    }
    assert!((phase_at(&phase, 1.0) - 1.0 / 1.3).abs() < 1e-9);
    for t in [1.301, 1.5, 2.6, 3.9, 4.0] {
        assert_eq!(phase_at(&phase, t), 1.0, "t = {t}");
    }
    // stride n is missed once the raw phase passes n + 0.1 (t = 1.43, 2.73, 4.03)
    // (accumulated time lands within one step of the nominal crossing)
    let expected = [(1.43, 1.0), (2.73, 2.0), (4.03, 3.0)];
    assert_eq!(rises.len(), expected.len(), "{rises:?}");
    for ((t, n), (t_expected, n_expected)) in rises.iter().zip(expected) {
        assert!(
            (t - t_expected).abs() <= H * 1.01 && *n == n_expected,
            "{rises:?}"
        );
    }
    // A missed heel strike is an expected condition: fmi2OK, logConditions, missed_strikes.
    assert_eq!(count(&log, Status::Ok, "phase held at 1"), 3);
    assert_eq!(count(&log, Status::Warning, "phase held at 1"), 0);
    // a late strike restarts the phase; the counter keeps its history
    sample(&mut c, 0.0, 0.0, 700.0, &mut log);
    assert_eq!(get(&c, "phase"), 0.0);
    assert_eq!(get(&c, "missed_strikes"), 3.0);
}

#[test]
fn do_step_does_not_detect_heel_strikes() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    run(&mut c, 1.0, |_| 0.0, &mut log);
    assert!(c.phase_state().armed);
    set(&mut c, "heel_force", 700.0).unwrap();
    // no calculate_values: the layer only calls it after a set, before get/do_step; here the
    // model is stepped without it, as if the sample had been seen already
    step(&mut c, H, &mut log);
    assert!(get(&c, "phase") > 0.7);
    assert!(c.phase_state().armed);
    c.calculate_values(&mut log);
    assert_eq!(get(&c, "phase"), 0.0);
    assert_eq!(c.phase_state().last_strike_time, c.time());
}

#[test]
fn repeated_calculate_values_at_one_point_is_idempotent() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    run(&mut c, 1.0, |_| 0.0, &mut log);
    sample(&mut c, 0.0, 0.0, 700.0, &mut log);
    let after_first = c.clone();
    sample(&mut c, 0.1, 0.0, 700.0, &mut log);
    assert_eq!(c.phase_state(), after_first.phase_state());
    assert_eq!(count(&log, Status::Ok, "heel strike at"), 1);
}

#[test]
fn periodic_gait_resets_every_stride() {
    let mut log = VecLogger::default();
    let mut c = initialized_at(0.0, &mut log);
    // a 1.25 s gait (faster than stride_period): every strike early, phase never held
    let gait = |t: f64| if (t % 1.25) < 0.78 { 650.0 } else { 0.0 };
    let trace = run(&mut c, 5.1, gait, &mut log);
    assert_eq!(resets(&trace), vec![1.25, 2.5, 3.75, 5.0]);
    assert!(trace.iter().all(|&(_, s)| s < 1.0));
    assert_eq!(get(&c, "missed_strikes"), 0.0);
}
