//! Shared body of the hardening tests of the real FMUs (`hardening_controller.rs`,
//! `hardening_plant.rs`). Each test binary exports one model with `legsim_fmi2::export_fmi2!` and
//! names it `Under`; everything here calls the exported `crate::fmi2*` functions through the
//! C ABI, exactly as a master does.
//!
//! The logger is `legsim_fmi2::testing`'s recording logger, which exists on x86-64 and AArch64 Linux
//! only (see there why); the test files are restricted to those targets.
#![allow(dead_code)]

pub mod bad_values;
pub mod concurrency;
pub mod leaks;
pub mod matrix;

use std::ffi::{CStr, CString, c_int};

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_fmi2::{Causality, Model, VarType};

use crate::Under;
use crate::{
    fmi2DeSerializeFMUstate, fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode,
    fmi2FreeFMUstate, fmi2FreeInstance, fmi2GetBoolean, fmi2GetFMUstate, fmi2GetInteger,
    fmi2GetReal, fmi2Instantiate, fmi2Reset, fmi2SerializeFMUstate, fmi2SerializedFMUstateSize,
    fmi2SetFMUstate, fmi2SetReal, fmi2SetupExperiment, fmi2Terminate,
};

#[allow(unused_imports)]
pub use legsim_fmi2::testing::{LogRecord as Record, LogRecorder as Recorder, callbacks};

pub fn guid() -> CString {
    CString::new(legsim_fmi2::description::guid::<Under>()).unwrap()
}

pub const CS: c_int = fmi2Type::fmi2CoSimulation as c_int;

/// The model's DefaultExperiment step.
pub fn step() -> f64 {
    Under::info().default_experiment.step_size
}

/// An instance with logging on, or null.
pub fn instantiate_named(recorder: &Recorder, name: &CStr) -> fmi2Component {
    let functions = callbacks(recorder);
    let guid = guid();
    // SAFETY: valid strings; the callbacks are copied by the call.
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            CS,
            guid.as_ptr(),
            c"file:///tmp/legsim-hardening".as_ptr(),
            &functions,
            fmi2False,
            fmi2True,
        )
    }
}

pub fn instantiate(recorder: &Recorder) -> fmi2Component {
    let c = instantiate_named(recorder, c"under_test");
    assert!(!c.is_null(), "instantiate failed: {}", recorder.dump());
    c
}

/// Experiment set up at 0, in initialization mode.
pub fn to_initialization_mode(c: fmi2Component) {
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
    }
}

/// Instantiated, initialized, in stepComplete at t = 0.
pub fn initialized(recorder: &Recorder) -> fmi2Component {
    let c = instantiate(recorder);
    to_initialization_mode(c);
    // SAFETY: live instance.
    let s = unsafe { fmi2ExitInitializationMode(c) };
    assert!(s <= fmi2Warning, "exit: {s:?}: {}", recorder.dump());
    c
}

pub fn free(c: fmi2Component) {
    // SAFETY: live instance (or null), not used afterwards.
    unsafe { fmi2FreeInstance(c) }
}

pub fn do_step(c: fmi2Component, t: f64, h: f64) -> fmi2Status {
    // SAFETY: live instance.
    unsafe { fmi2DoStep(c, t, h, fmi2True) }
}

pub fn get_real(c: fmi2Component, vr: u32) -> (fmi2Status, f64) {
    let mut v = f64::NAN;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetReal(c, &vr, 1, &mut v) };
    (s, v)
}

pub fn set_real(c: fmi2Component, vr: u32, v: f64) -> fmi2Status {
    // SAFETY: one vr, one value.
    unsafe { fmi2SetReal(c, &vr, 1, &v) }
}

pub fn get_integer(c: fmi2Component, vr: u32) -> (fmi2Status, i32) {
    let mut v = i32::MIN + 7;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetInteger(c, &vr, 1, &mut v) };
    (s, v)
}

pub fn get_boolean(c: fmi2Component, vr: u32) -> (fmi2Status, i32) {
    let mut v = -7;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetBoolean(c, &vr, 1, &mut v) };
    (s, v)
}

/// Value references of the model's variables with this causality and type.
pub fn vrs_where(causality: Causality, ty: VarType) -> Vec<u32> {
    Under::info()
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == causality && v.var_type == ty)
        .map(|(i, _)| i as u32)
        .collect()
}

pub fn name_of(vr: u32) -> &'static str {
    Under::info().variables[vr as usize].name
}

