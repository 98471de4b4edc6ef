//! `legsim tune SYSTEM.ssp --tune INSTANCE.NAME=LO:HI[:START] ... --out DIR`: Nelder-Mead
//! tuning of parameters against Winter's gait or the paper's criterion (see
//! tools/sweep/README.md and `legsim_sweep::tune`).
//!
//! Writes `DIR/history.csv` (every evaluation, as it finishes), `DIR/tuned_INSTANCE.ssv`
//! (the best parameters of each instance, as a parameter set named `tuned`) and `DIR/tune.json`.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use legsim_cosim::Package;
use legsim_sweep::tune::{Bound, Criterion, Reference, Target, Tune, WINTER_BODY_MASS};
use legsim_sweep::tuned;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetKind {
    /// Winter's ankle angle and torque (torque scaled by body mass), or --reference FILE.
    Winter,
    /// The paper's criterion: mid-stance dorsiflexion and swing clearance.
    Criterion,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The system: an .ssp archive, an unpacked SSP directory or a SystemStructure.ssd.
    pub system: PathBuf,
    /// A tuned parameter and its bounds: INSTANCE.NAME=LO:HI or INSTANCE.NAME=LO:HI:START.
    #[arg(
        long = "tune",
        value_name = "INSTANCE.NAME=LO:HI[:START]",
        required = true
    )]
    pub tune: Vec<Bound>,
    /// What the objective compares the gait with.
    #[arg(long, value_enum, default_value_t = TargetKind::Winter)]
    pub target: TargetKind,
    /// Reference gait CSV in the layout of data/winter2009_reference_every3.csv (default:
    /// Winter's trial, built in).
    #[arg(long, value_name = "FILE.csv")]
    pub reference: Option<PathBuf>,
    /// Body mass of the reference's subject, kg.
    #[arg(long, default_value_t = WINTER_BODY_MASS)]
    pub reference_mass: f64,
    /// Body mass of the simulated subject, kg (the reference torque is scaled by it).
    #[arg(long, default_value_t = 68.0)]
    pub body_mass: f64,
    /// Weight of the angle term (winter target).
    #[arg(long, default_value_t = 1.0)]
    pub weight_angle: f64,
    /// Weight of the torque term (winter target).
    #[arg(long, default_value_t = 1.0)]
    pub weight_torque: f64,
    /// Target peak stance dorsiflexion in degrees (criterion target).
    #[arg(long, default_value_t = 10.0)]
    pub dorsiflexion_deg: f64,
    /// Least swing foot clearance in m (criterion target).
    #[arg(long, default_value_t = 0.01)]
    pub clearance: f64,
    #[command(flatten)]
    pub run: crate::run_args::RunArgs,
    /// Complete strides, counted from the end, the analysis averages over.
    #[arg(long, default_value_t = 15)]
    pub average_last: usize,
    /// The runs' protocol: `auto` is the paper's, as `legsim demo` runs it, on the paper's
    /// treadmill (each parameter printed), the system's own defaults on any other system.
    #[arg(long, value_enum, default_value_t = crate::protocol::Choice::Auto)]
    pub protocol: crate::protocol::Choice,
    /// Nelder-Mead iterations at most (0..=10000; 0 evaluates the start only).
    #[arg(long, default_value_t = 40)]
    pub max_iters: u64,
    /// Stop when the SD of the simplex's objective values is below this.
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// Output directory: history.csv, tuned_INSTANCE.ssv, tune.json.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Body masses (`--body-mass`, `--reference-mass`) accepted, kg: those of `legsim estimate`.
const BODY_MASS_RANGE: std::ops::RangeInclusive<f64> = 1.0..=500.0;
/// The most Nelder-Mead iterations `--max-iters` accepts: each runs a co-simulation or more,
/// and the simplex of a few parameters has converged long before.
pub const MAX_ITERS: u64 = 10_000;

/// The numeric options, each refused by name: a NaN or infinite mass or weight made every
/// objective NaN, which surfaced as "every evaluation failed" after all the runs.
fn check_numbers(args: &Args) -> Result<()> {
    for (option, mass) in [
        ("--body-mass", args.body_mass),
        ("--reference-mass", args.reference_mass),
    ] {
        if !BODY_MASS_RANGE.contains(&mass) {
            bail!("{option} {mass} kg is outside [1, 500] kg");
        }
    }
    for (option, weight) in [
        ("--weight-angle", args.weight_angle),
        ("--weight-torque", args.weight_torque),
    ] {
        if !(weight.is_finite() && weight >= 0.0) {
            bail!("{option} {weight} must be finite and >= 0");
        }
    }
    if !(args.dorsiflexion_deg.is_finite() && args.dorsiflexion_deg.abs() <= 90.0) {
        bail!(
            "--dorsiflexion-deg {} must lie in [-90, 90] deg",
            args.dorsiflexion_deg
        );
    }
    if !(0.0..=1.0).contains(&args.clearance) {
        bail!("--clearance {} m must lie in [0, 1] m", args.clearance);
    }
    if args.average_last == 0 {
        bail!("--average-last 0: the analysis averages at least 1 stride");
    }
    // 0 is useful: it evaluates the start point only (to reproduce a tuned result).
    if args.max_iters > MAX_ITERS {
        bail!("--max-iters {} is outside 0..={MAX_ITERS}", args.max_iters);
    }
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        bail!("--tolerance {} must be finite and >= 0", args.tolerance);
    }
    Ok(())
}

