//! Hardening of the ImpedanceController FMU through its C ABI: the misuse matrix against an
//! FMI 2.0 oracle, bad values, bad arguments, concurrency, and the leak cycles run by
//! `tests/leaks.sh` under valgrind.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod hardening_support;

use hardening_support::*;
use impedance_controller::vr;
use legsim_fmi2::Model;
use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::{fmi2False, fmi2True};

pub type Under = impedance_controller::Controller;

legsim_fmi2::export_fmi2!(impedance_controller::Controller);

/// Input `k` (ankle_angle, ankle_velocity, heel_force) of instance `i` at `t`: a gait-like
/// signal with a per-instance amplitude and phase.
pub fn input_signal(i: usize, k: usize, t: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI / 1.3;
    let a = 1.0 + 0.05 * i as f64;
    let p = 0.1 * i as f64;
    match k {
        0 => 0.2 * a * (w * t + p).sin(),
        1 => 0.2 * a * w * (w * t + p).cos(),
        _ => {
            if ((t + p) / 1.3).fract() < 0.6 {
                650.0 * a
            } else {
                0.0
            }
        }
    }
}

#[test]
fn misuse_matrix_matches_the_fmi2_cs_state_machine() {
    let cells = matrix::run_matrix();
    assert_eq!(cells, matrix::ORACLE.len() * STATES.len());
}

#[test]
fn instance_usable_after_illegal_calls() {
    matrix::usable_after_illegal_calls();
}

#[test]
fn bad_values_for_every_input_and_parameter() {
    let violations = bad_values::bad_values_for_every_variable();
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// alpha, beta, gamma and the coefficients are bounded so that K and D stay finite.
#[test]
fn alpha_near_f64_max_keeps_the_stiffness_finite() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let alpha = Under::info()
        .variables
        .iter()
        .position(|v| v.name == "alpha")
        .unwrap() as u32;
    let s = set_real(c, alpha, 1e308);
    if s == fmi2OK {
        let h = step();
        for n in 0..20 {
            assert!(do_step(c, n as f64 * h, h) <= fmi2Warning);
        }
        let (_, outputs) = real_outputs(c);
        assert!(outputs.iter().all(|v| v.is_finite()), "{outputs:?}");
    } else {
        assert!(rec.error_contains("`alpha`"));
    }
    free(c);
}

#[test]
fn non_finite_inputs_give_zero_torque_and_finite_outputs() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let h = step();
    let mut t = 0.0;
    for input in [vr::ANKLE_ANGLE, vr::ANKLE_VELOCITY, vr::HEEL_FORCE] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(set_real(c, input, bad), fmi2OK);
            rec.clear();
            let s = do_step(c, t, h);
            assert_eq!(s, fmi2Warning, "{}", rec.dump());
            assert!(rec.contains("is not finite"));
            t += h;
            let (s, torque) = get_real(c, vr::ANKLE_TORQUE);
            assert!(s <= fmi2Warning);
            assert_eq!(torque, 0.0, "{} = {bad}", name_of(input));
            let (_, outputs) = real_outputs(c);
            assert!(outputs.iter().all(|v| v.is_finite()), "{outputs:?}");
            // Back to a finite input: the controller recovers.
            assert_eq!(set_real(c, input, 0.1), fmi2OK);
            assert!(do_step(c, t, h) <= fmi2Warning);
            t += h;
        }
        // Huge but finite inputs: the torque saturates.
        assert_eq!(set_real(c, input, 1e308), fmi2OK);
        assert!(do_step(c, t, h) <= fmi2Warning);
        t += h;
        let (_, torque) = get_real(c, vr::ANKLE_TORQUE);
        assert!(torque.is_finite());
        assert_eq!(set_real(c, input, 0.0), fmi2OK);
    }
    free(c);
}

#[test]
fn booleans_normalise() {
    bad_values::booleans_normalise();
}

#[test]
fn bad_references_and_null_arrays() {
    bad_values::bad_references_and_null_arrays();
}

#[test]
fn bad_step_arguments() {
    bad_values::bad_step_arguments();
}

#[test]
fn instantiate_rejects_bad_arguments() {
    bad_values::instantiate_rejects_bad_arguments();
}

