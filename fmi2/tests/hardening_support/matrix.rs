//! The FMI misuse matrix: every function with an instance argument (and the two without) in
//! every state, against an oracle written from the FMI 2.0 Co-Simulation state machine
//! (section 4.2.4, the table of legal calls per state), independent of the slave's own
//! `allowed` table (which it was cross-checked against by reading only).

use std::ffi::{CStr, c_int};

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_fmi2::{Causality, Model, VarType};

use super::*;
use crate::*;

/// The oracle. Columns: instantiated, initializationMode, stepComplete, stepFailed,
/// terminated, error, fatal ("after reset" uses the instantiated column).
/// `x`: legal by the standard. `l`: not in the standard's table, accepted by this layer on
/// purpose (README "The state machine": start values can be read before initialization;
/// fmi2FreeInstance is accepted in fatal so the memory is not leaked). `.`: illegal.
/// `stepInProgress`/`stepCanceled` never occur (synchronous fmi2DoStep), so fmi2CancelStep
/// has no legal state.
pub const ORACLE: &[(&str, &str)] = &[
    ("fmi2GetTypesPlatform", "xxxxxxx"),
    ("fmi2GetVersion", "xxxxxxx"),
    ("fmi2SetDebugLogging", "xxxxxx."),
    ("fmi2FreeInstance", "xxxxxxl"),
    ("fmi2SetupExperiment", "x......"),
    ("fmi2EnterInitializationMode", "x......"),
    ("fmi2ExitInitializationMode", ".x....."),
    ("fmi2Terminate", "..xx..."),
    ("fmi2Reset", "xxxxxx."),
    ("fmi2GetReal", "lxxxxx."),
    ("fmi2GetInteger", "lxxxxx."),
    ("fmi2GetBoolean", "lxxxxx."),
    ("fmi2GetString", "lxxxxx."),
    ("fmi2SetReal", "xxx...."),
    ("fmi2SetInteger", "xxx...."),
    ("fmi2SetBoolean", "xxx...."),
    ("fmi2SetString", "xxx...."),
    ("fmi2GetFMUstate", "xxxxxx."),
    ("fmi2SetFMUstate", "xxxxxx."),
    ("fmi2FreeFMUstate", "xxxxxx."),
    ("fmi2SerializedFMUstateSize", "xxxxxx."),
    ("fmi2SerializeFMUstate", "xxxxxx."),
    ("fmi2DeSerializeFMUstate", "xxxxxx."),
    ("fmi2GetDirectionalDerivative", ".xxxxx."),
    ("fmi2SetRealInputDerivatives", "xxx...."),
    ("fmi2GetRealOutputDerivatives", "..xxxx."),
    ("fmi2DoStep", "..x...."),
    ("fmi2CancelStep", "......."),
    ("fmi2GetStatus", "..xxx.."),
    ("fmi2GetRealStatus", "..xxx.."),
    ("fmi2GetIntegerStatus", "..xxx.."),
    ("fmi2GetBooleanStatus", "..xxx.."),
    ("fmi2GetStringStatus", "..xxx.."),
];

fn column(state: State) -> usize {
    match state {
        State::Instantiated | State::AfterReset => 0,
        State::InitializationMode => 1,
        State::StepComplete => 2,
        State::StepFailed => 3,
        State::Terminated => 4,
        State::Error => 5,
        State::Fatal => 6,
    }
}

pub fn legal(function: &str, state: State) -> bool {
    let (_, row) = ORACLE
        .iter()
        .find(|(f, _)| *f == function)
        .unwrap_or_else(|| panic!("{function} is not in the oracle"));
    row.as_bytes()[column(state)] != b'.'
}

