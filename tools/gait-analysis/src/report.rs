//! What the plant did, beside what the findings judge: the ankle's range, the ankle set
//! against the normative gait of Schwartz et al. (2008) ([`crate::normative`]), the humps of the
//! vertical ground reaction force, and whether the joint's range-of-motion stops and the drive's
//! envelope were reached.
//!
//! Plain functions of plain data ([`range`], [`grf_humps`], [`share_percent`], [`limits`]) and
//! [`plant_report`], which applies them to a results table with the strides [`crate::analyse`]
//! averages.

use anyhow::Result;
use serde::Serialize;

use crate::normative::{AnkleQuantity, Comparison, SpeedGroup, compare, schwartz2008};
use crate::{Columns, POINTS, Stride, col, complete_strides, ensemble, last_strides};

/// Window (in % of the cycle) of the first, loading-response hump of the vertical GRF.
pub const FIRST_HUMP_WINDOW: (usize, usize) = (0, 30);
/// Window (in % of the cycle) of the second, push-off hump of the vertical GRF.
pub const SECOND_HUMP_WINDOW: (usize, usize) = (30, 65);

/// The subject whose mass and weight normalise the kinetics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Subject {
    /// Body mass, kg.
    pub body_mass_kg: f64,
    /// Body height, m.
    pub body_height_m: f64,
}

impl Subject {
    /// Body weight, N.
    pub fn weight_n(&self) -> f64 {
        self.body_mass_kg * crate::normative::GRAVITY
    }
}

/// Least and greatest value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// Least value.
    pub min: f64,
    /// Greatest value.
    pub max: f64,
}

/// The least and greatest of `values` (NaNs ignored); `None` if there is none.
pub fn range(values: impl IntoIterator<Item = f64>) -> Option<Range> {
    values
        .into_iter()
        .filter(|v| !v.is_nan())
        .fold(None, |r: Option<Range>, v| {
            Some(r.map_or(Range { min: v, max: v }, |r| Range {
                min: r.min.min(v),
                max: r.max.max(v),
            }))
        })
}

/// A point of a curve on the 0-100 % grid: its value and where it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The curve's value there.
    pub value: f64,
    /// Where, in % of the gait cycle.
    pub percent: f64,
}

/// The humps of the vertical GRF of a stance, in the unit of the curve (body weights in
/// [`PlantReport`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GrfHumps {
    /// Loading-response hump: the greatest value over [`FIRST_HUMP_WINDOW`].
    pub first_hump: Peak,
    /// Mid-stance valley: the least value between the two humps (both included).
    pub valley: Peak,
    /// Push-off hump: the greatest value over [`SECOND_HUMP_WINDOW`].
    pub second_hump: Peak,
}

/// The humps of `curve`, a mean on the 0-100 % grid ([`POINTS`] values); the first extreme on
/// ties.
pub fn grf_humps(curve: &[f64]) -> GrfHumps {
    assert_eq!(curve.len(), POINTS, "a curve on the 0-100 % grid");
    let pick = |lo: usize, hi: usize, better: fn(f64, f64) -> bool| {
        let k = (lo..=hi).fold(lo, |best, k| {
            if better(curve[k], curve[best]) {
                k
            } else {
                best
            }
        });
        Peak {
            value: curve[k],
            percent: k as f64,
        }
    };
    let first_hump = pick(FIRST_HUMP_WINDOW.0, FIRST_HUMP_WINDOW.1, |a, b| a > b);
    let second_hump = pick(SECOND_HUMP_WINDOW.0, SECOND_HUMP_WINDOW.1, |a, b| a > b);
    let valley = pick(
        first_hump.percent as usize,
        second_hump.percent as usize,
        |a, b| a < b,
    );
    GrfHumps {
        first_hump,
        valley,
        second_hump,
    }
}

/// Share (%) of `values` for which `pred` holds; `0` for no values.
pub fn share_percent(values: &[f64], pred: impl Fn(f64) -> bool) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    100.0 * values.iter().filter(|&&v| pred(v)).count() as f64 / values.len() as f64
}

