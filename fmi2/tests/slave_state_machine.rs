//! The CS state machine of FMI 2.0 through the exported functions of a test model.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod slave_support;

use std::ffi::c_int;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use slave_support::*;

#[test]
fn nominal_sequence_runs_and_steps_the_lag() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[U], &[1.0]), fmi2OK);
    for i in 0..10 {
        assert_eq!(do_step(c, i as f64 * 0.1, 0.1), fmi2OK);
    }
    let (s, y) = get_real(c, Y);
    assert_eq!(s, fmi2OK);
    assert!((y - (1.0 - (-1.0f64 / 0.5).exp())).abs() < 1e-12, "{y}");
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Terminate(c), fmi2OK);
    }
    let (s, _) = get_real(c, Y);
    assert_eq!(s, fmi2OK, "get is legal in terminated");
    free(c);
}

#[test]
fn illegal_calls_are_refused_and_named() {
    let rec = Recorder::default();
    let c = instantiate(&rec);
    // SAFETY: live instance throughout.
    unsafe {
        assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
        assert!(rec.contains("fmi2DoStep: illegal call sequence"));
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(fmi2Terminate(c), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(fmi2CancelStep(c), fmi2Error);
        assert!(rec.contains("fmi2CancelStep: illegal call sequence"));
        assert_eq!(fmi2Terminate(c), fmi2OK);
        assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
        assert_eq!(set_reals(c, &[U], &[1.0]), fmi2Error);
        assert_eq!(fmi2Terminate(c), fmi2Error);
        // An illegal call does not poison the instance.
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
    }
    assert!(
        rec.messages()
            .iter()
            .all(|r| r.format == "%s" && r.instance == "lag")
    );
    free(c);
}

#[test]
fn null_and_garbage_components_are_errors() {
    let null = std::ptr::null_mut();
    // SAFETY: a null component is always refused.
    unsafe {
        assert_eq!(fmi2DoStep(null, 0.0, 0.1, 0), fmi2Error);
        assert_eq!(fmi2Reset(null), fmi2Error);
        fmi2FreeInstance(null);
    }
}

#[test]
fn instantiate_checks_its_arguments() {
    let rec = Recorder::default();
    let functions = callbacks(&rec);
    let guid = guid();
    let cs = fmi2Type::fmi2CoSimulation as c_int;
    // SAFETY: valid or null strings, callbacks outlive the calls.
    unsafe {
        let attempt = |name: fmi2String, ty: c_int, guid: fmi2String| {
            fmi2Instantiate(name, ty, guid, std::ptr::null(), &functions, 0, 0)
        };
        assert!(attempt(std::ptr::null(), cs, guid.as_ptr()).is_null());
        assert!(attempt(c"".as_ptr(), cs, guid.as_ptr()).is_null());
        assert!(attempt(c"x".as_ptr(), 0, guid.as_ptr()).is_null());
        assert!(rec.contains("Co-Simulation only"));
        assert!(attempt(c"x".as_ptr(), cs, c"{nope}".as_ptr()).is_null());
        assert!(rec.contains("does not match"));
        assert!(attempt(c"x".as_ptr(), cs, std::ptr::null()).is_null());
        let none = std::ptr::null();
        assert!(
            fmi2Instantiate(
                c"x".as_ptr(),
                cs,
                guid.as_ptr(),
                none,
                std::ptr::null(),
                0,
                0
            )
            .is_null()
        );
        // Errors are logged even with logging off.
        assert!(
            rec.messages()
                .iter()
                .all(|r| r.status == fmi2Error as c_int)
        );
        // A malformed resource URI is logged (when logging is on) and ignored.
        rec.clear();
        let c = fmi2Instantiate(
            c"x".as_ptr(),
            cs,
            guid.as_ptr(),
            c"http://x".as_ptr(),
            &functions,
            0,
            1,
        );
        assert!(!c.is_null());
        assert!(rec.contains("ignoring fmuResourceLocation"));
        fmi2FreeInstance(c);
        // A null logger is accepted: nothing is logged.
        let mut quiet = functions;
        quiet.logger = None;
        let c = fmi2Instantiate(c"q".as_ptr(), cs, guid.as_ptr(), none, &quiet, 0, 1);
        assert!(!c.is_null());
        assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn time_and_step_size_are_checked() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(do_step(c, 0.0, 0.0), fmi2Error);
    assert_eq!(do_step(c, 0.0, -0.1), fmi2Error);
    assert_eq!(do_step(c, 0.0, f64::NAN), fmi2Error);
    // Issue 18, defect 11: a NaN communication point is blamed, not the valid step size.
    for bad in [f64::NAN, f64::INFINITY] {
        rec.clear();
        assert_eq!(do_step(c, bad, 0.1), fmi2Error);
        assert!(
            rec.contains("currentCommunicationPoint must be finite"),
            "{bad}: {}",
            rec.dump()
        );
        assert!(
            !rec.contains("communicationStepSize must be"),
            "{}",
            rec.dump()
        );
    }
    assert_eq!(do_step(c, 0.5, 0.1), fmi2Error);
    assert!(rec.contains("does not match the FMU's time"));
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    // Accumulated rounding of the master's time is tolerated.
    assert_eq!(do_step(c, 0.1 + 1e-12, 0.1), fmi2OK);
    // canHandleVariableCommunicationStepSize=false
    assert_eq!(do_step(c, 0.2, 0.05), fmi2Error);
    assert!(rec.contains("differs from the first one"));
    let mut t = f64::NAN;
    // SAFETY: live instance, valid out pointer.
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(c, fmi2StatusKind::fmi2LastSuccessfulTime as c_int, &mut t),
            fmi2OK
        );
        let mut terminated = 7;
        assert_eq!(
            fmi2GetBooleanStatus(c, fmi2StatusKind::fmi2Terminated as c_int, &mut terminated),
            fmi2OK
        );
        assert_eq!(terminated, fmi2False);
        let mut status = fmi2OK;
        assert_eq!(
            fmi2GetStatus(c, fmi2StatusKind::fmi2DoStepStatus as c_int, &mut status),
            fmi2Discard
        );
        assert_eq!(fmi2GetStatus(c, 99, &mut status), fmi2Discard);
    }
    assert!((t - 0.2).abs() < 1e-9);
    free(c);
}

