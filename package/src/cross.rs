//! The binaries for the platforms other than x86-64 Linux: Windows, macOS and ARM64 Linux, built
//! on an x86-64 Linux machine.
//!
//! rustup's toolchain here has the x86-64 Linux std only, so the cross builds use Debian's Rust
//! (`rustc-web`, `cargo-web` and `rust-web-src`, 1.96 in bookworm-security), which ships std's
//! sources: cargo builds std for each target (`-Zbuild-std=std,panic_unwind`, a nightly flag
//! that `RUSTC_BOOTSTRAP=1` allows on a stable compiler; set on these commands only). The
//! linkers:
//!
//! - Windows (`x86_64-pc-windows-gnu`): MinGW-w64's gcc (`gcc-mingw-w64-x86-64`); the DLL
//!   exports exactly the FMI functions (zig's Windows link exported every symbol).
//! - ARM64 Linux (`aarch64-unknown-linux-gnu.2.17`) and macOS (`x86_64-` and
//!   `aarch64-apple-darwin`): zig, through cargo-zigbuild (both from PyPI). The Linux binary
//!   needs glibc 2.17 or newer (manylinux2014, as the x86-64 `--portable` build); the macOS ones
//!   are built for macOS 10.12 (x86-64) and 11.0 (arm64, its first release) with hidden default
//!   visibility, so that they export the FMI functions alone.
//! - FMI 2.0's `darwin64` is one universal binary of both macOS architectures, joined with
//!   `llvm-lipo` (Debian's `llvm-22`, which also provides the `rust-objcopy` that rustc calls
//!   to strip Apple binaries).
//!
//! The cross builds use their own target directory (`<target>/cross`): cargo would otherwise
//! rebuild the host's artefacts at every switch between the two compilers. Each tool's path can
//! be overridden by an environment variable ([`CrossToolchain::from_env`]).

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use crate::binaries::{PORTABLE_TARGET, workspace_root, zig_from_venv};
use crate::platform::Target;

/// The tools of the cross builds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CrossToolchain {
    /// Debian's cargo (`LEGSIM_CROSS_CARGO`, default `/usr/bin/cargo`).
    pub cargo: PathBuf,
    /// Debian's rustc, whose sysroot has std's sources (`LEGSIM_CROSS_RUSTC`, default
    /// `/usr/bin/rustc`).
    pub rustc: PathBuf,
    /// cargo-zigbuild (`LEGSIM_CROSS_ZIGBUILD`, default `cargo-zigbuild` on PATH).
    pub zigbuild: PathBuf,
    /// The Windows linker (`LEGSIM_CROSS_MINGW`, default `x86_64-w64-mingw32-gcc`).
    pub mingw_linker: PathBuf,
    /// llvm-lipo (`LEGSIM_CROSS_LIPO`, default `llvm-lipo-22`).
    pub lipo: PathBuf,
}

impl Default for CrossToolchain {
    fn default() -> Self {
        CrossToolchain {
            cargo: "/usr/bin/cargo".into(),
            rustc: "/usr/bin/rustc".into(),
            zigbuild: "cargo-zigbuild".into(),
            mingw_linker: "x86_64-w64-mingw32-gcc".into(),
            lipo: "llvm-lipo-22".into(),
        }
    }
}

/// How the Debian packages and the PyPI packages of the cross builds are installed.
pub const INSTALL_HINT: &str = "the cross builds need Debian's rustc-web, cargo-web, \
    rust-web-src (bookworm-security), gcc-mingw-w64-x86-64 and llvm-22, and cargo-zigbuild and \
    ziglang from PyPI (docs/PORTABILITY.md)";

impl CrossToolchain {
    /// The default tools, each overridden by its environment variable when that is set.
    pub fn from_env() -> CrossToolchain {
        let default = CrossToolchain::default();
        let var = |name: &str, default: PathBuf| {
            std::env::var_os(name).map(PathBuf::from).unwrap_or(default)
        };
        CrossToolchain {
            cargo: var("LEGSIM_CROSS_CARGO", default.cargo),
            rustc: var("LEGSIM_CROSS_RUSTC", default.rustc),
            zigbuild: var("LEGSIM_CROSS_ZIGBUILD", default.zigbuild),
            mingw_linker: var("LEGSIM_CROSS_MINGW", default.mingw_linker),
            lipo: var("LEGSIM_CROSS_LIPO", default.lipo),
        }
    }

