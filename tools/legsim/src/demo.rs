//! `legsim demo`: the paper's treadmill experiment in co-simulation (crate `legsim-demo`). The
//! command runs a packaged treadmill system (`--ssp`, or the one inside a bundled executable:
//! no cargo, no source tree) or packs one with the FMUs built from the source tree (as `legsim
//! fmu` does), hands its options to the library and prints what it reports.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use legsim_demo::{DemoOptions, Results};
use legsim_package::Build;
use legsim_shipped::{bundle, treadmill};

#[derive(clap::Args)]
pub struct Args {
    /// Directory for results_SET.csv, summary.json, gait_cycle.png, gait_cycle.csv (and the
    /// FMUs, the staged system and treadmill.ssp).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Tuned parameter sets to run, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "A,B,C,D", value_parser = ["A", "B", "C", "D"])]
    pub set: Vec<String>,
    /// Strides to simulate per set (1..=1000).
    #[arg(long, default_value_t = 20)]
    pub strides: usize,
    /// Complete strides, counted from the end, that the gait-cycle averages use (1..=1000).
    #[arg(long, default_value_t = 15)]
    pub average_last: usize,
    /// Analyse the results_SET.csv already in --out instead of simulating.
    #[arg(long)]
    pub from_csv: bool,
    /// Package the FMUs from the release binaries already built (no cargo build).
    #[arg(long)]
    pub no_build: bool,
    /// Run only the paper's sets, not the variants with the features beyond the paper
    /// (results_A_eq_blend.csv, ...; findings 8 and 9).
    #[arg(long)]
    pub paper_only: bool,
    /// Directory of the treadmill system (SystemStructure.ssd, resources/SET_tuned.ssv);
    /// default: examples/treadmill, built into legsim.
    #[arg(long, value_name = "DIR", conflicts_with = "ssp")]
    pub system: Option<PathBuf>,
    /// Run the experiment on this packaged system (the treadmill.ssp of `legsim fmu`, or any
    /// package of the same contract: a `controller` and a `plant` with the paper's parameter
    /// sets), as it is: nothing is built or packed, so neither cargo nor the source tree is
    /// needed.
    #[arg(long, value_name = "FILE.ssp", conflicts_with_all = ["no_build", "from_csv"])]
    pub ssp: Option<PathBuf>,
    #[command(flatten)]
    pub params: crate::run_args::ParamArgs,
    #[command(flatten)]
    pub partner: crate::run::PartnerArgs,
}

impl Args {
    fn options(&self) -> Result<DemoOptions> {
        Ok(DemoOptions {
            out: self.out.clone(),
            sets: self.set.clone(),
            strides: self.strides,
            average_last: self.average_last,
            results: if self.from_csv {
                Results::Existing
            } else {
                Results::Simulate {
                    ssp: self
                        .ssp
                        .clone()
                        .unwrap_or_else(|| self.out.join("treadmill.ssp")),
                    packed: self.ssp.is_none(),
                }
            },
            paper_only: self.paper_only,
            params: self.params.params.clone(),
            controller: self.partner.substitute()?,
        })
    }
}

pub fn run(args: Args) -> Result<()> {
    let options = args.options()?;
    let mut paths = legsim_demo::paths(&options);
    args.partner.inputs(&mut paths);
    // A --system directory is read while the demo writes into --out; `--ssp` is among the
    // demo's inputs already (never one of its outputs).
    if let (Results::Simulate { packed: true, .. }, Some(system)) = (&options.results, &args.system)
    {
        paths.input("--system", system);
    }
    paths.check()?;
    legsim_demo::prepare(&options)?;
    if let Results::Simulate { ssp, packed: true } = &options.results {
        match bundled(&args)? {
            Some(package) => {
                eprintln!(
                    "legsim demo: the treadmill.ssp inside this executable -> {}",
                    ssp.display()
                );
                legsim_cosim::output::write_atomic(ssp, &package)?;
            }
            None => pack_treadmill(&args, ssp)?,
        }
    }
    let analysis = legsim_demo::analyse(&options)?;
    print!("{}", analysis.tables());
    let written = analysis.write(&options)?;
    print!("{}", written.listing());
    Ok(())
}

/// The package inside this executable (`legsim fmu --bundle`), which the demo runs unless it
/// is told to pack one (`--system`, `--no-build`).
fn bundled(args: &Args) -> Result<Option<Vec<u8>>> {
    if args.system.is_some() || args.no_build {
        return Ok(None);
    }
    bundle::own_package().context("reading the package bundled with legsim")
}

/// Packages the FMUs into `OUT/fmus` and packs them with the treadmill system (`--system`,
/// default the one built in) and the paper's parameter sets into `ssp`.
fn pack_treadmill(args: &Args, ssp: &Path) -> Result<()> {
    let build = Build::from_flags(!args.no_build, false);
    treadmill::pack_treadmill(args.system.as_deref(), &args.out.join("fmus"), build, ssp)
}
