//! `legsim-package`: FMU packaging, next to the description generators it packs.
//!
//! An FMU is a zip archive ([`fmu::write_fmu`]): `modelDescription.xml` at its root, generated
//! from the model's variable declarations by `legsim_fmi2::description` (FMI 2.0) or
//! `legsim_fmi3::description` (FMI 3.0), the model's shared library for each platform as
//! `binaries/<platform>/<modelIdentifier>.<so|dll|dylib>` (`linux64`, `win64`, `darwin64` for
//! FMI 2.0, the platform tuples for FMI 3.0: [`platform::Platform`]) and its
//! `documentation/index.html`. [`spec::package_fmus`] builds the cdylibs with cargo
//! ([`binaries::Build`] for x86-64 Linux, [`cross::CrossToolchain`] for Windows, macOS and ARM
//! Linux), dates the release ([`spec::generation_date`], `SOURCE_DATE_EPOCH` for reproducible
//! builds), records the compilers in `generationTool` and writes one archive per
//! [`spec::FmuSpec`]. The project's own two FMUs are specified in
//! `legsim_shipped::fmus`; this crate knows no particular model.
//!
//! Below them are the zip writer ([`archive::write_zip`], also the SSP writer's in
//! `legsim_cosim`) and the result file written through a temporary file and a rename
//! ([`output::AtomicOutput`]), which `legsim_cosim` re-exports at its old paths.
//!
//! ```no_run
//! use legsim_package::{Build, FmiVersion, FmuSpec, Platform, package_fmus};
//!
//! # fn xml(_: &legsim_model::Release<'_>) -> String { String::new() }
//! # fn html(_: &legsim_model::Release<'_>) -> String { String::new() }
//! // One model's FMI 2.0 FMU from its prebuilt cdylib (`cargo build --release -p my-model-fmu`).
//! let spec = FmuSpec {
//!     model_identifier: "MyModel",
//!     cargo_package: "my-model-fmu",
//!     library: "my_model_fmu",
//!     model_description: xml, // e.g. legsim_fmi2::description::model_description_xml_for::<MyModel>
//!     documentation: html,    // e.g. legsim_fmi2::description::documentation_html_for::<MyModel>
//! };
//! let platforms = [Platform::Linux64];
//! let fmus = package_fmus(&[spec], FmiVersion::Fmi2, Build::HostPrebuilt, &platforms, "out".as_ref())?;
//! # anyhow::Ok(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod archive;
pub mod binaries;
pub mod cross;
pub mod fmu;
pub mod output;
pub mod platform;
pub mod spec;

pub use binaries::{Build, PORTABLE_TARGET};
pub use cross::{CargoCommand, CrossToolchain};
pub use fmu::{Binary, FmiVersion, FmuContents, write_fmu};
pub use platform::{Platform, Target};
pub use spec::{FmuSpec, generation_date, package_fmus};