    /// Builds the cargo `packages` (release, cargo `features`) for `target` into `target_dir`.
    pub fn build(
        &self,
        target: Target,
        packages: &[&str],
        target_dir: &Path,
        features: &[String],
    ) -> Result<()> {
        self.cargo(
            target,
            CargoCommand::Build,
            packages,
            target_dir,
            features,
            &[],
        )
    }

    /// Runs `cargo build` or `cargo test` of `packages` (release, cargo `features`, then the
    /// `extra` arguments) for `target` into `target_dir`. The tests run under [`runner`]: wine for Windows, qemu-user for ARM64
    /// Linux (macOS binaries cannot run here).
    pub fn cargo(
        &self,
        target: Target,
        command: CargoCommand,
        packages: &[&str],
        target_dir: &Path,
        features: &[String],
        extra: &[String],
    ) -> Result<()> {
        let mut cmd = self.command(target, command)?;
        if command == CargoCommand::Test {
            let Some(runner) = runner(target) else {
                bail!(
                    "the tests of {} cannot run on this machine",
                    target.triple()
                );
            };
            cmd.env(runner_variable(target), runner);
        }
        cmd.args(["--release", "-Zbuild-std=std,panic_unwind", "--target-dir"])
            .arg(target_dir);
        for package in packages {
            cmd.args(["-p", package]);
        }
        if !features.is_empty() {
            cmd.arg("--features").arg(features.join(","));
        }
        cmd.args(extra);
        let what = command.name();
        let status = cmd.status().with_context(|| {
            format!(
                "cannot run the {} {what} ({}; {INSTALL_HINT})",
                target.triple(),
                program_of(&cmd)
            )
        })?;
        if !status.success() {
            bail!(
                "the {} {what} of {} failed ({status})",
                target.triple(),
                packages.join(", ")
            );
        }
        Ok(())
    }

    /// The cargo (or cargo-zigbuild) command of `target`, in the workspace root, with the
    /// environment of the cross builds.
    fn command(&self, target: Target, command: CargoCommand) -> Result<Command> {
        let mut cmd = match target {
            Target::X86_64Windows => {
                let mut cmd = Command::new(&self.cargo);
                cmd.args([command.name(), "--target", target.triple()]);
                cmd.env(linker_variable(target), &self.mingw_linker);
                cmd
            }
            _ => {
                let mut cmd = Command::new(&self.zigbuild);
                let subcommand = match command {
                    CargoCommand::Build => "zigbuild",
                    CargoCommand::Test => "test",
                };
                cmd.args([subcommand, "--target", &zig_target(target)]);
                // cargo-zigbuild runs the cargo of CARGO: Debian's, not rustup's.
                cmd.env("CARGO", &self.cargo);
                zig_from_venv(&mut cmd);
                cmd
            }
        };
        cmd.current_dir(workspace_root()?)
            .env("RUSTC", &self.rustc)
            // The doctests of `cargo test` compile with rustdoc: the cross rustc's own.
            .env("RUSTDOC", self.rustc.with_file_name("rustdoc"))
            .env("RUSTC_BOOTSTRAP", "1")
            // Symbols out: an FMU carries four platforms' binaries.
            .env("CARGO_PROFILE_RELEASE_STRIP", "symbols")
            // Debian's llvm-22 has the rust-objcopy rustc strips Apple binaries with.
            .env("PATH", path_with_llvm());
        if let Some(args) = bindgen_clang_args(target) {
            // The hyphenated name is the one bindgen reads first (cargo-zigbuild sets one too).
            cmd.env(
                format!("BINDGEN_EXTRA_CLANG_ARGS_{}", target.triple()),
                args,
            );
        }
        if let Some(deployment) = macos_deployment_target(target) {
            cmd.env("MACOSX_DEPLOYMENT_TARGET", deployment);
            // -dead_strip_dylibs: no load command for a system library nothing calls (std
            // names libiconv, which the FMUs never use).
            cmd.env(
                rustflags_variable(target),
                "-Zdefault-visibility=hidden -Clink-arg=-Wl,-dead_strip_dylibs",
            );
        }
        Ok(cmd)
    }

