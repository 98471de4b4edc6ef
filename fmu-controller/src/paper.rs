//! The paper's eight parameter sets (A-D, optimized and tuned) as FMU variable values.
//!
//! Read from `data/paper_parameter_sets.json`, whose coefficient lists are highest power
//! first; here they are reordered to the FMU's power index (`k[i]` multiplies `s^i`).

use std::collections::BTreeMap;

use legsim_model::Model;
use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::law::{MAX_SECTIONS, N_COEFFICIENTS};

const PAPER_JSON: &str = include_str!("../../data/paper_parameter_sets.json");

/// One named set of FMU parameter values, e.g. `A_tuned`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterSet {
    /// `<set>_optimized` or `<set>_tuned`.
    pub name: String,
    /// The paper's set label, `A`..`D`.
    pub set: String,
    /// Tuned (alpha, beta, gamma and theta_eq of Section III-B) or optimized (alpha = beta = 1,
    /// gamma = 0, the optimized equilibria).
    pub tuned: bool,
    /// `(FMU variable name, value)`: every `k[i]`, `d[i]`, `stance_end`, `n_sections` (as f64),
    /// every `section_end[j]` and `theta_eq[j]` (unused entries 1.0 and 0.0), `alpha`, `beta`,
    /// `gamma`.
    pub values: Vec<(String, f64)>,
}

impl ParameterSet {
    pub fn value(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }

    /// Set every value through the declared setters, then run the cross-variable checks;
    /// on any error `model` is left unchanged.
    pub fn apply_to(&self, model: &mut Controller) -> Result<(), String> {
        let info = Controller::info();
        let mut candidate = model.clone();
        for (name, value) in &self.values {
            let vr = info
                .value_reference(name)
                .ok_or_else(|| format!("{}: no variable {name}", self.name))?;
            let var = &info.variables[vr as usize];
            if var.set.is_none() {
                return Err(format!("{}: {name} is not settable", self.name));
            }
            var.write(&mut candidate, *value)
                .map_err(|e| format!("{}: {e}", self.name))?;
        }
        candidate
            .check_parameters()
            .map_err(|e| format!("{}: {e}", self.name))?;
        *model = candidate;
        Ok(())
    }
}

#[derive(Deserialize)]
struct PaperFile {
    conventions: Conventions,
    sets: BTreeMap<String, PaperSet>,
}

#[derive(Deserialize)]
struct Conventions {
    stance_end: f64,
}

#[derive(Deserialize)]
struct PaperSet {
    sections: Vec<f64>,
    theta_eq_optimized: Vec<f64>,
    theta_eq_tuned: Vec<f64>,
    k: Vec<f64>,
    d: Vec<f64>,
    alpha: f64,
    beta: f64,
    gamma: f64,
}

/// All eight sets, in the order A_optimized, A_tuned, B_optimized, ..., D_tuned.
pub fn paper_sets() -> Vec<ParameterSet> {
    let file: PaperFile =
        serde_json::from_str(PAPER_JSON).expect("data/paper_parameter_sets.json is valid");
    let stance_end = file.conventions.stance_end;
    file.sets
        .iter()
        .flat_map(|(label, set)| {
            [false, true].map(|tuned| parameter_set(label, set, tuned, stance_end))
        })
        .collect()
}

/// One set by name, e.g. `paper_set("B_tuned")`.
pub fn paper_set(name: &str) -> Option<ParameterSet> {
    paper_sets().into_iter().find(|s| s.name == name)
}

fn parameter_set(label: &str, set: &PaperSet, tuned: bool, stance_end: f64) -> ParameterSet {
    let (theta_eq, alpha, beta, gamma) = if tuned {
        (&set.theta_eq_tuned, set.alpha, set.beta, set.gamma)
    } else {
        (&set.theta_eq_optimized, 1.0, 1.0, 0.0)
    };
    let n_sections = set.sections.len() - 1;
    assert_eq!(
        theta_eq.len(),
        n_sections,
        "set {label}: one theta_eq per section"
    );
    let mut values = Vec::new();
    values.extend(power_indexed("k", &set.k));
    values.extend(power_indexed("d", &set.d));
    values.push(("stance_end".to_string(), stance_end));
    values.push(("n_sections".to_string(), n_sections as f64));
    // sections = [0, end_0, ..., 1]: the interior points are the section ends.
    let ends = &set.sections[1..n_sections];
    values.extend(padded("section_end", ends, MAX_SECTIONS - 1, 1.0));
    values.extend(padded("theta_eq", theta_eq, MAX_SECTIONS, 0.0));
    values.push(("alpha".to_string(), alpha));
    values.push(("beta".to_string(), beta));
    values.push(("gamma".to_string(), gamma));
    ParameterSet {
        name: format!("{label}_{}", if tuned { "tuned" } else { "optimized" }),
        set: label.to_string(),
        tuned,
        values,
    }
}

/// The paper lists the highest power first; the FMU indexes by power.
fn power_indexed(base: &str, highest_first: &[f64]) -> Vec<(String, f64)> {
    assert!(
        highest_first.len() <= N_COEFFICIENTS,
        "{base}: at most 9 coefficients"
    );
    let by_power: Vec<f64> = highest_first.iter().rev().copied().collect();
    padded(base, &by_power, N_COEFFICIENTS, 0.0)
}

fn padded(base: &str, values: &[f64], len: usize, fill: f64) -> Vec<(String, f64)> {
    (0..len)
        .map(|i| {
            (
                format!("{base}[{i}]"),
                values.get(i).copied().unwrap_or(fill),
            )
        })
        .collect()
}
