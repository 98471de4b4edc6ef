//! `legsim-demo`: the paper's treadmill experiment in co-simulation, what `legsim demo` runs.
//!
//! For each tuned set (and, beyond the paper, each [`beyond::VARIANTS`] run of it) the packed
//! treadmill system is co-simulated for a number of strides into `results_<run>.csv`; each
//! results table is then analysed over its last strides ([`legsim_gait::analyse`]), summarised
//! ([`summary`]), reported against the normative gait ([`report`]) and the paper's findings are
//! tested on the summaries ([`findings`]). [`Analysis::write`] writes `summary.json`,
//! `gait_cycle.csv`, `gait_cycle.png`, the OpenSim files of each set ([`opensim`]) and the
//! stride animations ([`animate`]).
//!
//! ```no_run
//! use legsim_demo::{DemoOptions, Results};
//!
//! let options = DemoOptions {
//!     results: Results::Existing,
//!     ..DemoOptions::paper("out".into())
//! };
//! let report = legsim_demo::run(&options)?;
//! print!("{}{}", report.analysis.tables(), report.written.listing());
//! # anyhow::Ok(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod animate;
pub mod beyond;
pub mod export;
pub mod findings;
pub mod opensim;
pub mod plant_params;
pub mod plot;
pub mod protocol;
pub mod report;
pub mod simulate;
pub mod subject;
pub mod summary;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_gait::{GaitCycle, Table};
use serde::Serialize;

use findings::{Finding, Summaries};

/// The paper's belt speed (data/paper_parameter_sets.json `experiment`), m/s.
pub const BELT_SPEED: f64 = 0.7;
/// The paper's stride period, s.
pub const STRIDE_PERIOD: f64 = 1.3;
/// The co-simulation's communication step, s.
pub const STEP: f64 = 0.001;
/// The paper's subject's mass (`experiment.subject_mass_kg`), kg: passed to the plant
/// explicitly, and the body mass and weight the report normalises the kinetics by.
pub const BODY_MASS: f64 = 68.0;
/// The paper's subject's height (`experiment.subject_height_m`), m: passed to the plant
/// explicitly, and the height of the report's non-dimensional speed.
pub const BODY_HEIGHT: f64 = 1.70;

/// The most strides `strides` and `average_last` accept: 50 times the paper's 20, 1300 s
/// simulated per run (seconds of computing each); more is no better an average, and an
/// unbounded count ran for days.
pub const MAX_STRIDES: usize = 1000;

/// What one demo runs and where it writes (plain data; `legsim demo`'s options).
#[derive(Debug, Clone, PartialEq)]
pub struct DemoOptions {
    /// Directory of the results CSVs and every output.
    pub out: PathBuf,
    /// Tuned parameter sets to run (`A`..`D`), in order.
    pub sets: Vec<String>,
    /// Strides simulated per run (1..=[`MAX_STRIDES`]).
    pub strides: usize,
    /// Complete strides, counted from the end, that the averages use (1..=[`MAX_STRIDES`]).
    pub average_last: usize,
    /// Where the results CSVs come from.
    pub results: Results,
    /// Only the paper's sets, not the variants with the features beyond the paper.
    pub paper_only: bool,
    /// Every run's `INSTANCE.NAME=VALUE` overrides, after the protocol's own.
    pub params: Vec<String>,
    /// Another lab's controller FMU in the treadmill's `controller`, under its name mapping
    /// (`--controller`, `legsim_cosim::Substitute`); `None`: the package's own.
    pub controller: Option<legsim_cosim::Substitute>,
}

/// Where the `results_<run>.csv` files come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Results {
    /// Co-simulated from the packed treadmill system `ssp` (an SSP with the `<set>_tuned`
    /// parameter sets).
    Simulate {
        /// The SSP package.
        ssp: PathBuf,
        /// Whether the demo packs `ssp` itself (one of its outputs) or was given it (an input,
        /// `legsim demo --ssp`).
        packed: bool,
    },
    /// Already in `out` (a variant's file may be missing: it is then skipped).
    Existing,
}