fn target(args: &Args) -> Result<Target> {
    check_numbers(args)?;
    Ok(match args.target {
        TargetKind::Winter => {
            let mut r = match &args.reference {
                None if args.reference_mass == WINTER_BODY_MASS => {
                    Reference::winter(args.body_mass)?
                }
                None => bail!("--reference-mass applies to a --reference file"),
                Some(path) => Reference::from_winter_csv(
                    std::fs::File::open(path)
                        .with_context(|| format!("cannot open {}", path.display()))?,
                    args.reference_mass,
                    args.body_mass,
                )
                .with_context(|| format!("reference {}", path.display()))?,
            };
            if args.weight_angle + args.weight_torque == 0.0 {
                bail!("--weight-angle and --weight-torque must not both be 0");
            }
            r.weight_angle = args.weight_angle;
            r.weight_torque = args.weight_torque;
            Target::Reference(r)
        }
        TargetKind::Criterion => Target::Criterion(Criterion {
            dorsiflexion_rad: args.dorsiflexion_deg.to_radians(),
            clearance_m: args.clearance,
        }),
    })
}

/// The tuning's inputs and outputs under the output rule: the files it writes into `--out`
/// (`history.csv`, `tune.json`, a `tuned_INSTANCE.ssv` per tuned instance).
fn tune_paths(args: &Args, tune: &Tune) -> legsim_cosim::output::Paths {
    let mut paths = legsim_cosim::output::Paths::new();
    paths.input("the system", &args.system);
    args.run.partner.inputs(&mut paths);
    if let Some(reference) = &args.reference {
        paths.input("--reference", reference);
    }
    paths.output_dir("--out", &args.out);
    for name in ["history.csv", "tune.json"] {
        paths.output(format!("{name} in --out"), args.out.join(name));
    }
    let instances: std::collections::BTreeSet<&str> = tune
        .bounds
        .iter()
        .filter_map(|b| b.name.split_once('.').map(|(i, _)| i))
        .collect();
    for instance in instances {
        let name = format!("tuned_{instance}.ssv");
        paths.output(format!("{name} in --out"), args.out.join(&name));
    }
    paths
}

pub fn run(args: Args) -> Result<()> {
    let tune = Tune {
        system: args.system.clone(),
        bounds: args.tune.clone(),
        target: target(&args)?,
        base: args.run.batch_options()?,
        average_last: args.average_last,
        max_iters: args.max_iters,
        tolerance: args.tolerance,
        progress: true,
    };
    legsim_cosim::check_options(&tune.base)?;
    let package = Package::open(&args.system)
        .with_context(|| format!("cannot open the system {}", args.system.display()))?;
    let mut tune = tune;
    crate::protocol::apply(args.protocol, &package, &mut tune.base, "tune")?;
    tuned::check_names(&tune, &package)?;
    tune_paths(&args, &tune).check()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let history_path = args.out.join("history.csv");
    let report = tuned::run_with_history(&tune, &history_path)?;
    let sets = tuned::tuned_sets(
        &package,
        args.run.parameter_set.as_deref(),
        &args.run.params.params,
        &tune,
        &report,
    )?;
    let ssvs = tuned::write_tuned_sets(&args.out, &sets)?;
    tuned::write_tune_json(&args.out.join("tune.json"), &tune, &report)?;
    let best = &report.best;
    let failed = report.history.iter().filter(|e| e.error.is_some()).count();
    eprintln!(
        "legsim tune: {} evaluations ({failed} failed), {} iterations in {:.1} s; stopped: {}",
        report.history.len(),
        report.iterations,
        report.elapsed.as_secs_f64(),
        report.termination
    );
    println!(
        "best objective {} at evaluation {}:",
        best.objective, best.index
    );
    for (b, v) in tune.bounds.iter().zip(&best.params) {
        let on = b.active(*v).map_or_else(String::new, |(side, limit)| {
            format!(
                "  (on its {} bound {limit}: the optimum may lie beyond it; widen --tune)",
                side.name()
            )
        });
        println!("  {} = {v}{on}", b.name);
    }
    for (name, v) in tune.target.term_names().iter().zip(&best.terms) {
        println!("  ({name} = {v})");
    }
    let files: Vec<String> = ssvs.iter().map(|p| p.display().to_string()).collect();
    println!(
        "wrote {}, {}, {}",
        history_path.display(),
        files.join(", "),
        args.out.join("tune.json").display()
    );
    Ok(())
}
