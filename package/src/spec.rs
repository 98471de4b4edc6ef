//! Packaging FMUs from their specifications: build (or take) the binaries, date the release,
//! write one archive per model.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_model::Release;

use crate::binaries::{BinaryDirs, Build, build_binaries};
use crate::cross::{CrossToolchain, compiler_version, cross_target_dir, release_dir};
use crate::fmu::{Binary, FmiVersion, FmuContents, write_fmu};
use crate::platform::{Platform, Slot, Target, cross_targets};

/// One FMU to package: its model's generators and the cargo package of its binary.
#[derive(Debug, Clone, Copy)]
pub struct FmuSpec {
    /// The `modelIdentifier`: the archive is `<id>.fmu`, its binaries `<id>.so` (`.dll`,
    /// `.dylib`).
    pub model_identifier: &'static str,
    /// The cargo package of the cdylib.
    pub cargo_package: &'static str,
    /// The cdylib's library name (`impedance_controller_fmu`: cargo writes
    /// `libimpedance_controller_fmu.so`, `impedance_controller_fmu.dll`, ...).
    pub library: &'static str,
    /// The generator of `modelDescription.xml`.
    pub model_description: fn(&Release<'_>) -> String,
    /// The generator of `documentation/index.html`.
    pub documentation: fn(&Release<'_>) -> String,
}

/// Where the binaries of one packaging are: the host's and the cross builds' directories.
struct Libraries {
    /// The x86-64 Linux cdylibs (the workspace's toolchain).
    host: PathBuf,
    /// The cross builds' target directory (`<target>/cross`).
    cross: PathBuf,
    cross_tools: CrossToolchain,
}

impl Libraries {
    /// The bytes of `spec`'s binary in `slot`: a target's library, or the two macOS libraries
    /// joined into one universal binary.
    fn binary(&self, spec: &FmuSpec, slot: &Slot) -> Result<Vec<u8>> {
        let paths: Vec<PathBuf> = slot
            .targets
            .iter()
            .map(|&t| self.library(spec, t))
            .collect();
        for path in &paths {
            if !path.is_file() {
                bail!(
                    "cannot read the {} binary {} (build it, or drop --no-build)",
                    spec.model_identifier,
                    path.display()
                );
            }
        }
        let path = match paths.as_slice() {
            [one] => one.clone(),
            slices => {
                let dir = self.cross.join(slot.folder);
                fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                let universal = dir.join(slot.targets[0].library_file(spec.library));
                self.cross_tools.lipo(slices, &universal)?;
                universal
            }
        };
        fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
    }

    fn library(&self, spec: &FmuSpec, target: Target) -> PathBuf {
        let dir = match target {
            Target::X86_64Linux => self.host.clone(),
            _ => release_dir(&self.cross, target),
        };
        dir.join(target.library_file(spec.library))
    }
}

impl FmuSpec {
    /// The archive's contents with a binary for each of `platforms`.
    fn contents(
        &self,
        version: FmiVersion,
        release: &Release<'_>,
        platforms: &[Platform],
        libraries: &Libraries,
    ) -> Result<FmuContents<'static>> {
        let mut binaries = Vec::new();
        for platform in platforms {
            for slot in platform.slots(version) {
                binaries.push(Binary {
                    folder: slot.folder,
                    extension: slot.targets[0].extension(),
                    bytes: libraries.binary(self, slot)?,
                });
            }
        }
        Ok(FmuContents {
            model_identifier: self.model_identifier,
            model_description: (self.model_description)(release),
            binaries,
            documentation: Some((self.documentation)(release)),
        })
    }
}

/// Builds (as `build` says) and packages the FMUs of `specs` as FMI `version` archives
/// `out/<id>.fmu` with a binary for each of `platforms`; returns their paths in the order of
/// `specs`. The x86-64 Linux binaries come from the workspace's toolchain as `build` says, the
/// others from the cross builds ([`crate::cross`]), which run unless `build` is a prebuilt
/// variant. The FMI 3.0 cdylibs are built with their cargo feature `export` (rust-fmi's
/// fmi-export, which needs libclang).
pub fn package_fmus(
    specs: &[FmuSpec],
    version: FmiVersion,
    build: Build,
    platforms: &[Platform],
    out: &Path,
) -> Result<Vec<PathBuf>> {
    if platforms.is_empty() {
        bail!("no platform to package binaries for");
    }
    if let Some(why) = platforms.iter().find_map(|p| p.unbuildable(version)) {
        bail!("{why}");
    }
    let dirs = BinaryDirs::of(build)?;
    let packages: Vec<&str> = specs.iter().map(|s| s.cargo_package).collect();
    let features = cargo_features(specs, version);
    let cross_targets = cross_targets(platforms, version);
    let libraries = Libraries {
        host: dirs.lib_dir.clone(),
        cross: cross_target_dir(&dirs.target_dir),
        cross_tools: CrossToolchain::from_env(),
    };
    if platforms.contains(&Platform::Linux64) {
        build_binaries(build, &packages, &dirs.target_dir, &features)?;
    }
    if build.builds() {
        for &target in &cross_targets {
            let built = libraries
                .cross_tools
                .build(target, &packages, &libraries.cross, &features);
            with_build_hint(built, &features)?;
        }
    }
    let date = generation_date()?;
    let compilers = compilers(platforms, build, &cross_targets, &libraries.cross_tools)?;
    let words = platform_words(version, build, platforms);
    let release = Release {
        date_and_time: &date,
        platforms: &words,
        compilers: &compilers,
    };
    fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // Each archive on its own thread: compressing the binaries is most of a packaging that
    // builds nothing (the demo's, before its runs start).
    std::thread::scope(|scope| {
        let written: Vec<_> = specs
            .iter()
            .map(|spec| {
                let fmu = out.join(format!("{}.fmu", spec.model_identifier));
                let (release, libraries) = (&release, &libraries);
                let target = fmu.clone();
                let handle = scope.spawn(move || {
                    spec.contents(version, release, platforms, libraries)
                        .and_then(|contents| write_fmu(contents, &target))
                });
                (handle, fmu)
            })
            .collect();
        written
            .into_iter()
            .map(|(handle, fmu)| {
                let result = handle
                    .join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("packing {} panicked", fmu.display())));
                with_build_hint(result, &features)?;
                Ok(fmu)
            })
            .collect()
    })
}

