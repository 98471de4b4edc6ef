//! `legsim subject optimize --out DIR --seed N`: CMA-ES over the neuromuscular subject's reflex
//! gains (tools/subject, `legsim_subject::optimize`); `legsim subject walk`: one walk measured.
//!
//! `optimize` writes `DIR/gains.json` (the gains with their provenance: cost terms, weights,
//! bounds, seed, generations, final cost) and `DIR/history.csv` (the best cost after each
//! generation). The same seed and settings give the same gains bit for bit.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use legsim_subject::gait::evaluate;
use legsim_subject::optimize::{GainsFile, Settings, optimize, score};
use legsim_subject::walk::walk;
use neuromuscular_subject::reflex::Gains;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// Optimise the reflex and supraspinal gains with CMA-ES (all cores).
    Optimize(OptimizeArgs),
    /// Walk once and print the gait measures (JSON).
    Walk(WalkArgs),
    /// With --controller-set: the prosthetic ankle's late-stance response to one equilibrium
    /// changed by +-delta (strides 6-10, 40-60 %), decomposed into trunk, hip, knee and foot.
    Respond(RespondArgs),
}

#[derive(clap::Args, Debug)]
pub struct Common {
    /// Start (or walk) from this gains file (default: the published gains).
    #[arg(long, value_name = "GAINS.json")]
    pub gains: Option<PathBuf>,
    /// Belt speed, m/s.
    #[arg(long, default_value_t = 0.7)]
    pub speed: f64,
    /// Simulated seconds per walk.
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Body mass, kg.
    #[arg(long, default_value_t = 68.0)]
    pub body_mass: f64,
    /// Body height, m.
    #[arg(long, default_value_t = 1.70)]
    pub body_height: f64,
    /// Walk the plant's transfemoral amputee (subject = 2) with the ideal biological ankle
    /// (Schwartz Slow's moment plus a stiff PD on its angle over the gait phase).
    #[arg(long)]
    pub amputee: bool,
    /// Walk the amputee with the paper's controller in the loop instead of the ideal ankle: its
    /// tuned set A, B, C or D (its stride_period the --stride-period).
    #[arg(long, value_name = "SET")]
    pub controller_set: Option<legsim_subject::walk::PaperSet>,
    /// The amputee's first stride estimate, s (the plant's stride_period: the prosthetic knee's
    /// phase runs at it until the first stride is measured).
    #[arg(long, default_value_t = 1.3)]
    pub stride_period: f64,
    /// The body's largest substep, s (1 ms must be a whole number of them).
    #[arg(long, default_value_t = 2.5e-4)]
    pub substep: f64,
    /// With --controller-set: synchronise the controller's phase with the subject as `legsim
    /// demo` does (a warm-up of 6 strides at --stride-period; the walk then at the mean of its
    /// strides after the first 2).
    #[arg(long, requires = "controller_set")]
    pub synchronise: bool,
    /// With --controller-set: the controller's `eq_blend` (smooth equilibrium transitions, the
    /// demo's `_eq_blend` variants: 0.12); 0, the paper's switched equilibria.
    #[arg(long, requires = "controller_set", default_value_t = 0.0)]
    pub eq_blend: f64,
    /// With --controller-set: the controller's `phase_mode` (1: the state-based phase, the
    /// demo's `_phase_mode` variant); 0, the paper's time-based phase.
    #[arg(long, requires = "controller_set", default_value_t = 0)]
    pub phase_mode: i64,
}

#[derive(clap::Args, Debug)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub common: Common,
    /// Output directory (gains.json, history.csv).
    #[arg(long)]
    pub out: PathBuf,
    /// CMA-ES seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Generations at most.
    #[arg(long, default_value_t = 150)]
    pub generations: usize,
    /// Candidates per generation.
    #[arg(long, default_value_t = 16)]
    pub population: usize,
    /// Initial step in log space.
    #[arg(long, default_value_t = 0.125)]
    pub sigma: f64,
}

#[derive(clap::Args, Debug)]
pub struct WalkArgs {
    #[command(flatten)]
    pub common: Common,
}

#[derive(clap::Args, Debug)]
pub struct RespondArgs {
    #[command(flatten)]
    pub common: Common,
    /// The equilibrium changed: `theta_eq[I]`.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(0..4))]
    pub equilibrium: u8,
    /// The change, rad (walked +delta and -delta).
    #[arg(long, default_value_t = 0.1)]
    pub delta: f64,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Optimize(a) => run_optimize(a),
        Command::Walk(a) => run_walk(a),
        Command::Respond(a) => run_respond(a),
    }
}

