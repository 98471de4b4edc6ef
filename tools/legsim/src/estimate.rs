//! `legsim estimate`: least-squares impedance estimation (crate `legsim-estimate`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::ValueEnum;
use legsim_estimate::{self as est, AngleUnit, Joint, Options, ReadOptions, ResultsTorque};
use serde_json::json;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum JointArg {
    Ankle,
    Knee,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TorqueArg {
    /// The torque on the ankle joint: plant.applied_torque + plant.stop_torque + J_r theta''
    /// (the reflected rotor inertia times the ankle's acceleration).
    Joint,
    /// plant.applied_torque: the drive's delivered torque plus the joint friction.
    Applied,
    /// controller.ankle_torque: the controller's command.
    Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AngleUnitArg {
    Rad,
    Deg,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Gait data: a CSV, generic (`gait_fraction,angle,torque[,velocity]`), Winter's
    /// `winter2009_reference_every3.csv` or the Schwartz normative data (detected by header); or
    /// OpenSim inverse-kinematics / inverse-dynamics results (`.sto`, `.mot`: detected by
    /// `endheader`) with `ankle_angle_r` (or `_l`, `knee_angle_*`) and its `_moment`, cut into
    /// gait cycles at heel strikes (--events, or a `*force_vy` column).
    #[arg(long)]
    pub data: PathBuf,
    /// OpenSim data: the side, r or l (default: the one the file has).
    #[arg(long, value_parser = ["r", "l"])]
    pub side: Option<String>,
    /// OpenSim data: the inverse-dynamics results (`*_moment` columns) if --data has none.
    #[arg(long, value_name = "FILE.sto")]
    pub moments: Option<PathBuf>,
    /// OpenSim data: a storage file with the vertical ground reaction (e.g. the external-loads
    /// `.mot`) if --data has none; heel strikes where it rises through 20 N.
    #[arg(long, value_name = "FILE.mot")]
    pub forces: Option<PathBuf>,
    /// OpenSim data: the vertical force column (default: the one `*force_vy` column).
    #[arg(long, value_name = "NAME")]
    pub strike_column: Option<String>,
    /// OpenSim data: heel-strike times (s) instead of a force column.
    #[arg(long, value_delimiter = ',', value_name = "T0,T1,...")]
    pub events: Option<Vec<f64>>,
    /// The paper's equilibrium set: A (0.13,0.40,0.63), B (0.40,0.63), C (0.63), D (none).
    #[arg(long, conflicts_with = "sections")]
    pub set: Option<String>,
    /// Interior section boundaries as gait fractions, e.g. `0.13,0.40,0.63`.
    #[arg(long, value_delimiter = ',')]
    pub sections: Option<Vec<f64>>,
    /// Joint: ankle (whole cycle) or knee (stance only, as the paper).
    #[arg(long, value_enum, default_value = "ankle")]
    pub joint: JointArg,
    /// Output params.json; the .ssv and .png are written next to it with the same stem.
    #[arg(long, default_value = "params.json")]
    pub out: PathBuf,
    /// Order of the stiffness polynomial.
    #[arg(long, default_value_t = 4)]
    pub order_k: usize,
    /// Order of the damping polynomial.
    #[arg(long, default_value_t = 4)]
    pub order_d: usize,
    /// End of stance as a gait fraction.
    #[arg(long, default_value_t = 0.63)]
    pub stance_end: f64,
    /// Bound on |delta tau / delta t| between consecutive samples (N.m per unit gait fraction).
    #[arg(long)]
    pub lipschitz: Option<f64>,
    /// Bounds on every equilibrium angle, rad: `LO,HI`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub theta_eq_bounds: Option<Vec<f64>>,
    /// Fix the equilibria (rad, one per section) and solve only the QP.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub theta_eq: Option<Vec<f64>>,
    /// Report the cost for polynomial orders 1..8 (K and D of the same order).
    #[arg(long)]
    pub order_sweep: bool,
    /// Unit of the generic format's angle and velocity columns.
    #[arg(long, value_enum, default_value = "rad")]
    pub angle_unit: AngleUnitArg,
    /// Stride duration (s) for differentiating the angle (default: the data set's own).
    #[arg(long)]
    pub stride_period: Option<f64>,
    /// Body mass (kg) for per-kg moments (Schwartz data).
    #[arg(long)]
    pub body_mass: Option<f64>,
    /// Schwartz speed group: VerySlow, Slow, Free, Fast, VeryFast.
    #[arg(long, default_value = "Free")]
    pub speed: String,
    /// Spacing of the K >= 0, D >= 0 grid over stance.
    #[arg(long, default_value_t = 1e-3)]
    pub grid_step: f64,
    /// Outer-search grid points per equilibrium (default by the number of sections).
    #[arg(long)]
    pub grid_points: Option<usize>,
    /// legsim results CSVs: the torque to fit. joint (default): the torque that acts on the
    /// ankle joint, plant.applied_torque + plant.stop_torque + J_r d(plant.ankle_velocity)/dt;
    /// applied: plant.applied_torque alone; command: controller.ankle_torque.
    #[arg(long, value_enum)]
    pub torque: Option<TorqueArg>,
    /// legsim results CSVs, --torque joint: the run's reflected rotor inertia at the ankle,
    /// kg.m^2 (default: the plant's declared default, rotor_inertia * transmission_ratio^2 =
    /// 0.05; a results CSV does not record the run's value).
    #[arg(long, value_name = "KG_M2")]
    pub reflected_inertia: Option<f64>,
    /// Compare with one of the paper's controller parameter sets (A_optimized, A_tuned, ...,
    /// D_tuned) as the controller evaluates it (its K and D clamped at 0): K, D and theta_eq
    /// per section, tuned and estimated, printed, in params.json (`compare`) and drawn in the
    /// PNG. For a results CSV of a run of that set.
    #[arg(long, value_name = "SET")]
    pub compare: Option<String>,
    /// Do not write the PNG.
    #[arg(long)]
    pub no_plot: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    check_numbers(&args)?;
    check_outputs(&args)?;
    let read = read_options(&args);
    let data = est::data::read_file(&args.data, &read)
        .with_context(|| format!("reading {}", args.data.display()))?;
    check_results_options(&args, &data)?;
    let opts = estimate_options(&args)?;
    let sweep = if args.order_sweep {
        Some(order_sweep(&data, &opts)?)
    } else {
        None
    };
    let law = args.compare.as_deref().map(paper_law).transpose()?;
    let estimate = est::estimate(&data, &opts)?;
    let comparison = law.as_ref().map(|law| compare(law, &estimate));
    write_outputs(&args, &estimate, sweep, law.as_ref(), comparison)?;
    print_summary(&estimate);
    if let Some(law) = &law {
        print_comparison(law, &estimate);
    }
    Ok(())
}

/// One of the paper's controller parameter sets, as the controller's law.
struct PaperLaw {
    name: String,
    law: impedance_controller::law::LawParameters,
}

impl PaperLaw {
    fn at(&self, s: f64) -> impedance_controller::law::Impedance {
        impedance_controller::law::impedance(&self.law, s)
    }
}

fn paper_law(name: &str) -> anyhow::Result<PaperLaw> {
    let set = impedance_controller::paper::paper_set(name).with_context(|| {
        let names: Vec<String> = impedance_controller::paper::paper_sets()
            .into_iter()
            .map(|s| s.name)
            .collect();
        format!("--compare {name:?}: not one of the paper's sets {names:?}")
    })?;
    let mut controller = impedance_controller::controller::Controller::default();
    set.apply_to(&mut controller)
        .map_err(|e| anyhow::anyhow!("--compare {name}: {e}"))?;
    Ok(PaperLaw {
        name: set.name,
        law: controller.law,
    })
}

/// Per section of the estimate: the means over its samples of the reference's and the
/// estimate's K and D, and of the reference's theta_eq, beside the estimated theta_eq.
fn compare(law: &PaperLaw, e: &est::Estimate) -> serde_json::Value {
    let sections = &e.impedance.sections;
    let ends = sections.ends();
    let rows: Vec<_> = (0..sections.count())
        .map(|j| {
            let t: Vec<f64> = e
                .data
                .t
                .iter()
                .copied()
                .filter(|&t| sections.index_of(t) == j)
                .collect();
            let mean = |f: &dyn Fn(f64) -> f64| {
                t.iter().map(|&t| f(t)).sum::<f64>() / t.len().max(1) as f64
            };
            json!({
                "from": if j == 0 { 0.0 } else { ends[j - 1] },
                "to": ends[j],
                "k_reference": mean(&|t| law.at(t).stiffness),
                "k_estimated": mean(&|t| e.impedance.stiffness(t)),
                "d_reference": mean(&|t| law.at(t).damping),
                "d_estimated": mean(&|t| e.impedance.damping(t)),
                "theta_eq_reference": mean(&|t| law.at(t).theta_eq),
                "theta_eq_estimated": e.impedance.theta_eq[j],
            })
        })
        .collect();
    json!({
        "set": law.name,
        "what": "per section of the estimate, the means over its samples of K (N.m/rad), D \
                 (N.m.s/rad) and the reference's theta_eq (rad), and the estimated theta_eq",
        "sections": rows,
    })
}

fn print_comparison(law: &PaperLaw, e: &est::Estimate) {
    let doc = compare(law, e);
    println!(
        "against {} (section means; reference / estimated):",
        law.name
    );
    for row in doc["sections"].as_array().into_iter().flatten() {
        let v = |key: &str| row[key].as_f64().unwrap_or(f64::NAN);
        println!(
            "  {:.2}-{:.2}: K {:.2} / {:.2} N.m/rad, D {:.3} / {:.3} N.m.s/rad, theta_eq {:.4} / {:.4} rad",
            v("from"),
            v("to"),
            v("k_reference"),
            v("k_estimated"),
            v("d_reference"),
            v("d_estimated"),
            v("theta_eq_reference"),
            v("theta_eq_estimated")
        );
    }
}

/// Accepted `--stride-period`, s: a human stride takes about 1 s.
const STRIDE_PERIOD_RANGE: (f64, f64) = (0.2, 10.0);

/// Accepted `--body-mass`, kg.
const BODY_MASS_RANGE: (f64, f64) = (1.0, 500.0);

/// Accepted `--reflected-inertia`, kg.m^2: the plant's own range of `reflected_inertia`
/// (prosthesis_plant::parameters, 0 to 2).
const REFLECTED_INERTIA_RANGE: (f64, f64) = (0.0, 2.0);

/// The numeric options the estimation library does not see before reading the data (the
/// library checks the rest: --stance-end, --grid-step, --grid-points, --theta-eq, ...).
fn check_numbers(args: &Args) -> anyhow::Result<()> {
    for (name, value, (lo, hi)) in [
        ("--stride-period", args.stride_period, STRIDE_PERIOD_RANGE),
        ("--body-mass", args.body_mass, BODY_MASS_RANGE),
        (
            "--reflected-inertia",
            args.reflected_inertia,
            REFLECTED_INERTIA_RANGE,
        ),
    ] {
        if let Some(v) = value
            && !(lo..=hi).contains(&v)
        {
            bail!("{name} {v} must be in [{lo}, {hi}]");
        }
    }
    if let Some(sections) = &args.sections
        && let Some(b) = sections.iter().find(|b| !(**b > 0.0 && **b < 1.0))
    {
        bail!("--sections: boundary {b} is not a gait fraction inside (0, 1)");
    }
    Ok(())
}

/// `--torque` and `--reflected-inertia` say which torque of a legsim results CSV to fit: on
/// other data they would be silently ignored, so they are refused, as is a rotor inertia for a
/// torque that has no rotor term.
fn check_results_options(args: &Args, data: &est::GaitData) -> anyhow::Result<()> {
    let results = data.format.starts_with("legsim results");
    if !results {
        for (name, given) in [
            ("--torque", args.torque.is_some()),
            ("--reflected-inertia", args.reflected_inertia.is_some()),
        ] {
            if given {
                bail!(
                    "{name} applies to a legsim results CSV only ({} is read as {})",
                    args.data.display(),
                    data.format
                );
            }
        }
    }
    if args.reflected_inertia.is_some()
        && !matches!(args.torque.unwrap_or(TorqueArg::Joint), TorqueArg::Joint)
    {
        bail!("--reflected-inertia applies to --torque joint only (the rotor's term)");
    }
    Ok(())
}

/// The output rule over `--data`, `--moments`, `--forces` and the outputs (`--out` and the
/// .ssv and .png beside it).
fn check_outputs(args: &Args) -> anyhow::Result<()> {
    let mut paths = legsim_cosim::output::Paths::new();
    paths.input("--data", &args.data);
    if let Some(moments) = &args.moments {
        paths.input("--moments", moments);
    }
    if let Some(forces) = &args.forces {
        paths.input("--forces", forces);
    }
    paths.output_with_side_files("--out", &args.out);
    let mut beside = vec![args.out.with_extension("ssv")];
    if !args.no_plot {
        beside.push(args.out.with_extension("png"));
    }
    for out in &beside {
        paths.output(format!("the output beside --out, {},", out.display()), out);
    }
    paths.check()
}

fn read_options(args: &Args) -> ReadOptions {
    ReadOptions {
        joint: match args.joint {
            JointArg::Ankle => Joint::Ankle,
            JointArg::Knee => Joint::Knee,
        },
        angle_unit: match args.angle_unit {
            AngleUnitArg::Rad => AngleUnit::Rad,
            AngleUnitArg::Deg => AngleUnit::Deg,
        },
        stride_period: args.stride_period,
        body_mass: args.body_mass,
        speed: Some(args.speed.clone()),
        opensim: est::opensim::OpenSimOptions {
            side: args.side.clone(),
            moments: args.moments.clone(),
            forces: args.forces.clone(),
            strike_column: args.strike_column.clone(),
            events: args.events.clone(),
        },
        results_torque: match args.torque.unwrap_or(TorqueArg::Joint) {
            TorqueArg::Joint => ResultsTorque::Joint,
            TorqueArg::Applied => ResultsTorque::Applied,
            TorqueArg::Command => ResultsTorque::Command,
        },
        reflected_inertia: args.reflected_inertia,
    }
}

fn estimate_options(args: &Args) -> anyhow::Result<Options> {
    let boundaries = match (&args.set, &args.sections) {
        (Some(set), None) => est::paper_set_boundaries(set)
            .with_context(|| format!("unknown --set {set:?}: expected A, B, C or D"))?,
        (None, Some(b)) => b.clone(),
        (None, None) => bail!("pass --set A|B|C|D or --sections T1,T2,..."),
        (Some(_), Some(_)) => unreachable!("clap rejects --set with --sections"),
    };
    let theta_eq_bounds = match args.theta_eq_bounds.as_deref() {
        None => est::DEFAULT_THETA_EQ_BOUNDS,
        Some([lo, hi]) => (*lo, *hi),
        Some(other) => bail!("--theta-eq-bounds takes LO,HI, got {other:?}"),
    };
    Ok(Options {
        boundaries,
        order_k: args.order_k,
        order_d: args.order_d,
        stance_end: args.stance_end,
        lipschitz: args.lipschitz,
        theta_eq_bounds,
        theta_eq: args.theta_eq.clone(),
        stance_only: matches!(args.joint, JointArg::Knee),
        grid_step: args.grid_step,
        grid_points: args.grid_points,
        ..Options::default()
    })
}

fn order_sweep(data: &est::GaitData, opts: &Options) -> anyhow::Result<serde_json::Value> {
    let results = est::order_sweep(data, opts, est::MAX_ORDER)?;
    println!("order  cost (N.m)  rmse (N.m)");
    let rows: Vec<_> = results
        .iter()
        .map(|(order, e)| {
            println!("{order:>5}  {:>10.4}  {:>10.4}", e.fit.cost, e.fit.rmse);
            json!({"order": order, "cost": e.fit.cost, "rmse": e.fit.rmse, "r2": e.fit.r2,
                   "theta_eq": e.impedance.theta_eq})
        })
        .collect();
    Ok(serde_json::Value::Array(rows))
}

fn print_summary(e: &est::Estimate) {
    println!("data: {}; torque: {}", e.data.format, e.data.torque_source);
    println!(
        "status {}  cost {:.4} N.m  rmse {:.4} N.m  r2 {:.4}  ({} QPs, {:.3} s)",
        e.status, e.fit.cost, e.fit.rmse, e.fit.r2, e.qp_solves, e.elapsed_s
    );
    println!(
        "theta_eq {:?} rad, sections {:?}",
        e.impedance.theta_eq,
        e.impedance.sections.ends()
    );
    println!("k {:?}", e.impedance.k);
    println!("d {:?}", e.impedance.d);
    println!(
        "min K {:.4e}, min D {:.4e} on a 1e-3 grid",
        e.k_min, e.d_min
    );
    for on in &e.at_bounds {
        println!("on a bound: {on}: the constraint, not the data, sets it");
    }
    if let Some(m) = &e.stance_means {
        println!(
            "stance means: K {:.4} +- {:.4} N.m/rad, D {:.4} +- {:.4} N.m.s/rad (1 SE, lower bounds)",
            m.stiffness, m.stiffness_se, m.damping, m.damping_se
        );
        for u in m.unidentified() {
            println!("not identified: {u}");
        }
    }
}

fn write_outputs(
    args: &Args,
    e: &est::Estimate,
    sweep: Option<serde_json::Value>,
    law: Option<&PaperLaw>,
    comparison: Option<serde_json::Value>,
) -> anyhow::Result<()> {
    let extra = json!({
        "data": args.data.display().to_string(),
        "set": args.set,
        "joint": format!("{:?}", args.joint).to_lowercase(),
        "angle_unit": format!("{:?}", args.angle_unit).to_lowercase(),
        "body_mass": args.body_mass,
        "speed": args.speed,
        // The torque fitted of a legsim results CSV (null for other data).
        "torque": e.data.format.starts_with("legsim results").then(|| {
            format!("{:?}", args.torque.unwrap_or(TorqueArg::Joint)).to_lowercase()
        }),
        "reflected_inertia": args.reflected_inertia,
        "order_sweep": sweep,
    });
    let mut doc = est::output::params_json(e, extra);
    if let (Some(c), Some(map)) = (comparison, doc.as_object_mut()) {
        map.insert("compare".into(), c);
    }
    write(&args.out, &serde_json::to_string_pretty(&doc)?)?;
    let name = args
        .out
        .file_stem()
        .map_or("params".into(), |s| s.to_string_lossy().into_owned());
    let ssv = est::output::ssv(e, &name).map_err(anyhow::Error::msg)?;
    write(&args.out.with_extension("ssv"), &ssv)?;
    if !args.no_plot {
        let png = args.out.with_extension("png");
        // A results CSV's torque is named: the same run gives different fits of each.
        let torque = if e.data.format.starts_with("legsim results") {
            let name = format!("{:?}", args.torque.unwrap_or(TorqueArg::Joint));
            format!(", {} torque", name.to_lowercase())
        } else {
            String::new()
        };
        let title = format!(
            "{} impedance, {}{torque} (RMSE {:.2} N.m)",
            format!("{:?}", args.joint).to_lowercase(),
            args.set
                .as_deref()
                .map_or("custom sections".into(), |s| format!("set {s}")),
            e.fit.rmse
        );
        let (k, d, q) = (
            |t: f64| law.map_or(0.0, |l| l.at(t).stiffness),
            |t: f64| law.map_or(0.0, |l| l.at(t).damping),
            |t: f64| law.map_or(0.0, |l| l.at(t).theta_eq),
        );
        let reference = law.map(|l| est::plot::Reference {
            label: &l.name,
            stiffness: &k,
            damping: &d,
            theta_eq: &q,
        });
        legsim_figure::png::write_atomic(&png, est::plot::SIZE, |root| {
            est::plot::draw_against(e, reference.as_ref(), root, &title).map_err(anyhow::Error::msg)
        })?;
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    legsim_cosim::output::write_atomic(path, text.as_bytes())
}