/// What a legal call with the arguments of [`call`] returns: the functions this FMU does not
/// support (no input interpolation, no output derivatives, no directional derivatives for a
/// model without them, no status a synchronous FMU cannot give) are legal calls that fail
/// with a reason.
fn expected_when_legal(function: &str) -> fmi2Status {
    match function {
        "fmi2SetRealInputDerivatives" | "fmi2GetRealOutputDerivatives" => fmi2Error,
        "fmi2GetDirectionalDerivative" if !Under::info().provides_directional_derivative => {
            fmi2Error
        }
        "fmi2GetStatus" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => fmi2Discard,
        _ => fmi2OK,
    }
}

/// An FMU state and its bytes from a donor instance in stepComplete (states belong to the
/// model type, so any instance of it accepts them).
pub struct Donor {
    pub rec: Box<Recorder>,
    pub c: fmi2Component,
    pub state: fmi2FMUstate,
    pub bytes: Vec<u8>,
}

impl Donor {
    pub fn new() -> Donor {
        let rec = Box::new(Recorder::default());
        let c = initialized(&rec);
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance, valid out pointer.
        assert_eq!(unsafe { fmi2GetFMUstate(c, &mut state) }, fmi2OK);
        let bytes = serialized_state(c).unwrap();
        Donor {
            rec,
            c,
            state,
            bytes,
        }
    }

    fn fresh_state(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance, valid out pointer.
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut state) }, fmi2OK);
        state
    }

    fn free_state(&self, mut state: fmi2FMUstate) {
        // SAFETY: a state of this model (or null).
        assert_eq!(unsafe { fmi2FreeFMUstate(self.c, &mut state) }, fmi2OK);
    }
}

impl Drop for Donor {
    fn drop(&mut self) {
        self.free_state(self.state);
        free(self.c);
    }
}

fn first(causality: Causality, ty: VarType, with_start: bool) -> Option<u32> {
    vrs_where(causality, ty)
        .into_iter()
        .find(|&vr| !with_start || Under::info().variables[vr as usize].start.is_some())
}

/// A variable of type `ty` that can be read in every state where gets are legal (it has a
/// start value), if the model has one.
fn readable(ty: VarType) -> Option<u32> {
    [Causality::Input, Causality::Parameter]
        .into_iter()
        .find_map(|c| first(c, ty, true))
}