fn start_gains(path: &Option<PathBuf>) -> Result<Gains> {
    match path {
        None => Ok(Gains::PUBLISHED),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let file: GainsFile = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a gains file", p.display()))?;
            Ok(file.gains)
        }
    }
}

/// Longest walk (s): an hour of walking; longer is no better a measure and ran unbounded.
pub const MAX_DURATION: f64 = 3600.0;
/// Most generations and candidates per generation: each candidate is a walk.
pub const MAX_GENERATIONS: usize = 10_000;
pub const POPULATION_RANGE: (usize, usize) = (4, 1000);
/// Largest initial step in log space (a factor e^4 = 55 per unit).
pub const MAX_SIGMA: f64 = 4.0;

/// Refuses values outside the bounds, by option, before anything is allocated: the body, the
/// belt, the stride estimate and the substep within the plant's own declared ranges (the walks
/// run the plant), the duration within [`MAX_DURATION`].
fn check_common(c: &Common) -> Result<()> {
    for (option, name, value) in [
        ("--speed", "belt_speed", c.speed),
        ("--body-mass", "body_mass", c.body_mass),
        ("--body-height", "body_height", c.body_height),
        ("--stride-period", "stride_period", c.stride_period),
        ("--substep", "max_substep", c.substep),
    ] {
        let (lo, hi) = legsim_subject::walk::plant_range(name)
            .with_context(|| format!("the plant has no {name}"))?;
        if !(value.is_finite() && value >= lo && value <= hi && value > 0.0) {
            bail!("{option} {value} is outside the plant's {name} range [{lo}, {hi}] (and > 0)");
        }
    }
    let per_ms = 1e-3 / c.substep;
    if (per_ms - per_ms.round()).abs() > 1e-9 {
        bail!(
            "--substep {}: 1 ms must be a whole number of substeps",
            c.substep
        );
    }
    if !(c.duration.is_finite() && c.duration > 0.0 && c.duration <= MAX_DURATION) {
        bail!("--duration {} is outside (0, {MAX_DURATION}] s", c.duration);
    }
    Ok(())
}

fn check_optimize(a: &OptimizeArgs) -> Result<()> {
    check_common(&a.common)?;
    if !(1..=MAX_GENERATIONS).contains(&a.generations) {
        bail!(
            "--generations {} is outside 1..={MAX_GENERATIONS}",
            a.generations
        );
    }
    let (lo, hi) = POPULATION_RANGE;
    if !(lo..=hi).contains(&a.population) {
        bail!("--population {} is outside {lo}..={hi}", a.population);
    }
    if !(a.sigma.is_finite() && a.sigma > 0.0 && a.sigma <= MAX_SIGMA) {
        bail!("--sigma {} is outside (0, {MAX_SIGMA}]", a.sigma);
    }
    Ok(())
}

fn settings(c: &Common, seed: u64) -> Settings {
    let mut s = Settings::paper(seed);
    s.walk.belt_speed = c.speed;
    s.walk.duration = c.duration;
    s.walk.body_mass = c.body_mass;
    s.walk.body_height = c.body_height;
    if c.amputee {
        s.walk.walker = legsim_subject::walk::Walker::Amputee;
    }
    if let Some(set) = c.controller_set {
        s.walk.walker = legsim_subject::walk::Walker::Paper(set);
    }
    s.walk.stride_period = c.stride_period;
    s.walk.synchronise = c.synchronise;
    s.walk.features = legsim_subject::walk::Features {
        eq_blend: c.eq_blend,
        phase_mode: c.phase_mode,
    };
    s.walk.substep = c.substep;
    s
}

/// The optimisation's inputs and outputs under the output rule (SECURITY.md): the start gains
/// file, and `gains.json`, `history.csv` in `--out`.
fn optimize_paths(a: &OptimizeArgs) -> legsim_cosim::output::Paths {
    let mut paths = legsim_cosim::output::Paths::new();
    if let Some(g) = &a.common.gains {
        paths.input("--gains", g);
    }
    paths.output_dir("--out", &a.out);
    for name in ["gains.json", "history.csv"] {
        paths.output(format!("{name} in --out"), a.out.join(name));
    }
    paths
}

