//! The simulate half of the demo: the packed treadmill system run once per tuned parameter set
//! (and per variant beyond the paper) into `results_<run>.csv`, under the paper's protocol.
//!
//! The package must hold the `<set>_tuned` parameter sets; `legsim demo` packs them from the
//! paper's tables (the controller crate's `paper_sets`), exactly as `legsim fmu` does.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
use legsim_cosim::params::ParamOverride;
use legsim_cosim::{Coupling, RunOptions};
use legsim_gait::Table;
use serde::Serialize;

use super::beyond::variants_of;
use super::protocol::Protocol;
use super::subject::{self, Exposure};
use super::{DemoOptions, STRIDE_PERIOD, results_path};

/// One run of the demo: a tuned set, at first exposure or adapted, or a variant of a set.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Results file `results_<name>.csv`, key in `summary.json`.
    pub name: String,
    /// The tuned set.
    pub set: String,
    /// How the subject meets the set.
    pub exposure: Exposure,
    /// `INSTANCE.NAME=VALUE` beyond the protocol: a variant's parameter, the adapted gains.
    pub extra: Vec<ParamOverride>,
    /// The variant ([`crate::beyond::VARIANTS`]) the run is, if it is one.
    pub variant: Option<&'static str>,
}

/// The runs of `options`: each set at first exposure, then (with the neuromuscular subject)
/// each set adapted, then (unless `paper_only`) the variants at first exposure and, with the
/// neuromuscular subject, adapted (the gains re-optimised with the variant in the loop).
pub fn runs(options: &DemoOptions) -> Result<Vec<Run>> {
    let neuromuscular = subject::subject_code(&options.params)? == subject::NEUROMUSCULAR;
    let sets: Vec<Run> = options
        .sets
        .iter()
        .map(|s| Run {
            name: s.clone(),
            set: s.clone(),
            exposure: Exposure::FirstExposure,
            extra: vec![],
            variant: None,
        })
        .collect();
    let variants: Vec<Run> = if options.paper_only {
        Vec::new()
    } else {
        variants_of(&options.sets)
            .map(|v| {
                Ok(Run {
                    name: v.name.to_owned(),
                    set: v.set.to_owned(),
                    exposure: Exposure::FirstExposure,
                    extra: vec![v.param.parse().map_err(anyhow::Error::msg)?],
                    variant: Some(v.name),
                })
            })
            .collect::<Result<_>>()?
    };
    let mut runs = Vec::new();
    for group in [sets, variants] {
        let adapted = if neuromuscular {
            group.iter().map(Run::adapted).collect::<Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        runs.extend(group);
        runs.extend(adapted);
    }
    Ok(runs)
}

impl Run {
    /// This first-exposure run with the subject adapted to its set or variant
    /// (`<name>_adapted`: its own parameters, then the adapted gains).
    fn adapted(&self) -> Result<Run> {
        let key = self.variant.unwrap_or(&self.set);
        let Some(gains) = subject::adapted_params(key) else {
            bail!("no adapted gains for {key}");
        };
        let mut extra = self.extra.clone();
        extra.extend(gains);
        Ok(Run {
            name: subject::adapted_name(key),
            set: self.set.clone(),
            exposure: Exposure::Adapted,
            extra,
            variant: self.variant,
        })
    }
}

/// How a run's controller phase was synchronised with the subject, and how the run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// How the subject meets the set.
    pub exposure: Exposure,
    /// The plant's subject code.
    pub subject: i64,
    /// The warm-up's stride (s; the neuromuscular subject only; walked or on record, as
    /// `stride_from` says): `None` when the warm-up completed no stride past its settling
    /// strides.
    pub warm_up_stride_s: Option<f64>,
    /// Where the stride period came from.
    pub stride_from: StrideSource,
    /// The stride period of the run's controller and the plant's first estimate (s).
    pub stride_period_s: f64,
    /// Simulated time the run was planned for (s).
    pub planned_s: f64,
    /// When the plant ended the run (the subject fell or stepped off the belt), if it did (s).
    pub ended_at_s: Option<f64>,
}

/// Where a run's stride period came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrideSource {
    /// The paper's 1.3 s (the prescribed subjects).
    Paper,
    /// Measured by the run's own warm-up walk.
    WarmUp,
    /// The stride the same warm-up measured when the adapted gains were committed
    /// (`prosthesis_plant::amputee::ADAPTED_STRIDES`, which treadmill.ssp's sets carry):
    /// read with the gains for an adapted run (a set's or a variant's) on the demo's own
    /// package without `--param`, where the warm-up would give it back to the bit
    /// (tests/python/test_master_crosscheck.py walks the sets' with `legsim run` and the
    /// demo's warm-ups of every adapted run).
    AdaptedRecord,
}