impl DemoOptions {
    /// The paper's experiment into `out`: sets A-D, 20 strides, the last 15 averaged, the
    /// variants included, simulated from `out/treadmill.ssp`.
    pub fn paper(out: PathBuf) -> DemoOptions {
        DemoOptions {
            results: Results::Simulate {
                ssp: out.join("treadmill.ssp"),
                packed: true,
            },
            out,
            sets: ["A", "B", "C", "D"].map(str::to_owned).to_vec(),
            strides: 20,
            average_last: 15,
            paper_only: false,
            params: vec![],
            controller: None,
        }
    }

    /// Refuses an empty set list and stride counts outside 1..=[`MAX_STRIDES`] (named as the
    /// CLI's options).
    pub fn validate(&self) -> Result<()> {
        if self.sets.is_empty() {
            bail!("--set names no parameter set");
        }
        subject::subject_code(&self.params)?;
        for (option, value) in [
            ("--strides", self.strides),
            ("--average-last", self.average_last),
        ] {
            if !(1..=MAX_STRIDES).contains(&value) {
                bail!("{option} {value} is outside 1..={MAX_STRIDES}");
            }
        }
        Ok(())
    }

    fn simulated(&self) -> bool {
        matches!(self.results, Results::Simulate { .. })
    }
}

/// The demo's files under the output rule (`legsim_cosim::output::Paths`): `--out` is a
/// directory; the results CSVs are read back after the runs wrote them (inputs with
/// `--from-csv`), so a device or FIFO in their place is refused; the other files (summary,
/// gait cycle, figures, the packed system) are written once.
pub fn paths(options: &DemoOptions) -> legsim_cosim::output::Paths {
    let out = &options.out;
    let mut paths = legsim_cosim::output::Paths::new();
    paths.output_dir("--out", out);
    // A bad --param plant.subject is reported by `validate`; here it counts as the default.
    let runs = simulate::runs(options).unwrap_or_default();
    for run in &runs {
        let results = results_path(out, &run.name);
        if options.simulated() {
            paths.output_read_back("a results file in --out,", results);
        } else {
            paths.input("--from-csv", results);
        }
    }
    let mut files = vec![
        "summary.json".to_string(),
        "gait_cycle.csv".into(),
        "gait_cycle.png".into(),
        "gait_cycle_adapted.png".into(),
        "stride_phases.png".into(),
    ];
    files.extend(options.sets.iter().map(|s| format!("stride_{s}.gif")));
    files.extend(
        options
            .sets
            .iter()
            .map(|s| format!("stride_{s}_adapted.gif")),
    );
    match &options.results {
        Results::Simulate { ssp, packed: true } => {
            paths.output("the packed system in --out,", ssp);
        }
        Results::Simulate { ssp, packed: false } => {
            paths.input("--ssp", ssp);
        }
        Results::Existing => {}
    }
    for name in files {
        paths.output(format!("{name} in --out"), out.join(name));
    }
    let opensim = out.join("opensim");
    paths.output_dir("the OpenSim directory in --out,", &opensim);
    for set in &options.sets {
        for name in [set.clone(), subject::adapted_name(set)] {
            for (what, file) in opensim::Written::in_dir(&opensim, &name).files() {
                paths.output(format!("{what} in --out"), file);
            }
        }
    }
    paths
}

/// Validates `options`, applies the output rule ([`paths`]) and creates the output
/// directory: before anything is packed into it.
pub fn prepare(options: &DemoOptions) -> Result<()> {
    options.validate()?;
    paths(options).check()?;
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))
}

/// The results CSV of the run `name` in `out`.
pub fn results_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!("results_{name}.csv"))
}

/// The analysed demo and the files it wrote.
#[derive(Debug)]
pub struct DemoReport {
    /// Summaries, findings and the console tables.
    pub analysis: Analysis,
    /// The output files.
    pub written: Written,
}

/// The whole demo: [`prepare`], [`analyse`], [`Analysis::write`].
pub fn run(options: &DemoOptions) -> Result<DemoReport> {
    prepare(options)?;
    let analysis = analyse(options)?;
    let written = analysis.write(options)?;
    Ok(DemoReport { analysis, written })
}

