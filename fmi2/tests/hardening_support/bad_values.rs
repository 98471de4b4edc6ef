//! Bad values for every input and parameter, bad value references, null arrays and bad
//! instantiation arguments, through the C ABI.

use std::ffi::c_int;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_fmi2::{Causality, Model, VarType, Variability};

use super::*;
use crate::*;

/// Reals no setter may turn into a non-finite state or output.
pub const BAD_REALS: [f64; 10] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -1e308,
    f64::MAX,
    5e-324,
    -5e-324,
    f64::MIN_POSITIVE / 2.0,
    -0.0,
];

pub const BAD_INTEGERS: [i32; 7] = [i32::MIN, i32::MIN + 1, -1, 5, 1000, i32::MAX - 1, i32::MAX];

/// Where a variable can be set: fixed parameters before initialization, the others also in
/// stepComplete.
fn settable_states(vr: u32) -> Vec<State> {
    let v = &Under::info().variables[vr as usize];
    match (v.causality, v.variability) {
        (Causality::Parameter, Variability::Fixed) => vec![State::Instantiated],
        _ => vec![State::Instantiated, State::StepComplete],
    }
}

fn settable_vrs() -> Vec<u32> {
    Under::info()
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            matches!(v.causality, Causality::Input | Causality::Parameter) && v.set.is_some()
        })
        .map(|(i, _)| i as u32)
        .collect()
}

/// The controller and the plant declare no String variables; bad texts (null, not UTF-8, a
/// refused setter) are tested on the String test model in tests/slave_strings.rs.
const NO_STRINGS: &str = "the model under test has a String variable: add its bad texts here";

/// One bad value on one variable in one state: a refusal is `fmi2Error` with a line naming the
/// variable and leaves the old value; an acceptance reads back what was set. Then the run goes
/// on (initialization, a few steps) and every Real output stays finite whenever the FMU
/// reports success. Returns a description of each violation.
fn check_one(vr: u32, state: State, set: &dyn Fn(fmi2Component) -> fmi2Status) -> Vec<String> {
    let mut problems = Vec::new();
    let name = name_of(vr);
    let ty = Under::info().variables[vr as usize].var_type;
    let rec = Recorder::default();
    let (c, mut t) = in_state(&rec, state);
    let read = |c| match ty {
        VarType::Real => get_real(c, vr).1.to_bits() as i64,
        VarType::Integer => i64::from(get_integer(c, vr).1),
        VarType::Boolean => i64::from(get_boolean(c, vr).1),
        VarType::String => unreachable!("{}", NO_STRINGS),
    };
    let old = read(c);
    rec.clear();
    let status = set(c);
    match status {
        fmi2OK | fmi2Warning => {}
        fmi2Error => {
            if !rec.error_contains(&format!("`{name}`")) {
                problems.push(format!(
                    "refusal without a line naming `{name}`: {}",
                    rec.dump()
                ));
            }
            if read(c) != old {
                problems.push("a refused set changed the value".into());
            }
        }
        other => problems.push(format!("set returned {other:?}")),
    }
    // Go on as a master would: initialize if needed, then a few steps.
    // SAFETY: live instance.
    unsafe {
        if state == State::Instantiated {
            to_initialization_mode(c);
            let s = fmi2ExitInitializationMode(c);
            if s == fmi2Error {
                // Legal: cross-parameter checks refuse; it must say so and stay in
                // initialization mode.
                if rec
                    .messages()
                    .iter()
                    .all(|r| r.status != fmi2Error as c_int)
                {
                    problems.push("exit refused without a log line".into());
                }
                free(c);
                return problems;
            }
            if s > fmi2Warning {
                problems.push(format!("exit returned {s:?}"));
            }
        }
    }
    let h = step();
    for _ in 0..20 {
        let s = do_step(c, t, h);
        if s > fmi2Warning {
            if s != fmi2Error
                || rec
                    .messages()
                    .iter()
                    .all(|r| r.status != fmi2Error as c_int)
            {
                problems.push(format!("step at {t} returned {s:?} without an error line"));
            }
            break;
        }
        t += h;
        let (s, outputs) = real_outputs(c);
        if s <= fmi2Warning && outputs.iter().any(|v| !v.is_finite()) {
            let bad: Vec<String> = vrs_where(Causality::Output, VarType::Real)
                .iter()
                .zip(&outputs)
                .filter(|(_, v)| !v.is_finite())
                .map(|(&o, v)| format!("{} = {v}", name_of(o)))
                .collect();
            problems.push(format!(
                "non-finite outputs at t = {t} after status {s:?}: {}",
                bad.join(", ")
            ));
            break;
        }
    }
    free(c);
    problems
}

