//! `legsim demo`: the paper's treadmill experiment in co-simulation. For each tuned set it runs
//! controller + plant for a number of strides into `results_<set>.csv`, then analyses the gait
//! cycle (`summary.json`), tests the paper's findings (table on stdout and in the summary) and
//! draws `gait_cycle.png`; `gait_cycle.csv` holds the mean and SD curves behind the figure.

mod analysis;
mod animate;
mod beyond;
mod export;
mod findings;
mod plot;
mod report;
mod simulate;
mod summary;
pub(crate) mod table;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;

use analysis::GaitCycle;
use findings::{Finding, Summaries};
use table::Table;

/// The paper's protocol (data/paper_parameter_sets.json `experiment`).
pub const BELT_SPEED: f64 = 0.7;
pub const STRIDE_PERIOD: f64 = 1.3;
pub const STEP: f64 = 0.001;
/// The paper's subject's mass (`experiment.subject_mass_kg`), kg: passed to the plant
/// explicitly, and the body mass and weight the report normalises the kinetics by.
pub const BODY_MASS: f64 = 68.0;
/// The paper's subject's height (`experiment.subject_height_m`), m: passed to the plant
/// explicitly, and the height of the report's non-dimensional speed.
pub const BODY_HEIGHT: f64 = 1.70;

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
    /// default: examples/treadmill of the source tree.
    #[arg(long, value_name = "DIR")]
    pub system: Option<PathBuf>,
    /// Override a parameter of every run, INSTANCE.NAME=VALUE (repeatable), after the
    /// protocol's own (e.g. `--param plant.residual_limb=0` for the prescribed residual limb).
    #[arg(long = "param", value_name = "INSTANCE.NAME=VALUE")]
    pub params: Vec<String>,
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    if !args.from_csv {
        simulate::run_sets(&args)?;
    }
    let Analysed {
        cycles,
        variant_cycles,
        phase_rms,
        reports,
    } = analyse_sets(&args)?;
    let summarise = |cycles: &BTreeMap<String, GaitCycle>| -> Summaries {
        cycles
            .iter()
            .map(|(name, cycle)| {
                let mut summary = summary::summarise(name, cycle);
                summary.plant_report = reports.get(name).copied();
                (name.clone(), summary)
            })
            .collect()
    };
    let summaries = summarise(&cycles);
    let variants = summarise(&variant_cycles);
    let mut findings = findings::evaluate(&summaries);
    if !args.paper_only {
        findings.push(beyond::smooth_transitions(
            &summaries,
            &variants,
            &cycles,
            &variant_cycles,
        ));
        findings.push(beyond::state_phase(&phase_rms));
    }
    print!("{}", summary_table(&summaries));
    println!();
    let report_rows: Vec<_> = summaries
        .iter()
        .chain(&variants)
        .filter_map(|(name, s)| Some((name.as_str(), s.plant_report.as_ref()?)))
        .collect();
    print!(
        "{}",
        report::table(report_rows, report::normative_group(&args.params))
    );
    println!();
    print!("{}", findings::table(&findings));
    write_summary(&args, &summaries, &variants, &findings)?;
    export::write_gait_cycle_csv(&args.out.join("gait_cycle.csv"), &cycles)?;
    let series: Vec<plot::Series> = cycles
        .iter()
        .map(|(set, cycle)| plot::Series { set, cycle })
        .collect();
    let png = args.out.join("gait_cycle.png");
    plot::gait_cycle_png(&png, &series)?;
    export_opensim(&args, cycles.keys())?;
    println!(
        "\nwrote {}, {}, {}",
        args.out.join("summary.json").display(),
        args.out.join("gait_cycle.csv").display(),
        png.display()
    );
    animate::write_stride_figures(&args.out, &args.set, &args.params)?;
    Ok(())
}

/// Each set's run as OpenSim files in `OUT/opensim/` (crate::opensim): the model with the
/// protocol's body, its motion and ground reaction.
fn export_opensim<'a>(args: &Args, sets: impl Iterator<Item = &'a String>) -> Result<()> {
    let mut params = vec![
        format!("plant.body_mass={BODY_MASS}"),
        format!("plant.body_height={BODY_HEIGHT}"),
    ];
    params.extend(args.params.iter().cloned());
    let dir = args.out.join("opensim");
    for set in sets {
        let results = results_path(&args.out, set);
        if let Some(column) = crate::opensim::missing_output(&results)? {
            eprintln!(
                "legsim demo: warning: no OpenSim export: {} has no column `{column}`",
                results.display()
            );
            return Ok(());
        }
        crate::opensim::export_run(&results, &params, &dir, set)
            .with_context(|| format!("OpenSim export of set {set}"))?;
    }
    println!(
        "wrote OpenSim model, motion and ground reaction of each set to {}",
        dir.display()
    );
    Ok(())
}