/// Every run analysed: summaries of the sets and of the variants, the findings, and the
/// gait cycles behind the figure and `gait_cycle.csv`.
#[derive(Debug)]
pub struct Analysis {
    /// Per paper set.
    pub summaries: Summaries,
    /// Per variant run (beyond the paper), same fields.
    pub variants: Summaries,
    /// Per paper set, the subject adapted to it ([`subject`]; keyed by the set).
    pub adapted: Summaries,
    /// Per variant, the subject adapted to it (keyed by the variant: `A_eq_blend`).
    pub variants_adapted: Summaries,
    /// The paper's findings at first exposure, then the lines beyond it.
    pub findings: Vec<Finding>,
    /// The paper's findings with the adapted subject, then the lines beyond it.
    pub findings_adapted: Vec<Finding>,
    /// How each run walked: strides, its end, its drift on the belt, its synchronisation.
    pub walks: BTreeMap<String, subject::Walk>,
    /// The gait cycle of each paper set (first exposure).
    pub cycles: BTreeMap<String, GaitCycle>,
    /// The gait cycle of each paper set with the adapted subject.
    pub adapted_cycles: BTreeMap<String, GaitCycle>,
    /// The normative speed group the report compares with.
    pub group: legsim_gait::normative::SpeedGroup,
    /// The results of the runs the OpenSim files and the stride animations show
    /// ([`Analysis::animated`]), as their CSVs hold them.
    tables: BTreeMap<String, Table>,
}

/// Simulates the runs (with [`Results::Simulate`]), then analyses them and tests the findings.
/// Writes the results CSVs only.
pub fn analyse(options: &DemoOptions) -> Result<Analysis> {
    prepare(options)?;
    let (records, tables) = match &options.results {
        Results::Simulate { ssp, .. } => {
            let simulated = simulate::run_sets(ssp, options)?;
            let mut records = BTreeMap::new();
            let mut tables = BTreeMap::new();
            for (name, run) in simulated {
                records.insert(name.clone(), run.record);
                tables.insert(name, run.table);
            }
            (records, tables)
        }
        Results::Existing => (BTreeMap::new(), read_results(options)?),
    };
    let runs = analyse_runs(options, &records, tables)?;
    // Each cycle's summary with its run's report on the plant; `run` names the run of a key
    // (the adapted cycles are keyed by their set or variant, their runs `<key>_adapted`).
    let summarise = |cycles: &BTreeMap<String, GaitCycle>, run: fn(&str) -> String| -> Summaries {
        cycles
            .iter()
            .map(|(key, cycle)| {
                let mut summary = summary::summarise(key, cycle);
                summary.plant_report = runs.reports.get(&run(key)).copied();
                (key.clone(), summary)
            })
            .collect()
    };
    let summaries = summarise(&runs.cycles, str::to_owned);
    let variants = summarise(&runs.variant_cycles, str::to_owned);
    let adapted = summarise(&runs.adapted_cycles, subject::adapted_name);
    let variants_adapted = summarise(&runs.adapted_variant_cycles, subject::adapted_name);
    let mut findings_adapted = findings::evaluate(&adapted);
    let mut findings = findings::evaluate(&summaries);
    if !options.paper_only {
        findings.push(beyond::smooth_transitions(
            &summaries,
            &variants,
            &runs.cycles,
            &runs.variant_cycles,
        ));
        findings.push(beyond::state_phase(&runs.phase_rms));
        if !runs.adapted_cycles.is_empty() {
            findings_adapted.push(beyond::smooth_transitions(
                &adapted,
                &variants_adapted,
                &runs.adapted_cycles,
                &runs.adapted_variant_cycles,
            ));
            // The adapted runs' phase errors under their set's or variant's name, as the
            // finding reads the first exposure's.
            let adapted_rms: BTreeMap<String, f64> = runs
                .phase_rms
                .iter()
                .filter_map(|(run, rms)| Some((subject::adapted_key(run)?.to_owned(), *rms)))
                .collect();
            findings_adapted.push(beyond::state_phase(&adapted_rms));
        }
    }
    Ok(Analysis {
        summaries,
        variants,
        adapted,
        variants_adapted,
        findings,
        findings_adapted,
        walks: runs.walks,
        cycles: runs.cycles,
        adapted_cycles: runs.adapted_cycles,
        group: report::normative_group(&options.params),
        tables: runs.tables,
    })
}