/// Calls `function` on `c` (in a state with FMU time `t`) with arguments that are valid for
/// a legal call; `None` for fmi2FreeInstance, which returns nothing (and frees `c`).
pub fn call(function: &str, c: fmi2Component, t: f64, donor: &Donor) -> Option<fmi2Status> {
    let null_vr: *const fmi2ValueReference = std::ptr::null();
    let real_in = first(Causality::Input, VarType::Real, true).expect("a Real input");
    let real_out = first(Causality::Output, VarType::Real, false).expect("a Real output");
    // SAFETY: every pointer passed is valid for the length passed (or null with length 0),
    // and `c` is a live instance of `Under`.
    unsafe {
        Some(match function {
            "fmi2GetTypesPlatform" => {
                assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()), c"default");
                fmi2OK
            }
            "fmi2GetVersion" => {
                assert_eq!(CStr::from_ptr(fmi2GetVersion()), c"2.0");
                fmi2OK
            }
            "fmi2SetDebugLogging" => fmi2SetDebugLogging(c, fmi2True, 0, std::ptr::null()),
            "fmi2FreeInstance" => {
                fmi2FreeInstance(c);
                return None;
            }
            "fmi2SetupExperiment" => fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => fmi2EnterInitializationMode(c),
            "fmi2ExitInitializationMode" => fmi2ExitInitializationMode(c),
            "fmi2Terminate" => fmi2Terminate(c),
            "fmi2Reset" => fmi2Reset(c),
            "fmi2GetReal" => {
                let mut v = 0.0;
                fmi2GetReal(c, &real_in, 1, &mut v)
            }
            "fmi2GetInteger" => match readable(VarType::Integer) {
                Some(vr) => {
                    let mut v = 0;
                    fmi2GetInteger(c, &vr, 1, &mut v)
                }
                None => fmi2GetInteger(c, null_vr, 0, std::ptr::null_mut()),
            },
            "fmi2GetBoolean" => match readable(VarType::Boolean) {
                Some(vr) => {
                    let mut v = 0;
                    fmi2GetBoolean(c, &vr, 1, &mut v)
                }
                None => fmi2GetBoolean(c, null_vr, 0, std::ptr::null_mut()),
            },
            "fmi2GetString" => fmi2GetString(c, null_vr, 0, std::ptr::null_mut()),
            "fmi2SetReal" => {
                let v = 0.0;
                fmi2SetReal(c, &real_in, 1, &v)
            }
            // Integer and Boolean variables of these models are parameters, some of them
            // fixed (not settable in stepComplete), so the state machine is probed with an
            // empty call; the value rules are the business of the bad-value tests.
            "fmi2SetInteger" => fmi2SetInteger(c, null_vr, 0, std::ptr::null()),
            "fmi2SetBoolean" => fmi2SetBoolean(c, null_vr, 0, std::ptr::null()),
            "fmi2SetString" => fmi2SetString(c, null_vr, 0, std::ptr::null()),
            "fmi2GetFMUstate" => {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                let status = fmi2GetFMUstate(c, &mut s);
                assert_eq!(status == fmi2OK, !s.is_null());
                donor.free_state(s);
                status
            }
            "fmi2SetFMUstate" => fmi2SetFMUstate(c, donor.state),
            "fmi2FreeFMUstate" => {
                let mut s = donor.fresh_state();
                let status = fmi2FreeFMUstate(c, &mut s);
                assert_eq!(status == fmi2OK, s.is_null());
                donor.free_state(s);
                status
            }
            "fmi2SerializedFMUstateSize" => {
                let mut size = 0;
                let status = fmi2SerializedFMUstateSize(c, donor.state, &mut size);
                if status == fmi2OK {
                    assert_eq!(size, donor.bytes.len());
                }
                status
            }
            "fmi2SerializeFMUstate" => {
                let mut buf = vec![0u8; donor.bytes.len()];
                let status =
                    fmi2SerializeFMUstate(c, donor.state, buf.as_mut_ptr().cast(), buf.len());
                if status == fmi2OK {
                    assert_eq!(buf, donor.bytes);
                }
                status
            }
            "fmi2DeSerializeFMUstate" => {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                let b = &donor.bytes;
                let status = fmi2DeSerializeFMUstate(c, b.as_ptr().cast(), b.len(), &mut s);
                assert_eq!(status == fmi2OK, !s.is_null());
                donor.free_state(s);
                status
            }
            "fmi2GetDirectionalDerivative" => {
                let (dv_known, mut dv_unknown) = (1.0, f64::NAN);
                let status = fmi2GetDirectionalDerivative(
                    c,
                    &real_out,
                    1,
                    &real_in,
                    1,
                    &dv_known,
                    &mut dv_unknown,
                );
                if status == fmi2OK {
                    assert!(dv_unknown.is_finite());
                }
                status
            }
            "fmi2SetRealInputDerivatives" => {
                let (order, v) = (1, 0.0);
                fmi2SetRealInputDerivatives(c, &real_in, 1, &order, &v)
            }
            "fmi2GetRealOutputDerivatives" => {
                let (order, mut v) = (1, 0.0);
                fmi2GetRealOutputDerivatives(c, &real_out, 1, &order, &mut v)
            }
            "fmi2DoStep" => fmi2DoStep(c, t, step(), fmi2True),
            "fmi2CancelStep" => fmi2CancelStep(c),
            "fmi2GetStatus" => {
                let mut v = fmi2OK;
                fmi2GetStatus(c, fmi2StatusKind::fmi2DoStepStatus as c_int, &mut v)
            }
            "fmi2GetRealStatus" => {
                let mut v = f64::NAN;
                let kind = fmi2StatusKind::fmi2LastSuccessfulTime as c_int;
                let status = fmi2GetRealStatus(c, kind, &mut v);
                if status == fmi2OK {
                    assert_eq!(v, t);
                }
                status
            }
            "fmi2GetIntegerStatus" => {
                let mut v = 0;
                fmi2GetIntegerStatus(c, fmi2StatusKind::fmi2LastSuccessfulTime as c_int, &mut v)
            }
            "fmi2GetBooleanStatus" => {
                let mut v = -1;
                let status =
                    fmi2GetBooleanStatus(c, fmi2StatusKind::fmi2Terminated as c_int, &mut v);
                if status == fmi2OK {
                    assert_eq!(v, fmi2False);
                }
                status
            }
            "fmi2GetStringStatus" => {
                let mut v: fmi2String = std::ptr::null();
                fmi2GetStringStatus(c, fmi2StatusKind::fmi2DoStepStatus as c_int, &mut v)
            }
            other => panic!("no call for {other}"),
        })
    }
}

