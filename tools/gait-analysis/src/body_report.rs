//! What the whole body did, for a plant whose subject has one (the neuromuscular amputee,
//! `subject = 2`): the intact leg's vertical ground reaction, the trunk's pitch, the steps, the
//! hip's drift on the belt and the muscles' mean activation, over the analysed strides.
//!
//! - **Intact strides** are cut at the intact foot's own heel strikes (`plant.intact_grf_y`
//!   rising through [`STRIKE_FORCE`], the plant's event threshold, at least half a stride after
//!   the one before, the plant's rule for the prosthetic foot) and resampled on the 0-100 %
//!   grid, so that its humps are read in its own stance, as the prosthetic side's are.
//! - **Steps**: a prosthetic step ends at a prosthetic heel strike, an intact step at an intact
//!   one; a step's length is the mean walking speed over the belt (`plant.walking_speed`) times
//!   its duration, the treadmill's convention (the belt carries the foot back as fast as the
//!   body walks forward).
//! - **Drift**: the farthest the hip got from the belt's middle (`plant.hip_x`).

use serde::Serialize;

use crate::report::{GrfHumps, Range, grf_humps, range, stride_samples};
use crate::{Columns, POINTS, Stride, resample};

/// Vertical force at which a foot's heel strike is counted (N): the plant's event threshold.
pub const STRIKE_FORCE: f64 = 20.0;

/// The muscles whose mean activation is reported, as the plant names its outputs.
pub const ACTIVATIONS: [&str; 10] = [
    "activation_sol",
    "activation_ta",
    "activation_gas",
    "activation_vas",
    "activation_ham",
    "activation_glu",
    "activation_hfl",
    "residual_activation_ham",
    "residual_activation_glu",
    "residual_activation_hfl",
];

/// One step side's mean duration and length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// Mean duration, s.
    pub time_s: f64,
    /// Mean length over the belt, m.
    pub length_m: f64,
}

/// The whole body's report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodyReport {
    /// Humps of the intact foot's mean vertical GRF over its own strides, in body weights.
    pub intact_vertical_grf_bw: Option<GrfHumps>,
    /// Trunk pitch (deg, forward), over the analysed samples.
    pub trunk_pitch_deg: Range,
    /// Steps that end at a prosthetic heel strike (the prosthetic foot forward).
    pub prosthetic_step: Option<Step>,
    /// Steps that end at an intact heel strike.
    pub intact_step: Option<Step>,
    /// Farthest the hip got from the belt's middle, m.
    pub drift_m: f64,
    /// Mean activation of each of [`ACTIVATIONS`], over the analysed samples.
    pub mean_activation: [f64; 10],
}

/// The body's report over `strides` (prosthetic heel strike to heel strike) of `table`, with
/// `weight` (N) normalising the force; `None` for a table without the body's outputs.
pub fn body_report<T: Columns + ?Sized>(
    table: &T,
    strides: &[Stride],
    weight: f64,
) -> Option<BodyReport> {
    let time = table.column(crate::col::TIME)?;
    let intact = table.column("plant.intact_grf_y")?;
    let pitch = table.column("plant.trunk_pitch")?;
    let speed = table.column("plant.walking_speed")?;
    let hip = table.column("plant.hip_x")?;
    let (first, last) = (strides.first()?, strides.last()?);
    let span = first.start..last.end;
    let mut mean_activation = [0.0; 10];
    for (mean, name) in mean_activation.iter_mut().zip(ACTIVATIONS) {
        let samples = stride_samples(table.column(&format!("plant.{name}"))?, strides);
        *mean = samples.iter().sum::<f64>() / samples.len().max(1) as f64;
    }
    // A plant without a neuromuscular subject records its outputs as 0 (activations are at
    // least 0.01 when there is one).
    if mean_activation.iter().all(|&a| a == 0.0) {
        return None;
    }
    let half_stride = (last.end - first.start) / (2 * strides.len());
    let intact_strikes = rising_through(intact, STRIKE_FORCE, span.clone(), half_stride);
    // Every prosthetic heel strike in the span: the analysed strides may skip one that the
    // analysis did not take as complete.
    let phase = table.column(crate::col::GAIT_PHASE)?;
    let prosthetic_strikes: Vec<usize> = crate::heel_strikes(phase)
        .into_iter()
        .filter(|i| span.contains(i) || *i == span.end)
        .collect();
    let step = |ends: &[usize], starts: &[usize]| steps(time, speed, ends, starts);
    Some(BodyReport {
        intact_vertical_grf_bw: intact_humps(intact, &intact_strikes, weight),
        trunk_pitch_deg: range(span.clone().map(|i| pitch[i].to_degrees()))?,
        prosthetic_step: step(&prosthetic_strikes, &intact_strikes),
        intact_step: step(&intact_strikes, &prosthetic_strikes),
        drift_m: span.map(|i| hip[i].abs()).fold(0.0, f64::max),
        mean_activation,
    })
}

/// The samples in `span` at which `force` rises through `level`, each at least `apart`
/// samples after the one before: a foot that bounces in stance (the plant's rule for the
/// prosthetic side, half a stride) does not start a stride.
fn rising_through(
    force: &[f64],
    level: f64,
    span: std::ops::Range<usize>,
    apart: usize,
) -> Vec<usize> {
    let mut strikes: Vec<usize> = Vec::new();
    for i in span.skip(1) {
        let rises = force[i - 1] < level && force[i] >= level;
        if rises && strikes.last().is_none_or(|&last| i - last >= apart) {
            strikes.push(i);
        }
    }
    strikes
}