/// The existing results files of the runs (`--from-csv`), read in parallel (each tens of MB
/// with the neuromuscular subject); a variant's or adapted run's missing file is skipped.
fn read_results(options: &DemoOptions) -> Result<BTreeMap<String, Table>> {
    use rayon::prelude::*;
    let mut present = Vec::new();
    for run in simulate::runs(options)? {
        let path = results_path(&options.out, &run.name);
        if run.extra.is_empty() || path.is_file() {
            present.push((run.name, path));
        }
    }
    present
        .into_par_iter()
        .map(|(name, path)| Ok((name, Table::read_csv(&path)?)))
        .collect()
}

impl Analysis {
    /// The console text: the headline numbers per set, the report on the plant, the findings.
    pub fn tables(&self) -> String {
        let adapted_names: BTreeMap<&String, String> = self
            .adapted
            .keys()
            .map(|set| (set, subject::adapted_name(set)))
            .collect();
        let report_rows: Vec<_> = self
            .summaries
            .iter()
            .chain(&self.variants)
            .map(|(name, s)| (name.as_str(), s))
            .chain(
                self.adapted
                    .iter()
                    .map(|(set, s)| (adapted_names[set].as_str(), s)),
            )
            .filter_map(|(name, s)| Some((name, s.plant_report.as_ref()?)))
            .collect();
        let neuromuscular = self.walks.keys().any(|n| subject::adapted_key(n).is_some());
        let heading = if neuromuscular {
            "first exposure (the subject's gains found with the ideal ankle):\n"
        } else {
            ""
        };
        let mut text = format!(
            "{}\n{heading}{}",
            subject::walk_table(&self.walks),
            summary_table(&self.summaries),
        );
        if neuromuscular {
            let _ = write!(
                text,
                "\nadapted (the subject's gains re-optimised with the set in the loop):\n{}",
                summary_table(&self.adapted)
            );
        }
        let _ = write!(
            text,
            "\n{}\n{}{}",
            report::table(report_rows, self.group),
            if neuromuscular {
                "findings at first exposure:\n"
            } else {
                ""
            },
            findings::table(&self.findings)
        );
        if neuromuscular {
            let _ = write!(
                text,
                "\nfindings with the adapted subject:\n{}",
                findings::table(&self.findings_adapted)
            );
        }
        text
    }

    /// Writes `summary.json`, `gait_cycle.csv`, `gait_cycle.png`, the OpenSim files and the
    /// stride animations into `options.out`, in that order; each file is replaced whole.
    pub fn write(&self, options: &DemoOptions) -> Result<Written> {
        let out = &options.out;
        let written = Written {
            summary: out.join("summary.json"),
            gait_cycle_csv: out.join("gait_cycle.csv"),
            gait_cycle_png: out.join("gait_cycle.png"),
            opensim: None,
            stride_figures: None,
        };
        write_summary(&written.summary, options, self)?;
        export::write_gait_cycle_csv(&written.gait_cycle_csv, &self.cycles)?;
        let normative = Some(plot::Normative {
            group: report::normative_group(&options.params),
            body_mass: BODY_MASS,
        });
        let foot_off = |summaries: &Summaries, set: &str| {
            summaries
                .get(set)
                .and_then(|s| s.plant_report.as_ref())
                .and_then(|r| r.foot_off_percent)
        };
        let series: Vec<plot::Series> = self
            .cycles
            .iter()
            .map(|(set, cycle)| plot::Series {
                set,
                cycle,
                foot_off: foot_off(&self.summaries, set),
            })
            .collect();
        let exposure = (!self.adapted.is_empty()).then_some("first exposure");
        plot::gait_cycle_png(&written.gait_cycle_png, exposure, &series, normative)?;
        if !self.adapted_cycles.is_empty() {
            let series: Vec<plot::Series> = self
                .adapted_cycles
                .iter()
                .map(|(set, cycle)| plot::Series {
                    set,
                    cycle,
                    foot_off: foot_off(&self.adapted, set),
                })
                .collect();
            plot::gait_cycle_png(
                &options.out.join("gait_cycle_adapted.png"),
                Some("adapted"),
                &series,
                normative,
            )?;
        }
        // Independent: the OpenSim files beside the animations.
        let animated = self.animated();
        let tables: Vec<(&str, &Table)> = animated
            .iter()
            .filter_map(|name| Some((name.as_str(), self.tables.get(name)?)))
            .collect();
        let (opensim, stride_figures) = rayon::join(
            || export_opensim(options, &tables),
            || animate::write_stride_figures(out, &tables, &options.params),
        );
        let (opensim, stride_figures) = (opensim?, stride_figures?);
        Ok(Written {
            opensim,
            stride_figures,
            ..written
        })
    }
}

