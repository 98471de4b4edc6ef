//! FMI 3.0 Co-Simulation variants of the legsim model cores.
//!
//! - [`description`]: the FMI 3.0 `modelDescription.xml` from a core's declaration (always
//!   built; `legsim fmu --fmi3` uses it).
//! - `export` (feature `export`): the adapter onto rust-fmi's `fmi-export` and
//!   `export_fmi3!`, used by the cdylibs in `fmu-controller/fmi3` and `fmu-plant/fmi3`. It
//!   needs libclang at build time (fmi-sys runs bindgen), so it is off by default.
//!
//! Importing FMI 3.0 FMUs is `legsim-import`'s (its `fmi3` backend).

pub mod description;
#[cfg(feature = "export")]
pub mod export;

/// The model core, for the expansion of `export_fmi3!` in the cdylib crates.
#[doc(hidden)]
pub use legsim_model as model;
