//! The packed treadmill system: the shipped FMUs ([`crate::shipped`]) with the
//! system of `examples/treadmill` and the paper's eight parameter sets, as one SSP package
//! (what `legsim fmu` writes next to the FMUs and what `legsim demo` runs).
//!
//! It sits here rather than in `legsim-package` because it needs the SSP writer of
//! `legsim_cosim`, which itself writes through the package crate's zip writer.

use std::path::{Path, PathBuf};

use crate::shipped;
use crate::simulate::parameter_set_name;
use anyhow::{Context, Result, bail};
use legsim_cosim::SetFile;
use legsim_package::Build;

/// The committed system description of the paper's treadmill experiment
/// (`SystemStructure.ssd`, `resources/<set>_tuned.ssv`).
pub fn treadmill_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill")
}

/// The system in `system_dir` (e.g. `examples/treadmill`) as the SSP package `ssp`, with the
/// given FMUs and [`treadmill_sets`] as `.ssv` files (they replace same-named files the system
/// ships).
pub fn pack_with_paper_sets(system_dir: &Path, fmus: &[PathBuf], ssp: &Path) -> Result<()> {
    legsim_cosim::pack_with_sets(system_dir, &treadmill_sets()?, fmus, ssp)
        .with_context(|| format!("cannot pack {}", ssp.display()))
}

/// The parameter sets of treadmill.ssp: the paper's eight controller sets (`resources/`), and
/// the neuromuscular subject adapted to each tuned set (`resources/subject/<set>_tuned.ssv`,
/// [`prosthesis_plant::amputee::adapted_subject_values`]), which `--parameter-set <set>_tuned`
/// selects with the controller's. A tuned set's controller walks at its subject's stride
/// ([`prosthesis_plant::amputee::adapted_stride`]), in its own file: libcosim and fmpy.ssp
/// apply a component's binding, not the system's.
pub fn treadmill_sets() -> Result<Vec<SetFile>> {
    let mut sets = Vec::new();
    for s in impedance_controller::paper_sets() {
        let mut values = s.values.clone();
        let tuned = s.name.strip_suffix("_tuned");
        if let Some(stride) = tuned.and_then(prosthesis_plant::amputee::adapted_stride) {
            values.push(("stride_period".to_owned(), stride));
        }
        let params = legsim_cosim::parameters_for::<impedance_controller::Controller>(&values)?;
        sets.push(SetFile::new(s.name.clone(), params));
    }
    for set in ["A", "B", "C", "D"] {
        let values = prosthesis_plant::amputee::adapted_subject_values(set)
            .with_context(|| format!("no adapted subject of set {set}"))?;
        let params = legsim_cosim::parameters_for::<prosthesis_plant::Plant>(&values)?;
        sets.push(SetFile::new(parameter_set_name(set), params).in_folder(SUBJECT_FOLDER));
    }
    Ok(sets)
}

/// The folder of the plant's parameter sets in treadmill.ssp's `resources/`.
pub const SUBJECT_FOLDER: &str = "subject";

/// Packages the FMI 2.0 FMUs (binaries as `build` says) into `fmus_dir` and packs them with
/// the treadmill system in `system_dir` and the paper's parameter sets into `ssp`.
pub fn pack_treadmill(system_dir: &Path, fmus_dir: &Path, build: Build, ssp: &Path) -> Result<()> {
    if !system_dir.join("SystemStructure.ssd").is_file() {
        bail!(
            "no treadmill system at {} (SystemStructure.ssd); pass --system DIR or use \
             --from-csv to analyse existing results",
            system_dir.display()
        );
    }
    let fmus = shipped::package_with(fmus_dir, build).context("packaging the FMUs for the demo")?;
    pack_with_paper_sets(system_dir, &fmus, ssp)
}