/// Runs the whole matrix; returns the number of cells. Every disagreement with the oracle is
/// collected and reported at once.
pub fn run_matrix() -> usize {
    let donor = Donor::new();
    let mut failures = Vec::new();
    let mut cells = 0;
    for &(function, _) in ORACLE {
        for state in STATES {
            cells += 1;
            let rec = Recorder::default();
            let (c, t) = in_state(&rec, state);
            let before = serialized_state(c);
            rec.clear();
            let status = call(function, c, t, &donor);
            let Some(status) = status else {
                continue; // fmi2FreeInstance: it must not crash, and c is gone
            };
            let illegal_line = format!("{function}: illegal call sequence");
            let cell = format!("{function} in {state:?}");
            if legal(function, state) {
                let expected = expected_when_legal(function);
                if status != expected {
                    failures.push(format!(
                        "{cell}: legal, expected {expected:?}, got {status:?}; log: {}",
                        rec.dump()
                    ));
                }
                if rec.contains(&illegal_line) {
                    failures.push(format!("{cell}: legal but logged as illegal"));
                }
                if expected == fmi2Error && !rec.error_contains(function) {
                    failures.push(format!("{cell}: unsupported call without a reason logged"));
                }
            } else {
                if status != fmi2Error {
                    failures.push(format!(
                        "{cell}: illegal, expected fmi2Error, got {status:?}"
                    ));
                }
                if !rec.error_contains(&illegal_line) {
                    failures.push(format!(
                        "{cell}: illegal without the log line; log: {}",
                        rec.dump()
                    ));
                }
                // An illegal call changes nothing (FMU state bytes identical before and after).
                if before.is_some() && serialized_state(c) != before {
                    failures.push(format!("{cell}: illegal call changed the instance"));
                }
            }
            free(c);
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {cells} cells disagree with the oracle:\n{}",
        failures.len(),
        failures.join("\n")
    );
    cells
}

/// After every illegal call the instance is still usable: from stepComplete, an illegal call
/// of each kind is followed by a successful step.
pub fn usable_after_illegal_calls() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let h = step();
    let mut t = 0.0;
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(fmi2CancelStep(c), fmi2Error);
    }
    for _ in 0..3 {
        assert!(do_step(c, t, h) <= fmi2Warning);
        t += h;
    }
    // Null components are refused everywhere without a crash (nothing can be logged).
    let null = std::ptr::null_mut();
    // SAFETY: null is always refused.
    unsafe {
        assert_eq!(fmi2DoStep(null, 0.0, h, 0), fmi2Error);
        assert_eq!(fmi2Reset(null), fmi2Error);
        assert_eq!(fmi2Terminate(null), fmi2Error);
        assert_eq!(fmi2SetDebugLogging(null, 1, 0, std::ptr::null()), fmi2Error);
        fmi2FreeInstance(null);
    }
    free(c);
}
