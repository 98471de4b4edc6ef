//! Who wears the prosthesis in the demo: the plant's neuromuscular amputee (`subject = 2`,
//! Geyer and Herr 2010 amputated as in Thatte and Geyer 2016), at *first exposure* and
//! *adapted*, and the controller's time-based phase synchronised with the subject's own stride.
//!
//! - **First exposure**: the subject's gains found with an ideal biological ankle
//!   (`subject/gains/amputee.json`, the plant's start values), unchanged.
//! - **Adapted**: the gains re-optimised with the paper's controller and that set in the loop
//!   (`subject/gains/adapted/<set>.json`: from the first-exposure gains, the same cost, the
//!   budget and seed in each file's provenance), as Thatte and Geyer 2016 re-optimised the
//!   human with each prosthesis controller. Read, never recomputed here.
//! - **Synchronisation** (the paper's subject walked each set after a tuning phase, his gait
//!   in step with the time-based phase): each run first walks `WARM_UP_STRIDES` (6) strides
//!   with the controller's `stride_period` at [`OWN_STRIDE`]; the mean of its strides after the
//!   first `SETTLING_STRIDES` (2; prosthetic heel strike to heel strike, the plant's
//!   `gait_phase` wraps) is then the run's `stride_period`, for the controller and the plant's
//!   first estimate (`legsim_subject::walk::synchronised_stride`, the rule the adapted gains
//!   were searched under). A warm-up the subject fell in, or without such a stride, keeps
//!   [`OWN_STRIDE`]. An adapted subject (a set's or a variant's) on the demo's own package and
//!   protocol (no `--param`) reads the stride that warm-up gave when its gains were committed
//!   (`prosthesis_plant::amputee::ADAPTED_STRIDES`, which tests/python/test_master_crosscheck.py
//!   walks back to the bit: the sets' with `legsim run`, every one with the demo's warm-ups),
//!   as it reads its gains.
//! - **Numerics**: the body's substep is [`SUBSTEP`], the one every committed gains file was
//!   found with (their provenance), so that a run is the walk the gains were scored on.
//!
//! This subject is the demo's default ([`DEFAULT_SUBJECT`]); `--param plant.subject=0` (or 1)
//! runs the plant's prescribed subjects instead: the paper's 1.3 s stride, no warm-up, no
//! adapted runs. The plant FMU's own default stays the prescribed limb (its `subject`
//! parameter, 0): a system that loads it alone, a sweep or a tuning runs that.

use anyhow::{Result, bail};
use legsim_cosim::params::ParamOverride;
use legsim_gait::{Columns, Table};

use crate::simulate::{RunRecord, StrideSource};
use neuromuscular_subject::reflex::Gains;

/// The plant's gait phase, whose wraps are the prosthetic heel strikes a warm-up's stride is
/// measured between.
pub const GAIT_PHASE: &str = "plant.gait_phase";

/// The plant's code of the neuromuscular amputee (`plant.subject`).
pub const NEUROMUSCULAR: i64 = 2;

/// The demo's subject without a `--param plant.subject=N`: the neuromuscular amputee (issue
/// 28: its adapted subjects of all four sets walk their 20 strides); `--param plant.subject=0`
/// runs the plant's own default, the prescribed residual limb, for comparison.
pub const DEFAULT_SUBJECT: i64 = 2;

/// The subject's own stride before the paper's controller (s): the amputee with the ideal
/// ankle on the committed gains, 0.7 m/s (tools/subject known answer 1.578 s, rounded as the
/// adapted searches used it).
pub const OWN_STRIDE: f64 = 1.58;

pub use legsim_subject::walk::WARM_UP_STRIDES;

/// The body's substep with the neuromuscular subject (s): `legsim subject`'s walks'.
pub const SUBSTEP: f64 = prosthesis_plant::amputee::GAINS_SUBSTEP;

/// The subject of the runs: the plant's `subject` as the last override of it in `params`
/// sets it (typed by the plant's variable), else [`DEFAULT_SUBJECT`].
pub fn subject_code(params: &[ParamOverride]) -> Result<i64> {
    let Some(code) = crate::plant_params::overridden(params, "subject")? else {
        return Ok(DEFAULT_SUBJECT);
    };
    if !(0.0..=2.0).contains(&code) {
        let given = legsim_cosim::params::last_of(params, "plant", "subject");
        bail!(
            "--param {}: the plant's subject is 0, 1 or 2",
            given.map_or("plant.subject", ParamOverride::as_str)
        );
    }
    Ok(code as i64)
}