/// Whether the joint's range-of-motion stops and the drive's envelope were reached; every field
/// `None` when the plant does not record the signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// Share (%) of the samples with a stop engaged (|`plant.stop_torque`| > 0).
    pub stop_engaged_percent: Option<f64>,
    /// Largest |`plant.stop_torque`|, N.m.
    pub peak_stop_torque_nm: Option<f64>,
    /// Share (%) of the samples with the drive at its envelope (`plant.drive_limited` > 0.5).
    pub drive_limited_percent: Option<f64>,
}

/// [`Limits`] from the samples of the stop torque (N.m) and of the drive-limited flag, each
/// `None` when not recorded.
pub fn limits(stop_torque: Option<&[f64]>, drive_limited: Option<&[f64]>) -> Limits {
    Limits {
        stop_engaged_percent: stop_torque.map(|s| share_percent(s, |v| v.abs() > 0.0)),
        peak_stop_torque_nm: stop_torque.map(|s| s.iter().fold(0.0, |m: f64, v| m.max(v.abs()))),
        drive_limited_percent: drive_limited.map(|d| share_percent(d, |v| v > 0.5)),
    }
}

/// The stride-averaged ankle angle's range and the range of the raw samples, deg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleRange {
    /// Least and greatest value of the mean curve over the cycle, deg.
    pub mean: Range,
    /// Least and greatest sample over the analysed strides, deg.
    pub samples: Range,
}

/// The ankle of the mean stride against the normative gait of one speed group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NormativeReport {
    /// The Schwartz et al. (2008) speed group compared with.
    pub speed_group: SpeedGroup,
    /// Ankle angle, deg.
    pub angle_deg: Comparison,
    /// Ankle moment per body mass (`plant.applied_torque` / mass), N.m/kg.
    pub moment_n_m_per_kg: Comparison,
    /// Ankle power per body mass (`plant.ankle_power` / mass), W/kg.
    pub power_w_per_kg: Comparison,
}

/// Everything this module reports on one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlantReport {
    /// Ankle angle range, deg.
    pub ankle_angle_deg: AngleRange,
    /// The mean ankle against the normative gait.
    pub normative: NormativeReport,
    /// Humps of the mean `plant.grf_y` in body weights; `None` if not recorded.
    pub vertical_grf_bw: Option<GrfHumps>,
    /// When the prosthetic foot leaves the belt (% of the gait cycle): the first sample past
    /// 30 % of each analysed stride at which `plant.grf_y` is below the 20 N event threshold,
    /// averaged over the strides; `None` without the column or when a stride has none.
    pub foot_off_percent: Option<f64>,
    /// Stops and drive envelope, over the samples of the analysed strides.
    pub limits: Limits,
    /// The whole body (the neuromuscular subject's outputs); `None` without them.
    pub body: Option<crate::body_report::BodyReport>,
}

/// The report on the last `average_last` complete strides of `table` (the strides
/// [`crate::analyse`] averages), with the kinetics normalised by `subject` and compared with
/// the normative `group`.
pub fn plant_report<T: Columns + ?Sized>(
    table: &T,
    average_last: usize,
    subject: Subject,
    group: SpeedGroup,
) -> Result<PlantReport> {
    let phase = table.require(col::GAIT_PHASE)?;
    let complete = complete_strides(phase);
    let used = last_strides(&complete, average_last);
    let angle = table.require(col::ANKLE_ANGLE)?;
    let to_deg = |v: &[f64]| -> Vec<f64> { v.iter().map(|a| a.to_degrees()).collect() };
    let scaled = |name: &str, by: f64| -> Result<Vec<f64>> {
        let curve = ensemble(table.require(name)?, used)?;
        Ok(curve.mean.iter().map(|v| v / by).collect())
    };
    let angle_mean = to_deg(&ensemble(angle, used)?.mean);
    let samples = |v: &[f64]| -> Vec<f64> { stride_samples(v, used) };
    let mass = subject.body_mass_kg;
    let normative = |q| schwartz2008(group, q);
    Ok(PlantReport {
        ankle_angle_deg: AngleRange {
            mean: range(angle_mean.iter().copied()).expect("a curve has points"),
            samples: range(samples(angle).iter().map(|a| a.to_degrees()))
                .expect("a stride has samples"),
        },
        normative: NormativeReport {
            speed_group: group,
            angle_deg: compare(&angle_mean, &normative(AnkleQuantity::Angle)?),
            moment_n_m_per_kg: compare(
                &scaled(col::APPLIED_TORQUE, mass)?,
                &normative(AnkleQuantity::Moment)?,
            ),
            power_w_per_kg: compare(
                &scaled(col::ANKLE_POWER, mass)?,
                &normative(AnkleQuantity::Power)?,
            ),
        },
        vertical_grf_bw: match table.column(col::GRF_Y) {
            Some(_) => Some(grf_humps(&scaled(col::GRF_Y, subject.weight_n())?)),
            None => None,
        },
        foot_off_percent: table
            .column(col::GRF_Y)
            .and_then(|grf| foot_off_percent(grf, used)),
        limits: limits(
            table.column(col::STOP_TORQUE).map(samples).as_deref(),
            table.column(col::DRIVE_LIMITED).map(samples).as_deref(),
        ),
        body: crate::body_report::body_report(table, used, subject.weight_n()),
    })
}

