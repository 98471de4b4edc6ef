//! Packaging FMUs from their specifications: build (or take) the binaries, date the release,
//! write one archive per model.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use legsim_model::Release;

use crate::binaries::{BinaryDirs, Build, build_binaries};
use crate::fmu::{FmiVersion, FmuContents, write_fmu};

/// One FMU to package: its model's generators and the cargo package of its binary.
#[derive(Debug, Clone, Copy)]
pub struct FmuSpec {
    /// The `modelIdentifier`: the archive is `<id>.fmu`, its binary `<id>.so`.
    pub model_identifier: &'static str,
    /// The cargo package of the cdylib.
    pub cargo_package: &'static str,
    /// The cdylib's file name in the target directory (`lib<crate>.so`).
    pub library_file: &'static str,
    /// The generator of `modelDescription.xml`.
    pub model_description: fn(&Release<'_>) -> String,
    /// The generator of `documentation/index.html`.
    pub documentation: fn(&Release<'_>) -> String,
}

impl FmuSpec {
    /// The archive's contents with the binary read from `lib_dir`.
    fn contents(
        &self,
        version: FmiVersion,
        release: &Release<'_>,
        lib_dir: &Path,
    ) -> Result<FmuContents<'static>> {
        let so = lib_dir.join(self.library_file);
        let binary = fs::read(&so).with_context(|| {
            format!(
                "cannot read the {} binary {} (build it, or drop --no-build)",
                self.model_identifier,
                so.display()
            )
        })?;
        Ok(FmuContents {
            model_identifier: self.model_identifier,
            version,
            model_description: (self.model_description)(release),
            binary,
            documentation: Some((self.documentation)(release)),
        })
    }
}

/// Builds (as `build` says) and packages the FMUs of `specs` as FMI `version` archives
/// `out/<id>.fmu`; returns their paths in the order of `specs`. The FMI 3.0 cdylibs are built
/// with their cargo feature `export` (rust-fmi's fmi-export, which needs libclang).
pub fn package_fmus(
    specs: &[FmuSpec],
    version: FmiVersion,
    build: Build,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let dirs = BinaryDirs::of(build)?;
    let packages: Vec<&str> = specs.iter().map(|s| s.cargo_package).collect();
    let features = cargo_features(specs, version);
    build_binaries(build, &packages, &dirs.target_dir, &features)?;
    let date = generation_date()?;
    let release = Release {
        date_and_time: &date,
        platforms: platforms(version, build),
    };
    fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    specs
        .iter()
        .map(|spec| {
            let fmu = out.join(format!("{}.fmu", spec.model_identifier));
            let written = spec
                .contents(version, &release, &dirs.lib_dir)
                .and_then(|contents| write_fmu(contents, &fmu));
            with_build_hint(written, &features)?;
            Ok(fmu)
        })
        .collect()
}

/// The cargo features the binaries of `version` need: `<package>/export` for FMI 3.0.
fn cargo_features(specs: &[FmuSpec], version: FmiVersion) -> Vec<String> {
    match version {
        FmiVersion::Fmi2 => Vec::new(),
        FmiVersion::Fmi3 => specs
            .iter()
            .map(|s| format!("{}/export", s.cargo_package))
            .collect(),
    }
}

/// A failure to find or pack binaries built with cargo `features`, with how they are built
/// (the FMI 3.0 ones need their `export` feature and libclang).
fn with_build_hint(result: Result<()>, features: &[String]) -> Result<()> {
    if features.is_empty() {
        return result;
    }
    result.with_context(|| {
        format!(
            "the FMI 3.0 binaries are built with `--features {}` (needs libclang)",
            features.join(",")
        )
    })
}

/// The documentation's words on the `binaries/` platforms of the archives.
fn platforms(version: FmiVersion, build: Build) -> &'static str {
    match (version, build.portable()) {
        (FmiVersion::Fmi3, _) => {
            "x86_64-linux (FMI 3.0 platform tuple; x86-64 Linux); no Windows or macOS binaries"
        }
        (FmiVersion::Fmi2, true) => {
            "linux64 (x86-64 Linux with glibc 2.17 or newer, manylinux2014); no Windows or \
             macOS binaries"
        }
        (FmiVersion::Fmi2, false) => {
            "linux64 (x86-64 Linux, built for the glibc of the build machine); no Windows or \
             macOS binaries"
        }
    }
}

/// `generationDateAndTime`: the date of `SOURCE_DATE_EPOCH` if set (reproducible builds),
/// else [`legsim_model::interface::RELEASE_DATE_AND_TIME`].
pub fn generation_date() -> Result<String> {
    match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(text) => text
            .trim()
            .parse::<i64>()
            .ok()
            .and_then(legsim_model::interface::date_and_time_from_unix)
            .with_context(|| {
                format!("SOURCE_DATE_EPOCH={text:?} is not a Unix time in seconds (1970..9999)")
            }),
        Err(_) => Ok(legsim_model::interface::RELEASE_DATE_AND_TIME.to_string()),
    }
}