/// The most strides `--strides` and `--average-last` accept: 50 times the paper's 20, 1300 s
/// simulated per run (seconds of computing each); more is no better an average, and an
/// unbounded count ran for days.
pub const MAX_STRIDES: usize = 1000;

fn validate(args: &Args) -> Result<()> {
    if args.set.is_empty() {
        bail!("--set names no parameter set");
    }
    for (option, value) in [
        ("--strides", args.strides),
        ("--average-last", args.average_last),
    ] {
        if !(1..=MAX_STRIDES).contains(&value) {
            bail!("{option} {value} is outside 1..={MAX_STRIDES}");
        }
    }
    Ok(())
}

pub fn results_path(out: &Path, set: &str) -> PathBuf {
    out.join(format!("results_{set}.csv"))
}

/// The analysed runs: gait cycles of the paper's sets and of the variants, every run's
/// RMS phase error and every run's report on the plant (demo/report.rs).
struct Analysed {
    cycles: BTreeMap<String, GaitCycle>,
    variant_cycles: BTreeMap<String, GaitCycle>,
    phase_rms: BTreeMap<String, f64>,
    reports: BTreeMap<String, legsim_gait::report::PlantReport>,
}

/// The sets, then the variants (demo/beyond.rs) whose results exist (they are optional with
/// `--from-csv`).
fn analyse_sets(args: &Args) -> Result<Analysed> {
    let variants = beyond::variants_of(&args.set)
        .filter(|_| !args.paper_only)
        .map(|v| v.name.to_string())
        .filter(|name| !args.from_csv || results_path(&args.out, name).is_file());
    let mut analysed = Analysed {
        cycles: BTreeMap::new(),
        variant_cycles: BTreeMap::new(),
        phase_rms: BTreeMap::new(),
        reports: BTreeMap::new(),
    };
    for name in args.set.iter().cloned().chain(variants) {
        let path = results_path(&args.out, &name);
        let table = Table::read_csv(&path)?;
        let cycle = analysis::analyse(&table, args.average_last)
            .with_context(|| format!("gait-cycle analysis of {}", path.display()))?;
        if cycle.strides_used < args.average_last {
            eprintln!(
                "legsim demo: warning: {name}: only {} complete strides, averaging all of them",
                cycle.strides_used
            );
        }
        let group = report::normative_group(&args.params);
        let plant_report = report::report(&table, args.average_last, group)
            .with_context(|| format!("plant report of {}", path.display()))?;
        analysed.reports.insert(name.clone(), plant_report);
        if let Some(rms) = beyond::phase_rms(&table, args.average_last) {
            analysed.phase_rms.insert(name.clone(), rms);
        }
        let into = if args.set.contains(&name) {
            &mut analysed.cycles
        } else {
            &mut analysed.variant_cycles
        };
        into.insert(name, cycle);
    }
    Ok(analysed)
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    metadata: Metadata,
    sets: &'a Summaries,
    /// The runs with a feature beyond the paper (demo/beyond.rs), same fields as `sets`.
    variants: &'a Summaries,
    findings: &'a [Finding],
}

#[derive(Serialize)]
struct Metadata {
    tool: String,
    source: &'static str,
    sets: Vec<String>,
    strides_simulated: Option<usize>,
    average_last: usize,
    belt_speed_m_per_s: f64,
    stride_period_s: f64,
    step_s: f64,
    conventions: &'static str,
    windows: &'static str,
    jump_index: &'static str,
    jump_threshold: f64,
    /// Every run's parameters beyond the protocol (`--param`), in order.
    params: Vec<String>,
    /// The subject and the normative gait of each run's `plant_report`.
    normative_reference: report::NormativeReference,
}