impl Analysis {
    /// The runs the stride animations show and the OpenSim files hold: each set at first
    /// exposure, then adapted, that completed a stride.
    fn animated(&self) -> Vec<String> {
        let mut names: Vec<&String> = self.summaries.keys().collect();
        let adapted: Vec<String> = self
            .adapted
            .keys()
            .map(|s| subject::adapted_name(s))
            .collect();
        names.extend(&adapted);
        names.into_iter().cloned().collect()
    }
}

/// The files [`Analysis::write`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// `summary.json`: metadata, per-run summaries, findings.
    pub summary: PathBuf,
    /// `gait_cycle.csv`: the mean and SD curves behind the figure.
    pub gait_cycle_csv: PathBuf,
    /// `gait_cycle.png`: angle, torque and power over the gait cycle.
    pub gait_cycle_png: PathBuf,
    /// The directory of the OpenSim files, unless a results file lacked the plant's pose.
    pub opensim: Option<PathBuf>,
    /// The stride animations and the phase grid, unless a results file lacked the pose.
    pub stride_figures: Option<Vec<PathBuf>>,
}

impl Written {
    /// The console lines that say what was written.
    pub fn listing(&self) -> String {
        let mut out = String::new();
        if let Some(dir) = &self.opensim {
            let _ = writeln!(
                out,
                "wrote OpenSim model, motion and ground reaction of each set to {}",
                dir.display()
            );
        }
        let _ = writeln!(
            out,
            "\nwrote {}, {}, {}",
            self.summary.display(),
            self.gait_cycle_csv.display(),
            self.gait_cycle_png.display()
        );
        if let Some(files) = &self.stride_figures {
            let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
            let _ = writeln!(out, "wrote {}", names.join(", "));
        }
        out
    }
}

/// Each set's run as OpenSim files in `OUT/opensim/` ([`opensim`]): the model with the
/// protocol's body, its motion and ground reaction; `None` (with a warning) if a results file
/// lacks the plant's pose outputs.
fn export_opensim(options: &DemoOptions, runs: &[(&str, &Table)]) -> Result<Option<PathBuf>> {
    let params = simulate::plant_config(&options.params);
    let dir = options.out.join("opensim");
    for (run, table) in runs {
        if let Some(column) = opensim::missing_output(table.names(), &params)? {
            eprintln!(
                "legsim demo: warning: no OpenSim export: {} has no column `{column}`",
                results_path(&options.out, run).display()
            );
            return Ok(None);
        }
    }
    {
        use rayon::prelude::*;
        runs.par_iter().try_for_each(|(run, table)| {
            let source = results_path(&options.out, run);
            opensim::export_table(table, &source, &params, &dir, run)
                .map(|_| ())
                .with_context(|| format!("OpenSim export of set {run}"))
        })?;
    }
    Ok(Some(dir))
}

/// The analysed runs: gait cycles of the paper's sets and of the variants, every run's
/// RMS phase error and every run's report on the plant ([`report`]).
struct Runs {
    cycles: BTreeMap<String, GaitCycle>,
    variant_cycles: BTreeMap<String, GaitCycle>,
    adapted_cycles: BTreeMap<String, GaitCycle>,
    /// The adapted variants' by variant name (`A_eq_blend`).
    adapted_variant_cycles: BTreeMap<String, GaitCycle>,
    walks: BTreeMap<String, subject::Walk>,
    phase_rms: BTreeMap<String, f64>,
    reports: BTreeMap<String, legsim_gait::report::PlantReport>,
    /// The sets' tables, first exposure and adapted, that completed their walk.
    tables: BTreeMap<String, Table>,
}