/// One run simulated: how, and its rows.
pub struct Simulated {
    /// How it was synchronised and how it ended.
    pub record: RunRecord,
    /// Its results table, as `results_<run>.csv` holds it.
    pub table: Table,
}

/// Runs every run of `options` from the package `ssp` into `options.out`; each run's record and
/// table.
pub fn run_sets(ssp: &Path, options: &DemoOptions) -> Result<BTreeMap<String, Simulated>> {
    let runs = runs(options)?;
    let package = legsim_cosim::Package::open(ssp)?;
    // The runs are independent co-simulations (each its own FMU instances), run on a thread
    // each; the first failing run in the order given is reported.
    std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter()
            .map(|run| scope.spawn(|| simulate(&package, run, options)))
            .collect();
        handles
            .into_iter()
            .zip(&runs)
            .map(|(handle, run)| {
                let simulated = handle
                    .join()
                    .unwrap_or_else(|_| bail!("a simulation thread panicked"))?;
                Ok((run.name.clone(), simulated))
            })
            .collect()
    })
}

/// The protocol is passed explicitly so that the demo is the paper's experiment whatever the
/// SSD's own defaults are; `extra` are a run's own overrides, `user` the demo's `--param`,
/// `controller` the demo's `--controller`.
fn run_options(
    set: &str,
    strides: usize,
    stride_period: f64,
    extra: &[ParamOverride],
    user: &[ParamOverride],
    controller: Option<&legsim_cosim::Substitute>,
) -> RunOptions {
    let mut params = subject_params(user);
    let protocol = Protocol {
        stride_period,
        strides,
    };
    params.extend(protocol.assignments());
    params.extend(extra.iter().cloned());
    params.extend(user.iter().cloned());
    RunOptions {
        stop_time: Some(protocol.stop_time()),
        step: Some(protocol.step()),
        params,
        parameter_set: Some(parameter_set_name(set)),
        record: None,
        coupling: Coupling::Jacobi,
        // The sets run at once, each well under a second: no progress bars.
        progress: false,
        echo_log: false,
        rollback: None,
        keep_units: false,
        substitute: controller.cloned(),
    }
}

/// The subject's parameters of a run whose user overrides are `user`, which the run's own (the
/// adapted gains) and the user's then override. treadmill.ssp binds the subject adapted to the
/// set (`resources/subject/`), so each is given in full: the neuromuscular subject at first
/// exposure (its gains found with the ideal ankle) at the substep its gains were found with; a
/// user's `plant.subject` (after these) selects the others at the plant's own substep.
pub fn subject_params(user: &[ParamOverride]) -> Vec<ParamOverride> {
    if subject::subject_code(user).ok() == Some(subject::NEUROMUSCULAR) {
        let mut params = vec![
            ParamOverride::new("plant.subject", subject::NEUROMUSCULAR),
            ParamOverride::new("plant.max_substep", subject::SUBSTEP),
        ];
        params.extend(subject::gain_params(
            &neuromuscular_subject::gains::amputee(),
        ));
        params
    } else {
        vec![ParamOverride::new(
            "plant.max_substep",
            prosthesis_plant::parameters::Parameters::DEFAULT.max_substep,
        )]
    }
}

/// The plant's configuration of the demo's runs whose user overrides are `user`, as the
/// post-processing rebuilds it (the stride figures, the OpenSim export): the protocol's body,
/// the subject's parameters ([`subject_params`], which follow the demo's default subject), the
/// user's. A run's own overrides (a set's, the adapted gains) do not change the body's build.
pub fn plant_config(user: &[ParamOverride]) -> Vec<ParamOverride> {
    let mut params = vec![
        ParamOverride::new("plant.body_mass", crate::BODY_MASS),
        ParamOverride::new("plant.body_height", crate::BODY_HEIGHT),
    ];
    params.extend(subject_params(user));
    params.extend(user.iter().cloned());
    params
}

pub use legsim_shipped::treadmill::parameter_set_name;