/// How the subject meets the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Exposure {
    /// The gains found with the ideal ankle.
    FirstExposure,
    /// The gains re-optimised with this set in the loop.
    Adapted,
}

/// The run name of set `set` adapted (`A_adapted`).
pub fn adapted_name(set: &str) -> String {
    format!("{set}{ADAPTED_SUFFIX}")
}

/// The set (or variant) of an adapted run's name (`A` of `A_adapted`); `None` for another run.
pub fn adapted_key(run: &str) -> Option<&str> {
    run.strip_suffix(ADAPTED_SUFFIX)
}

const ADAPTED_SUFFIX: &str = "_adapted";

/// The adapted gains of `set` as the plant's parameters (`plant.gain_<name>=value`); `None`
/// for a set without committed adapted gains.
pub fn adapted_params(set: &str) -> Option<Vec<ParamOverride>> {
    neuromuscular_subject::gains::adapted_to(set).map(|g| gain_params(&g))
}

/// `gains` as the plant's `gain_<name>` parameters (shortest round-trip decimals).
pub fn gain_params(gains: &Gains) -> Vec<ParamOverride> {
    Gains::PARAMETER_NAMES
        .iter()
        .zip(gains.values())
        .map(|(name, value)| ParamOverride::new(&format!("plant.{name}"), value))
        .collect()
}

/// The warm-up's stride (s) by `legsim_subject::walk::synchronised_stride`; `None` if it has
/// no stride past its settling strides.
pub fn warm_up_stride(table: &Table) -> Result<Option<f64>> {
    let time = table.require("time")?;
    let phase = table.require(GAIT_PHASE)?;
    Ok(legsim_subject::walk::synchronised_stride(time, phase))
}

/// The synchronisation rule, as `summary.json` states it.
pub const SYNCHRONISATION: &str = "neuromuscular subject: a warm-up walk of 6 strides with the \
    controller's and the plant's stride_period at 1.58 s (the subject's stride with the ideal \
    ankle); the mean of its complete strides after the first 2 (prosthetic heel strike to heel \
    strike) is the run's stride_period, 1.58 s kept when the subject fell in the warm-up or it has \
    none; an adapted run (a set's or a variant's) on the demo's own package without --param reads the stride that \
    warm-up gave when its gains were committed (walks.*.stride_from = adapted-record); the \
    prescribed subjects keep the paper's 1.3 s";

/// How one run walked.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Walk {
    /// How it was simulated (absent with existing results).
    #[serde(flatten)]
    pub record: Option<crate::simulate::RunRecord>,
    /// Complete strides in the results (prosthetic heel strike to heel strike).
    pub strides_complete: usize,
    /// The mean duration of those strides (s).
    pub mean_stride_s: Option<f64>,
    /// Simulated time in the results (s).
    pub walked_s: f64,
    /// Farthest the hip got from the belt's middle (m, `plant.hip_x`).
    pub drift_m: Option<f64>,
    /// RMS of the controller's phase minus the gait's (`plant.gait_phase`) over the analysed
    /// strides: how far the time-based phase and the subject's gait drift apart.
    pub phase_rms: Option<f64>,
}

impl Walk {
    /// Whether the plant ended the run (the subject fell or stepped off the belt), as far as the
    /// run's record says (results read back without one: not known, false).
    pub fn ended(&self) -> bool {
        self.record.as_ref().is_some_and(|r| r.ended_at_s.is_some())
    }

    /// The walk of the results `table` (with the run's record when it was simulated).
    pub fn of(
        table: &Table,
        record: Option<&crate::simulate::RunRecord>,
        phase_rms: Option<f64>,
    ) -> Result<Walk> {
        let time = table.require("time")?;
        let phase = table.require("plant.gait_phase")?;
        let strides = legsim_gait::complete_strides(phase);
        let total: f64 = strides.iter().map(|s| time[s.end] - time[s.start]).sum();
        Ok(Walk {
            record: record.cloned(),
            strides_complete: strides.len(),
            mean_stride_s: (!strides.is_empty()).then(|| total / strides.len() as f64),
            walked_s: time.last().copied().unwrap_or_default(),
            drift_m: table
                .column("plant.hip_x")
                .map(|x| x.iter().fold(0.0f64, |m, v| m.max(v.abs()))),
            phase_rms,
        })
    }
}

