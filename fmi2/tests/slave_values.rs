//! Get/set rules, atomic roll-back, the dirty flag and directional derivatives.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod slave_support;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use slave_support::*;

#[test]
fn a_refused_value_rolls_the_whole_call_back() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    // tau = -1 is refused by its declaration (min 1e-3, checked by the layer before the
    // setter): u must stay 0 although it came first.
    assert_eq!(set_reals(c, &[U, TAU], &[5.0, -1.0]), fmi2Error);
    assert!(rec.contains("`tau` (vr 4) = -1: tau = -1 is out of range: it must be >= 0.001"));
    // Below the declared min but > 0: the setter alone accepted it before the layer checked
    // declarations.
    assert_eq!(set_reals(c, &[TAU], &[1e-4]), fmi2Error);
    assert_eq!(get_real(c, U), (fmi2OK, 0.0));
    assert_eq!(get_real(c, TAU), (fmi2OK, 0.5));
    // Unknown value reference, wrong type, output: all refused, nothing set.
    assert_eq!(set_reals(c, &[U, 999], &[5.0, 1.0]), fmi2Error);
    assert!(rec.contains("unknown value reference 999"));
    assert_eq!(set_reals(c, &[U, N], &[5.0, 1.0]), fmi2Error);
    assert!(rec.contains("`n` (vr 6) is of type Integer"));
    assert_eq!(set_reals(c, &[U, Y], &[5.0, 1.0]), fmi2Error);
    assert!(rec.contains("`y` (vr 2) cannot be set in state stepComplete: it is an output"));
    assert_eq!(get_real(c, U), (fmi2OK, 0.0));
    // The instance is still usable.
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    free(c);
}

#[test]
fn set_rules_follow_causality_and_variability() {
    let rec = Recorder::default();
    let c = instantiate(&rec);
    // instantiated: fixed and tunable parameters and inputs.
    assert_eq!(
        set_reals(c, &[GAIN, TAU, U, Y0], &[3.0, 0.2, 1.0, 0.5]),
        fmi2OK
    );
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
    }
    // initialization mode: the same.
    assert_eq!(set_reals(c, &[GAIN], &[4.0]), fmi2OK);
    assert_eq!(set_integer(c, N, 2), fmi2OK);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    assert_eq!(get_real(c, Y), (fmi2OK, 0.5), "y0 applied at exit");
    assert_eq!(get_real(c, Z), (fmi2OK, 4.0 * 1.0 + 0.5));
    // step mode: tunable parameters and inputs, not fixed parameters.
    assert_eq!(set_reals(c, &[GAIN], &[1.0]), fmi2Error);
    assert!(rec.contains("a fixed parameter can only be set before fmi2ExitInitializationMode"));
    assert_eq!(set_reals(c, &[TAU, U], &[0.3, 2.0]), fmi2OK);
    assert_eq!(set_integer(c, CALCULATIONS, 1), fmi2Error);
    free(c);
}

#[test]
fn check_parameters_rolls_back_a_tunable_set_in_step_mode() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_integer(c, N, 4), fmi2OK);
    // n = 4 without `enabled` is rejected as a combination.
    assert_eq!(set_boolean(c, ENABLED, fmi2False), fmi2Error);
    assert!(rec.contains("parameters rejected: `n` = 4 needs `enabled`"));
    assert_eq!(get_boolean(c, ENABLED), (fmi2OK, fmi2True));
    free(c);

    // At exit of initialization mode the same check refuses to start.
    let c = instantiate(&rec);
    assert_eq!(set_integer(c, N, 4), fmi2OK);
    assert_eq!(set_boolean(c, ENABLED, fmi2False), fmi2OK);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(set_boolean(c, ENABLED, 1), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    free(c);
}

#[test]
fn integer_and_boolean_conversions() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_integer(c, N, 2), fmi2OK);
    assert_eq!(get_integer(c, N), (fmi2OK, 2));
    assert_eq!(set_integer(c, N, 7), fmi2Error);
    // Any non-zero C int is true; the FMU answers 0/1.
    assert_eq!(set_boolean(c, ENABLED, 42), fmi2OK);
    assert_eq!(get_boolean(c, ENABLED), (fmi2OK, fmi2True));
    assert_eq!(get_boolean(c, N).0, fmi2Error);
    free(c);
}

#[test]
fn null_arrays_with_nvr_above_zero_are_errors() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let vr = U;
    let mut v = 0.0;
    // SAFETY: the null arrays are the point; nvr = 0 never reads them.
    unsafe {
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, &mut v), fmi2Error);
        assert_eq!(fmi2GetReal(c, &vr, 1, std::ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2SetReal(c, &vr, 1, std::ptr::null()), fmi2Error);
        assert!(rec.contains("value[] is a null pointer"));
        assert_eq!(
            fmi2GetReal(c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            fmi2SetReal(c, std::ptr::null(), 0, std::ptr::null()),
            fmi2OK
        );
    }
    free(c);
}

#[test]
fn calculate_values_runs_once_per_set_before_a_get_or_step() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let count = |c| get_integer(c, CALCULATIONS).1;
    let before = count(c);
    assert_eq!(get_real(c, Z).0, fmi2OK);
    assert_eq!(count(c), before, "no set, no calculation");
    assert_eq!(set_reals(c, &[U], &[1.5]), fmi2OK);
    assert_eq!(get_real(c, Z), (fmi2OK, 2.0 * 1.5));
    assert_eq!(count(c), before + 1);
    assert_eq!(get_real(c, Z).0, fmi2OK);
    assert_eq!(count(c), before + 1);
    assert_eq!(set_reals(c, &[U], &[1.0]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    assert_eq!(
        count(c),
        before + 2,
        "a step after a set recalculates first"
    );
    assert_eq!(get_real(c, Z).0, fmi2OK);
    assert_eq!(
        count(c),
        before + 2,
        "do_step leaves the outputs up to date"
    );
    free(c);
}

#[test]
fn directional_derivative_combines_partials() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let unknown = [Z, Y];
    let known = [U, W];
    let dv_known = [1.0, 10.0];
    let mut dv_unknown = [f64::NAN; 2];
    // SAFETY: arrays of the stated lengths.
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(
                c,
                unknown.as_ptr(),
                2,
                known.as_ptr(),
                2,
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr()
            ),
            fmi2OK
        );
        assert_eq!(dv_unknown, [2.0, 0.0]);
        let not_provided = [TAU];
        assert_eq!(
            fmi2GetDirectionalDerivative(
                c,
                not_provided.as_ptr(),
                1,
                known.as_ptr(),
                1,
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr()
            ),
            fmi2Error
        );
        assert!(rec.contains("d `tau` / d `u` is not provided"));
    }
    free(c);
}
