//! Outputs of an estimate: `params.json` (the contract's fields), an SSP 1.0 parameter-values
//! file for the controller and a PNG of K, D and the torque fit.

use std::fmt::Write as _;

use serde_json::{Value, json};

use crate::Estimate;

/// Slots of the controller's parameter vectors (`k[0]..k[8]`, `theta_eq[0]..theta_eq[3]`).
const COEFFICIENT_SLOTS: usize = 9;
const SECTION_SLOTS: usize = 4;

/// The `params.json` document: the contract's fields, diagnostics, and `extra` (options used).
pub fn params_json(est: &Estimate, extra: Value) -> Value {
    let imp = &est.impedance;
    let o = &est.options;
    json!({
        "k": imp.k,
        "d": imp.d,
        "theta_eq": imp.theta_eq,
        "sections": imp.sections.ends(),
        "stance_end": imp.stance_end,
        "cost": est.fit.cost,
        "rmse": est.fit.rmse,
        "r2": est.fit.r2,
        "status": est.status,
        "iterations": est.iterations,
        "qp_solves": est.qp_solves,
        "k_min": est.k_min,
        "d_min": est.d_min,
        "at_bounds": est.at_bounds,
        "stance_means": est.stance_means,
        "unidentified": est.stance_means.map(|m| m.unidentified()).unwrap_or_default(),
        "elapsed_s": est.elapsed_s,
        "n_samples": est.data.len(),
        "units": {
            "k": "N.m/rad, coefficient of t^i (t = gait fraction)",
            "d": "N.m.s/rad, coefficient of t^i",
            "theta_eq": "rad",
            "cost": "N.m, |tau_data - tau|_2",
            "rmse": "N.m",
        },
        "options": {
            "order_k": o.order_k,
            "order_d": o.order_d,
            "stance_end": o.stance_end,
            "lipschitz": o.lipschitz,
            "theta_eq_bounds": [o.theta_eq_bounds.0, o.theta_eq_bounds.1],
            "theta_eq_fixed": o.theta_eq,
            "stance_only": o.stance_only,
            "positivity_grid_step": o.grid_step,
            "format": est.data.format,
            "stride_period": est.data.stride_period,
            "stride_period_source": est.data.stride_period_source,
            "torque_source": est.data.torque_source,
            "extra": extra,
        },
        "samples": {
            "t": est.data.t,
            "theta": est.data.theta,
            "theta_dot": est.data.theta_dot,
            "tau_data": est.data.tau,
            "tau_fit": est.tau_fit,
        },
    })
}

/// SSP 1.0 ParameterValues (`.ssv`) with the controller's unqualified parameter names.
pub fn ssv(est: &Estimate, name: &str) -> Result<String, String> {
    let imp = &est.impedance;
    let ends = imp.sections.ends();
    if imp.k.len() > COEFFICIENT_SLOTS || imp.d.len() > COEFFICIENT_SLOTS {
        return Err("the controller holds polynomials up to order 8".into());
    }
    if imp.theta_eq.len() > SECTION_SLOTS {
        return Err("the controller holds at most 4 sections".into());
    }
    let mut params: Vec<(String, String, String)> = Vec::new();
    let mut real = |n: String, v: f64| params.push((n, "Real".into(), format!("{v:e}")));
    for (name, coef) in [("k", &imp.k), ("d", &imp.d)] {
        for i in 0..COEFFICIENT_SLOTS {
            real(format!("{name}[{i}]"), coef.get(i).copied().unwrap_or(0.0));
        }
    }
    real("stance_end".into(), imp.stance_end);
    // Unused section ends stay at 1 (never reached); unused equilibria at 0.
    for i in 0..SECTION_SLOTS - 1 {
        real(
            format!("section_end[{i}]"),
            ends.get(i).copied().unwrap_or(1.0),
        );
    }
    for i in 0..SECTION_SLOTS {
        real(
            format!("theta_eq[{i}]"),
            imp.theta_eq.get(i).copied().unwrap_or(0.0),
        );
    }
    // The estimate is untuned: K_tuned = 1 K + 0, D_tuned = 1 D.
    real("alpha".into(), 1.0);
    real("beta".into(), 1.0);
    real("gamma".into(), 0.0);
    params.push((
        "n_sections".into(),
        "Integer".into(),
        imp.theta_eq.len().to_string(),
    ));
    Ok(ssv_document(name, &params))
}

fn ssv_document(name: &str, params: &[(String, String, String)]) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<ssv:ParameterSet xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"{}\">",
        xml_escape(name)
    );
    s.push_str("  <ssv:Parameters>\n");
    for (n, kind, v) in params {
        let _ = writeln!(
            s,
            "    <ssv:Parameter name=\"{}\"><ssv:{kind} value=\"{v}\"/></ssv:Parameter>",
            xml_escape(n)
        );
    }
    s.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