/// Every bad value on every settable variable in every state it can be set in; returns the
/// violations as `variable = value in state: problem` (the caller decides which are known).
pub fn bad_values_for_every_variable() -> Vec<String> {
    let mut violations = Vec::new();
    let mut cases = 0;
    for vr in settable_vrs() {
        let ty = Under::info().variables[vr as usize].var_type;
        for state in settable_states(vr) {
            let mut each = |label: String, set: &dyn Fn(fmi2Component) -> fmi2Status| {
                cases += 1;
                for p in check_one(vr, state, set) {
                    violations.push(format!("{} = {label} in {state:?}: {p}", name_of(vr)));
                }
            };
            match ty {
                VarType::Real => {
                    for v in BAD_REALS {
                        each(format!("{v:e}"), &move |c| set_real(c, vr, v));
                    }
                }
                VarType::Integer => {
                    for v in BAD_INTEGERS {
                        // SAFETY: one vr, one value.
                        each(v.to_string(), &move |c| unsafe {
                            fmi2SetInteger(c, &vr, 1, &v)
                        });
                    }
                }
                VarType::String => unreachable!("{}", NO_STRINGS),
                VarType::Boolean => {
                    for v in [2, -1, i32::MIN, i32::MAX] {
                        // SAFETY: one vr, one value.
                        each(v.to_string(), &move |c| unsafe {
                            fmi2SetBoolean(c, &vr, 1, &v)
                        });
                    }
                }
            }
        }
    }
    assert!(cases > 0);
    violations
}

/// Any non-zero fmi2Boolean is true and reads back as fmi2True.
pub fn booleans_normalise() {
    for vr in settable_vrs() {
        if Under::info().variables[vr as usize].var_type != VarType::Boolean {
            continue;
        }
        let rec = Recorder::default();
        let c = instantiate(&rec);
        for v in [2, -1, i32::MIN] {
            // SAFETY: one vr, one value.
            assert_eq!(unsafe { fmi2SetBoolean(c, &vr, 1, &v) }, fmi2OK);
            assert_eq!(get_boolean(c, vr), (fmi2OK, fmi2True));
        }
        free(c);
    }
}

