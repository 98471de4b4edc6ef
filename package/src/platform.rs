//! The platforms an FMU carries binaries for, and where each one's binary goes in the archive.
//!
//! | platform | FMI 2.0 folder | FMI 3.0 folders | Rust targets | file |
//! |---|---|---|---|---|
//! | `linux64` | `linux64` | `x86_64-linux` | x86_64-unknown-linux-gnu | `<id>.so` |
//! | `win64` | `win64` | `x86_64-windows` | x86_64-pc-windows-gnu | `<id>.dll` |
//! | `darwin64` | `darwin64` (one universal binary) | `x86_64-darwin`, `aarch64-darwin` | x86_64- and aarch64-apple-darwin | `<id>.dylib` |
//! | `aarch64-linux` | `aarch64-linux` (FMI 3.0's name) | `aarch64-linux` | aarch64-unknown-linux-gnu | `<id>.so` |
//!
//! The folder names are those of the FMI 2.0 standard (section 2.3: `win64`, `linux64`,
//! `darwin64`) and the FMI 3.0 platform tuples (section 2.5.1.1: `<arch>-<sys>`). FMI 2.0 names
//! no ARM platform; its ARM64 Linux binary goes where an FMI 3.0 importer looks for it,
//! `aarch64-linux` (fmpy 0.3 on ARM looks for an FMI 2.0 binary in `linux64`, the x86-64
//! folder, which cannot hold both: there use the FMI 3.0 FMU, or fmpy's `libraryPath`).

use std::collections::BTreeSet;
use std::fmt;

use anyhow::{Result, bail};

use crate::fmu::FmiVersion;

/// One platform of [`Platform::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Platform {
    /// x86-64 Linux.
    Linux64,
    /// x86-64 Windows.
    Win64,
    /// macOS on Intel (x86-64) and Apple silicon (arm64).
    Darwin64,
    /// ARM64 Linux (the Open-Source Leg's computer is an ARM board).
    Aarch64Linux,
}

/// One binary of a platform: the archive folder it goes in and the Rust targets it is made of
/// (two for FMI 2.0's universal `darwin64` binary, joined with lipo).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// The folder below `binaries/`.
    pub folder: &'static str,
    /// The Rust targets whose libraries make the binary.
    pub targets: &'static [Target],
}

/// A Rust target a binary is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Target {
    /// x86_64-unknown-linux-gnu, with the workspace's own toolchain.
    X86_64Linux,
    /// x86_64-pc-windows-gnu (MinGW-w64).
    X86_64Windows,
    /// x86_64-apple-darwin.
    X86_64Darwin,
    /// aarch64-apple-darwin.
    Aarch64Darwin,
    /// aarch64-unknown-linux-gnu.
    Aarch64Linux,
}

impl Target {
    /// The Rust target triple: cargo's folder below the target directory.
    pub fn triple(self) -> &'static str {
        match self {
            Target::X86_64Linux => "x86_64-unknown-linux-gnu",
            Target::X86_64Windows => "x86_64-pc-windows-gnu",
            Target::X86_64Darwin => "x86_64-apple-darwin",
            Target::Aarch64Darwin => "aarch64-apple-darwin",
            Target::Aarch64Linux => "aarch64-unknown-linux-gnu",
        }
    }

    /// The file cargo writes for the cdylib of library crate `name` (`impedance_controller_fmu`).
    pub fn library_file(self, name: &str) -> String {
        match self {
            Target::X86_64Linux | Target::Aarch64Linux => format!("lib{name}.so"),
            Target::X86_64Windows => format!("{name}.dll"),
            Target::X86_64Darwin | Target::Aarch64Darwin => format!("lib{name}.dylib"),
        }
    }

    /// The binary's extension in the archive (`<modelIdentifier>.<ext>`, FMI 2.0 section 2.3).
    pub fn extension(self) -> &'static str {
        match self {
            Target::X86_64Linux | Target::Aarch64Linux => "so",
            Target::X86_64Windows => "dll",
            Target::X86_64Darwin | Target::Aarch64Darwin => "dylib",
        }
    }
}

