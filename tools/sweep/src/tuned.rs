//! What a tuning leaves behind: `history.csv` written as the evaluations come (kept whole or
//! not at all), `tuned_INSTANCE.ssv` with the best parameters as a parameter set named
//! `tuned`, and `tune.json` with the problem, the best point and the objective's history.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_cosim::Package;
use legsim_cosim::params::ParamOverride;
use legsim_cosim::ssp::{Parameter, ParameterValue};

use crate::tune::{Target, Tune, TuneReport, history_writer};

/// Checks every fixed `--param` and every `--tune` name (at its start value) against the FMUs
/// of `package`, so that a typo fails before the first evaluation.
pub fn check_names(tune: &Tune, package: &Package) -> Result<()> {
    let start: Vec<ParamOverride> = tune
        .bounds
        .iter()
        .map(|b| ParamOverride::new(&b.name, b.start.unwrap_or(0.5 * (b.lo + b.hi))))
        .collect();
    legsim_cosim::check_assignments_with(package, &tune.base, &start, "--tune")
        .context("checking the tuned parameters before the first evaluation")
}

/// Runs `tune` with its history written to `history` as the evaluations come, through a
/// temporary file beside it: a failed tuning keeps its rows (the error says where) and leaves
/// an earlier `history` as it was.
pub fn run_with_history(tune: &Tune, history: &Path) -> Result<TuneReport> {
    let output = legsim_cosim::output::AtomicOutput::create(history)?;
    let mut sink = history_writer(tune, output.temp_path())?;
    let report = tune.run(Some(&mut sink)).and_then(found_something);
    drop(sink);
    match report {
        Ok(r) => {
            output.commit()?;
            Ok(r)
        }
        Err(e) => Err(match output.abandon(1) {
            Some(kept) => e.context(format!("the evaluations so far are in {}", kept.display())),
            None => e,
        }),
    }
}

/// A tuning in which every evaluation failed found nothing: an error with the reason (so
/// that its history, .ssv and tune.json do not replace those of an earlier tuning).
pub fn found_something(report: TuneReport) -> Result<TuneReport> {
    match &report.best.error {
        Some(e) => bail!(
            "every one of the {} evaluations failed; the best: {e}",
            report.history.len()
        ),
        None => Ok(report),
    }
}

/// `(instance, name)` of `INSTANCE.NAME`; system-level names have no instance.
fn split(name: &str) -> (&str, &str) {
    name.split_once('.').unwrap_or(("system", name))
}

/// Replaces the parameter of `p`'s name in `params`, or appends `p`.
fn set_or_insert(params: &mut Vec<Parameter>, p: Parameter) {
    match params.iter_mut().find(|q| q.name == p.name) {
        Some(q) => *q = p,
        None => params.push(p),
    }
}

/// One parameter set per instance with a tuned parameter: the instance's parameters of the
/// parameter set `parameter_set` of `package` (if any), the fixed `INSTANCE.NAME=VALUE`
/// overrides `fixed`, then the best tuned values: the complete set that reproduces the best
/// run when bound in place of the original one.
pub fn tuned_sets(
    package: &Package,
    parameter_set: Option<&str>,
    fixed: &[ParamOverride],
    tune: &Tune,
    report: &TuneReport,
) -> Result<BTreeMap<String, Vec<Parameter>>> {
    let mut sets: BTreeMap<String, Vec<Parameter>> = BTreeMap::new();
    for b in &tune.bounds {
        sets.entry(split(&b.name).0.to_string()).or_default();
    }
    for (instance, params) in sets.iter_mut() {
        if let (Some(set), Some(component)) = (parameter_set, package.structure.component(instance))
        {
            for binding in component.bindings.iter().filter(|b| b.set.name == set) {
                for p in &binding.set.parameters {
                    set_or_insert(params, p.clone());
                }
            }
        }
        for assignment in fixed {
            set_fixed(params, instance, assignment)?;
        }
        for (b, v) in tune.bounds.iter().zip(&report.best.params) {
            let (i, n) = split(&b.name);
            if i == instance {
                set_or_insert(
                    params,
                    Parameter {
                        name: n.to_string(),
                        value: ParameterValue::Real(*v),
                    },
                );
            }
        }
    }
    Ok(sets)
}