/// Unknown value references, wrong types, batches with one bad entry, and null arrays with
/// `nvr > 0`: `fmi2Error`, a line, nothing changed, the instance usable.
pub fn bad_references_and_null_arrays() {
    let n = Under::info().variables.len() as u32;
    let real_in = vrs_where(Causality::Input, VarType::Real)[0];
    let rec = Recorder::default();
    let c = initialized(&rec);
    let before = get_real(c, real_in).1;
    // SAFETY: every non-null pointer is valid for the length passed; the null ones are what
    // is being tested and must be refused before use.
    unsafe {
        for bad in [n, n + 1, u32::MAX] {
            rec.clear();
            let mut v = 0.0;
            assert_eq!(fmi2GetReal(c, &bad, 1, &mut v), fmi2Error);
            assert!(
                rec.error_contains("unknown value reference"),
                "{}",
                rec.dump()
            );
            rec.clear();
            assert_eq!(fmi2SetReal(c, &bad, 1, &1.0), fmi2Error);
            assert!(rec.error_contains("unknown value reference"));
            let mut i = 0;
            assert_eq!(fmi2GetInteger(c, &bad, 1, &mut i), fmi2Error);
            assert_eq!(fmi2SetInteger(c, &bad, 1, &1), fmi2Error);
            let mut b = 0;
            assert_eq!(fmi2GetBoolean(c, &bad, 1, &mut b), fmi2Error);
            assert_eq!(fmi2SetBoolean(c, &bad, 1, &1), fmi2Error);
            let mut s: fmi2String = std::ptr::null();
            assert_eq!(fmi2GetString(c, &bad, 1, &mut s), fmi2Error);
            let text: fmi2String = c"x".as_ptr();
            assert_eq!(fmi2SetString(c, &bad, 1, &text), fmi2Error);
        }
        // A Real through the Integer and Boolean functions.
        rec.clear();
        assert_eq!(fmi2SetInteger(c, &real_in, 1, &1), fmi2Error);
        assert!(rec.error_contains("is of type Real"), "{}", rec.dump());
        let mut i = 0;
        assert_eq!(fmi2GetInteger(c, &real_in, 1, &mut i), fmi2Error);
        assert_eq!(fmi2SetBoolean(c, &real_in, 1, &1), fmi2Error);
        // Atomic batches: a valid value followed by an unknown reference sets nothing.
        let vrs = [real_in, n];
        let values = [before + 0.125, 1.0];
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 2, values.as_ptr()), fmi2Error);
        assert_eq!(get_real(c, real_in).1.to_bits(), before.to_bits());
        // nvr > 0 with null arrays, each function.
        let vr = real_in;
        let null_vr: *const fmi2ValueReference = std::ptr::null();
        let mut v = 0.0;
        let cases: [(&str, fmi2Status); 12] = [
            ("fmi2GetReal", fmi2GetReal(c, null_vr, 1, &mut v)),
            ("fmi2GetReal", fmi2GetReal(c, &vr, 1, std::ptr::null_mut())),
            ("fmi2SetReal", fmi2SetReal(c, null_vr, 1, &v)),
            ("fmi2SetReal", fmi2SetReal(c, &vr, 1, std::ptr::null())),
            (
                "fmi2GetInteger",
                fmi2GetInteger(c, &vr, 3, std::ptr::null_mut()),
            ),
            (
                "fmi2SetInteger",
                fmi2SetInteger(c, null_vr, 2, std::ptr::null()),
            ),
            (
                "fmi2GetBoolean",
                fmi2GetBoolean(c, null_vr, 1, std::ptr::null_mut()),
            ),
            (
                "fmi2SetBoolean",
                fmi2SetBoolean(c, &vr, 1, std::ptr::null()),
            ),
            (
                "fmi2GetString",
                fmi2GetString(c, &vr, 1, std::ptr::null_mut()),
            ),
            (
                "fmi2SetString",
                fmi2SetString(c, null_vr, 1, std::ptr::null()),
            ),
            (
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivative(
                    c,
                    null_vr,
                    1,
                    &vr,
                    1,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                ),
            ),
            (
                "fmi2SetDebugLogging",
                fmi2SetDebugLogging(c, 1, 2, std::ptr::null()),
            ),
        ];
        for (function, status) in cases {
            assert_eq!(status, fmi2Error, "{function}");
            assert!(rec.error_contains(function), "{function}: {}", rec.dump());
        }
        assert!(rec.contains("null pointer"));
        // Null out-pointers of the state and status functions.
        assert_eq!(fmi2GetFMUstate(c, std::ptr::null_mut()), fmi2Error);
        assert_eq!(fmi2SetFMUstate(c, std::ptr::null_mut()), fmi2Error);
        assert_eq!(
            fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(c, std::ptr::null(), 10, std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(fmi2GetRealStatus(c, 2, std::ptr::null_mut()), fmi2Error);
        // Garbage serialized states are refused with a reason.
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        for garbage in [&b""[..], b"LSFMUST1", b"LSFMUST1\xff\xff", &[0u8; 64]] {
            rec.clear();
            let status = fmi2DeSerializeFMUstate(c, garbage.as_ptr().cast(), garbage.len(), &mut s);
            assert_eq!(status, fmi2Error);
            assert!(s.is_null());
            assert!(rec.error_contains("fmi2DeSerializeFMUstate"));
        }
        // An unknown log category is refused.
        let names = [c"noSuchCategory".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, names.as_ptr()), fmi2Error);
        assert!(rec.error_contains("noSuchCategory"));
        // Out-of-range status kinds.
        let mut status = fmi2OK;
        assert_eq!(fmi2GetStatus(c, -1, &mut status), fmi2Discard);
        assert_eq!(fmi2GetStatus(c, c_int::MAX, &mut status), fmi2Discard);
    }
    // Still usable.
    assert!(do_step(c, 0.0, step()) <= fmi2Warning);
    free(c);
}

/// Bad step arguments: fmi2Error with a line, and the next valid step succeeds.
pub fn bad_step_arguments() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let h = step();
    for (t, dt) in [
        (0.0, 0.0),
        (0.0, -h),
        (0.0, f64::NAN),
        (0.0, f64::INFINITY),
        (f64::NAN, h),
        (f64::INFINITY, h),
        (1.0, h),
        (-1e308, h),
    ] {
        rec.clear();
        assert_eq!(do_step(c, t, dt), fmi2Error, "t = {t}, h = {dt}");
        assert!(rec.error_contains("fmi2DoStep"), "{}", rec.dump());
    }
    assert!(do_step(c, 0.0, h) <= fmi2Warning, "{}", rec.dump());
    free(c);
    let rec = Recorder::default();
    let c = instantiate(&rec);
    // SAFETY: live instance.
    unsafe {
        for (start, stop_defined, stop) in [
            (f64::NAN, 0, 0.0),
            (f64::INFINITY, 0, 0.0),
            (0.0, 1, -1.0),
            (0.0, 1, f64::NAN),
        ] {
            assert_eq!(
                fmi2SetupExperiment(c, 0, 0.0, start, stop_defined, stop),
                fmi2Error
            );
        }
        assert!(rec.error_contains("fmi2SetupExperiment"));
        assert_eq!(fmi2SetupExperiment(c, 1, f64::NAN, 0.0, 0, 0.0), fmi2OK);
    }
    free(c);
}

