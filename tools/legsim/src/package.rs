//! `legsim fmu --out DIR`: build the FMU binaries (release) and package them as FMI 2.0
//! archives, with `treadmill.ssp` next to them (crates `legsim-package` and `legsim-shipped`).
//!
//! An archive holds `modelDescription.xml` at its root, `binaries/linux64/<id>.so` (the cdylib
//! renamed) and `documentation/index.html`; the XML and the HTML are generated from the models'
//! variable declarations, the very code compiled into the binaries ([`legsim_package`]).
//! `treadmill.ssp` is the closed loop of `examples/treadmill` with both FMUs and the paper's
//! eight parameter sets as `.ssv` files ([`legsim_shipped::treadmill`]; the system is built into
//! legsim). `--bundle` also writes `legsim`: this executable with that treadmill.ssp inside
//! ([`legsim_shipped::bundle`]), which `legsim demo` runs by default, so that one file is all a
//! lab needs for the paper's experiment (no cargo, no source tree).
//!
//! `--fmi3` packages the FMI 3.0 Co-Simulation variants instead (the same cores through
//! rust-fmi's fmi-export: cargo feature `export` of `impedance-controller-fmi3` and
//! `prosthesis-plant-fmi3`, which needs libclang at build time): `modelDescription.xml` from
//! `legsim_fmi3::description`, `binaries/x86_64-linux/<id>.so`, and the same documentation.
//! Use another `--out` directory than the FMI 2.0 one: the file names are the same.
//!
//! `--portable` builds the binaries with `cargo zigbuild` for `x86_64-unknown-linux-gnu.2.17`,
//! the manylinux2014 baseline: they then need glibc 2.17 or newer and link only the C runtime
//! (libc, libm, libpthread, libdl, libgcc_s, ld-linux). It needs `cargo-zigbuild` and zig
//! (`zig` on PATH, or the PyPI package `ziglang`; the workspace's `.venv` is used when it has
//! it). `generationDateAndTime` is `RELEASE_DATE_AND_TIME` of the model core, or the date
//! of `SOURCE_DATE_EPOCH` when that is set (reproducible builds).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use legsim_package::{Build, FmiVersion, Platform};
use legsim_shipped::{bundle, fmus, treadmill};

#[derive(clap::Args)]
pub struct Args {
    /// Directory to write ImpedanceController.fmu, ProsthesisPlant.fmu and treadmill.ssp into.
    #[arg(long)]
    pub out: PathBuf,
    /// Use the binaries already built next to this executable instead of running cargo.
    #[arg(long)]
    pub no_build: bool,
    /// Build (or, with --no-build, take) the binaries for glibc 2.17 with cargo-zigbuild
    /// (target x86_64-unknown-linux-gnu.2.17), so that they load on older Linux.
    #[arg(long)]
    pub portable: bool,
    /// Package the FMI 3.0 Co-Simulation variants (built through rust-fmi's fmi-export, which
    /// needs libclang) instead of the FMI 2.0 ones; same file names, so use another --out.
    #[arg(long)]
    pub fmi3: bool,
    /// The platforms whose binaries the FMUs carry: `all` or a comma-separated list of linux64,
    /// win64, darwin64 and aarch64-linux. All but linux64 are cross-built with Debian's Rust
    /// (rustc-web, rust-web-src), MinGW-w64, zig and llvm-lipo (docs/PORTABILITY.md); FMI 2.0
    /// has no name for ARM Linux, so its binary goes in FMI 3.0's `aarch64-linux`.
    #[arg(long, default_value = "linux64", value_parser = parse_platforms)]
    pub platforms: Platforms,
    /// Also write OUT/legsim: this executable with OUT/treadmill.ssp inside, which its `legsim
    /// demo` runs by default (no cargo, no source tree needed). The package must carry this
    /// machine's platform.
    #[arg(long)]
    pub bundle: bool,
}

/// The platforms of `--platforms`, and whether they were given as `all`.
#[derive(Debug, Clone)]
pub struct Platforms(pub Vec<Platform>, pub bool);

pub fn parse_platforms(text: &str) -> Result<Platforms, String> {
    let all = text.split(',').any(|name| name.trim() == "all");
    Platform::parse_list(text)
        .map(|list| Platforms(list, all))
        .map_err(|e| e.to_string())
}

/// The platforms to package for `version`: as given, except that `all` leaves out the ones that
/// cannot be built here for this version, with a note saying why (named, they are refused).
fn platforms_for(platforms: &Platforms, version: FmiVersion) -> Vec<Platform> {
    let Platforms(list, all) = platforms;
    if !all {
        return list.clone();
    }
    list.iter()
        .copied()
        .filter(|p| match p.unbuildable(version) {
            Some(why) => {
                eprintln!("legsim fmu: no {p} binaries: {why}");
                false
            }
            None => true,
        })
        .collect()
}

/// `legsim fmu`'s files under the output rule: `--out` a directory, the FMUs and the packed
/// system in it, none of them the system directory the package is made from.
fn fmu_paths(out: &std::path::Path, bundle: bool) -> Result<legsim_cosim::output::Paths> {
    let mut paths = legsim_cosim::output::Paths::new();
    paths.output_dir("--out", out);
    for name in [
        "ImpedanceController.fmu",
        "ProsthesisPlant.fmu",
        "treadmill.ssp",
    ] {
        paths.output(format!("{name} in --out"), out.join(name));
    }
    if bundle {
        // The bundle is made of this executable: it may not replace it.
        let exe = std::env::current_exe().context("cannot locate the legsim executable")?;
        paths.input("this executable", exe);
        paths.output("legsim in --out", out.join("legsim"));
    }
    Ok(paths)
}

pub fn run(args: Args) -> Result<()> {
    fmu_paths(&args.out, args.bundle)?.check()?;
    let build = Build::from_flags(!args.no_build, args.portable);
    let version = if args.fmi3 {
        FmiVersion::Fmi3
    } else {
        FmiVersion::Fmi2
    };
    let platforms = platforms_for(&args.platforms, version);
    if args.bundle {
        match Platform::host() {
            Some(host) if platforms.contains(&host) => {}
            Some(host) => bail!(
                "--bundle: the package would carry no {host} binaries, which this executable \
                 needs (add {host} to --platforms)"
            ),
            None => bail!("--bundle: this machine is none of the platforms the FMUs are built for"),
        }
    }
    let mut paths = fmus::package_for(&args.out, version, build, &platforms)?;
    let ssp = args.out.join("treadmill.ssp");
    treadmill::pack_embedded(&paths, &ssp)?;
    paths.push(ssp.clone());
    if args.bundle {
        let exe = std::env::current_exe().context("cannot locate the legsim executable")?;
        let bundled = args.out.join("legsim");
        bundle::write_bundle(&exe, &ssp, &bundled)?;
        paths.push(bundled);
    }
    for p in &paths {
        println!("{}", p.display());
    }
    Ok(())
}