    /// Joins the thin macOS libraries `slices` into the universal binary `out` with lipo.
    pub fn lipo(&self, slices: &[PathBuf], out: &Path) -> Result<()> {
        let status = Command::new(&self.lipo)
            .arg("-create")
            .args(slices)
            .arg("-output")
            .arg(out)
            .status()
            .with_context(|| {
                format!(
                    "cannot run {} to join the macOS binaries ({INSTALL_HINT})",
                    self.lipo.display()
                )
            })?;
        if !status.success() {
            bail!(
                "{} -create {} failed ({status})",
                self.lipo.display(),
                out.display()
            );
        }
        Ok(())
    }

    /// `rustc --version` of the cross compiler (`rustc 1.96.0`), for `generationTool`.
    pub fn compiler_version(&self) -> Result<String> {
        compiler_version(&self.rustc)
    }
}

/// What cargo does in [`CrossToolchain::cargo`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CargoCommand {
    /// `cargo build`.
    Build,
    /// `cargo test`, each test binary run under the target's [`runner`].
    Test,
}

impl CargoCommand {
    fn name(self) -> &'static str {
        match self {
            CargoCommand::Build => "build",
            CargoCommand::Test => "test",
        }
    }
}

/// The program that runs `target`'s executables here: wine (Windows; Rust's std needs
/// `bcryptprimitives.dll`, which wine 8.0 lacks: put tests/cross/bcryptprimitives.c's stand-in
/// on `WINEPATH`), qemu-user with Debian's ARM64 sysroot (`libc6-dev-arm64-cross`,
/// `libgcc-s1-arm64-cross`); none for macOS.
pub fn runner(target: Target) -> Option<&'static str> {
    match target {
        Target::X86_64Windows => Some("wine"),
        Target::Aarch64Linux => Some("qemu-aarch64 -L /usr/aarch64-linux-gnu"),
        // x86-64 Linux is the host's: built and run by the workspace's own toolchain.
        Target::X86_64Linux | Target::X86_64Darwin | Target::Aarch64Darwin => None,
    }
}

/// The first two words of `rustc --version` (`rustc 1.96.0`).
pub fn compiler_version(rustc: &Path) -> Result<String> {
    let output = Command::new(rustc)
        .arg("--version")
        .output()
        .with_context(|| format!("cannot run {} --version", rustc.display()))?;
    if !output.status.success() {
        bail!("{} --version failed ({})", rustc.display(), output.status);
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let words: Vec<&str> = text.split_whitespace().take(2).collect();
    if words.len() != 2 {
        bail!("{} --version printed {text:?}", rustc.display());
    }
    Ok(words.join(" "))
}

/// The include directories bindgen needs to parse C headers for `target` (the FMI 3.0
/// variants' fmi-sys parses the FMI headers at build time): libclang's own built-in headers,
/// which it misses for a cross target (`stddef.h`; `mm_malloc.h`, which MinGW's `malloc.h`
/// includes), and for ARM64 Linux Debian's glibc headers of that target
/// (`libc6-dev-arm64-cross`; clang finds MinGW's by itself). cargo-zigbuild's own settings
/// point at zig's headers, which this libclang does not take. None for macOS, whose FMI 3.0
/// variants are not built here ([`crate::Platform::unbuildable`]).
fn bindgen_clang_args(target: Target) -> Option<String> {
    let include = clang_resource_include()?;
    match target {
        Target::X86_64Windows => Some(format!("-isystem {}", include.display())),
        Target::Aarch64Linux => Some(format!(
            "-isystem {} -isystem /usr/aarch64-linux-gnu/include",
            include.display()
        )),
        _ => None,
    }
}

/// The built-in headers of the libclang bindgen loads: `LEGSIM_CROSS_CLANG_INCLUDE`, else
/// `/usr/lib/llvm-<N>/lib/clang/<version>/include` of the newest LLVM with a `libclang.so`.
fn clang_resource_include() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("LEGSIM_CROSS_CLANG_INCLUDE") {
        return Some(dir.into());
    }
    let mut llvms: Vec<(u32, PathBuf)> = std::fs::read_dir("/usr/lib")
        .ok()?
        .flatten()
        .filter_map(|entry| {
            let name = entry.file_name().into_string().ok()?;
            let major = name.strip_prefix("llvm-")?.parse().ok()?;
            entry
                .path()
                .join("lib/libclang.so")
                .exists()
                .then(|| (major, entry.path()))
        })
        .collect();
    llvms.sort();
    let (_, llvm) = llvms.pop()?;
    std::fs::read_dir(llvm.join("lib/clang"))
        .ok()?
        .flatten()
        .map(|version| version.path().join("include"))
        .find(|include| include.join("stddef.h").is_file())
}

