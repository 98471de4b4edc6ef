//! Tiny models for tests of the importer and the master:
//! - [`FirstOrder`]: `x' = (u - x) / T`, output `x` (no direct feedthrough), stepped exactly
//!   for an input held constant over the step.
//! - [`Gain`]: `y = g * u + b` (direct feedthrough).
//! - [`Faulty`]: returns `fmi2Error` or `fmi2Discard`, or panics, in the `fmi2DoStep` that
//!   starts at or after `fail_time`, chosen by the Integer parameter `mode`; mode 4 discards
//!   those steps only when longer than `max_step` (for the master's step rejection).
//! - [`Strings`]: String variables of every causality (parameter, calculated parameter,
//!   input, output, local) beside Integer and Real ones.
//! - [`PartnerController`]: our controller law under other names, angles in degrees (the
//!   device's name mapping).
//!
//! [`harness`] builds their cdylibs and packs them as `.fmu` files for tests.
#![forbid(unsafe_code)]

#[cfg(feature = "harness")]
pub mod harness;
#[cfg(feature = "partner")]
mod partner;
mod strings;

#[cfg(feature = "partner")]
pub use partner::PartnerController;
pub use strings::{MAX_PREFIX, Strings};

use std::sync::LazyLock;

use legsim_model::{
    Causality, DefaultExperiment, Logger, Model, ModelInfo, Status, Variability, Variable,
};
use serde::{Deserialize, Serialize};

pub(crate) fn info_base<M>(
    model_identifier: &'static str,
    description: &'static str,
    variables: Vec<Variable<M>>,
) -> ModelInfo<M> {
    ModelInfo {
        model_identifier,
        model_name: model_identifier,
        description,
        author: "legsim contributors",
        version: "0.1.0",
        copyright: "legsim contributors",
        license: "MIT OR Apache-2.0",
        log_categories: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: None,
            step_size: 0.01,
        },
        can_handle_variable_communication_step_size: true,
        provides_directional_derivative: false,
        documentation_html: "<p>A test model of legsim.</p>",
        variables,
    }
}

/// `x' = (u - x) / T`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FirstOrder {
    u: f64,
    x: f64,
    x0: f64,
    time_constant: f64,
}

static FIRST_ORDER: LazyLock<ModelInfo<FirstOrder>> = LazyLock::new(|| {
    use Causality::*;
    use Variability::*;
    info_base(
        "FirstOrder",
        "x' = (u - x) / T",
        vec![
            Variable::real("u", Input, Continuous, |m: &FirstOrder| m.u)
                .start(0.0)
                .setter(|m, v| {
                    m.u = v;
                    Ok(())
                }),
            Variable::real("x", Output, Continuous, |m: &FirstOrder| m.x),
            Variable::real("T", Parameter, Fixed, |m: &FirstOrder| m.time_constant)
                .unit("s")
                .start(1.0)
                .setter(|m, v| {
                    if v > 0.0 {
                        m.time_constant = v;
                        Ok(())
                    } else {
                        Err(format!("T = {v} must be positive"))
                    }
                }),
            Variable::real("x0", Parameter, Fixed, |m: &FirstOrder| m.x0)
                .start(0.0)
                .setter(|m, v| {
                    m.x0 = v;
                    Ok(())
                }),
        ],
    )
});

impl Model for FirstOrder {
    fn info() -> &'static ModelInfo<Self> {
        &FIRST_ORDER
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        FirstOrder {
            u: 0.0,
            x: 0.0,
            x0: 0.0,
            time_constant: 1.0,
        }
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Logger) -> Status {
        self.x = self.x0;
        Status::Ok
    }

    fn calculate_values(&mut self, _log: &mut dyn Logger) -> Status {
        Status::Ok
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &mut dyn Logger) -> Status {
        self.x = self.u + (self.x - self.u) * (-h / self.time_constant).exp();
        Status::Ok
    }
}

/// `y = g * u + b`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Gain {
    u: f64,
    y: f64,
    g: f64,
    b: f64,
}

static GAIN: LazyLock<ModelInfo<Gain>> = LazyLock::new(|| {
    use Causality::*;
    use Variability::*;
    info_base(
        "Gain",
        "y = g * u + b",
        vec![
            Variable::real("u", Input, Continuous, |m: &Gain| m.u)
                .start(0.0)
                .setter(|m, v| {
                    m.u = v;
                    Ok(())
                }),
            Variable::real("y", Output, Continuous, |m: &Gain| m.y).depends_on(&["u"]),
            Variable::real("g", Parameter, Tunable, |m: &Gain| m.g)
                .start(2.0)
                .setter(|m, v| {
                    m.g = v;
                    Ok(())
                }),
            Variable::real("b", Parameter, Tunable, |m: &Gain| m.b)
                .start(0.0)
                .setter(|m, v| {
                    m.b = v;
                    Ok(())
                }),
        ],
    )
});

