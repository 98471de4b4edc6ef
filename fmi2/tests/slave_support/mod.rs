//! A small test model (a first-order lag with parameters of every type, one input with and
//! one without direct feedthrough), its exported `fmi2*` functions, and `legsim_fmi2::testing`'s
//! recording logger under the names the tests use.
#![allow(dead_code)]

use std::ffi::{CString, c_int};
use std::sync::LazyLock;

use legsim_fmi2::model::{Causality::*, Variability::*};
use legsim_fmi2::types::*;
use legsim_fmi2::{DefaultExperiment, Logger, Model, ModelInfo, Status, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Lag {
    pub u: f64,
    pub w: f64,
    pub y: f64,
    pub z: f64,
    pub tau: f64,
    pub gain: f64,
    pub n: f64,
    pub enabled: f64,
    pub y0: f64,
    pub calculations: u32,
}

pub const U: u32 = 0;
pub const W: u32 = 1;
pub const Y: u32 = 2;
pub const Z: u32 = 3;
pub const TAU: u32 = 4;
pub const GAIN: u32 = 5;
pub const N: u32 = 6;
pub const ENABLED: u32 = 7;
pub const Y0: u32 = 8;
pub const CALCULATIONS: u32 = 9;

/// Input `w` values that make the model misbehave on purpose. These test the export layer in
/// this test binary (its own `fmi2*` symbols, `fmi2Fatal` included); the importer's and the
/// master's fault tests use `legsim_test_models::Faulty` as a loaded `.fmu` instead.
pub const W_ERROR: f64 = 1e9;
pub const W_FATAL: f64 = 2e9;
pub const W_PANIC: f64 = 666.0;
pub const W_DISCARD: f64 = -1.0;

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("must be > 0, got {v}"))
    }
}

static INFO: LazyLock<ModelInfo<Lag>> = LazyLock::new(lag_info);

/// The declaration, fresh (tests of the description edit copies of it).
pub fn lag_info() -> ModelInfo<Lag> {
    ModelInfo {
        model_identifier: "TestLag",
        model_name: "Test lag",
        description: "A first-order lag for the tests of the FMI layer",
        author: "legsim contributors",
        version: "0.1.0",
        copyright: "",
        license: "MIT OR Apache-2.0",
        log_categories: &[("logLag", "Messages of the lag model")],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: None,
            step_size: 0.01,
        },
        can_handle_variable_communication_step_size: false,
        provides_directional_derivative: true,
        documentation_html: "<p>y' = (u - y) / tau; z = gain u + y</p>",
        variables: vec![
            Variable::real("u", Input, Continuous, |m: &Lag| m.u)
                .unit("N.m")
                .start(0.0)
                .description("input with direct feedthrough to z")
                .setter(|m, v| {
                    m.u = v;
                    Ok(())
                }),
            Variable::real("w", Input, Continuous, |m: &Lag| m.w)
                .start(0.0)
                .description("input without feedthrough")
                .setter(|m, v| {
                    m.w = v;
                    Ok(())
                }),
            Variable::real("y", Output, Continuous, |m: &Lag| m.y).unit("N.m"),
            Variable::real("z", Output, Continuous, |m: &Lag| m.z)
                .unit("N.m")
                .depends_on(&["u"]),
            Variable::real("tau", Parameter, Tunable, |m: &Lag| m.tau)
                .unit("s")
                .start(0.5)
                .min(1e-3)
                .setter(|m, v| positive(v).map(|()| m.tau = v)),
            Variable::real("gain", Parameter, Fixed, |m: &Lag| m.gain)
                .start(2.0)
                .setter(|m, v| {
                    m.gain = v;
                    Ok(())
                }),
            Variable::integer("n", Parameter, Tunable, |m: &Lag| m.n)
                .start(3.0)
                .min(1.0)
                .max(4.0)
                .setter(|m, v| {
                    if (1.0..=4.0).contains(&v) {
                        m.n = v;
                        Ok(())
                    } else {
                        Err(format!("must be in 1..4, got {v}"))
                    }
                }),
            Variable::boolean("enabled", Parameter, Tunable, |m: &Lag| m.enabled)
                .start(1.0)
                .setter(|m, v| {
                    m.enabled = v;
                    Ok(())
                }),
            Variable::real("y0", Parameter, Fixed, |m: &Lag| m.y0)
                .unit("N.m")
                .start(0.0)
                .setter(|m, v| {
                    m.y0 = v;
                    Ok(())
                }),
            Variable::integer("calculations", Output, Discrete, |m: &Lag| {
                f64::from(m.calculations)
            }),
        ],
    }
}

impl Lag {
    fn outputs(&mut self) {
        self.z = self.gain * self.u + self.y;
    }
}

