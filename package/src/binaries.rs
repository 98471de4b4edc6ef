//! Where the FMU binaries come from: `cargo build --release` of their cdylib packages for the
//! host, `cargo zigbuild` for the glibc 2.17 baseline, or binaries built before.
//!
//! The binaries are looked up in (and built into) the cargo target directory of the running
//! executable, so that `target/release/legsim` packages `target/release/lib*.so`.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The cargo-zigbuild target of [`Build::Portable`]: x86-64 Linux, glibc 2.17 (manylinux2014).
pub const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
/// Where cargo puts the binaries of [`PORTABLE_TARGET`] (the triple without the glibc suffix).
const PORTABLE_TRIPLE: &str = "x86_64-unknown-linux-gnu";

/// How the FMU binaries are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// `cargo build --release` for the host.
    Host,
    /// Prebuilt host binaries next to the running executable.
    HostPrebuilt,
    /// `cargo zigbuild --release --target x86_64-unknown-linux-gnu.2.17`.
    Portable,
    /// Prebuilt binaries of the portable target.
    PortablePrebuilt,
}

impl Build {
    /// The build of a command's flags: `build` (no `--no-build`) and `portable` (`--portable`).
    pub fn from_flags(build: bool, portable: bool) -> Build {
        match (build, portable) {
            (true, false) => Build::Host,
            (false, false) => Build::HostPrebuilt,
            (true, true) => Build::Portable,
            (false, true) => Build::PortablePrebuilt,
        }
    }

    /// Whether cargo runs (not one of the prebuilt variants).
    pub fn builds(self) -> bool {
        matches!(self, Build::Host | Build::Portable)
    }

    /// Whether the binaries are those of [`PORTABLE_TARGET`].
    pub fn portable(self) -> bool {
        matches!(self, Build::Portable | Build::PortablePrebuilt)
    }

    /// The cargo-zigbuild target to build for, `None` for the host or no build at all.
    fn zig_target(self) -> Option<&'static str> {
        self.portable().then_some(PORTABLE_TARGET)
    }
}

/// The cargo target directory and the directory holding the binaries of `build` in it.
#[derive(Debug, Clone)]
pub struct BinaryDirs {
    /// The cargo target directory of the running executable.
    pub target_dir: PathBuf,
    /// Where the release cdylibs are: `<target>/release` or `<target>/<triple>/release`.
    pub lib_dir: PathBuf,
}

impl BinaryDirs {
    /// The directories of `build` for the running executable.
    pub fn of(build: Build) -> Result<BinaryDirs> {
        let release = release_dir()?;
        let target_dir = release
            .parent()
            .context("release directory has no parent")?
            .to_path_buf();
        let lib_dir = if build.portable() {
            target_dir.join(PORTABLE_TRIPLE).join("release")
        } else {
            release
        };
        Ok(BinaryDirs {
            target_dir,
            lib_dir,
        })
    }
}

/// The release directory of the target dir the running executable was built in
/// (`<target>/release/legsim` → `<target>/release`).
fn release_dir() -> Result<PathBuf> {
    let exe = std::env::current_exe().context("cannot locate the legsim executable")?;
    let exe_dir = exe
        .parent()
        .context("the legsim executable has no parent directory")?;
    // Test binaries live in <target>/<profile>/deps; the libraries sit one level up.
    let profile_dir = if exe_dir.ends_with("deps") {
        exe_dir.parent().unwrap_or(exe_dir)
    } else {
        exe_dir
    };
    let target = profile_dir
        .parent()
        .context("cannot derive the cargo target directory")?;
    Ok(target.join("release"))
}

/// The source tree cargo builds the binaries in, found at run time (no build machine's path is
/// compiled in): the workspace whose target directory holds the running executable
/// (`<root>/target/<profile>/legsim`), else the working directory or the nearest one above it
/// that is the workspace (it has `Cargo.toml` and `package/Cargo.toml`).
pub fn workspace_root() -> Result<PathBuf> {
    let is_root = |dir: &Path| dir.join("Cargo.toml").is_file() && dir.join(MARKER).is_file();
    let from_exe = release_dir()
        .ok()
        .and_then(|release| Some(release.parent()?.parent()?.to_path_buf()));
    let cwd = std::env::current_dir().ok();
    let candidates = from_exe.into_iter().chain(
        cwd.iter()
            .flat_map(|d| d.ancestors().map(Path::to_path_buf)),
    );
    for dir in candidates {
        if is_root(&dir) {
            return Ok(dir);
        }
    }
    bail!(
        "cannot find legsim's source tree to build the FMU binaries in: neither above this \
         executable's target directory nor at or above the working directory (a directory with \
         Cargo.toml and {MARKER}); run from the checkout, or pass a packaged system (legsim demo \
         --ssp FILE, or a legsim made by `legsim fmu --bundle`)"
    )
}

/// A file only legsim's workspace has, relative to its root: this crate's manifest.
const MARKER: &str = "package/Cargo.toml";

/// Builds the cargo `packages` (release, with the cargo `features`) into `target_dir` as
/// `build` says: nothing for the prebuilt variants.
pub fn build_binaries(
    build: Build,
    packages: &[&str],
    target_dir: &Path,
    features: &[String],
) -> Result<()> {
    if matches!(build, Build::HostPrebuilt | Build::PortablePrebuilt) {
        return Ok(());
    }
    let zig_target = build.zig_target();
    let mut cmd = cargo_command(zig_target)?;
    cmd.args(["--release", "--target-dir"]).arg(target_dir);
    for package in packages {
        cmd.args(["-p", package]);
    }
    if !features.is_empty() {
        cmd.arg("--features").arg(features.join(","));
    }
    let what = if zig_target.is_some() {
        "cargo zigbuild (install it with `cargo install cargo-zigbuild` and zig with \
         `pip install ziglang`)"
    } else {
        "cargo"
    };
    let status = cmd.status().with_context(|| {
        format!("cannot run {what} to build the FMU binaries (use --no-build with prebuilt ones)")
    })?;
    if !status.success() {
        bail!("{what}: the build of the FMU binaries failed ({status})");
    }
    Ok(())
}

/// `cargo build` in the workspace root, or `cargo zigbuild --target <zig_target>`.
fn cargo_command(zig_target: Option<&str>) -> Result<Command> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root()?);
    match zig_target {
        None => {
            cmd.arg("build");
        }
        Some(target) => {
            cmd.args(["zigbuild", "--target", target]);
            zig_from_venv(&mut cmd);
        }
    }
    Ok(cmd)
}

/// cargo-zigbuild runs zig as `python3 -m ziglang` when zig is not on PATH: point it at the
/// workspace venv when that has one (and the user has not chosen a python).
pub(crate) fn zig_from_venv(cmd: &mut Command) {
    let Ok(root) = workspace_root() else {
        return;
    };
    let venv_python = root.join(".venv/bin/python");
    if std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH").is_none() && venv_python.is_file() {
        cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", venv_python);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_source_tree_is_found_from_the_executable() {
        // The test binary is <root>/target/debug/deps/...: its target directory's parent.
        let root = workspace_root().unwrap().canonicalize().unwrap();
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_eq!(root, manifest.canonicalize().unwrap());
        assert!(root.join(MARKER).is_file());
    }
}
