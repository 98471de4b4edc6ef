//! Gait metrics of one run, from the gait-cycle analysis shared with the demo
//! ([`legsim_gait::analyse`]: strides segmented at the wraps of `plant.gait_phase`, resampled
//! on 0..100 % of the gait cycle, ensemble mean over the last `average_last` complete strides);
//! each metric is an extremum of a mean curve over a window of the cycle.

use std::fmt;
use std::str::FromStr;

use anyhow::{Context, Result, bail};
use legsim_gait::{Columns, GaitCycle, STANCE_END, col};

pub use legsim_gait::Table;

pub const TIME: &str = col::TIME;
pub const GAIT_PHASE: &str = col::GAIT_PHASE;
pub const ANKLE_ANGLE: &str = col::ANKLE_ANGLE;
pub const APPLIED_TORQUE: &str = col::APPLIED_TORQUE;
pub const ANKLE_POWER: &str = col::ANKLE_POWER;
pub const FOOT_CLEARANCE: &str = col::FOOT_CLEARANCE;

/// The columns a sweep records (besides `time`): all the metrics need.
pub const RECORDED: [&str; 5] = [
    GAIT_PHASE,
    ANKLE_ANGLE,
    APPLIED_TORQUE,
    ANKLE_POWER,
    FOOT_CLEARANCE,
];

/// One column of `runs.csv` computed from a run's results.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Complete strides the averages use.
    StridesUsed,
    /// Greatest mean ankle angle over stance (0-63 %), rad.
    PeakStanceDorsiflexion,
    /// Least mean ankle angle over push-off (50-75 %), rad.
    PushOffMinAngle,
    /// Greatest mean applied torque (plantarflexor moment) over the cycle, N.m.
    PeakTorque,
    /// Greatest mean ankle power over push-off (40-70 %), W.
    PeakPushOffPower,
    /// Least mean foot clearance in mid swing (68-95 %), m.
    MinSwingFootClearance,
    /// Range of the mean ankle angle over the cycle, rad.
    RangeOfMotion,
}

impl Metric {
    pub const ALL: [Metric; 7] = [
        Metric::StridesUsed,
        Metric::PeakStanceDorsiflexion,
        Metric::PushOffMinAngle,
        Metric::PeakTorque,
        Metric::PeakPushOffPower,
        Metric::MinSwingFootClearance,
        Metric::RangeOfMotion,
    ];

    /// What a figure draws when no metric is chosen: the peak push-off power, the ankle's
    /// main contribution to propulsion and what tuning a prosthesis is mostly about
    /// (`strides_used`, the first column, is the same in every run of a sweep).
    pub const DEFAULT_PLOT: Metric = Metric::PeakPushOffPower;

    /// What the metric is, for a figure's title.
    pub fn description(self) -> &'static str {
        match self {
            Metric::StridesUsed => "complete strides averaged",
            Metric::PeakStanceDorsiflexion => "peak stance dorsiflexion",
            Metric::PushOffMinAngle => "push-off plantarflexion (least angle 50-75 %)",
            Metric::PeakTorque => "peak plantarflexor torque",
            Metric::PeakPushOffPower => "peak push-off power",
            Metric::MinSwingFootClearance => "least swing foot clearance",
            Metric::RangeOfMotion => "ankle range of motion",
        }
    }

    /// The metric's unit.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::StridesUsed => "strides",
            Metric::PeakStanceDorsiflexion | Metric::PushOffMinAngle | Metric::RangeOfMotion => {
                "rad"
            }
            Metric::PeakTorque => "N.m",
            Metric::PeakPushOffPower => "W",
            Metric::MinSwingFootClearance => "m",
        }
    }

    /// The column name in `runs.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Metric::StridesUsed => "strides_used",
            Metric::PeakStanceDorsiflexion => "peak_stance_dorsiflexion_rad",
            Metric::PushOffMinAngle => "push_off_min_angle_rad",
            Metric::PeakTorque => "peak_torque_nm",
            Metric::PeakPushOffPower => "peak_push_off_power_w",
            Metric::MinSwingFootClearance => "min_swing_foot_clearance_m",
            Metric::RangeOfMotion => "range_of_motion_rad",
        }
    }

    /// The metric of an analysed run.
    pub fn value(self, cycle: &GaitCycle) -> Result<f64> {
        Ok(match self {
            Metric::StridesUsed => cycle.strides_used as f64,
            Metric::PeakStanceDorsiflexion => cycle.angle.max_over(0, STANCE_END),
            Metric::PushOffMinAngle => cycle.angle.min_over(50, 75),
            Metric::PeakTorque => cycle.torque.max_over(0, 100),
            Metric::PeakPushOffPower => cycle.power.max_over(40, 70),
            Metric::MinSwingFootClearance => cycle
                .foot_clearance
                .as_ref()
                .with_context(|| format!("the results have no column {FOOT_CLEARANCE:?}"))?
                .min_over(STANCE_END + 5, 95),
            Metric::RangeOfMotion => cycle.angle.max_over(0, 100) - cycle.angle.min_over(0, 100),
        })
    }
}

impl FromStr for Metric {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Metric> {
        Metric::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .with_context(|| {
                let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
                format!("unknown metric {s:?}; known: {}", names.join(", "))
            })
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The metrics of one run's results, in the order of `metrics`.
pub fn compute<T: Columns + ?Sized>(
    table: &T,
    metrics: &[Metric],
    average_last: usize,
) -> Result<Vec<f64>> {
    let cycle = analyse(table, average_last)?;
    metrics.iter().map(|m| m.value(&cycle)).collect()
}

/// The shared gait-cycle analysis, with a hint when the run was too short.
pub fn analyse<T: Columns + ?Sized>(table: &T, average_last: usize) -> Result<GaitCycle> {
    let phase = table.require(GAIT_PHASE)?;
    if legsim_gait::complete_strides(phase).is_empty() {
        bail!(
            "no complete stride in the results ({} samples); simulate longer",
            phase.len()
        );
    }
    legsim_gait::analyse(table, average_last)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_synthetic_gait() {
        let h = 0.001;
        let n = (2.0 * 1.3 / h) as usize + 50;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let phase: Vec<f64> = time.iter().map(|t| (t / 1.3).fract()).collect();
        let angle: Vec<f64> = phase
            .iter()
            .map(|s| 0.2 * (std::f64::consts::TAU * s).sin())
            .collect();
        let clearance: Vec<f64> = phase.clone();
        let table = Table::from_columns(vec![
            (TIME.into(), time),
            (GAIT_PHASE.into(), phase),
            (ANKLE_ANGLE.into(), angle.clone()),
            (APPLIED_TORQUE.into(), angle.clone()),
            (ANKLE_POWER.into(), angle),
            (FOOT_CLEARANCE.into(), clearance),
        ])
        .unwrap();
        let v = compute(&table, &Metric::ALL, 15).unwrap();
        assert_eq!(v[0], 2.0);
        assert!((v[1] - 0.2).abs() < 1e-4, "{v:?}");
        assert!((v[6] - 0.4).abs() < 1e-4, "{v:?}");
        assert!((v[5] - 0.68).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn a_run_without_a_complete_stride_says_simulate_longer() {
        let table = Table::from_columns(vec![
            (TIME.into(), vec![0.0, 0.001]),
            (GAIT_PHASE.into(), vec![0.0, 0.001]),
        ])
        .unwrap();
        let e = compute(&table, &Metric::ALL, 15).unwrap_err();
        assert!(e.to_string().contains("simulate longer"), "{e}");
    }
}
