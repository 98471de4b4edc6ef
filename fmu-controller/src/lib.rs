//! The ankle impedance controller of Anil Kumar, Hong and Hur as a plain-Rust FMI model.
//!
//! - [`law`]: `tau = K(s) (theta - theta_eq(s)) + D(s) theta_dot`, tuned, clamped, saturated.
//! - [`phase`]: the time-based phase and heel-strike detection.
//! - [`state_phase`]: the state-based phase from the thigh angle's phase portrait (option).
//! - [`Controller`]: the controller's state and evaluation; [`model`]: its
//!   [`legsim_model::Model`] callbacks, [`variables`]: its declaration ([`variables::INFO`]).
//! - [`paper`]: the paper's eight parameter sets keyed by FMU variable names.
//!
//! See the crate README for the equations, the phase rules and the parameter table.
#![forbid(unsafe_code)]

pub mod controller;
pub mod doc;
pub mod law;
pub mod model;
pub mod paper;
pub mod phase;
pub mod releases;
pub mod state_phase;
pub mod variables;

pub use controller::{Controller, Inputs, LOG_CONDITIONS, Outputs, PhaseMode};
pub use law::LawParameters;
pub use paper::{ParameterSet, paper_set, paper_sets};
pub use phase::PhaseParameters;
pub use releases::RELEASES;
pub use variables::{INFO, vr};