/// Vertical force (N) below which the foot is off the belt: the events' threshold.
const FOOT_OFF_FORCE: f64 = 20.0;

/// The mean share of the stride (%, heel strike to heel strike, as the cycle is resampled)
/// at which the foot leaves the belt in `strides` (see [`PlantReport::foot_off_percent`]).
fn foot_off_percent(grf: &[f64], strides: &[Stride]) -> Option<f64> {
    let mut sum = 0.0;
    for s in strides {
        let share = |i: usize| (i - s.start) as f64 / (s.end - s.start) as f64;
        let off = (s.start..s.end).find(|&i| share(i) > 0.3 && grf[i] < FOOT_OFF_FORCE)?;
        sum += share(off) * 100.0;
    }
    (!strides.is_empty()).then(|| sum / strides.len() as f64)
}

/// The samples of `strides` (each from its heel strike up to, not including, the next).
pub fn stride_samples(values: &[f64], strides: &[Stride]) -> Vec<f64> {
    strides
        .iter()
        .flat_map(|s| values[s.start..s.end].iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Table;
    use crate::synthetic;
    use std::f64::consts::PI;

    const SUBJECT: Subject = Subject {
        body_mass_kg: 68.0,
        body_height_m: 1.70,
    };

    /// Two humps: 1.2 BW at 12 %, 1.1 BW at 48 %, a valley of 0.8 BW at 30 % between them
    /// (piecewise cosines), zero in swing from 62 %.
    fn two_humps(p: f64) -> f64 {
        let bump = |p: f64, at: f64, half: f64| {
            if (p - at).abs() < half {
                0.5 * (1.0 + (PI * (p - at) / half).cos())
            } else {
                0.0
            }
        };
        if p >= 62.0 {
            return 0.0;
        }
        0.8 + 0.4 * bump(p, 12.0, 18.0) + 0.3 * bump(p, 48.0, 18.0)
    }

    #[test]
    fn a_synthetic_two_hump_grf_gives_its_humps() {
        let curve: Vec<f64> = (0..POINTS).map(|k| two_humps(k as f64)).collect();
        let h = grf_humps(&curve);
        assert_eq!(h.first_hump.percent, 12.0);
        assert!((h.first_hump.value - 1.2).abs() < 1e-12);
        assert_eq!(h.second_hump.percent, 48.0);
        assert!((h.second_hump.value - 1.1).abs() < 1e-12);
        assert_eq!(h.valley.percent, 30.0);
        assert!((h.valley.value - 0.8).abs() < 1e-12);
    }

    #[test]
    fn ranges_and_shares() {
        assert_eq!(
            range([2.0, -1.0, f64::NAN, 3.0]),
            Some(Range {
                min: -1.0,
                max: 3.0
            })
        );
        assert_eq!(range(std::iter::empty()), None);
        assert_eq!(share_percent(&[0.0, 1.0, 0.0, 2.0], |v| v > 0.5), 50.0);
        assert_eq!(share_percent(&[], |_| true), 0.0);
    }

    #[test]
    fn limits_are_absent_when_not_recorded() {
        let none = limits(None, None);
        assert_eq!(none.stop_engaged_percent, None);
        assert_eq!(none.peak_stop_torque_nm, None);
        assert_eq!(none.drive_limited_percent, None);
        let some = limits(Some(&[0.0, -12.0, 3.0, 0.0]), Some(&[1.0, 0.0, 0.0, 0.0]));
        assert_eq!(some.stop_engaged_percent, Some(50.0));
        assert_eq!(some.peak_stop_torque_nm, Some(12.0));
        assert_eq!(some.drive_limited_percent, Some(25.0));
    }

    /// The synthetic gait plus GRF, stop torque and drive flag as functions of the phase.
    fn table_with(extra: bool) -> Table {
        let mut columns = synthetic::columns(20, 0.0);
        let phase = columns[1].1.clone();
        if extra {
            let weight = SUBJECT.weight_n();
            columns.push((
                col::GRF_Y.into(),
                phase
                    .iter()
                    .map(|s| weight * two_humps(100.0 * s))
                    .collect(),
            ));
            // A stop engaged over the last 10 % of each stride, the drive limited over 5 %.
            columns.push((
                col::STOP_TORQUE.into(),
                phase
                    .iter()
                    .map(|&s| if s >= 0.9 { -7.5 } else { 0.0 })
                    .collect(),
            ));
            columns.push((
                col::DRIVE_LIMITED.into(),
                phase
                    .iter()
                    .map(|&s| if s < 0.05 { 1.0 } else { 0.0 })
                    .collect(),
            ));
        }
        Table::from_columns(columns).unwrap()
    }

    #[test]
    fn report_on_a_synthetic_gait() {
        let r = plant_report(&table_with(true), 15, SUBJECT, SpeedGroup::VerySlow).unwrap();
        // The synthetic angle is 0.2 sin(2 pi s) rad.
        let peak = 0.2f64.to_degrees();
        assert!((r.ankle_angle_deg.mean.max - peak).abs() < 1e-2, "{r:?}");
        assert!((r.ankle_angle_deg.mean.min + peak).abs() < 1e-2, "{r:?}");
        assert!((r.ankle_angle_deg.samples.max - peak).abs() < 1e-3, "{r:?}");
        assert!(r.ankle_angle_deg.samples.min >= -peak - 1e-9);
        let grf = r.vertical_grf_bw.unwrap();
        assert!((grf.first_hump.value - 1.2).abs() < 1e-3, "{grf:?}");
        assert_eq!(grf.first_hump.percent, 12.0);
        assert_eq!(grf.second_hump.percent, 48.0);
        assert_eq!(grf.valley.percent, 30.0);
        let stops = r.limits.stop_engaged_percent.unwrap();
        assert!((stops - 10.0).abs() < 0.2, "{stops}");
        assert_eq!(r.limits.peak_stop_torque_nm, Some(7.5));
        let drive = r.limits.drive_limited_percent.unwrap();
        assert!((drive - 5.0).abs() < 0.2, "{drive}");
        // The foot is off where the synthetic swing starts, at 62 % (to the sample).
        let off = r.foot_off_percent.unwrap();
        assert!((off - 62.0).abs() < 0.2, "{off}");
        assert_eq!(
            plant_report(&table_with(false), 15, SUBJECT, SpeedGroup::VerySlow)
                .unwrap()
                .foot_off_percent,
            None
        );
        assert_eq!(r.normative.speed_group, SpeedGroup::VerySlow);
        assert_eq!(r.normative.angle_deg.points, 51);
        assert!(r.normative.moment_n_m_per_kg.rms_difference > 0.0);
    }

    #[test]
    fn absent_columns_are_reported_absent() {
        let r = plant_report(&table_with(false), 15, SUBJECT, SpeedGroup::Free).unwrap();
        assert!(r.vertical_grf_bw.is_none());
        assert_eq!(r.limits.stop_engaged_percent, None);
        assert_eq!(r.limits.drive_limited_percent, None);
    }
}