/// The mean of the intact strides' vertical GRF (strike to strike) on the 0-100 % grid, humps
/// in body weights.
fn intact_humps(force: &[f64], strikes: &[usize], weight: f64) -> Option<GrfHumps> {
    let strides: Vec<Stride> = strikes
        .windows(2)
        .map(|w| Stride {
            start: w[0],
            end: w[1],
        })
        .collect();
    if strides.is_empty() {
        return None;
    }
    let mut mean = vec![0.0; POINTS];
    for &s in &strides {
        for (m, v) in mean.iter_mut().zip(resample(force, s)) {
            *m += v / weight / strides.len() as f64;
        }
    }
    Some(grf_humps(&mean))
}

/// Mean duration and length of the steps that end at each of `ends`, from the latest of
/// `starts` before it.
fn steps(time: &[f64], speed: &[f64], ends: &[usize], starts: &[usize]) -> Option<Step> {
    let pairs: Vec<(usize, usize)> = ends
        .iter()
        .filter_map(|&e| starts.iter().rev().find(|&&s| s < e).map(|&s| (s, e)))
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let n = pairs.len() as f64;
    let time_s = pairs.iter().map(|&(s, e)| time[e] - time[s]).sum::<f64>() / n;
    let length_m = pairs
        .iter()
        .map(|&(s, e)| {
            let mean_speed = speed[s..e].iter().sum::<f64>() / (e - s) as f64;
            mean_speed * (time[e] - time[s])
        })
        .sum::<f64>()
        / n;
    Some(Step { time_s, length_m })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Table;

    /// Two legs stepping in turn: the prosthetic strikes at 0, 1, 2, 3 s, the intact at 0.4,
    /// 1.4, 2.4 s (steps of 0.4 and 0.6 s); speed 0.7 m/s; the trunk swings +-2 deg.
    fn walk() -> (Table, Vec<Stride>) {
        let h = 1e-3;
        let n = 3001;
        let time: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
        let stance = |t: f64, strike: f64| ((t - strike).rem_euclid(1.0)) < 0.6;
        let intact: Vec<f64> = time
            .iter()
            .map(|&t| {
                if t >= 0.4 && stance(t, 0.4) {
                    700.0
                } else {
                    0.0
                }
            })
            .collect();
        let phase: Vec<f64> = time.iter().map(|t| t.rem_euclid(1.0)).collect();
        let mut columns = vec![
            ("time".to_owned(), time.clone()),
            ("plant.gait_phase".to_owned(), phase),
            ("plant.intact_grf_y".to_owned(), intact),
            (
                "plant.trunk_pitch".to_owned(),
                time.iter()
                    .map(|t| (2f64).to_radians() * (std::f64::consts::TAU * t).sin())
                    .collect(),
            ),
            ("plant.walking_speed".to_owned(), vec![0.7; n]),
            (
                "plant.hip_x".to_owned(),
                time.iter().map(|t| -0.05 * t).collect(),
            ),
        ];
        for (k, name) in ACTIVATIONS.iter().enumerate() {
            columns.push((format!("plant.{name}"), vec![0.01 * (k + 1) as f64; n]));
        }
        let strides = (0..3)
            .map(|k| Stride {
                start: k * 1000,
                end: (k + 1) * 1000,
            })
            .collect();
        (Table::from_columns(columns).unwrap(), strides)
    }

    #[test]
    fn steps_trunk_drift_and_activations() {
        let (table, strides) = walk();
        let r = body_report(&table, &strides, 700.0).unwrap();
        let intact = r.intact_step.unwrap();
        assert!((intact.time_s - 0.4).abs() < 1e-9, "{intact:?}");
        assert!((intact.length_m - 0.28).abs() < 1e-9);
        let prosthetic = r.prosthetic_step.unwrap();
        assert!((prosthetic.time_s - 0.6).abs() < 1e-9, "{prosthetic:?}");
        assert!(
            (r.trunk_pitch_deg.max - 2.0).abs() < 1e-3
                && (r.trunk_pitch_deg.min + 2.0).abs() < 1e-3
        );
        assert!((r.drift_m - 0.15).abs() < 1e-3);
        assert!((r.mean_activation[9] - 0.10).abs() < 1e-12);
        // The intact foot loaded over the first 60 % of its own stride, one body weight.
        let humps = r.intact_vertical_grf_bw.unwrap();
        assert!((humps.first_hump.value - 1.0).abs() < 1e-9);
        assert!(humps.second_hump.percent < 61.0);
    }

    #[test]
    fn a_plant_without_the_subject_has_no_body_report() {
        let (table, strides) = walk();
        let zeroed: Vec<(String, Vec<f64>)> = table
            .names()
            .iter()
            .map(|n| {
                let v = table.column(n).unwrap().to_vec();
                let off = n.contains("activation");
                (n.clone(), if off { vec![0.0; v.len()] } else { v })
            })
            .collect();
        let table = Table::from_columns(zeroed).unwrap();
        assert!(body_report(&table, &strides, 700.0).is_none());
    }

    #[test]
    fn a_table_without_the_body_has_no_report() {
        let table = Table::from_columns(vec![("time".to_owned(), vec![0.0, 1.0])]).unwrap();
        assert!(body_report(&table, &[Stride { start: 0, end: 1 }], 1.0).is_none());
    }
}
