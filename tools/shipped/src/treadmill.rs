//! The packed treadmill system: the shipped FMUs ([`crate::fmus`]) with the system of
//! `examples/treadmill` (embedded at build time: [`SYSTEM`]) and the paper's parameter sets, as
//! one SSP package (what `legsim fmu` writes next to the FMUs and what `legsim demo` runs).
//!
//! It sits above `legsim-package` because it needs the SSP writer of `legsim_cosim`, which
//! itself writes through the package crate's zip writer.

use std::path::{Path, PathBuf};

use crate::fmus;
use anyhow::{Context, Result, bail};
use legsim_cosim::SetFile;
use legsim_package::Build;

/// The committed system description of the paper's treadmill experiment, `examples/treadmill`
/// of the source tree, as (path in the system directory, contents): compiled in, so that
/// packing needs no source tree (a test keeps the list equal to the directory).
pub const SYSTEM: [(&str, &str); 3] = [
    (
        "SystemStructure.ssd",
        include_str!("../../../examples/treadmill/SystemStructure.ssd"),
    ),
    (
        "resources/gait.ssv",
        include_str!("../../../examples/treadmill/resources/gait.ssv"),
    ),
    (
        "resources/gait.ssm",
        include_str!("../../../examples/treadmill/resources/gait.ssm"),
    ),
];

/// Writes the embedded treadmill system ([`SYSTEM`]) into `dir` (created): the directory
/// `legsim demo --system` and [`pack_with_paper_sets`] take.
pub fn write_system(dir: &Path) -> Result<()> {
    for (name, text) in SYSTEM {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The `.ssv` parameter set of a tuned set in the treadmill system (`B` -> `B_tuned`).
pub fn parameter_set_name(set: &str) -> String {
    format!("{set}_tuned")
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

/// The embedded treadmill system ([`SYSTEM`]) packed with `fmus` and the paper's parameter sets
/// into `ssp`.
pub fn pack_embedded(fmus: &[PathBuf], ssp: &Path) -> Result<()> {
    let staging = tempfile::tempdir().context("cannot stage the treadmill system")?;
    write_system(staging.path())?;
    pack_with_paper_sets(staging.path(), fmus, ssp)
}

/// Packages the FMI 2.0 FMUs (binaries as `build` says) into `fmus_dir` and packs them with
/// the treadmill system in `system_dir` (`None`: the embedded one, [`SYSTEM`]) and the paper's
/// parameter sets into `ssp`.
pub fn pack_treadmill(
    system_dir: Option<&Path>,
    fmus_dir: &Path,
    build: Build,
    ssp: &Path,
) -> Result<()> {
    if let Some(dir) = system_dir
        && !dir.join("SystemStructure.ssd").is_file()
    {
        bail!(
            "no treadmill system at {} (SystemStructure.ssd); pass --system DIR or use \
             --from-csv to analyse existing results",
            dir.display()
        );
    }
    let fmus = fmus::package_with(fmus_dir, build).context("packaging the FMUs for the demo")?;
    match system_dir {
        Some(dir) => pack_with_paper_sets(dir, &fmus, ssp),
        None => pack_embedded(&fmus, ssp),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every file of examples/treadmill, relative, `/`-separated.
    fn files_of(dir: &Path, prefix: &str, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let entry = entry.unwrap();
            let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
            if entry.path().is_dir() {
                files_of(&entry.path(), &format!("{name}/"), out);
            } else {
                out.push(name);
            }
        }
    }

    #[test]
    fn the_embedded_system_is_examples_treadmill() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill");
        let mut files = Vec::new();
        files_of(&dir, "", &mut files);
        files.sort();
        let mut embedded: Vec<String> = SYSTEM.iter().map(|(n, _)| n.to_string()).collect();
        embedded.sort();
        assert_eq!(
            files, embedded,
            "add the new file of examples/treadmill to SYSTEM"
        );
        for (name, text) in SYSTEM {
            assert_eq!(
                std::fs::read_to_string(dir.join(name)).unwrap(),
                text,
                "{name}"
            );
        }
        let staged = tempfile::tempdir().unwrap();
        write_system(staged.path()).unwrap();
        for (name, text) in SYSTEM {
            assert_eq!(
                std::fs::read_to_string(staged.path().join(name)).unwrap(),
                text
            );
        }
    }

    #[test]
    fn a_system_directory_without_its_ssd_is_refused_by_name() {
        let empty = tempfile::tempdir().unwrap();
        let e = pack_treadmill(
            Some(empty.path()),
            empty.path(),
            Build::HostPrebuilt,
            &empty.path().join("t.ssp"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("SystemStructure.ssd"), "{e}");
    }
}
