//! FMI 2.0 Co-Simulation for Rust models, without libclang.
//!
//! - [`types`]: the C types of the standard, written by hand (`legsim-fmi2-types`, which the
//!   importer uses too), re-exported.
//! - [`model`]: the model core (`legsim-model`), re-exported: what a model author implements
//!   ([`Model`]) and declares ([`ModelInfo`]), in no FMI version.
//! - [`slave`]: the generic layer behind the 34 exported `fmi2*` functions (state machine,
//!   logging, FMU state); [`export_fmi2!`] emits the exports for one model type.
//! - [`description`]: `modelDescription.xml` and `documentation/index.html` from the declaration.
//! - [`testing`]: a counting allocator for the zero-allocation tests of every crate and a
//!   recording logger for tests that drive an FMU through the C ABI.
//!
//! All `unsafe` of the export side lives in this crate and in `legsim-fmi3` (FMI 3.0); the
//! import side's is in `legsim-import`, which reads FMUs of both versions.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub mod description;
pub mod slave;
pub mod testing;
/// The C types of the standard (`legsim-fmi2-types`), re-exported: the shell's and the
/// importer's one declaration.
pub use legsim_fmi2_types as types;

/// The model core, re-exported for the models and tools that name it through this crate.
pub use legsim_model as model;
pub use legsim_model::{
    Causality, DefaultExperiment, Initial, Logger, Model, ModelInfo, Status, VarType, Variability,
    Variable, VecLogger,
};
