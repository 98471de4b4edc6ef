//! `legsim-import`: the one place legsim's tools open an FMU. The master (`legsim-cosim`), the
//! device runtime (`legsim-device`), the sweeps and the tests all go through it.
//!
//! - [`archive`]: the archive opener: `.fmu` and `.ssp` archives unpacked safely into private
//!   temporary directories (bounded, no path escapes, removed on drop);
//! - [`component`]: an FMU of either FMI version, chosen by the `fmiVersion` of its
//!   modelDescription.xml, behind one API ([`Fmu`], [`Instance`]): the master does not care
//!   which version a component is;
//! - [`fmu`]: an FMI 2.0 FMU unpacked, its description read and its binary loaded and checked
//!   against it (the FMI 2.0 path of [`component`], and the device runtime's FMU).
//!
//! - [`description`]: the one [`ModelDescription`] of both versions (it carries
//!   `fmiVersion`), read from FMI 2.0 or FMI 3.0 text;
//! - [`Component`] ([`calls`]): the calls a master makes on an instance, one trait with two
//!   backends, [`fmi2`] and [`fmi3`], where all `unsafe` of the import side lives; their
//!   failures are one [`CallError`] (instance, function, time, status in the function's
//!   version, recent log) and their FMUs' messages go to one log sink per instance ([`log`]);
//! - everything else that can fail (opening, unpacking and reading an FMU or its description,
//!   loading its binary, instantiating) returns the one [`ImportError`].
//!
//! ```no_run
//! use legsim_import::{Component, Fmu, InstanceOptions};
//!
//! # fn main() -> anyhow::Result<()> {
//! let fmu = Fmu::open(std::path::Path::new("target/fmus/ImpedanceController.fmu"))?;
//! println!("{} {}", fmu.description.model_name, fmu.description.fmi_version);
//! let mut controller = fmu.instantiate("controller", &InstanceOptions::default())?;
//! controller.setup_experiment(0.0, None)?;
//! controller.enter_initialization_mode()?;
//! controller.exit_initialization_mode()?;
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

pub mod archive;
pub mod calls;
pub mod component;
pub mod description;
mod elf;
pub mod error;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
mod loading;
pub mod log;
pub mod values;

pub use calls::{Component, InstanceOptions};
pub use component::{Fmu, Instance};
pub use description::{
    BaseUnit, CoSimulationCapabilities, Declared, DefaultExperimentInfo, DependencyKind, Dimension,
    ModelDescription, ModelVariable, OutputDependencies, ScalarType, UnitDefinition,
};
pub use error::{CallError, ImportError};
pub use fmi2::SavedState;
pub use log::{LOG_CAPACITY, LogLine};
pub use values::{Value, Values, from_hex, to_hex};