fn run_optimize(a: OptimizeArgs) -> Result<()> {
    check_optimize(&a)?;
    let start = start_gains(&a.common.gains)?;
    let mut s = settings(&a.common, a.seed);
    s.generations = a.generations;
    s.population = a.population;
    s.sigma = a.sigma;
    optimize_paths(&a).check()?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let bar = indicatif::ProgressBar::new(s.generations as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} generations, {msg} [{elapsed_precise} < {eta}]",
        )
        .expect("a valid template"),
    );
    let mut history = String::from("generation,best_cost\n");
    // Without a terminal the bar draws nothing: a line every 10 generations instead.
    let logging = !std::io::IsTerminal::is_terminal(&std::io::stderr());
    let file = optimize(&start, &s, |g, best| {
        bar.set_position(g as u64);
        bar.set_message(format!("best cost {best:.4}"));
        let _ = writeln!(history, "{g},{best}");
        if logging && g % 10 == 0 {
            eprintln!("generation {g}/{}: best cost {best:.4}", s.generations);
        }
    })?;
    bar.finish();
    legsim_cosim::output::write_atomic(&a.out.join("history.csv"), history.as_bytes())?;
    let json = serde_json::to_string_pretty(&file)? + "\n";
    legsim_cosim::output::write_atomic(&a.out.join("gains.json"), json.as_bytes())?;
    println!(
        "cost {:.4} (start {:.4}) after {} generations, {} walks: {}",
        file.provenance.cost.total,
        file.provenance.start_cost.total,
        file.provenance.generations,
        file.provenance.evaluations,
        a.out.join("gains.json").display()
    );
    Ok(())
}

fn run_walk(a: WalkArgs) -> Result<()> {
    check_common(&a.common)?;
    let gains = start_gains(&a.common.gains)?;
    let s = settings(&a.common, 0);
    let trace = walk(&gains, &s.walk);
    let eval = evaluate(&trace, s.warm_up)?;
    let terms = score(&gains, &s);
    let out = serde_json::json!({
        "walk": s.walk,
        "stride_period_walked": trace.stride_period,
        "evaluation": eval,
        "cost": terms,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// Largest equilibrium change (rad): the controller's equilibria are bounded to +-30 deg.
pub const MAX_DELTA: f64 = 0.5;

fn run_respond(a: RespondArgs) -> Result<()> {
    check_common(&a.common)?;
    if a.common.controller_set.is_none() {
        bail!("respond needs --controller-set (the paper's controller is what it changes)");
    }
    if !(a.delta.is_finite() && a.delta > 0.0 && a.delta <= MAX_DELTA) {
        bail!("--delta {} is outside (0, {MAX_DELTA}] rad", a.delta);
    }
    let gains = start_gains(&a.common.gains)?;
    let s = settings(&a.common, 0);
    let r = legsim_subject::response::respond(&gains, &s.walk, a.equilibrium as usize, a.delta);
    let i = a.equilibrium;
    eprintln!(
        "theta_eq[{i}] +-{} rad at a {:.4} s stride; strides 6-10, 40-60 % (deg):",
        a.delta, r.stride_period
    );
    eprintln!("  walk      strides  end       ankle   trunk    hip  thigh   knee   foot");
    for w in &r.walks {
        let end = w
            .fell_at
            .map_or("walked".to_owned(), |t| format!("fell {t:.2}s"));
        match &w.late_stance {
            Some(l) => eprintln!(
                "  {:+.3}  {:>7}  {end:<9} {:6.2} {:6.2} {:6.2} {:6.2} {:6.2} {:6.2}",
                w.change, w.strides, l.ankle, l.trunk_pitch, l.hip, l.thigh, l.knee, l.foot
            ),
            None => eprintln!(
                "  {:+.3}  {:>7}  {end:<9} (strides 6-10 not walked)",
                w.change, w.strides
            ),
        }
    }
    for (label, d) in [("+delta", &r.up), ("-delta", &r.down)] {
        if let Some(d) = d {
            eprintln!(
                "  {label}: ankle {:+.2} = trunk {:+.2} - hip {:+.2} + knee {:+.2} + foot {:+.2} \
                 (thigh {:+.2})",
                d.ankle, d.trunk_pitch, d.hip, d.knee, d.foot, d.thigh
            );
        }
    }
    println!("{}", serde_json::to_string_pretty(&r)?);
    Ok(())
}