/// The sets, the adapted sets, then the variants ([`beyond`]); with [`Results::Existing`] the
/// adapted and variant runs whose results exist. A run without a complete stride, or in which
/// the subject fell, is reported by its walk alone.
fn analyse_runs(
    options: &DemoOptions,
    records: &BTreeMap<String, simulate::RunRecord>,
    mut tables: BTreeMap<String, Table>,
) -> Result<Runs> {
    let mut runs = Runs {
        cycles: BTreeMap::new(),
        variant_cycles: BTreeMap::new(),
        adapted_cycles: BTreeMap::new(),
        adapted_variant_cycles: BTreeMap::new(),
        walks: BTreeMap::new(),
        phase_rms: BTreeMap::new(),
        reports: BTreeMap::new(),
        tables: BTreeMap::new(),
    };
    let group = report::normative_group(&options.params);
    for run in simulate::runs(options)? {
        let Some(table) = tables.remove(&run.name) else {
            continue;
        };
        let path = results_path(&options.out, &run.name);
        let name = run.name.clone();
        let phase_rms = beyond::phase_rms(&table, options.average_last);
        let walk = subject::Walk::of(&table, records.get(&name), phase_rms)?;
        let (strides, ended) = (walk.strides_complete, walk.ended());
        runs.walks.insert(name.clone(), walk);
        if strides == 0 {
            eprintln!("legsim demo: {name}: no complete stride: reported by its walk alone");
            continue;
        }
        // The paper's findings are about walking with a set: the strides before a fall (a
        // stumble of a few strides here) are the fall's, not the set's gait.
        if ended {
            eprintln!(
                "legsim demo: {name}: the subject fell after {strides} complete strides: reported \
                 by its walk alone"
            );
            continue;
        }
        let cycle = legsim_gait::analyse(&table, options.average_last)
            .with_context(|| format!("gait-cycle analysis of {}", path.display()))?;
        if cycle.strides_used < options.average_last {
            eprintln!(
                "legsim demo: warning: {name}: only {} complete strides, averaging all of them",
                cycle.strides_used
            );
        }
        let plant_report = report::report(&table, options.average_last, group)
            .with_context(|| format!("plant report of {}", path.display()))?;
        runs.reports.insert(name.clone(), plant_report);
        if let Some(rms) = phase_rms {
            runs.phase_rms.insert(name.clone(), rms);
        }
        match (run.exposure, run.variant) {
            (subject::Exposure::Adapted, None) => runs.adapted_cycles.insert(run.set, cycle),
            (subject::Exposure::Adapted, Some(v)) => {
                runs.adapted_variant_cycles.insert(v.to_owned(), cycle)
            }
            (_, None) => runs.cycles.insert(name.clone(), cycle),
            (_, Some(_)) => runs.variant_cycles.insert(name.clone(), cycle),
        };
        if run.variant.is_none() {
            runs.tables.insert(name, table);
        }
    }
    Ok(runs)
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    metadata: Metadata<'a>,
    sets: &'a Summaries,
    /// The runs with a feature beyond the paper ([`beyond`]), same fields as `sets`.
    variants: &'a Summaries,
    /// Per set, the subject adapted to it, same fields as `sets`.
    adapted: &'a Summaries,
    /// Per variant, the subject adapted to it, same fields as `sets`.
    variants_adapted: &'a Summaries,
    findings: &'a [Finding],
    /// The paper's findings with the adapted subject, then the lines beyond it.
    findings_adapted: &'a [Finding],
    /// How each run walked and how its phase was synchronised ([`subject::Walk`]).
    walks: &'a BTreeMap<String, subject::Walk>,
}