/// Every Real output, which must be finite whenever the FMU reports success.
pub fn real_outputs(c: fmi2Component) -> (fmi2Status, Vec<f64>) {
    let vrs = vrs_where(Causality::Output, VarType::Real);
    let mut values = vec![f64::NAN; vrs.len()];
    // SAFETY: arrays of equal length.
    let s = unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
    (s, values)
}

/// The instance's FMU state in serialized form (the probe for "unchanged"), or `None` when
/// the state cannot be taken in the current state of the machine (fatal).
pub fn serialized_state(c: fmi2Component) -> Option<Vec<u8>> {
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instance, out pointers valid, the state freed below.
    unsafe {
        if fmi2GetFMUstate(c, &mut state) != fmi2OK {
            return None;
        }
        let mut size = 0usize;
        let mut bytes = Vec::new();
        if fmi2SerializedFMUstateSize(c, state, &mut size) == fmi2OK {
            bytes = vec![0u8; size];
            assert_eq!(
                fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
                fmi2OK
            );
        }
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
        assert!(state.is_null());
        Some(bytes)
    }
}

/// Rewrites the state-machine state inside serialized FMU-state bytes (header: magic, two
/// u16-prefixed strings, a u64 payload length, then JSON with `"state":"<FmiState>"`).
/// This is how the tests reach `error`, `stepFailed` and `fatal` through the C ABI on
/// models that never fail on their own for valid inputs.
pub fn with_machine_state(bytes: &[u8], state: &str) -> Vec<u8> {
    let mut at = 8;
    for _ in 0..2 {
        let len = u16::from_le_bytes([bytes[at], bytes[at + 1]]) as usize;
        at += 2 + len;
    }
    let header = &bytes[..at];
    let payload = std::str::from_utf8(&bytes[at + 8..]).unwrap();
    let key = "\"state\":\"";
    let start = payload.find(key).expect("layer state in the payload") + key.len();
    let end = start + payload[start..].find('"').unwrap();
    let payload = format!("{}{state}{}", &payload[..start], &payload[end..]);
    let mut out = header.to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload.as_bytes());
    out
}

/// Puts `c` into the machine state `state` (`"Error"`, `"StepFailed"`, `"Fatal"`) by
/// restoring a crafted FMU state of its own.
pub fn force_machine_state(c: fmi2Component, state: &str) {
    let bytes = serialized_state(c).expect("a state can be taken");
    let crafted = with_machine_state(&bytes, state);
    let mut fmu_state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instance, valid buffers; the state is freed after use.
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(c, crafted.as_ptr().cast(), crafted.len(), &mut fmu_state),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(c, fmu_state), fmi2OK);
        // In fatal nothing but FreeInstance is legal any more, so the state box cannot be
        // freed through this instance: a second instance of the same model frees it.
        let rec = Recorder::default();
        let other = instantiate(&rec);
        assert_eq!(fmi2FreeFMUstate(other, &mut fmu_state), fmi2OK);
        free(other);
    }
}

/// The states of the matrix (FMI 2.0 CS, 4.2.4, without the asynchronous ones), plus
/// "after reset" (which must behave exactly as instantiated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    AfterReset,
}

pub const STATES: [State; 8] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::Terminated,
    State::Error,
    State::Fatal,
    State::AfterReset,
];

/// A fresh instance brought into `state`, and the FMU's time there.
pub fn in_state(recorder: &Recorder, state: State) -> (fmi2Component, f64) {
    let c = instantiate(recorder);
    if state == State::Instantiated {
        return (c, 0.0);
    }
    to_initialization_mode(c);
    if state == State::InitializationMode {
        return (c, 0.0);
    }
    // SAFETY: live instance.
    unsafe {
        assert!(fmi2ExitInitializationMode(c) <= fmi2Warning);
    }
    let h = step();
    assert!(do_step(c, 0.0, h) <= fmi2Warning, "{}", recorder.dump());
    match state {
        State::StepComplete => {}
        // SAFETY: live instance.
        State::Terminated => assert_eq!(unsafe { fmi2Terminate(c) }, fmi2OK),
        State::AfterReset => {
            // SAFETY: live instance.
            assert_eq!(unsafe { fmi2Reset(c) }, fmi2OK);
            return (c, 0.0);
        }
        State::Error => force_machine_state(c, "Error"),
        State::StepFailed => force_machine_state(c, "StepFailed"),
        State::Fatal => force_machine_state(c, "Fatal"),
        State::Instantiated | State::InitializationMode => unreachable!(),
    }
    (c, h)
}
