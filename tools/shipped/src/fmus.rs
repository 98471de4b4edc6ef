//! The FMUs the project ships: the impedance controller and the prosthesis plant, as FMI 2.0
//! (`fmu-controller/fmu`, `fmu-plant/fmu`) or FMI 3.0 (`fmu-controller/fmi3`,
//! `fmu-plant/fmi3`) archives of the same model cores, packed by `legsim-package`. They are
//! specified here, above the packaging crate, so that it (and the master above it) depends on
//! no particular model.

use std::path::{Path, PathBuf};

use anyhow::Result;
use impedance_controller::Controller;
use legsim_fmi2::description::documentation_html_for;
use legsim_model::{Model, Release};
use prosthesis_plant::Plant;

use legsim_package::{Build, FmiVersion, FmuSpec, Platform, package_fmus};

/// The FMI 2.0 FMUs: the cdylibs of `fmu-controller/fmu` and `fmu-plant/fmu`.
pub fn shipped_fmus() -> [FmuSpec; 2] {
    use legsim_fmi2::description::model_description_xml_for;
    [
        FmuSpec {
            model_identifier: "ImpedanceController",
            cargo_package: "impedance-controller-fmu",
            library: "impedance_controller_fmu",
            model_description: model_description_xml_for::<Controller>,
            documentation: documentation_html_for::<Controller>,
        },
        FmuSpec {
            model_identifier: "ProsthesisPlant",
            cargo_package: "prosthesis-plant-fmu",
            library: "prosthesis_plant_fmu",
            model_description: model_description_xml_for::<Plant>,
            documentation: documentation_html_for::<Plant>,
        },
    ]
}

/// The FMI 3.0 variants: the same cores, the cdylibs of `fmu-controller/fmi3` and
/// `fmu-plant/fmi3`, the descriptions of [`legsim_fmi3::description`].
pub fn fmi3_fmus() -> [FmuSpec; 2] {
    use legsim_fmi3::description::model_description_xml_for;
    [
        FmuSpec {
            model_identifier: "ImpedanceController",
            cargo_package: "impedance-controller-fmi3",
            library: "impedance_controller_fmi3",
            model_description: model_description_xml_for::<Controller>,
            documentation: fmi3_documentation_for::<Controller>,
        },
        FmuSpec {
            model_identifier: "ProsthesisPlant",
            cargo_package: "prosthesis-plant-fmi3",
            library: "prosthesis_plant_fmi3",
            model_description: model_description_xml_for::<Plant>,
            documentation: fmi3_documentation_for::<Plant>,
        },
    ]
}

/// The FMI 2.0 documentation of `M` with a note on the FMI 3.0 value references.
fn fmi3_documentation_for<M: Model>(release: &Release<'_>) -> String {
    fmi3_documentation(documentation_html_for::<M>(release))
}

/// `html` with the FMI 3.0 note at the start of its body.
fn fmi3_documentation(html: String) -> String {
    const NOTE: &str = "<p><strong>FMI 3.0 variant.</strong> This is the FMI 3.0 \
        Co-Simulation FMU of the same model. Value references: <code>time</code> is 0 and every \
        variable's is one more than the <em>vr</em> column below (that of the FMI 2.0 variant); \
        <code>Real</code> is <code>Float64</code>, <code>Integer</code> is <code>Int32</code>; \
        statuses are <code>fmi3*</code> instead of <code>fmi2*</code>; no FMU state.</p>";
    match html.find("<body>") {
        Some(i) => {
            let at = i + "<body>".len();
            format!("{}{NOTE}{}", &html[..at], &html[at..])
        }
        None => html,
    }
}

/// Builds (unless `build` is false) and packages every shipped FMI 2.0 FMU into `out`;
/// returns the paths.
pub fn package_all(out: &Path, build: bool) -> Result<Vec<PathBuf>> {
    package_with(out, Build::from_flags(build, false))
}

/// [`package_all`] with the binaries obtained as `build` says, for x86-64 Linux.
pub fn package_with(out: &Path, build: Build) -> Result<Vec<PathBuf>> {
    package_for(out, FmiVersion::Fmi2, build, &[Platform::Linux64])
}

/// Builds (as `build` says) and packages the shipped FMUs of `version` into `out` with binaries
/// for `platforms`; returns the paths.
pub fn package_for(
    out: &Path,
    version: FmiVersion,
    build: Build,
    platforms: &[Platform],
) -> Result<Vec<PathBuf>> {
    let specs = match version {
        FmiVersion::Fmi2 => shipped_fmus(),
        FmiVersion::Fmi3 => fmi3_fmus(),
    };
    package_fmus(&specs, version, build, platforms, out)
}