/// The walks as a console table.
pub fn walk_table(walks: &std::collections::BTreeMap<String, Walk>) -> String {
    use std::fmt::Write as _;
    let mut out = String::from(
        "run           exposure        stride period (s)  warm-up (s)  strides  mean stride (s)  ended at (s)  drift (m)  phase RMS\n",
    );
    let opt = |v: Option<f64>, digits: usize| {
        v.map_or_else(|| "-".to_owned(), |v| format!("{v:.digits$}"))
    };
    let warm_up = |r: Option<&RunRecord>| {
        let stride = opt(r.and_then(|r| r.warm_up_stride_s), 3);
        match r.map(|r| r.stride_from) {
            Some(StrideSource::AdaptedRecord) => format!("{stride}*"),
            _ => stride,
        }
    };
    let on_record = walks.values().any(|w| {
        w.record
            .as_ref()
            .is_some_and(|r| r.stride_from == StrideSource::AdaptedRecord)
    });
    for (name, w) in walks {
        let r = w.record.as_ref();
        let exposure = r.map_or("-", |r| match r.exposure {
            _ if r.subject != NEUROMUSCULAR => "prescribed",
            Exposure::FirstExposure => "first exposure",
            Exposure::Adapted => "adapted",
        });
        let ended = match r {
            Some(r) => r
                .ended_at_s
                .map_or_else(|| "no".to_owned(), |t| format!("{t:.3}")),
            None => "-".to_owned(),
        };
        let _ = writeln!(
            out,
            "{name:<13} {exposure:<15} {:>17}  {:>11}  {:>7}  {:>15}  {ended:>12}  {:>9}  {:>9}",
            opt(r.map(|r| r.stride_period_s), 3),
            warm_up(r),
            w.strides_complete,
            opt(w.mean_stride_s, 3),
            opt(w.drift_m, 2),
            opt(w.phase_rms, 3),
        );
    }
    if on_record {
        out.push_str(
            "* the adapted subject's stride on record with its gains (the same warm-up, walked \
             when they were committed; with a --param the run walks it again)\n",
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_subject_is_the_last_override_or_the_default() {
        assert_eq!(subject_code(&[]).unwrap(), DEFAULT_SUBJECT);
        let given = |texts: &[&str]| {
            legsim_cosim::params::parse_all(texts.iter().copied(), "--param").unwrap()
        };
        assert_eq!(
            subject_code(&given(&["plant.subject=2", "plant.subject=0"])).unwrap(),
            0
        );
        let why = subject_code(&given(&["plant.subject=3"]))
            .unwrap_err()
            .to_string();
        assert_eq!(
            why,
            "--param plant.subject=3: the plant's subject is 0, 1 or 2"
        );
        let why = format!(
            "{:#}",
            subject_code(&given(&["plant.subject=one"])).unwrap_err()
        );
        assert!(
            why.contains("--param plant.subject=one") && why.contains("Integer"),
            "{why}"
        );
    }

    #[test]
    fn the_substep_is_the_one_the_gains_were_found_with() {
        let files = neuromuscular_subject::gains::ADAPTED_JSON.map(|(_, text)| text);
        for text in [neuromuscular_subject::gains::AMPUTEE_JSON]
            .into_iter()
            .chain(files)
        {
            let file: serde_json::Value = serde_json::from_str(text).unwrap();
            assert_eq!(file["provenance"]["settings"]["walk"]["substep"], SUBSTEP);
        }
    }

    #[test]
    fn every_set_has_adapted_gains_as_plant_parameters() {
        for set in ["A", "B", "C", "D"] {
            let params = adapted_params(set).unwrap();
            assert_eq!(params.len(), neuromuscular_subject::reflex::COUNT);
            assert!(
                params[0].as_str().starts_with("plant.gain_sol_force="),
                "{}",
                params[0]
            );
        }
        assert!(adapted_params("E").is_none());
    }

    #[test]
    fn the_warm_up_stride_skips_the_settling_strides() {
        // Strides of 1.0, 1.2, 1.5 and 1.5 s: the mean of the last two.
        let strikes = [0.0, 1.0, 2.2, 3.7, 5.2];
        let time: Vec<f64> = (0..=5400).map(|k| k as f64 * 1e-3).collect();
        let phase = time
            .iter()
            .map(|&t| {
                let k = strikes.iter().rposition(|&s| s <= t).unwrap();
                let next = strikes.get(k + 1).copied().unwrap_or(strikes[k] + 1.5);
                (t - strikes[k]) / (next - strikes[k])
            })
            .collect();
        let table = Table::from_columns(vec![
            ("time".into(), time),
            ("plant.gait_phase".into(), phase),
        ])
        .unwrap();
        let stride = warm_up_stride(&table).unwrap().unwrap();
        assert!((stride - 1.5).abs() < 2e-3, "{stride}");
    }
}