/// The synchronising warm-up ([`subject`]) in memory: the run's stride period.
fn warm_up(
    package: &legsim_cosim::Package,
    run: &Run,
    options: &DemoOptions,
) -> Result<Option<f64>> {
    let mut warm = run_options(
        &run.set,
        subject::WARM_UP_STRIDES,
        subject::OWN_STRIDE,
        &run.extra,
        &options.params,
        options.controller.as_ref(),
    );
    // The stride needs the gait phase alone: the other columns would be formatted for nothing.
    warm.record = Some(vec![subject::GAIT_PHASE.to_owned()]);
    let (walked, rows) = legsim_cosim::run_recorded(package, &warm, std::io::sink())
        .with_context(|| format!("warm-up walk of {}", run.name))?;
    // A warm-up the subject did not finish says nothing about its stride.
    if walked.ended.is_some() {
        return Ok(None);
    }
    subject::warm_up_stride(&table_of(rows)?)
}

/// The stride a run's warm-up would measure, when it is on record: a set's adapted run on the
/// demo's own package, controller and protocol (no `--param`, which could change the walk).
fn recorded_stride(run: &Run, options: &DemoOptions) -> Option<f64> {
    let own_package = matches!(
        options.results,
        crate::Results::Simulate { packed: true, .. }
    );
    let on_record = run.exposure == Exposure::Adapted
        && options.params.is_empty()
        && options.controller.is_none()
        && own_package;
    on_record
        .then(|| prosthesis_plant::amputee::adapted_stride(run.variant.unwrap_or(&run.set)))
        .flatten()
}

/// The master's recorded rows as a results table.
fn table_of(rows: legsim_cosim::Recorded) -> Result<Table> {
    if let Some(column) = rows.text_column {
        bail!("column {column} holds text, not numbers");
    }
    Table::from_columns(rows.names.into_iter().zip(rows.columns).collect())
}

