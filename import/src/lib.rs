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
//! The calls themselves go through the backends, where all `unsafe` of the import side lives:
//! FMI 2.0 through `fmi2::import`, FMI 3.0 through `legsim_fmi3::import` (which reads an FMI 3.0
//! description into the same [`ModelDescription`]). Their types are re-exported here, so a
//! tool names one crate:
//!
//! ```no_run
//! use legsim_import::{Fmu, InstanceOptions};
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
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod archive;
pub mod component;
pub mod fmu;

pub use component::{Fmu, Instance};
pub use fmi2::import::{
    CallError, ImportError, InstanceOptions, LogLine, ModelDescription, ModelVariable, ScalarType,
};
