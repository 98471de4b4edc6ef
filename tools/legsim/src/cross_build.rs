//! `legsim cross-build --platforms aarch64-linux -p legsim`: any workspace package built (or, with
//! `--test`, tested) for another platform with the cross toolchain `legsim fmu --platforms`
//! uses ([`legsim_package::cross`]): the device runtime for the prosthesis's ARM computer, the
//! model crates' tests under wine and qemu. The artefacts land in `<target>/cross/<triple>/release`.

use anyhow::{Result, bail};
use legsim_package::binaries::BinaryDirs;
use legsim_package::cross::{cross_target_dir, release_dir};
use legsim_package::platform::cross_targets;
use legsim_package::{Build, CargoCommand, CrossToolchain, FmiVersion, Platform};

use crate::package::{Platforms, parse_platforms};

#[derive(clap::Args)]
pub struct Args {
    /// The platforms to build for: `all` or a comma-separated list of win64, darwin64 and
    /// aarch64-linux (linux64 is the host's: use cargo).
    #[arg(long, value_parser = parse_platforms)]
    pub platforms: Platforms,
    /// The workspace packages to build.
    #[arg(short = 'p', long = "package", required = true)]
    pub packages: Vec<String>,
    /// Run the packages' tests instead (Windows under wine, ARM64 Linux under qemu-user).
    #[arg(long)]
    pub test: bool,
    /// Further cargo arguments, after `--` (e.g. `-- --lib` for the unit tests alone).
    #[arg(last = true)]
    pub cargo_args: Vec<String>,
}

pub fn run(args: Args) -> Result<()> {
    if args.platforms.0.contains(&Platform::Linux64) {
        bail!("linux64 is this machine's platform: build it with cargo, not cross-build");
    }
    let command = if args.test {
        CargoCommand::Test
    } else {
        CargoCommand::Build
    };
    let cross_dir = cross_target_dir(&BinaryDirs::of(Build::HostPrebuilt)?.target_dir);
    let packages: Vec<&str> = args.packages.iter().map(String::as_str).collect();
    let tools = CrossToolchain::from_env();
    // Both FMI versions' slots name the same targets; the version only names their folders.
    for target in cross_targets(&args.platforms.0, FmiVersion::Fmi3) {
        tools.cargo(
            target,
            command,
            &packages,
            &cross_dir,
            &[],
            &args.cargo_args,
        )?;
        if command == CargoCommand::Build {
            println!("{}", release_dir(&cross_dir, target).display());
        }
    }
    Ok(())
}