/// Wrong GUID, null callbacks, null or empty instance name, wrong fmuType: null with a line
/// (except for null callbacks, where nothing can be logged); a malformed resource URI: an
/// instance and a warning.
pub fn instantiate_rejects_bad_arguments() {
    let rec = Recorder::default();
    let functions = callbacks(&rec);
    let guid = guid();
    let uri = c"file:///tmp".as_ptr();
    // SAFETY: valid or null strings; the callbacks outlive the calls.
    unsafe {
        let attempt = |name: fmi2String, ty: c_int, guid: fmi2String| {
            fmi2Instantiate(name, ty, guid, uri, &functions, 0, 0)
        };
        let cases: [(&str, fmi2Component, &str); 8] = [
            (
                "wrong GUID",
                attempt(
                    c"x".as_ptr(),
                    CS,
                    c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
                ),
                "does not match",
            ),
            (
                "empty GUID",
                attempt(c"x".as_ptr(), CS, c"".as_ptr()),
                "does not match",
            ),
            (
                "null GUID",
                attempt(c"x".as_ptr(), CS, std::ptr::null()),
                "(null)",
            ),
            (
                "null name",
                attempt(std::ptr::null(), CS, guid.as_ptr()),
                "instanceName",
            ),
            (
                "empty name",
                attempt(c"".as_ptr(), CS, guid.as_ptr()),
                "instanceName",
            ),
            (
                "ModelExchange",
                attempt(c"x".as_ptr(), 0, guid.as_ptr()),
                "Co-Simulation only",
            ),
            (
                "fmuType 7",
                attempt(c"x".as_ptr(), 7, guid.as_ptr()),
                "Co-Simulation only",
            ),
            (
                "fmuType -1",
                attempt(c"x".as_ptr(), -1, guid.as_ptr()),
                "Co-Simulation only",
            ),
        ];
        for (case, c, line) in cases {
            assert!(c.is_null(), "{case}: instantiated");
            assert!(
                rec.error_contains(line),
                "{case}: no line with {line:?}: {}",
                rec.dump()
            );
        }
        let c = fmi2Instantiate(
            c"x".as_ptr(),
            CS,
            guid.as_ptr(),
            uri,
            std::ptr::null(),
            0,
            1,
        );
        assert!(c.is_null(), "null callbacks");
        // Malformed resource URIs: logged and ignored (README "Instantiation").
        for bad in [
            c"http://example.invalid/r",
            c"file://remotehost/tmp",
            c"file:relative/path",
            c"file:///tmp/%zz",
            c"file:///tmp/%",
            c"",
            c"/tmp/no-scheme",
        ] {
            rec.clear();
            let c = fmi2Instantiate(
                c"x".as_ptr(),
                CS,
                guid.as_ptr(),
                bad.as_ptr(),
                &functions,
                0,
                1,
            );
            assert!(!c.is_null(), "{bad:?}");
            assert!(
                rec.contains("ignoring fmuResourceLocation"),
                "{bad:?}: {}",
                rec.dump()
            );
            assert!(do_step(c, 0.0, step()) == fmi2Error, "not initialized");
            fmi2FreeInstance(c);
        }
        // Null resource location, null logger: fine.
        let mut quiet = functions;
        quiet.logger = None;
        let c = fmi2Instantiate(
            c"q".as_ptr(),
            CS,
            guid.as_ptr(),
            std::ptr::null(),
            &quiet,
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        fmi2FreeInstance(c);
        // A very long name with a '%' and non-ASCII is passed through as the instance name.
        let long = std::ffi::CString::new(format!("%s%n{}é", "n".repeat(5000))).unwrap();
        let c = fmi2Instantiate(long.as_ptr(), CS, guid.as_ptr(), uri, &functions, 0, 1);
        assert!(!c.is_null());
        rec.clear();
        assert_eq!(fmi2DoStep(c, 0.0, step(), 0), fmi2Error);
        let line = &rec.messages()[0];
        assert_eq!(line.format, "%s");
        assert_eq!(line.instance, long.to_str().unwrap());
        fmi2FreeInstance(c);
    }
}