impl Platform {
    /// Every platform, in the order of `--platforms all`.
    pub const ALL: [Platform; 4] = [
        Platform::Linux64,
        Platform::Win64,
        Platform::Darwin64,
        Platform::Aarch64Linux,
    ];

    /// The platform this program runs on, if it is one of [`Platform::ALL`].
    pub fn host() -> Option<Platform> {
        match (std::env::consts::OS, std::env::consts::ARCH) {
            ("linux", "x86_64") => Some(Platform::Linux64),
            ("windows", "x86_64") => Some(Platform::Win64),
            ("macos", "x86_64" | "aarch64") => Some(Platform::Darwin64),
            ("linux", "aarch64") => Some(Platform::Aarch64Linux),
            _ => None,
        }
    }

    /// The name `--platforms` takes.
    pub fn name(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// The platforms of a comma-separated list of names, or `all`; sorted, without repeats.
    pub fn parse_list(text: &str) -> Result<Vec<Platform>> {
        let mut platforms = Vec::new();
        for name in text.split(',').map(str::trim) {
            if name == "all" {
                platforms.extend(Platform::ALL);
                continue;
            }
            match Platform::ALL.into_iter().find(|p| p.name() == name) {
                Some(p) => platforms.push(p),
                None => bail!(
                    "unknown platform {name:?} in --platforms: expected `all` or a comma-separated \
                     list of {}",
                    Platform::ALL.map(Platform::name).join(", ")
                ),
            }
        }
        platforms.sort();
        platforms.dedup();
        Ok(platforms)
    }

    /// Why this platform's binaries of `version` cannot be built here, if they cannot.
    ///
    /// FMI 3.0 on macOS: rust-fmi's fmi-export depends on chrono, whose iana-time-zone links
    /// Apple's CoreFoundation framework, and zig links macOS binaries without Apple's SDK, so
    /// it has no CoreFoundation to link (`unable to find system framework "CoreFoundation"`).
    pub fn unbuildable(self, version: FmiVersion) -> Option<&'static str> {
        match (self, version) {
            (Platform::Darwin64, FmiVersion::Fmi3) => Some(
                "the FMI 3.0 variants cannot be built for macOS here: rust-fmi's fmi-export \
                 needs chrono, whose iana-time-zone links Apple's CoreFoundation framework, and \
                 zig links macOS binaries without Apple's SDK (package the FMI 2.0 FMUs for \
                 darwin64, or build the FMI 3.0 ones on a Mac)",
            ),
            _ => None,
        }
    }

