//! `legsim sweep SYSTEM.ssp --grid INSTANCE.NAME=LO:HI:STEP ... --out runs.csv` and
//! `legsim sweep merge A.csv B.csv ... --out all.csv` (see tools/sweep/README.md).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_cosim::output::Paths;
use legsim_sweep::plot::{SweepTable, plot};
use legsim_sweep::{Grid, Metric, Shard, Sweep, merge, runs::abbreviate};

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    #[command(flatten)]
    pub run: SweepArgs,
}

#[derive(clap::Subcommand, Debug)]
pub enum SweepCommand {
    /// Join the runs.csv files of shards: same header, sorted by run index, no run missing.
    Merge(MergeArgs),
    /// Draw a metric of a runs.csv: a heat map over two swept parameters, a line over one.
    Plot(PlotArgs),
}

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The sweep's runs.csv (a merged one, or one shard's).
    #[arg(value_name = "RUNS.csv")]
    pub runs: PathBuf,
    /// The metric to draw (default: peak_push_off_power_w, else the first metric column).
    #[arg(long, value_name = "NAME")]
    pub metric: Option<String>,
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The shard files.
    #[arg(required = true, value_name = "RUNS.csv")]
    pub inputs: Vec<PathBuf>,
    #[arg(long, value_name = "ALL.csv")]
    pub out: PathBuf,
    /// Number of runs of the grid (default: the largest run index found + 1).
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// Write the merge even if runs are missing (they are listed on stderr).
    #[arg(long)]
    pub allow_missing: bool,
    /// Also write the merged table as Apache Parquet.
    #[arg(long, value_name = "ALL.parquet")]
    pub parquet: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The system: an .ssp archive, an unpacked SSP directory or a SystemStructure.ssd.
    #[arg(required = true)]
    pub system: Option<PathBuf>,
    /// A swept parameter: INSTANCE.NAME=LO:HI:STEP (HI included), NAME=V or NAME=V1,V2,...
    #[arg(
        long = "grid",
        value_name = "INSTANCE.NAME=LO:HI:STEP",
        required = true
    )]
    pub grid: Vec<String>,
    /// A metric column (repeatable; default: all).
    #[arg(long = "metric", value_name = "NAME")]
    pub metrics: Vec<String>,
    #[command(flatten)]
    pub run: crate::run_args::RunArgs,
    /// Complete strides, counted from the end, the metrics average over.
    #[arg(long, default_value_t = 15)]
    pub average_last: usize,
    /// Runs in parallel (default: one per core; at most 256, never more than the runs).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only shard I of N: the run indices r with r % N == I - 1.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// After the sweep, also write runs.csv as Apache Parquet (runs.csv stays: resume, merge).
    #[arg(long, value_name = "RUNS.parquet")]
    pub parquet: Option<PathBuf>,
    /// After the sweep, draw a metric to this PNG (heat map for two swept parameters).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// The metric --plot draws (default: the first --metric, else peak_push_off_power_w).
    #[arg(long, value_name = "NAME")]
    pub plot_metric: Option<String>,
    /// runs.csv: one row per run; an existing file of the same sweep is resumed (the fixed
    /// options it was computed with are in RUNS.csv.options.json and must match).
    #[arg(long, value_name = "RUNS.csv")]
    pub out: Option<PathBuf>,
    /// Start over: drop the rows of an existing --out computed with other fixed options
    /// (--param, --parameter-set, --stop-time, --step, --average-last).
    #[arg(long)]
    pub restart: bool,
    /// The runs' protocol: `auto` is the paper's, as `legsim demo` runs it (20 strides of 1.3
    /// s at 0.7 m/s, the 68 kg subject, the plant's seeded variability; each parameter printed),
    /// on the paper's treadmill, and the system's own defaults on any other system.
    #[arg(long, value_enum, default_value_t = crate::protocol::Choice::Auto)]
    pub protocol: crate::protocol::Choice,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Some(SweepCommand::Merge(m)) => run_merge(m),
        Some(SweepCommand::Plot(p)) => run_plot(&p.runs, p.metric.as_deref(), &p.out),
        None => run_sweep(args.run),
    }
}

