//! The packed treadmill system: the shipped FMUs ([`crate::shipped`]) with the
//! system of `examples/treadmill` and the paper's eight parameter sets, as one SSP package
//! (what `legsim fmu` writes next to the FMUs and what `legsim demo` runs).
//!
//! It sits here rather than in `legsim-package` because it needs the SSP writer of
//! `legsim_cosim`, which itself writes through the package crate's zip writer.

use std::path::{Path, PathBuf};

use crate::shipped;
use anyhow::{Context, Result, bail};
use legsim_package::Build;

/// The committed system description of the paper's treadmill experiment
/// (`SystemStructure.ssd`, `resources/<set>_tuned.ssv`).
pub fn treadmill_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill")
}

/// The system in `system_dir` (e.g. `examples/treadmill`) as the SSP package `ssp`, with the
/// given FMUs and the paper's eight parameter sets as `.ssv` files (they replace same-named
/// files the system ships).
pub fn pack_with_paper_sets(system_dir: &Path, fmus: &[PathBuf], ssp: &Path) -> Result<()> {
    let sets = impedance_controller::paper_sets()
        .iter()
        .map(|s| {
            let params =
                legsim_cosim::parameters_for::<impedance_controller::Controller>(&s.values)?;
            Ok((s.name.clone(), params))
        })
        .collect::<Result<Vec<_>>>()?;
    legsim_cosim::pack_with_sets(system_dir, &sets, fmus, ssp)
        .with_context(|| format!("cannot pack {}", ssp.display()))
}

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