/// One run into its results CSV: the warm-up, then the recorded walk.
fn simulate(
    package: &legsim_cosim::Package,
    run: &Run,
    options: &DemoOptions,
) -> Result<Simulated> {
    let (strides, out) = (options.strides, &options.out);
    let name = &run.name;
    let code = subject::subject_code(&options.params)?;
    let (stride_from, warm_up_stride) = if code != subject::NEUROMUSCULAR {
        (StrideSource::Paper, None)
    } else if let Some(stride) = recorded_stride(run, options) {
        (StrideSource::AdaptedRecord, Some(stride))
    } else {
        (StrideSource::WarmUp, warm_up(package, run, options)?)
    };
    let stride_period = match stride_from {
        StrideSource::Paper => STRIDE_PERIOD,
        _ => warm_up_stride.unwrap_or(subject::OWN_STRIDE),
    };
    let csv = results_path(out, name);
    let with = if run.extra.is_empty() {
        String::new()
    } else if run.exposure == Exposure::Adapted {
        " adapted".to_owned()
    } else {
        let texts: Vec<&str> = run.extra.iter().map(ParamOverride::as_str).collect();
        format!(" with {}", texts.join(" "))
    };
    eprintln!(
        "legsim demo: {name}: set {}{with}, {strides} strides of {stride_period:.3} s -> {}",
        run.set,
        csv.display()
    );
    let options_of_run = run_options(
        &run.set,
        strides,
        stride_period,
        &run.extra,
        &options.params,
        options.controller.as_ref(),
    );
    // Through a temporary file: a failed run leaves an earlier results CSV as it was (the
    // error says where the rows so far are).
    let (summary, rows) = legsim_cosim::run_to_output_recorded(package, &options_of_run, &csv)
        .with_context(|| format!("co-simulation of {name}"))?;
    let ended = summary.ended.as_ref().map(|e| e.time);
    match ended {
        Some(t) => eprintln!(
            "legsim demo: {name}: {} rows; the plant ended the run at t = {t:.3} s (the subject \
             fell or stepped off the belt)",
            summary.rows
        ),
        None => eprintln!(
            "legsim demo: {name}: {} rows, t = {} .. {} s",
            summary.rows, summary.start_time, summary.stop_time
        ),
    }
    let record = RunRecord {
        exposure: run.exposure,
        subject: code,
        warm_up_stride_s: warm_up_stride,
        stride_from,
        stride_period_s: stride_period,
        planned_s: options_of_run.stop_time.unwrap_or_default(),
        ended_at_s: ended,
    };
    let table = table_of(rows).with_context(|| format!("results of {name}"))?;
    Ok(Simulated { record, table })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn overrides(texts: &[&str]) -> Vec<ParamOverride> {
        legsim_cosim::params::parse_all(texts.iter().copied(), "--param").unwrap()
    }

    #[test]
    fn options_follow_the_paper_protocol() {
        let user = overrides(&["plant.residual_limb=0"]);
        let extra = overrides(&["controller.eq_blend=0.04"]);
        let options = run_options("B", 20, STRIDE_PERIOD, &extra, &user, None);
        assert_eq!(options.params.last(), Some(&user[0]));
        let has = |p: &str| options.params.iter().any(|x| x.as_str() == p);
        assert_eq!(options.parameter_set.as_deref(), Some("B_tuned"));
        let stop = options.stop_time.unwrap();
        assert!(stop > 26.0 && stop < 26.0 + STRIDE_PERIOD);
        assert_eq!(options.step, Some(0.001));
        assert!(has("plant.belt_speed=0.7"));
        assert!(has("plant.body_mass=68"));
        assert!(has("plant.body_height=1.7"));
        assert_eq!(options.coupling, Coupling::Jacobi);
        assert!(has("controller.eq_blend=0.04"));
    }

    #[test]
    fn the_neuromuscular_subject_runs_at_its_substep_and_the_others_at_the_plants() {
        let has = |o: &RunOptions, p: &str| o.params.iter().any(|x| x.as_str() == p);
        let nm = run_options("A", 20, 1.6, &[], &overrides(&["plant.subject=2"]), None);
        assert!(has(&nm, "plant.subject=2") && has(&nm, "plant.max_substep=0.00025"));
        assert!(has(&nm, "controller.stride_period=1.6") && has(&nm, "plant.stride_period=1.6"));
        // At first exposure: the gains found with the ideal ankle, not treadmill.ssp's adapted.
        let first = neuromuscular_subject::gains::amputee();
        assert!(has(
            &nm,
            &format!("plant.gain_sol_force={}", first.sol_force)
        ));
        let prescribed = run_options("A", 20, 1.3, &[], &overrides(&["plant.subject=0"]), None);
        assert!(has(&prescribed, "plant.max_substep=0.0002"));
        assert!(!has(&prescribed, "plant.subject=2"));
    }

    #[test]
    fn only_an_adapted_run_on_the_demos_own_package_reads_its_stride() {
        let mut options = DemoOptions::paper("out".into());
        options.paper_only = true;
        let all = runs(&options).unwrap();
        let stride = |options: &DemoOptions, name: &str| {
            let run = all.iter().find(|r| r.name == name).unwrap();
            recorded_stride(run, options)
        };
        assert_eq!(
            stride(&options, "B_adapted"),
            prosthesis_plant::amputee::adapted_stride("B")
        );
        assert!(stride(&options, "B_adapted").is_some());
        // First exposure walks its warm-up; so does any run with a --param, which could change
        // the walk, and any run of a package the demo did not pack (`--ssp`).
        assert_eq!(stride(&options, "B"), None);
        let mut with_param = options.clone();
        with_param.params = overrides(&["plant.belt_speed=0.8"]);
        assert_eq!(stride(&with_param, "B_adapted"), None);
        let mut given = options.clone();
        given.results = crate::Results::Simulate {
            ssp: "partner.ssp".into(),
            packed: false,
        };
        assert_eq!(stride(&given, "B_adapted"), None);
        // A variant's adapted subject reads its own (not its set's).
        options.paper_only = false;
        for variant in runs(&options)
            .unwrap()
            .into_iter()
            .filter(|r| r.exposure == Exposure::Adapted && r.variant.is_some())
        {
            let own = prosthesis_plant::amputee::adapted_stride(variant.variant.unwrap());
            assert!(
                own.is_some() && own != prosthesis_plant::amputee::adapted_stride(&variant.set)
            );
            assert_eq!(recorded_stride(&variant, &options), own, "{}", variant.name);
        }
    }

    #[test]
    fn adapted_runs_come_with_the_neuromuscular_subject_only() {
        let mut options = DemoOptions::paper("out".into());
        options.paper_only = true;
        options.params = overrides(&["plant.subject=2"]);
        let names = |o: &DemoOptions| -> Vec<String> {
            runs(o).unwrap().into_iter().map(|r| r.name).collect()
        };
        assert_eq!(
            names(&options),
            [
                "A",
                "B",
                "C",
                "D",
                "A_adapted",
                "B_adapted",
                "C_adapted",
                "D_adapted"
            ]
        );
        let adapted = &runs(&options).unwrap()[4];
        assert_eq!(
            (adapted.set.as_str(), adapted.exposure),
            ("A", Exposure::Adapted)
        );
        assert_eq!(adapted.extra.len(), neuromuscular_subject::reflex::COUNT);
        // The default is the neuromuscular subject; the prescribed ones run no adapted runs.
        options.params = vec![];
        assert_eq!(names(&options).len(), 8);
        for other in ["plant.subject=0", "plant.subject=1"] {
            options.params = overrides(&[other]);
            assert_eq!(names(&options), ["A", "B", "C", "D"]);
        }
    }
}