impl Gain {
    fn update(&mut self) {
        self.y = self.g * self.u + self.b;
    }
}

impl Model for Gain {
    fn info() -> &'static ModelInfo<Self> {
        &GAIN
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        Gain {
            u: 0.0,
            y: 0.0,
            g: 2.0,
            b: 0.0,
        }
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Logger) -> Status {
        self.update();
        Status::Ok
    }

    fn calculate_values(&mut self, _log: &mut dyn Logger) -> Status {
        self.update();
        Status::Ok
    }

    fn do_step(&mut self, _t: f64, _h: f64, _log: &mut dyn Logger) -> Status {
        self.update();
        Status::Ok
    }
}

/// Fails on purpose; output `y` is the model's own time. The faulty model of the importer's
/// and the master's tests (a loaded `.fmu`, the fault chosen by parameters); the export
/// layer's own tests make their in-process `Lag` misbehave instead (`fmi2/tests/slave_support`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Faulty {
    mode: i32,
    fail_time: f64,
    max_step: f64,
    time: f64,
    u: f64,
}

/// Values of [`Faulty`]'s `mode` parameter.
pub mod fault {
    pub const NONE: i32 = 0;
    pub const ERROR: i32 = 1;
    pub const DISCARD: i32 = 2;
    pub const PANIC: i32 = 3;
    /// `fmi2Discard` for a step from `fail_time` on that is longer than `max_step`.
    pub const DISCARD_LONG_STEPS: i32 = 4;
}

static FAULTY: LazyLock<ModelInfo<Faulty>> = LazyLock::new(|| {
    use Causality::*;
    use Variability::*;
    info_base(
        "Faulty",
        "fails in the step starting at fail_time: mode 1 fmi2Error, 2 fmi2Discard, 3 panic; \
         mode 4 discards the steps from fail_time on that are longer than max_step",
        vec![
            Variable::real("u", Input, Continuous, |m: &Faulty| m.u)
                .start(0.0)
                .setter(|m, v| {
                    m.u = v;
                    Ok(())
                }),
            Variable::real("y", Output, Continuous, |m: &Faulty| m.time),
            Variable::integer("mode", Parameter, Fixed, |m: &Faulty| f64::from(m.mode))
                .start(0.0)
                .min(0.0)
                .max(4.0)
                .setter(|m, v| {
                    m.mode = v as i32;
                    Ok(())
                }),
            Variable::real("fail_time", Parameter, Fixed, |m: &Faulty| m.fail_time)
                .unit("s")
                .start(0.5)
                .setter(|m, v| {
                    m.fail_time = v;
                    Ok(())
                }),
            Variable::real("max_step", Parameter, Fixed, |m: &Faulty| m.max_step)
                .unit("s")
                .start(1.0)
                .setter(|m, v| {
                    if v > 0.0 {
                        m.max_step = v;
                        Ok(())
                    } else {
                        Err(format!("max_step = {v} must be positive"))
                    }
                }),
        ],
    )
});

impl Model for Faulty {
    fn info() -> &'static ModelInfo<Self> {
        &FAULTY
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        Faulty {
            mode: 0,
            fail_time: 0.5,
            max_step: 1.0,
            time: 0.0,
            u: 0.0,
        }
    }

    fn setup_experiment(&mut self, start_time: f64, _stop_time: Option<f64>) {
        self.time = start_time;
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Logger) -> Status {
        Status::Ok
    }

    fn calculate_values(&mut self, _log: &mut dyn Logger) -> Status {
        Status::Ok
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Logger) -> Status {
        // A relative margin so that a step of exactly max_step (a power-of-two fraction of the
        // master's step) is never discarded by rounding.
        let failing = t >= self.fail_time - 1e-12;
        if failing && self.mode == fault::DISCARD_LONG_STEPS && h > self.max_step * (1.0 + 1e-12) {
            log.warning(format_args!(
                "discarded the step of {h} s from t = {t}: longer than max_step = {}",
                self.max_step
            ));
            return Status::Discard;
        }
        if failing {
            match self.mode {
                fault::ERROR => {
                    log.error(format_args!("injected error in the step from t = {t}"));
                    return Status::Error;
                }
                fault::DISCARD => {
                    log.warning(format_args!("injected discard of the step from t = {t}"));
                    return Status::Discard;
                }
                fault::PANIC => panic!("injected panic in the step from t = {t}"),
                _ => {}
            }
        }
        self.time = t + h;
        Status::Ok
    }
}