#[derive(Serialize)]
struct Metadata<'a> {
    tool: String,
    source: &'static str,
    sets: Vec<String>,
    strides_simulated: Option<usize>,
    average_last: usize,
    belt_speed_m_per_s: f64,
    /// The paper's stride period (s); each run's own is in `walks` (the neuromuscular subject's
    /// is synchronised with its stride, `subject`).
    stride_period_s: f64,
    /// How the stride period of a run with the neuromuscular subject was found.
    synchronisation: &'static str,
    step_s: f64,
    conventions: &'static str,
    windows: &'static str,
    jump_index: &'static str,
    jump_threshold: f64,
    /// Every run's parameters beyond the protocol (`--param`), in order.
    params: Vec<String>,
    /// The subject and the normative gait of each run's `plant_report`.
    normative_reference: report::NormativeReference,
    /// The package the runs were simulated from (absent with existing results).
    package: Option<PackageUsed>,
    /// Another lab's controller in the package's `controller` (`--controller`): its FMU and
    /// the contract's names it was run under.
    controller: Option<&'a legsim_cosim::Substitute>,
}

/// Which system the runs co-simulated: the FMUs and parameter sets a result came from.
#[derive(Serialize)]
struct PackageUsed {
    path: String,
    /// SHA-256 of the `.ssp` file (hex).
    sha256: String,
    /// Written by this demo (packed from the source tree's FMUs, or the one inside a bundled
    /// legsim), or given (`--ssp`).
    origin: &'static str,
}

/// The package of `results`, hashed: `None` for existing results.
fn package_used(results: &Results) -> Result<Option<PackageUsed>> {
    use sha2::{Digest, Sha256};
    let Results::Simulate { ssp, packed } = results else {
        return Ok(None);
    };
    let bytes = std::fs::read(ssp).with_context(|| format!("cannot read {}", ssp.display()))?;
    let sha256 = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok(Some(PackageUsed {
        path: ssp.display().to_string(),
        sha256,
        origin: if *packed {
            "written by the demo"
        } else {
            "given (--ssp)"
        },
    }))
}

fn write_summary(path: &Path, options: &DemoOptions, analysis: &Analysis) -> Result<()> {
    let simulated = options.simulated();
    let file = SummaryFile {
        metadata: Metadata {
            // The workspace shares one version: the demo's is the CLI's.
            tool: format!("legsim {}", env!("CARGO_PKG_VERSION")),
            source: if simulated {
                "co-simulation"
            } else {
                "existing results CSV files"
            },
            sets: options.sets.clone(),
            strides_simulated: simulated.then_some(options.strides),
            average_last: options.average_last,
            belt_speed_m_per_s: BELT_SPEED,
            stride_period_s: STRIDE_PERIOD,
            synchronisation: subject::SYNCHRONISATION,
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
            params: options.params.clone(),
            normative_reference: report::normative_reference(analysis.group),
            package: package_used(&options.results)?,
            controller: options.controller.as_ref(),
        },
        sets: &analysis.summaries,
        variants: &analysis.variants,
        adapted: &analysis.adapted,
        variants_adapted: &analysis.variants_adapted,
        findings: &analysis.findings,
        findings_adapted: &analysis.findings_adapted,
        walks: &analysis.walks,
    };
    let text = serde_json::to_string_pretty(&file)?;
    legsim_cosim::output::write_atomic(path, (text + "\n").as_bytes())
}

/// The headline numbers per set, in the units customary for gait plots.
fn summary_table(sets: &Summaries) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "set  strides  stance DF (deg @%)  push-off PF (deg @%)  swing DF (deg)  peak torque (N.m @%)  \
         jump 13/40 %  push-off power (W)  angle SD (deg)"
    );
    if sets.is_empty() {
        let _ = writeln!(
            out,
            "(no set completed a stride: the walks above say how each ended)"
        );
    }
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

/// Synthetic results of the tests, as the master would write them.
#[cfg(test)]
pub(crate) mod test_support {
    use std::path::Path;

    use legsim_gait::{Columns, Table, synthetic};

    /// A synthetic gait (legsim_gait::synthetic): angle a sine of the phase, torque a smooth
    /// hump plus an optional step of `torque_step` N.m from 40 % to the end of stance, power
    /// from the two.
    pub fn synthetic_table(strides: usize, torque_step: f64) -> Table {
        Table::from_columns(synthetic::columns(strides, torque_step)).unwrap()
    }