/// The fixed override `assignment` (`INSTANCE.NAME=VALUE`) into `params` if it is one of
/// `instance`'s, typed as the parameter it replaces (a Real when new) by the one reading of
/// `--param` ([`ParamOverride::as_set_value`]).
fn set_fixed(
    params: &mut Vec<Parameter>,
    instance: &str,
    assignment: &ParamOverride,
) -> Result<()> {
    let Some(n) = assignment.name_in(instance) else {
        return Ok(());
    };
    let like = params.iter().find(|q| q.name == n).map(|q| &q.value);
    let value = assignment
        .as_set_value(like)
        .with_context(|| format!("--param {assignment}"))?;
    set_or_insert(
        params,
        Parameter {
            name: n.to_string(),
            value,
        },
    );
    Ok(())
}

/// Writes each of `sets` as `out/tuned_INSTANCE.ssv` (parameter set `tuned`); returns the paths.
pub fn write_tuned_sets(
    out: &Path,
    sets: &BTreeMap<String, Vec<Parameter>>,
) -> Result<Vec<PathBuf>> {
    sets.iter()
        .map(|(instance, params)| {
            let path = out.join(format!("tuned_{instance}.ssv"));
            let text = legsim_cosim::ssp::ssv_text("tuned", params);
            legsim_cosim::output::write_atomic(&path, text.as_bytes())?;
            Ok(path)
        })
        .collect()
}

/// The tuned values of `params` on a bound of `tune`: name, value, which bound and its limit.
fn active_bounds(tune: &Tune, params: &[f64]) -> Vec<serde_json::Value> {
    tune.bounds
        .iter()
        .zip(params)
        .filter_map(|(b, v)| {
            let (side, limit) = b.active(*v)?;
            Some(
                serde_json::json!({"name": b.name, "value": v, "bound": side.name(),
                "limit": limit}),
            )
        })
        .collect()
}

/// `tune.json`: the system, the target and its objective, the bounds, the best evaluation
/// and the history of the objective.
pub fn tune_json(tune: &Tune, report: &TuneReport) -> serde_json::Value {
    let best = &report.best;
    let params: serde_json::Map<String, serde_json::Value> = tune
        .bounds
        .iter()
        .zip(&best.params)
        .map(|(b, v)| (b.name.clone(), (*v).into()))
        .collect();
    let terms: serde_json::Map<String, serde_json::Value> = tune
        .target
        .term_names()
        .iter()
        .zip(&best.terms)
        .map(|(n, v)| (n.to_string(), (*v).into()))
        .collect();
    let bounds: Vec<serde_json::Value> = tune
        .bounds
        .iter()
        .map(|b| serde_json::json!({"name": b.name, "lo": b.lo, "hi": b.hi, "start": b.start}))
        .collect();
    serde_json::json!({
        // The workspace shares one version: the library's is the CLI's.
        "tool": format!("legsim {}", env!("CARGO_PKG_VERSION")),
        "system": tune.system.display().to_string(),
        "target": target_json(&tune.target),
        "bounds": bounds,
        // The tuned values the search left on a bound (within a millionth of its range).
        "active_bounds": active_bounds(tune, &best.params),
        "best": {
            "evaluation": best.index,
            "objective": best.objective,
            "params": params,
            "terms": terms,
        },
        "evaluations": report.history.len(),
        "failed": report.history.iter().filter(|e| e.error.is_some()).count(),
        "iterations": report.iterations,
        "termination": report.termination,
        "elapsed_s": report.elapsed.as_secs_f64(),
        "objective_history": report.history.iter().map(|e| e.objective).collect::<Vec<_>>(),
    })
}

/// The target's kind, weights and objective formula.
fn target_json(target: &Target) -> serde_json::Value {
    match target {
        Target::Reference(r) => serde_json::json!({
            "kind": "reference",
            "weight_angle": r.weight_angle,
            "weight_torque": r.weight_torque,
            "objective": "w_a (RMSE_angle / range_angle)^2 + w_t (RMSE_torque / range_torque)^2",
        }),
        Target::Criterion(c) => serde_json::json!({
            "kind": "criterion",
            "dorsiflexion_rad": c.dorsiflexion_rad,
            "clearance_m": c.clearance_m,
            "objective": "((DF - target) / 0.05 rad)^2 + (max(0, c_min - clearance) / 0.01 m)^2",
        }),
    }
}

/// Writes [`tune_json`] to `path` (replaced whole).
pub fn write_tune_json(path: &Path, tune: &Tune, report: &TuneReport) -> Result<()> {
    let text = serde_json::to_string_pretty(&tune_json(tune, report))? + "\n";
    legsim_cosim::output::write_atomic(path, text.as_bytes())
}
