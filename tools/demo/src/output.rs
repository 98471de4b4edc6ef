//! What the demo writes and prints: the console tables, `summary.json`, `gait_cycle.csv` and
//! the figures, the OpenSim files.

use super::*;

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
            report::table(report_rows, self.walk.group),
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
            group: self.walk.group,
            body_mass: BODY_MASS,
        });
        let exposure = (!self.adapted.is_empty()).then_some("first exposure");
        let first = gait_series(&self.cycles, &self.summaries);
        plot::gait_cycle_png(&written.gait_cycle_png, exposure, &first, normative)?;
        if !self.adapted_cycles.is_empty() {
            plot::gait_cycle_png(
                &options.out.join("gait_cycle_adapted.png"),
                Some("adapted"),
                &gait_series(&self.adapted_cycles, &self.adapted),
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

/// Each set's cycle for the gait-cycle figure, with the foot-off its summary's report on the
/// plant found.
fn gait_series<'a>(
    cycles: &'a BTreeMap<String, GaitCycle>,
    summaries: &Summaries,
) -> Vec<plot::Series<'a>> {
    cycles
        .iter()
        .map(|(set, cycle)| plot::Series {
            set,
            cycle,
            foot_off: summaries
                .get(set)
                .and_then(|s| s.plant_report.as_ref())
                .and_then(|r| r.foot_off_percent),
        })
        .collect()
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
pub(crate) fn export_opensim(
    options: &DemoOptions,
    runs: &[(&str, &Table)],
) -> Result<Option<PathBuf>> {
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

#[derive(Serialize)]
pub(crate) struct SummaryFile<'a> {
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
pub(crate) struct Metadata<'a> {
    tool: String,
    source: &'static str,
    sets: Vec<String>,
    strides_simulated: Option<usize>,
    average_last: usize,
    /// The configured plant's belt speed (the paper's unless a `--param` sets it).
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
    params: Vec<legsim_cosim::params::ParamOverride>,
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
pub(crate) struct PackageUsed {
    path: String,
    /// SHA-256 of the `.ssp` file (hex).
    sha256: String,
    /// Written by this demo (packed from the source tree's FMUs, or the one inside a bundled
    /// legsim), or given (`--ssp`).
    origin: &'static str,
}

/// The package of `results`, hashed: `None` for existing results.
pub(crate) fn package_used(results: &Results) -> Result<Option<PackageUsed>> {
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

pub(crate) fn write_summary(path: &Path, options: &DemoOptions, analysis: &Analysis) -> Result<()> {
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
            belt_speed_m_per_s: analysis.walk.belt_speed,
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
            normative_reference: report::normative_reference(analysis.walk),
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
pub(crate) fn summary_table(sets: &Summaries) -> String {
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