#[test]
fn model_status_drives_the_state() {
    let rec = Recorder::default();
    // Discard: stepFailed; terminate and get are legal, do_step is not.
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[W], &[W_DISCARD]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Discard);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
    assert_eq!(get_real(c, Y).0, fmi2OK);
    let mut t = f64::NAN;
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2OK);
        assert_eq!(
            t, 0.0,
            "last successful time is the start of the failed step"
        );
        assert_eq!(fmi2Terminate(c), fmi2OK);
    }
    free(c);

    // Error: the error state allows get and reset only.
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[W], &[W_ERROR]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
    assert_eq!(set_reals(c, &[W], &[0.0]), fmi2Error);
    assert_eq!(get_real(c, Y).0, fmi2OK);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Terminate(c), fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2OK);
    }
    free(c);

    // Fatal: nothing but free.
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[W], &[W_FATAL]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Fatal);
    assert_eq!(get_real(c, Y).0, fmi2Error);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Reset(c), fmi2Error);
    }
    free(c);
}

#[test]
fn a_panic_is_caught_logged_and_leaves_the_error_state() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[W], &[W_PANIC]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
    assert!(rec.contains("fmi2DoStep: panic: the lag was told to panic"));
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Reset(c), fmi2OK);
    }
    free(c);
}

#[test]
fn reset_restores_start_values() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[U, TAU], &[3.0, 0.7]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    assert_eq!(set_integer(c, N, 2), fmi2OK);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2Reset(c), fmi2OK);
    }
    // In `instantiated`, variables with start values can be read; calculated ones cannot.
    assert_eq!(get_real(c, U), (fmi2OK, 0.0));
    assert_eq!(get_real(c, TAU), (fmi2OK, 0.5));
    assert_eq!(get_real(c, GAIN), (fmi2OK, 2.0));
    assert_eq!(get_integer(c, N), (fmi2OK, 3));
    assert_eq!(get_boolean(c, ENABLED), (fmi2OK, fmi2True));
    assert_eq!(get_real(c, Y).0, fmi2Error);
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 5.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    assert_eq!(do_step(c, 5.0, 0.1), fmi2OK);
    free(c);
}