impl Model for Lag {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        Lag {
            u: f64::NAN,
            w: f64::NAN,
            y: 0.0,
            z: 0.0,
            tau: f64::NAN,
            gain: f64::NAN,
            n: f64::NAN,
            enabled: f64::NAN,
            y0: f64::NAN,
            calculations: 0,
        }
    }

    fn check_parameters(&self) -> Result<(), String> {
        if self.n == 4.0 && self.enabled == 0.0 {
            return Err("`n` = 4 needs `enabled`".into());
        }
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &mut dyn Logger) -> Status {
        self.y = self.y0;
        self.outputs();
        log.event(format_args!("initialized with y = {}", self.y));
        Status::Ok
    }

    fn calculate_values(&mut self, _log: &mut dyn Logger) -> Status {
        self.calculations += 1;
        self.outputs();
        Status::Ok
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &mut dyn Logger) -> Status {
        match self.w {
            W_PANIC => panic!("the lag was told to panic"),
            W_ERROR => return Status::Error,
            W_FATAL => return Status::Fatal,
            W_DISCARD => {
                log.warning(format_args!("discarding a step of {h}"));
                return Status::Discard;
            }
            _ => {}
        }
        self.y = self.u + (self.y - self.u) * (-h / self.tau).exp();
        self.outputs();
        log.log(
            Status::Ok,
            "logLag",
            format_args!("100% done: y = {}", self.y),
        );
        Status::Ok
    }

    fn partial_derivative(&mut self, unknown: u32, known: u32) -> Option<f64> {
        match (unknown, known) {
            (Z, U) => Some(self.gain),
            (Z | Y, W) | (Y, U) => Some(0.0),
            _ => None,
        }
    }
}

legsim_fmi2::export_fmi2!(Lag);

// Not every test binary uses every name.
#[allow(unused_imports)]
pub use legsim_fmi2::testing::{
    FixedLogger, LogRecord as Record, LogRecorder as Recorder, as_variadic, callbacks,
};

pub fn guid() -> CString {
    CString::new(legsim_fmi2::description::guid::<Lag>()).unwrap()
}

/// An instance named "lag" with logging on.
pub fn instantiate(recorder: &Recorder) -> fmi2Component {
    let functions = callbacks(recorder);
    let guid = guid();
    // SAFETY: valid strings and callbacks that outlive the call (they are copied).
    unsafe {
        fmi2Instantiate(
            c"lag".as_ptr(),
            fmi2Type::fmi2CoSimulation as c_int,
            guid.as_ptr(),
            c"file:///tmp/lag%20resources".as_ptr(),
            &functions,
            fmi2False,
            fmi2True,
        )
    }
}

/// Instantiated, experiment set up at t = 0, initialized: in `stepComplete`.
pub fn initialized(recorder: &Recorder) -> fmi2Component {
    let c = instantiate(recorder);
    assert!(!c.is_null());
    // SAFETY: c is a live instance.
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status::fmi2OK);
    }
    c
}

pub fn get_real(c: fmi2Component, vr: u32) -> (fmi2Status, f64) {
    let mut v = f64::NAN;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetReal(c, &vr, 1, &mut v) };
    (s, v)
}

pub fn set_reals(c: fmi2Component, vrs: &[u32], values: &[f64]) -> fmi2Status {
    assert_eq!(vrs.len(), values.len());
    // SAFETY: arrays of equal length.
    unsafe { fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
}

pub fn get_integer(c: fmi2Component, vr: u32) -> (fmi2Status, i32) {
    let mut v = -99;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetInteger(c, &vr, 1, &mut v) };
    (s, v)
}

pub fn set_integer(c: fmi2Component, vr: u32, value: i32) -> fmi2Status {
    // SAFETY: one vr, one value.
    unsafe { fmi2SetInteger(c, &vr, 1, &value) }
}

pub fn get_boolean(c: fmi2Component, vr: u32) -> (fmi2Status, i32) {
    let mut v = -99;
    // SAFETY: one vr, one value.
    let s = unsafe { fmi2GetBoolean(c, &vr, 1, &mut v) };
    (s, v)
}

pub fn set_boolean(c: fmi2Component, vr: u32, value: i32) -> fmi2Status {
    // SAFETY: one vr, one value.
    unsafe { fmi2SetBoolean(c, &vr, 1, &value) }
}

pub fn do_step(c: fmi2Component, t: f64, h: f64) -> fmi2Status {
    // SAFETY: c is a live instance.
    unsafe { fmi2DoStep(c, t, h, fmi2True) }
}

pub fn free(c: fmi2Component) {
    // SAFETY: c is a live instance, not used afterwards.
    unsafe { fmi2FreeInstance(c) }
}