#[test]
fn sixteen_instances_on_eight_threads_match_a_sequential_run() {
    concurrency::parallel_equals_sequential(2000);
    concurrency::lockstep_equals_sequential(1000);
}

/// The cycles `tests/leaks.sh` runs under valgrind (`LEGSIM_LEAK_CYCLES`, default 50 here).
#[test]
fn leak_cycles() {
    assert!(leaks::run_cycles(50) > 0);
}

/// The controller's expected, documented conditions (K or D clamped, the torque limit, a
/// missed heel strike) return fmi2OK from every call (a master that stops on fmi2Warning,
/// OMSimulator, runs through them), are flagged by outputs, and are logged in
/// `logConditions`, which `fmi2SetDebugLogging` switches on and off on its own.
#[test]
fn documented_conditions_return_ok_flagged_and_logged_in_log_conditions() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let limit = Under::info().value_reference("torque_limit").unwrap();
    assert_eq!(set_real(c, limit, 5.0), fmi2OK);
    let h = step();
    // Strikes at 0 (start), 2.6 and 3.9: the one at 1.3 is missed.
    let heel = |t: f64| {
        let late = (1.3..2.6).contains(&t);
        if !late && (t / 1.3).fract() < 0.6 {
            650.0
        } else {
            0.0
        }
    };
    let (mut clamped, mut saturated) = (false, false);
    let steps = (4.5 / h).round() as usize;
    let conditions_on = |c| {
        let cats = [c"logConditions".as_ptr()];
        // SAFETY: live instance, a valid category array.
        unsafe {
            assert_eq!(
                crate::fmi2SetDebugLogging(c, fmi2False, 0, std::ptr::null()),
                fmi2OK
            );
            assert_eq!(
                crate::fmi2SetDebugLogging(c, fmi2True, 1, cats.as_ptr()),
                fmi2OK
            );
        }
    };
    for n in 0..steps {
        let t = n as f64 * h;
        if n == steps / 2 {
            // Only the conditions' category from here on: no more events.
            conditions_on(c);
            rec.clear();
        }
        assert_eq!(set_real(c, vr::ANKLE_ANGLE, input_signal(0, 0, t)), fmi2OK);
        assert_eq!(
            set_real(c, vr::ANKLE_VELOCITY, input_signal(0, 1, t)),
            fmi2OK
        );
        assert_eq!(set_real(c, vr::HEEL_FORCE, heel(t)), fmi2OK);
        let (s, _) = get_real(c, vr::ANKLE_TORQUE);
        assert_eq!(s, fmi2OK, "t = {t}: {}", rec.dump());
        clamped |= get_boolean(c, vr::CLAMPING_ACTIVE).1 == fmi2True;
        saturated |= get_boolean(c, vr::TORQUE_SATURATED).1 == fmi2True;
        assert_eq!(do_step(c, t, h), fmi2OK, "t = {t}: {}", rec.dump());
    }
    assert!(clamped && saturated);
    assert_eq!(get_integer(c, vr::MISSED_STRIKES).1, 1);
    let records = rec.messages();
    assert!(
        records.iter().all(|r| r.status == fmi2OK as i32),
        "{}",
        rec.dump()
    );
    assert!(
        records.iter().all(|r| r.category == "logConditions"),
        "{}",
        rec.dump()
    );
    for text in ["stiffness clamped", "ankle_torque limited"] {
        assert!(rec.contains(text), "{text}: {}", rec.dump());
    }
    free(c);

    // The first half (every category on) saw the miss in logConditions as well.
    let rec = Recorder::default();
    let c = initialized(&rec);
    for n in 0..(2.0 / h).round() as usize {
        let t = n as f64 * h;
        assert_eq!(set_real(c, vr::HEEL_FORCE, heel(t)), fmi2OK);
        assert_eq!(do_step(c, t, h), fmi2OK, "t = {t}: {}", rec.dump());
    }
    let miss: Vec<_> = rec
        .messages()
        .into_iter()
        .filter(|r| r.message.contains("no heel strike"))
        .collect();
    assert_eq!(miss.len(), 1, "{}", rec.dump());
    assert_eq!(
        (miss[0].status, miss[0].category.as_str()),
        (fmi2OK as i32, "logConditions")
    );
    free(c);
}
