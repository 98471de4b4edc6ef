//! [`Strings`]: String variables of every causality, for the master's String support
//! (issue 17). `message = prefix + label` (direct feedthrough), `length` its length in
//! characters, `banner = "<" + prefix + ">"` (a calculated parameter), `previous` (local) the
//! label of the last step, and a Real feedthrough `y = 2 u` beside them.
//!
//! The texts are `String`s, so unlike the other models FMU state and a longer text allocate;
//! `calculate_values` and `do_step` refill them in place.

use std::sync::LazyLock;

use legsim_model::{Causality, Logger, Model, ModelInfo, Status, Variability, Variable};
use serde::{Deserialize, Serialize};

/// The longest `prefix` the model accepts, in bytes (so a refused set can be tested).
pub const MAX_PREFIX: usize = 64;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Strings {
    prefix: String,
    label: String,
    message: String,
    banner: String,
    previous: String,
    u: f64,
}

fn set_prefix(m: &mut Strings, text: &str) -> Result<(), String> {
    if text.len() > MAX_PREFIX {
        return Err(format!(
            "prefix of {} bytes is longer than {MAX_PREFIX}",
            text.len()
        ));
    }
    m.prefix.clear();
    m.prefix.push_str(text);
    Ok(())
}

static STRINGS: LazyLock<ModelInfo<Strings>> = LazyLock::new(|| {
    use Causality::*;
    use Variability::*;
    crate::info_base(
        "Strings",
        "message = prefix + label; banner = <prefix>; previous = the label of the last step",
        vec![
            Variable::string("prefix", Parameter, Tunable, |m: &Strings| &m.prefix)
                .text_start("id: ")
                .text_setter(set_prefix),
            Variable::string("banner", CalculatedParameter, Fixed, |m: &Strings| {
                &m.banner
            }),
            Variable::string("label", Input, Discrete, |m: &Strings| &m.label)
                .text_start("none")
                .text_setter(|m, text| {
                    m.label.clear();
                    m.label.push_str(text);
                    Ok(())
                }),
            Variable::string("message", Output, Discrete, |m: &Strings| &m.message)
                .depends_on(&["label"]),
            Variable::integer("length", Output, Discrete, |m: &Strings| {
                m.message.chars().count() as f64
            })
            .depends_on(&["label"]),
            Variable::string("previous", Local, Discrete, |m: &Strings| &m.previous),
            Variable::real("u", Input, Continuous, |m: &Strings| m.u)
                .start(0.0)
                .setter(|m, v| {
                    m.u = v;
                    Ok(())
                }),
            Variable::real("y", Output, Continuous, |m: &Strings| 2.0 * m.u).depends_on(&["u"]),
        ],
    )
});

impl Strings {
    fn update(&mut self) {
        self.message.clear();
        self.message.push_str(&self.prefix);
        self.message.push_str(&self.label);
    }
}

impl Model for Strings {
    fn info() -> &'static ModelInfo<Self> {
        &STRINGS
    }

    fn new(_resource_location: Option<&std::path::Path>) -> Self {
        Strings {
            prefix: String::new(),
            label: String::new(),
            message: String::new(),
            banner: String::new(),
            previous: String::new(),
            u: 0.0,
        }
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Logger) -> Status {
        self.banner.clear();
        self.banner.push('<');
        self.banner.push_str(&self.prefix);
        self.banner.push('>');
        self.update();
        Status::Ok
    }

    fn calculate_values(&mut self, _log: &mut dyn Logger) -> Status {
        self.update();
        Status::Ok
    }

    fn do_step(&mut self, _t: f64, _h: f64, _log: &mut dyn Logger) -> Status {
        self.previous.clone_from(&self.label);
        self.update();
        Status::Ok
    }
}