/// cargo-zigbuild's target: the triple, with the x86-64 `--portable` build's glibc baseline
/// for Linux.
fn zig_target(target: Target) -> String {
    let glibc = PORTABLE_TARGET
        .rsplit_once("gnu")
        .map_or("", |(_, version)| version);
    match target {
        Target::Aarch64Linux | Target::X86_64Linux => format!("{}{glibc}", target.triple()),
        _ => target.triple().to_owned(),
    }
}

/// The cross builds' own target directory in the workspace's `target_dir`: `<target>/cross`
/// (the two compilers would otherwise rebuild each other's artefacts at every switch).
pub fn cross_target_dir(target_dir: &Path) -> PathBuf {
    target_dir.join("cross")
}

/// Where cargo writes `target`'s release artefacts in the cross target directory `cross_dir`.
pub fn release_dir(cross_dir: &Path, target: Target) -> PathBuf {
    cross_dir.join(target.triple()).join("release")
}

/// The first macOS release of each architecture a binary supports: 10.12 (Sierra, rustc's own
/// minimum for x86-64 since 1.74) and 11.0 (Big Sur, the first on Apple silicon).
fn macos_deployment_target(target: Target) -> Option<&'static str> {
    match target {
        Target::X86_64Darwin => Some("10.12"),
        Target::Aarch64Darwin => Some("11.0"),
        _ => None,
    }
}

/// `CARGO_TARGET_<TRIPLE>_LINKER`.
fn linker_variable(target: Target) -> String {
    format!("CARGO_TARGET_{}_LINKER", env_triple(target))
}

/// `CARGO_TARGET_<TRIPLE>_RUNNER`.
fn runner_variable(target: Target) -> String {
    format!("CARGO_TARGET_{}_RUNNER", env_triple(target))
}

/// `CARGO_TARGET_<TRIPLE>_RUSTFLAGS`: flags for this target's crates only (not build scripts).
fn rustflags_variable(target: Target) -> String {
    format!("CARGO_TARGET_{}_RUSTFLAGS", env_triple(target))
}

fn env_triple(target: Target) -> String {
    target.triple().to_uppercase().replace('-', "_")
}

/// PATH with Debian's LLVM 22 tools appended.
fn path_with_llvm() -> OsString {
    let mut paths: Vec<PathBuf> = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).collect())
        .unwrap_or_default();
    paths.push("/usr/lib/llvm-22/bin".into());
    std::env::join_paths(paths).unwrap_or_default()
}

fn program_of(cmd: &Command) -> String {
    Path::new(cmd.get_program()).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_target_gets_its_linker_its_flags_and_its_glibc() {
        assert_eq!(
            linker_variable(Target::X86_64Windows),
            "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER"
        );
        assert_eq!(
            rustflags_variable(Target::Aarch64Darwin),
            "CARGO_TARGET_AARCH64_APPLE_DARWIN_RUSTFLAGS"
        );
        assert_eq!(
            zig_target(Target::Aarch64Linux),
            "aarch64-unknown-linux-gnu.2.17"
        );
        assert_eq!(zig_target(Target::X86_64Darwin), "x86_64-apple-darwin");
        let cmd = CrossToolchain::default()
            .command(Target::X86_64Darwin, CargoCommand::Build)
            .unwrap();
        let env: Vec<_> = cmd.get_envs().collect();
        assert!(
            env.iter()
                .any(|(k, v)| *k == "MACOSX_DEPLOYMENT_TARGET" && *v == Some("10.12".as_ref()))
        );
        assert!(
            env.iter()
                .any(|(k, v)| *k == "RUSTC_BOOTSTRAP" && *v == Some("1".as_ref()))
        );
    }

    #[test]
    fn a_missing_tool_is_named_with_how_to_install_it() {
        let tools = CrossToolchain {
            cargo: "/nonexistent/cargo".into(),
            ..CrossToolchain::default()
        };
        let err = tools
            .build(Target::X86_64Windows, &["p"], Path::new("/tmp"), &[])
            .unwrap_err();
        let text = format!("{err:#}");
        assert!(
            text.contains("/nonexistent/cargo") && text.contains("rust-web-src"),
            "{text}"
        );
    }
}