fn run_sweep(args: SweepArgs) -> Result<()> {
    let system = args.system.context("the system is required")?;
    let Some(out) = args.out else {
        bail!("--out RUNS.csv is required");
    };
    let mut paths = sweep_paths(&system, &out, args.parquet.as_deref(), args.plot.as_deref());
    args.run.partner.inputs(&mut paths);
    paths.check()?;
    // The analysis would quietly average one stride for 0; the demo refuses it too.
    if args.average_last == 0 {
        bail!("--average-last 0: the metrics average at least 1 stride");
    }
    let grid = Grid::parse(&args.grid)?;
    let varied = grid.axes.iter().filter(|a| a.values.len() > 1).count();
    if args.plot.is_some() && varied > 2 {
        bail!("--plot draws one or two varied parameters; this sweep varies {varied}");
    }
    let metrics = if args.metrics.is_empty() {
        Metric::ALL.to_vec()
    } else {
        args.metrics
            .iter()
            .map(|m| m.parse())
            .collect::<Result<Vec<Metric>>>()?
    };
    let mut base = args.run.batch_options()?;
    legsim_cosim::check_options(&base)?;
    let package = legsim_cosim::Package::open(&system)
        .with_context(|| format!("cannot open the system {}", system.display()))?;
    crate::protocol::apply(args.protocol, &package, &mut base, "sweep")?;
    drop(package);
    let sweep = Sweep {
        system,
        grid,
        metrics,
        average_last: args.average_last,
        base,
        jobs: args.jobs,
        shard: args.shard.unwrap_or(Shard::ALL),
        progress: true,
    };
    let report = legsim_sweep::resume::run_resumable(&sweep, &out, args.restart)?;
    eprintln!(
        "legsim sweep: {} runs in the grid, {} in shard {}; {} already done, {} run ({} failed) \
         on {} threads in {:.1} s ({:.2} runs/s) -> {}",
        report.total,
        report.in_shard,
        sweep.shard,
        report.skipped,
        report.ran,
        report.failed,
        report.threads,
        report.elapsed.as_secs_f64(),
        report.runs_per_second(),
        out.display()
    );
    if report.ran > 0 && report.failed == report.ran {
        // The first run's reason names what to change (e.g. a --stop-time before the start);
        // a device or FIFO --out is not read back for it.
        let first = (!legsim_cosim::output::is_special(&out))
            .then(|| legsim_sweep::runs::first_failure(&out))
            .flatten()
            .map(|(run, e)| format!("; run {run}: {e}"))
            .unwrap_or_default();
        bail!(
            "every one of the {} runs failed{first} (the error column of {} has each run's \
             reason)",
            report.ran,
            out.display()
        );
    }
    if let Some(parquet) = &args.parquet {
        legsim_sweep::parquet::write(&out, parquet)?;
        eprintln!("legsim sweep: -> {}", parquet.display());
    }
    if let Some(png) = &args.plot {
        // Without --metric every metric is computed, and the first (strides_used) is the same
        // in every run: the table's default is then a gait metric.
        let chosen = (!args.metrics.is_empty()).then(|| sweep.metrics[0].name());
        let metric = args.plot_metric.as_deref().or(chosen);
        run_plot(&out, metric, png)?;
    }
    Ok(())
}

/// The sweep's inputs and outputs under the output rule: `--out` is read back for resuming,
/// `--parquet` and `--plot` (a device or FIFO `--out` is written through and then cannot be),
/// and its sidecar `RUNS.csv.options.json` is an output too.
fn sweep_paths(system: &Path, out: &Path, parquet: Option<&Path>, plot: Option<&Path>) -> Paths {
    let mut paths = Paths::new();
    paths.input("the system", system);
    if parquet.is_some() || plot.is_some() {
        paths.output_read_back("--out", out);
    } else {
        paths.output("--out", out);
    }
    if !legsim_cosim::output::is_special(out) {
        paths.output(
            "the options record beside --out,",
            legsim_sweep::resume::options_path(out),
        );
    }
    if let Some(parquet) = parquet {
        paths.output("--parquet", parquet);
    }
    if let Some(png) = plot {
        paths.output("--plot", png);
    }
    paths
}

fn run_plot(runs: &Path, metric: Option<&str>, out: &Path) -> Result<()> {
    Paths::new()
        .input("RUNS.csv", runs)
        .output("--out", out)
        .check()?;
    let table = SweepTable::read(runs, metric)?;
    plot(&table, out)?;
    eprintln!(
        "legsim sweep: {} of {} runs -> {}",
        table.metric,
        table.rows.len(),
        out.display()
    );
    Ok(())
}

fn run_merge(args: MergeArgs) -> Result<()> {
    let mut paths = Paths::new();
    for input in &args.inputs {
        paths.input("RUNS.csv", input);
    }
    match &args.parquet {
        // The Parquet copy is made from the merged CSV, read back.
        Some(parquet) => paths
            .output_read_back("--out", &args.out)
            .output("--parquet", parquet),
        None => paths.output("--out", &args.out),
    };
    paths.check()?;
    let report = merge(&args.inputs, &args.out, args.runs, args.allow_missing)?;
    if !report.duplicates.is_empty() {
        eprintln!(
            "legsim sweep merge: {} identical duplicate rows written once (runs {})",
            report.duplicates.len(),
            abbreviate(&report.duplicates)
        );
    }
    if !report.missing.is_empty() {
        eprintln!(
            "legsim sweep merge: {} runs missing: {}",
            report.missing.len(),
            abbreviate(&report.missing)
        );
    }
    eprintln!(
        "legsim sweep merge: {} runs ({} failed) from {} files -> {}",
        report.runs,
        report.failed,
        args.inputs.len(),
        args.out.display()
    );
    if let Some(parquet) = &args.parquet {
        legsim_sweep::parquet::write(&args.out, parquet)?;
        eprintln!("legsim sweep merge: -> {}", parquet.display());
    }
    Ok(())
}