    /// The binaries this platform adds to an archive of `version`.
    pub fn slots(self, version: FmiVersion) -> &'static [Slot] {
        const fn slot(folder: &'static str, targets: &'static [Target]) -> Slot {
            Slot { folder, targets }
        }
        const LINUX64: [Slot; 1] = [slot("linux64", &[Target::X86_64Linux])];
        const X86_64_LINUX: [Slot; 1] = [slot("x86_64-linux", &[Target::X86_64Linux])];
        const WIN64: [Slot; 1] = [slot("win64", &[Target::X86_64Windows])];
        const X86_64_WINDOWS: [Slot; 1] = [slot("x86_64-windows", &[Target::X86_64Windows])];
        const DARWIN64: [Slot; 1] = [slot(
            "darwin64",
            &[Target::X86_64Darwin, Target::Aarch64Darwin],
        )];
        const DARWIN_TUPLES: [Slot; 2] = [
            slot("x86_64-darwin", &[Target::X86_64Darwin]),
            slot("aarch64-darwin", &[Target::Aarch64Darwin]),
        ];
        const AARCH64_LINUX: [Slot; 1] = [slot("aarch64-linux", &[Target::Aarch64Linux])];
        match (self, version) {
            (Platform::Linux64, FmiVersion::Fmi2) => &LINUX64,
            (Platform::Linux64, FmiVersion::Fmi3) => &X86_64_LINUX,
            (Platform::Win64, FmiVersion::Fmi2) => &WIN64,
            (Platform::Win64, FmiVersion::Fmi3) => &X86_64_WINDOWS,
            (Platform::Darwin64, FmiVersion::Fmi2) => &DARWIN64,
            (Platform::Darwin64, FmiVersion::Fmi3) => &DARWIN_TUPLES,
            (Platform::Aarch64Linux, _) => &AARCH64_LINUX,
        }
    }

    /// The platform in words, for the FMU's documentation.
    pub fn describe(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (Platform::Linux64, _) => "x86-64 Linux",
            (Platform::Win64, _) => "x86-64 Windows 10 or newer",
            (Platform::Darwin64, FmiVersion::Fmi2) => {
                "macOS 10.12 or newer on Intel and 11.0 or newer on Apple silicon, one universal \
                 binary (not run by the project: no Mac in its CI)"
            }
            (Platform::Darwin64, FmiVersion::Fmi3) => {
                "macOS 10.12 or newer on Intel, 11.0 or newer on Apple silicon (not run by the \
                 project: no Mac in its CI)"
            }
            (Platform::Aarch64Linux, FmiVersion::Fmi2) => {
                "ARM64 Linux with glibc 2.17 or newer, in FMI 3.0's folder name: FMI 2.0 names no \
                 ARM platform"
            }
            (Platform::Aarch64Linux, FmiVersion::Fmi3) => "ARM64 Linux with glibc 2.17 or newer",
        }
    }
}

/// The Rust targets the cross toolchain builds for `platforms` (all but x86-64 Linux, the
/// host's), each once.
pub fn cross_targets(platforms: &[Platform], version: FmiVersion) -> BTreeSet<Target> {
    platforms
        .iter()
        .flat_map(|p| p.slots(version))
        .flat_map(|slot| slot.targets.iter().copied())
        .filter(|&t| t != Target::X86_64Linux)
        .collect()
}

impl fmt::Display for Platform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_list_of_names_or_all_gives_the_platforms_sorted_once_each() {
        assert_eq!(
            Platform::parse_list("win64,linux64,win64").unwrap(),
            [Platform::Linux64, Platform::Win64]
        );
        assert_eq!(Platform::parse_list("all").unwrap(), Platform::ALL);
        assert_eq!(
            Platform::parse_list("aarch64-linux, all").unwrap(),
            Platform::ALL
        );
        let err = Platform::parse_list("linux64,win32")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("\"win32\"") && err.contains("darwin64"),
            "{err}"
        );
    }

    #[test]
    fn fmi2_has_one_universal_mac_binary_and_fmi3_one_per_architecture() {
        let folders =
            |p: Platform, v| -> Vec<&str> { p.slots(v).iter().map(|s| s.folder).collect() };
        assert_eq!(folders(Platform::Darwin64, FmiVersion::Fmi2), ["darwin64"]);
        assert_eq!(
            Platform::Darwin64.slots(FmiVersion::Fmi2)[0].targets.len(),
            2
        );
        assert_eq!(
            folders(Platform::Darwin64, FmiVersion::Fmi3),
            ["x86_64-darwin", "aarch64-darwin"]
        );
        assert_eq!(
            folders(Platform::Win64, FmiVersion::Fmi3),
            ["x86_64-windows"]
        );
        assert_eq!(
            folders(Platform::Aarch64Linux, FmiVersion::Fmi2),
            ["aarch64-linux"]
        );
        assert_eq!(Target::X86_64Windows.library_file("m"), "m.dll");
        assert_eq!(Target::Aarch64Darwin.library_file("m"), "libm.dylib");
    }
}