    /// Write `table` in the contract's CSV layout (the master's job in production).
    pub fn write_csv(table: &Table, path: &Path) {
        let mut csv = csv::Writer::from_path(path).unwrap();
        csv.write_record(table.names()).unwrap();
        let columns: Vec<&[f64]> = table
            .names()
            .iter()
            .map(|n| table.column(n).unwrap())
            .collect();
        for row in 0..table.rows() {
            csv.write_record(columns.iter().map(|c| c[row].to_string()))
                .unwrap();
        }
        csv.flush().unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::{synthetic_table, write_csv};
    use super::*;
    use legsim_gait::{POINTS, Stride, complete_strides, heel_strikes, interpolate, resample};

    #[test]
    fn a_run_that_fell_before_a_stride_is_reported_by_its_walk() {
        let dir = tempfile::tempdir().unwrap();
        write_csv(&synthetic_table(6, 0.0), &results_path(dir.path(), "A"));
        // B: the first half stride only, as when the plant ended the run early.
        let full = synthetic_table(6, 0.0);
        let cut: Vec<(String, Vec<f64>)> = full
            .names()
            .iter()
            .map(|n| {
                (
                    n.clone(),
                    legsim_gait::Columns::column(&full, n).unwrap()[..400].to_vec(),
                )
            })
            .collect();
        write_csv(
            &Table::from_columns(cut).unwrap(),
            &results_path(dir.path(), "B"),
        );
        let options = DemoOptions {
            sets: vec!["A".into(), "B".into()],
            results: Results::Existing,
            paper_only: true,
            ..DemoOptions::paper(dir.path().to_owned())
        };
        let analysis = analyse(&options).unwrap();
        assert!(analysis.summaries.contains_key("A") && !analysis.summaries.contains_key("B"));
        assert_eq!(analysis.walks["B"].strides_complete, 0);
        assert_eq!(analysis.walks["A"].strides_complete, 6);
        assert!(analysis.tables().contains("B "));
        analysis.write(&options).unwrap();
    }

    #[test]
    fn analyses_existing_csvs_end_to_end() {
        let dir = tempfile::tempdir().unwrap();
        for (set, step) in [("A", 6.0), ("B", 0.0)] {
            let table = synthetic_table(6, step);
            write_csv(&table, &results_path(dir.path(), set));
        }
        let options = DemoOptions {
            out: dir.path().to_owned(),
            sets: vec!["A".into(), "B".into()],
            strides: 6,
            average_last: 15,
            results: Results::Existing,
            paper_only: false,
            params: vec![],
            controller: None,
        };
        run(&options).unwrap();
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

    #[test]
    fn stride_counts_outside_the_bounds_are_refused_by_option() {
        let mut options = DemoOptions::paper("out".into());
        assert!(options.validate().is_ok());
        options.average_last = 0;
        let e = options.validate().unwrap_err();
        assert_eq!(e.to_string(), "--average-last 0 is outside 1..=1000");
        options.sets.clear();
        assert!(options.validate().is_err());
    }

    #[test]
    fn the_demo_table_feeds_the_shared_analysis() {
        let cycle = legsim_gait::analyse(&synthetic_table(20, 0.0), 15).unwrap();
        assert_eq!(cycle.strides_complete, 20);
        assert_eq!(cycle.strides_used, 15);
        assert_eq!(cycle.angle.mean.len(), POINTS);
        assert!(cycle.controller_phase.is_some());
        assert!(legsim_gait::analyse(&synthetic_table(0, 0.0), 15).is_err());
    }

    #[test]
    fn segments_at_every_wrap() {
        let phase = [0.0, 0.3, 0.6, 0.97, 0.01, 0.4, 0.98, 0.02, 0.5];
        assert_eq!(heel_strikes(&phase), vec![0, 4, 7]);
        assert_eq!(
            complete_strides(&phase),
            vec![Stride { start: 0, end: 4 }, Stride { start: 4, end: 7 }]
        );
        let cycle = resample(&phase, Stride { start: 0, end: 4 });
        assert!((interpolate(&[0.0, 1.0], &[0.0, 2.0], 0.5) - 1.0).abs() < 1e-12);
        assert_eq!(cycle.len(), POINTS);
    }
}
