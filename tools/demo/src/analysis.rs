//! The runs analysed: each run's gait cycle, walk and report on the plant, the summaries per
//! set, and the paper's findings tested on them.

use super::*;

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
    pub walk: report::NormativeWalk,
    /// The results of the runs the OpenSim files and the stride animations show
    /// ([`Analysis::animated`]), as their CSVs hold them.
    pub(crate) tables: BTreeMap<String, Table>,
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
        walk: report::normative_walk(&options.params)?,
        tables: runs.tables,
    })
}

/// The existing results files of the runs (`--from-csv`), read in parallel (each tens of MB
/// with the neuromuscular subject); a variant's or adapted run's missing file is skipped.
pub(crate) fn read_results(options: &DemoOptions) -> Result<BTreeMap<String, Table>> {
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

/// The analysed runs: gait cycles of the paper's sets and of the variants, every run's
/// RMS phase error and every run's report on the plant ([`report`]).
pub(crate) struct Runs {
    cycles: BTreeMap<String, GaitCycle>,
    variant_cycles: BTreeMap<String, GaitCycle>,
    adapted_cycles: BTreeMap<String, GaitCycle>,
    /// The adapted variants' by variant name (`A_eq_blend`).
    adapted_variant_cycles: BTreeMap<String, GaitCycle>,
    walks: BTreeMap<String, subject::Walk>,
    phase_rms: BTreeMap<String, f64>,
    reports: BTreeMap<String, legsim_gait::report::PlantReport>,
    /// The sets' tables, first exposure and adapted, that completed their walk.
    pub(crate) tables: BTreeMap<String, Table>,
}

/// The sets, the adapted sets, then the variants ([`beyond`]); with [`Results::Existing`] the
/// adapted and variant runs whose results exist. A run without a complete stride, or in which
/// the subject fell, is reported by its walk alone.
pub(crate) fn analyse_runs(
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
    let normative = report::normative_walk(&options.params)?;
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
        let plant_report = report::report(&table, options.average_last, &normative)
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
