//! The model core of legsim's FMUs: what a model is, in no FMI version.
//!
//! A model is plain Rust data with a few callbacks ([`Model`]) and one static declaration of
//! its variables ([`ModelInfo`], [`Variable`]). Everything the FMI 2.0 shell (`legsim-fmi2`)
//! and the FMI 3.0 shell (`legsim-fmi3`) need to know about a model comes from here:
//!
//! - [`variable`]: a variable declared once (name, type, causality, variability, unit, bounds,
//!   start value, documentation, getter and setter), and [`Variable::write`], the one checked
//!   way to set a value: the layer checks the declared bounds, so a setter is a field write;
//! - [`mod@parameters`]: a parameter block whose fields each state their default and their
//!   declaration in one entry ([`parameters!`]), for the models' parameter structs;
//! - [`info`]: the model's identity, capabilities and variables;
//! - [`model`]: the trait a model implements; [`logger`] and [`status`]: what it reports;
//! - [`validate`]: the rules a declaration follows (the generators panic on a broken one);
//! - [`interface`]: the GUID, a hash of the interface, and the release data of a package;
//! - [`units`]: the unit table behind the descriptions' `UnitDefinitions`;
//! - [`rules`]: the call rules both shells apply (start values, when a variable may be set,
//!   the step arguments), so that FMI 2.0 and 3.0 runs give identical trajectories.
//!
//! # Example
//! A gain `y = k u` with one tunable parameter and one input:
//! ```
//! use std::sync::LazyLock;
//! use legsim_model::{
//!     Causality, DefaultExperiment, Logger, Model, ModelInfo, Status, Variability, Variable,
//! };
//!
//! #[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
//! struct Gain { k: f64, u: f64, y: f64 }
//!
//! static INFO: LazyLock<ModelInfo<Gain>> = LazyLock::new(|| ModelInfo {
//!     model_identifier: "Gain",
//!     model_name: "Gain",
//!     description: "y = k u",
//!     author: "", version: "0.1.0", copyright: "", license: "MIT",
//!     log_categories: &[],
//!     default_experiment: DefaultExperiment {
//!         start_time: 0.0, stop_time: 1.0, tolerance: None, step_size: 0.01,
//!     },
//!     can_handle_variable_communication_step_size: true,
//!     provides_directional_derivative: false,
//!     documentation_html: "<p>y = k u</p>",
//!     variables: vec![
//!         // Declared once: the bounds are checked by the layer, the setter only stores.
//!         Variable::real("k", Causality::Parameter, Variability::Tunable, |m: &Gain| m.k)
//!             .description("gain").start(1.0).min(0.0).max(10.0)
//!             .setter(|m, x| { m.k = x; Ok(()) }),
//!         Variable::real("u", Causality::Input, Variability::Continuous, |m: &Gain| m.u)
//!             .start(0.0).setter(|m, x| { m.u = x; Ok(()) }),
//!         Variable::real("y", Causality::Output, Variability::Continuous, |m: &Gain| m.y)
//!             .depends_on(&["u"]),
//!     ],
//! });
//!
//! impl Model for Gain {
//!     fn info() -> &'static ModelInfo<Self> { &INFO }
//!     fn new(_resources: Option<&std::path::Path>) -> Self { Gain::default() }
//!     fn exit_initialization_mode(&mut self, log: &mut dyn Logger) -> Status {
//!         self.calculate_values(log)
//!     }
//!     fn calculate_values(&mut self, _: &mut dyn Logger) -> Status {
//!         self.y = self.k * self.u;
//!         Status::Ok
//!     }
//!     fn do_step(&mut self, _t: f64, _h: f64, log: &mut dyn Logger) -> Status {
//!         self.calculate_values(log)
//!     }
//! }
//!
//! legsim_model::validate::validate(Gain::info()).unwrap();
//! let mut gain = legsim_model::rules::model_with_start_values::<Gain>(None).unwrap();
//! let k = &Gain::info().variables[0];
//! assert!(k.write(&mut gain, 20.0).unwrap_err().contains("must be in [0, 10]"));
//! k.write(&mut gain, 2.0).unwrap();
//! assert_eq!(gain.k, 2.0);
//! ```
//!
//! The export shells turn any `M: Model` into an FMU: `legsim_fmi2::export_fmi2!` (FMI 2.0) and
//! `legsim_fmi3::export_fmi3!` (FMI 3.0).

#![warn(missing_docs)]

pub mod field;
pub mod info;
pub mod interface;
pub mod logger;
pub mod model;
pub mod parameters;
pub mod rules;
pub mod status;
pub mod units;
pub mod validate;
pub mod variable;

pub use info::{DefaultExperiment, ModelInfo};
pub use interface::{
    DEFAULT_RELEASE, Release, Released, check_releases, current_version, guid, interface_guid,
};
pub use logger::{Logger, VecLogger};
pub use model::Model;
pub use parameters::{HasParameters, in_value_reference_order, placed_from};
pub use status::Status;
pub use variable::{
    Causality, Getter, Initial, Setter, TextAccess, TextGetter, TextSetter, VarType, Variability,
    Variable,
};