/// The compilers of the binaries for `generationTool`: the workspace's rustc for linux64, the
/// cross rustc for the others (`rustc 1.95.0: linux64; rustc 1.96.0: win64, darwin64`).
fn compilers(
    platforms: &[Platform],
    build: Build,
    cross_targets: &BTreeSet<Target>,
    cross: &CrossToolchain,
) -> Result<String> {
    let mut parts = Vec::new();
    if platforms.contains(&Platform::Linux64) {
        parts.push(format!("{}: linux64", host_compiler(build)));
    }
    if !cross_targets.is_empty() {
        let names: Vec<&str> = platforms
            .iter()
            .filter(|&&p| p != Platform::Linux64)
            .map(|p| p.name())
            .collect();
        parts.push(format!(
            "{}: {}",
            cross.compiler_version()?,
            names.join(", ")
        ));
    }
    Ok(parts.join("; "))
}

/// The rustc of the x86-64 Linux binaries: the one cargo builds with when it builds them (RUSTC,
/// else `rustc` in the workspace), else the one this executable was built with (prebuilt
/// binaries sit next to it, built by the same `cargo build`; also when no rustc answers: the
/// packaging does not fail for a word of its description).
fn host_compiler(build: Build) -> String {
    let built_with = || env!("LEGSIM_PACKAGE_RUSTC").to_owned();
    if !build.builds() {
        return built_with();
    }
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    compiler_version(Path::new(&rustc)).unwrap_or_else(|_| built_with())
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
fn platform_words(version: FmiVersion, build: Build, platforms: &[Platform]) -> String {
    let mut words: Vec<String> = Vec::new();
    for &platform in platforms {
        let folders: Vec<&str> = platform.slots(version).iter().map(|s| s.folder).collect();
        let describe = match (platform, version, build.portable()) {
            (Platform::Linux64, _, true) => "x86-64 Linux with glibc 2.17 or newer, manylinux2014",
            (Platform::Linux64, _, false) => {
                "x86-64 Linux, built for the glibc of the build machine"
            }
            _ => platform.describe(version),
        };
        words.push(format!("{} ({describe})", folders.join(", ")));
    }
    let missing: Vec<&str> = Platform::ALL
        .iter()
        .filter(|p| !platforms.contains(p))
        .map(|p| p.name())
        .collect();
    let mut text = words.join("; ");
    if !missing.is_empty() {
        text.push_str(&format!("; no binaries for {}", missing.join(", ")));
    }
    text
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