#[test]
fn debug_logging_categories() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    rec.clear();
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    let lag = rec.messages();
    assert!(
        lag.iter()
            .any(|r| r.category == "logLag" && r.message.contains("100% done"))
    );
    // SAFETY: live instance, valid category arrays.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(c, fmi2False, 0, std::ptr::null()),
            fmi2OK
        );
        rec.clear();
        assert_eq!(do_step(c, 0.1, 0.1), fmi2OK);
        assert!(rec.messages().is_empty(), "logging off: no event messages");

        let cats = [c"logLag".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, fmi2True, 1, cats.as_ptr()), fmi2OK);
        assert_eq!(do_step(c, 0.2, 0.1), fmi2OK);
        assert_eq!(rec.messages().len(), 1);

        let bad = [c"logEvents".as_ptr(), c"logNothing".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(c, fmi2False, 2, bad.as_ptr()),
            fmi2Error
        );
        assert!(rec.contains("unknown log category `logNothing`"));
        // The bad call changed nothing.
        rec.clear();
        assert_eq!(do_step(c, 0.3, 0.1), fmi2OK);
        assert_eq!(rec.messages().len(), 1);

        assert_eq!(
            fmi2SetDebugLogging(c, fmi2True, 1, std::ptr::null()),
            fmi2Error
        );
        let all = [c"logAll".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, fmi2True, 1, all.as_ptr()), fmi2OK);
    }
    free(c);
}

#[test]
fn the_message_is_never_the_format() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    let record = rec
        .messages()
        .into_iter()
        .find(|r| r.message.contains("100% done"))
        .expect("message logged");
    assert_eq!(record.format, "%s");
    assert_eq!(record.status, fmi2OK as c_int);
    assert_eq!(record.instance, "lag");
    free(c);
}

#[test]
fn string_and_derivative_functions_are_refused() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let vr = U;
    let order = 1;
    let value = 1.0;
    let mut out = 0.0;
    let mut text: fmi2String = std::ptr::null();
    // SAFETY: live instance and valid arrays.
    unsafe {
        assert_eq!(
            fmi2GetString(c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(fmi2GetString(c, &vr, 1, &mut text), fmi2Error);
        assert_eq!(fmi2SetString(c, &vr, 1, &text), fmi2Error);
        assert_eq!(
            fmi2SetRealInputDerivatives(c, &vr, 1, &order, &value),
            fmi2Error
        );
        assert!(rec.contains("canInterpolateInputs=false"));
        assert_eq!(
            fmi2GetRealOutputDerivatives(c, &vr, 1, &order, &mut out),
            fmi2Error
        );
        assert!(rec.contains("maxOutputDerivativeOrder=0"));
    }
    free(c);
}

#[test]
fn instances_on_many_threads_are_independent() {
    let handles: Vec<_> = (0..4)
        .map(|k| {
            std::thread::spawn(move || {
                let rec = Recorder::default();
                let c = initialized(&rec);
                assert_eq!(set_reals(c, &[U], &[k as f64]), fmi2OK);
                for i in 0..100 {
                    assert_eq!(do_step(c, i as f64 * 0.01, 0.01), fmi2OK);
                }
                let y = get_real(c, Y).1;
                free(c);
                y
            })
        })
        .collect();
    let ys: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    for (k, y) in ys.iter().enumerate() {
        assert!((y - k as f64 * (1.0 - (-2.0f64).exp())).abs() < 1e-9);
    }
}

#[test]
fn version_and_platform() {
    // SAFETY: static strings.
    unsafe {
        assert_eq!(std::ffi::CStr::from_ptr(fmi2GetVersion()), c"2.0");
        assert_eq!(std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()), c"default");
    }
}