fn write_summary(
    args: &Args,
    sets: &Summaries,
    variants: &Summaries,
    findings: &[Finding],
) -> Result<()> {
    let file = SummaryFile {
        metadata: Metadata {
            tool: format!("legsim {}", env!("CARGO_PKG_VERSION")),
            source: if args.from_csv {
                "existing results CSV files"
            } else {
                "co-simulation"
            },
            sets: args.set.clone(),
            strides_simulated: (!args.from_csv).then_some(args.strides),
            average_last: args.average_last,
            belt_speed_m_per_s: BELT_SPEED,
            stride_period_s: STRIDE_PERIOD,
            step_s: STEP,
            conventions: "SI units; angle + = dorsiflexion (rad); torque + = plantarflexor \
                          moment (N.m, plant.applied_torque); power + = generation (W); \
                          phases in % of the gait cycle from the prescribed heel strike \
                          (plant.gait_phase), values from the mean curve of the strides used",
            windows: "stance 0-63 %, loading 0-15 %, terminal stance 30-63 %, push-off angle \
                      50-75 %, push-off power 40-70 %, swing 63-100 %, early swing 63-75 %",
            jump_index: "|T(p+1.5) - T(p-1.5) - 3 m| / median |d| of the flanks, with p = \
                         where the controller phase passes the switch (% of the true cycle), \
                         d = per-% changes of the mean torque within 5 % beyond the window on \
                         either side, m = their median",
            jump_threshold: findings::JUMP_THRESHOLD,
            params: args.params.clone(),
            normative_reference: report::normative_reference(report::normative_group(&args.params)),
        },
        sets,
        variants,
        findings,
    };
    let path = args.out.join("summary.json");
    let text = serde_json::to_string_pretty(&file)?;
    legsim_cosim::output::write_atomic(&path, (text + "\n").as_bytes())
}

/// The headline numbers per set, in the units customary for gait plots.
fn summary_table(sets: &Summaries) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "set  strides  stance DF (deg @%)  push-off PF (deg @%)  swing DF (deg)  peak torque (N.m @%)  \
         jump 13/40 %  push-off power (W)  angle SD (deg)"
    );
    for s in sets.values() {
        let (k, t, p) = (&s.kinematics, &s.kinetics, &s.power);
        let _ = writeln!(
            out,
            "{:<3}  {:>7}  {:>10.1} @{:>3.0}     {:>10.1} @{:>3.0}      {:>10.1}      {:>10.1} @{:>3.0}        {:>5.1}/{:<5.1}  {:>14.1}      {:>10.2}",
            s.set,
            s.strides_used,
            k.peak_stance_dorsiflexion_rad.to_degrees(),
            k.peak_stance_dorsiflexion_percent,
            k.push_off_plantarflexion_rad.to_degrees(),
            k.push_off_plantarflexion_percent,
            k.peak_swing_dorsiflexion_rad.to_degrees(),
            t.peak_torque_nm,
            t.peak_torque_percent,
            t.jump_foot_drop.index,
            t.jump_heel_off.index,
            p.peak_push_off_w,
            s.variability.mean_angle_sd_rad.to_degrees(),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analyses_existing_csvs_end_to_end() {
        let dir = tempfile::tempdir().unwrap();
        for (set, step) in [("A", 6.0), ("B", 0.0)] {
            let table = analysis::tests::synthetic_table(6, step);
            table::tests::write_csv(&table, &results_path(dir.path(), set));
        }
        let args = Args {
            out: dir.path().to_owned(),
            set: vec!["A".into(), "B".into()],
            strides: 6,
            average_last: 15,
            from_csv: true,
            no_build: true,
            paper_only: false,
            system: None,
            params: vec![],
        };
        run(args).unwrap();
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(json["sets"]["A"]["strides_used"], 6);
        // The report on the plant: what the synthetic gait does not record is null.
        let report = &json["sets"]["A"]["plant_report"];
        assert_eq!(report["normative"]["speed_group"], "Slow");
        assert_eq!(report["normative"]["angle_deg"]["points"], 51);
        assert!(report["ankle_angle_deg"]["mean"]["max"].as_f64().unwrap() > 11.0);
        assert!(report["vertical_grf_bw"].is_null());
        assert!(report["limits"]["stop_engaged_percent"].is_null());
        assert!(report["limits"]["drive_limited_percent"].is_null());
        assert_eq!(
            json["metadata"]["normative_reference"]["speed_group"],
            "Slow"
        );
        // Seven findings of the paper, two lines beyond it (no variant results here).
        assert_eq!(json["findings"].as_array().unwrap().len(), 9);
        assert_eq!(json["findings"][0]["verdict"], "not_evaluated");
        assert_eq!(json["findings"][6]["kind"], "paper");
        assert_eq!(json["findings"][7]["kind"], "beyond_paper");
        assert_eq!(json["findings"][7]["verdict"], "not_evaluated");
    }
}
