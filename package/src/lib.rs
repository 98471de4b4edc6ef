//! `legsim-package`: FMU packaging, next to the description generators it packs.
//!
//! An FMU is a zip archive ([`fmu::write_fmu`]): `modelDescription.xml` at its root, generated
//! from the model's variable declarations by `fmi2::description` (FMI 2.0) or
//! `legsim_fmi3::description` (FMI 3.0), the model's shared library as
//! `binaries/<platform>/<modelIdentifier>.so` (`linux64` for FMI 2.0, `x86_64-linux` for FMI
//! 3.0, see [`fmu::FmiVersion`]) and its `documentation/index.html`. [`spec::package_fmus`]
//! builds the cdylibs with cargo ([`binaries::Build`]), dates the release
//! ([`spec::generation_date`], `SOURCE_DATE_EPOCH` for reproducible builds) and writes one
//! archive per [`spec::FmuSpec`]. The project's own two FMUs are specified in
//! `legsim_demo::shipped`; this crate knows no particular model.
//!
//! Below them are the zip writer ([`archive::write_zip`], also the SSP writer's in
//! `legsim_cosim`) and the result file written through a temporary file and a rename
//! ([`output::AtomicOutput`]), which `legsim_cosim` re-exports at its old paths.
//!
//! ```no_run
//! use legsim_package::{Build, FmiVersion, FmuSpec, package_fmus};
//!
//! # fn xml(_: &legsim_model::Release<'_>) -> String { String::new() }
//! # fn html(_: &legsim_model::Release<'_>) -> String { String::new() }
//! // One model's FMI 2.0 FMU from its prebuilt cdylib (`cargo build --release -p my-model-fmu`).
//! let spec = FmuSpec {
//!     model_identifier: "MyModel",
//!     cargo_package: "my-model-fmu",
//!     library_file: "libmy_model_fmu.so",
//!     model_description: xml, // e.g. fmi2::description::model_description_xml_for::<MyModel>
//!     documentation: html,    // e.g. fmi2::description::documentation_html_for::<MyModel>
//! };
//! let fmus = package_fmus(&[spec], FmiVersion::Fmi2, Build::HostPrebuilt, "out".as_ref())?;
//! # anyhow::Ok(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod archive;
pub mod binaries;
pub mod fmu;
pub mod output;
pub mod spec;

pub use binaries::{Build, PORTABLE_TARGET};
pub use fmu::{FmiVersion, FmuContents, write_fmu};
pub use spec::{FmuSpec, generation_date, package_fmus};
