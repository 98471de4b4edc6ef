//! `legsim-shipped`: what the project ships, and nothing that analyses it. The two FMUs (the
//! impedance controller and the prosthesis plant, FMI 2.0 or 3.0 archives of the model cores:
//! [`fmus`]), the paper's treadmill system packed with them and the parameter sets as
//! `treadmill.ssp` ([`treadmill`]; the system of `examples/treadmill` is embedded at build
//! time, so no source path is needed at run time), and a `legsim` executable with that package
//! inside it ([`bundle`]), which `legsim demo` runs by default.
//!
//! `legsim fmu` and `legsim demo` pack through this crate; the demo's analysis, figures and
//! OpenSim export sit in `legsim-demo`, which `legsim fmu` does not need.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bundle;
pub mod fmus;
pub mod treadmill;
