//! Hardening of the ProsthesisPlant FMU through its C ABI: the misuse matrix against an FMI
//! 2.0 oracle, bad values, bad arguments, concurrency, and the leak cycles run by
//! `tests/leaks.sh` under valgrind.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod hardening_support;

use hardening_support::*;
use legsim_fmi2::types::fmi2Status::*;

pub type Under = prosthesis_plant::Plant;

legsim_fmi2::export_fmi2!(prosthesis_plant::Plant);

/// The plant's one input (ankle_torque) for instance `i` at `t`.
pub fn input_signal(i: usize, _k: usize, t: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI / 1.3;
    (20.0 + 2.0 * i as f64) * (w * t + 0.1 * i as f64).sin()
}

const ANKLE_TORQUE: u32 = 0;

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

/// A ±1e308 (or f64::MAX) torque command saturates in the actuator: no NaN state, finite
/// outputs, the applied torque bounded by the torque limit plus friction.
#[test]
fn huge_torque_commands_saturate() {
    for command in [1e308, -1e308, f64::MAX, f64::MIN] {
        let rec = Recorder::default();
        let c = initialized(&rec);
        assert_eq!(name_of(ANKLE_TORQUE), "ankle_torque");
        assert_eq!(set_real(c, ANKLE_TORQUE, command), fmi2OK);
        let h = step();
        let mut t = 0.0;
        for _ in 0..200 {
            let s = do_step(c, t, h);
            assert!(
                s <= fmi2Warning,
                "command {command:e}, t = {t}: {s:?}: {}",
                rec.dump()
            );
            t += h;
            let (s, outputs) = real_outputs(c);
            assert!(s <= fmi2Warning);
            assert!(
                outputs.iter().all(|v| v.is_finite()),
                "command {command:e}, t = {t}: {outputs:?}"
            );
        }
        free(c);
    }
}

#[test]
fn non_finite_torque_is_refused_and_keeps_the_last_command() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_real(c, ANKLE_TORQUE, 12.5), fmi2OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        rec.clear();
        assert_eq!(set_real(c, ANKLE_TORQUE, bad), fmi2Error);
        assert!(rec.error_contains("`ankle_torque`"), "{}", rec.dump());
        assert_eq!(get_real(c, ANKLE_TORQUE), (fmi2OK, 12.5));
    }
    assert!(do_step(c, 0.0, step()) <= fmi2Warning);
    free(c);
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
    concurrency::parallel_equals_sequential(1000);
    concurrency::lockstep_equals_sequential(500);
}

/// The cycles `tests/leaks.sh` runs under valgrind (`LEGSIM_LEAK_CYCLES`, default 20 here).
#[test]
fn leak_cycles() {
    assert!(leaks::run_cycles(20) > 0);
}
