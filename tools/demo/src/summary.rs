//! Per-set gait metrics computed from the ensemble-mean curves (SI units; phases in % of the
//! gait cycle from the prescribed heel strike).

use serde::Serialize;

use legsim_gait::{Curve, GaitCycle, POINTS, STANCE_END};

/// The foot-drop equilibrium switch of the paper's sets, in controller phase.
pub const FOOT_DROP: f64 = 0.13;
/// The heel-off equilibrium switch of the paper's sets, in controller phase.
pub const HEEL_OFF: f64 = 0.40;

/// Half-width (in %) of the window across a switch: wide enough for the actuator's lag and the
/// stride-to-stride jitter of the controller's heel strike to keep a step inside it.
const JUMP_HALF_WINDOW: f64 = 1.5;
/// Length (in %) of the flanks beyond the window whose per-% changes give the local trend.
const JUMP_FLANK: f64 = 5.0;
/// Floor of the local scale, as a fraction of the typical stance slope: near a torque extremum
/// the local slope tends to zero and would turn any wiggle into a "jump".
const JUMP_SCALE_FLOOR: f64 = 0.1;

/// The gait metrics of one run from its mean curves (`summary.json`, `sets` and `variants`).
#[derive(Debug, Clone, Serialize)]
pub struct SetSummary {
    /// The run's name.
    pub set: String,
    /// Complete strides in the results.
    pub strides_complete: usize,
    /// Strides averaged (the last ones).
    pub strides_used: usize,
    /// Mean stride duration, heel strike to heel strike.
    pub stride_duration_s: f64,
    /// Ankle angle metrics.
    pub kinematics: Kinematics,
    /// Torque metrics.
    pub kinetics: Kinetics,
    /// Ankle power metrics.
    pub power: Power,
    /// Stride-to-stride variability.
    pub variability: Variability,
    /// What the plant did beside the findings ([`crate::report`]): ankle range, the ankle against
    /// Schwartz et al. (2008), vertical GRF humps, stops and drive envelope. Set by the demo
    /// from the results table; not read by any finding.
    pub plant_report: Option<legsim_gait::report::PlantReport>,
}

/// Ankle angle metrics of the mean stride (rad, + dorsiflexion; phases in %).
#[derive(Debug, Clone, Serialize)]
pub struct Kinematics {
    /// Least dorsiflexed angle just after heel strike (0-15 %): loading-response plantarflexion.
    pub loading_min_angle_rad: f64,
    /// Where that minimum is.
    pub loading_min_angle_percent: f64,
    /// Peak dorsiflexion over stance (0-63 %).
    pub peak_stance_dorsiflexion_rad: f64,
    /// Where that peak is.
    pub peak_stance_dorsiflexion_percent: f64,
    /// Peak dorsiflexion in mid and terminal stance (30-63 %).
    pub terminal_stance_dorsiflexion_rad: f64,
    /// Where that peak is.
    pub terminal_stance_dorsiflexion_percent: f64,
    /// Push-off plantarflexion: least angle over 50-75 %.
    pub push_off_plantarflexion_rad: f64,
    /// Where that minimum is.
    pub push_off_plantarflexion_percent: f64,
    /// Where the descent from the terminal-stance peak to the push-off minimum is half done.
    pub half_descent_percent: f64,
    /// Peak swing dorsiflexion: greatest angle over 63-100 %.
    pub peak_swing_dorsiflexion_rad: f64,
    /// Where that peak is.
    pub peak_swing_dorsiflexion_percent: f64,
    /// Greatest minus least angle over the cycle.
    pub range_of_motion_rad: f64,
    /// Least foot clearance over 68-95 % (mid and late swing), if recorded.
    pub min_swing_foot_clearance_m: Option<f64>,
}

/// Torque metrics of the mean stride (N.m, + plantarflexor).
#[derive(Debug, Clone, Serialize)]
pub struct Kinetics {
    /// Peak plantarflexor moment of the applied torque over the cycle.
    pub peak_torque_nm: f64,
    /// Where that peak is.
    pub peak_torque_percent: f64,
    /// Peak applied torque in mid and terminal stance (30-63 %).
    pub terminal_stance_peak_torque_nm: f64,
    /// Mean applied torque in early swing (63-75 %); negative = dorsiflexor moment.
    pub early_swing_mean_torque_nm: f64,
    /// Median |change per %| of the mean torque over stance: the scale of the jump index.
    pub typical_stance_slope_nm_per_percent: f64,
    /// The jump at the foot-drop switch ([`FOOT_DROP`]).
    pub jump_foot_drop: Jump,
    /// The jump at the heel-off switch ([`HEEL_OFF`]).
    pub jump_heel_off: Jump,
    /// The controller's commanded torque, if recorded.
    pub commanded: Option<CommandedTorque>,
    /// Peak heel load-cell force of the mean stride (what the controller's heel strike sees).
    pub peak_heel_force_n: Option<f64>,
}

/// Metrics of the commanded torque (`controller.ankle_torque`), before the actuator.
#[derive(Debug, Clone, Serialize)]
pub struct CommandedTorque {
    /// Its peak over the cycle.
    pub peak_torque_nm: f64,
    /// Largest |commanded - applied| of the mean curves: how far the actuator lags.
    pub max_tracking_error_nm: f64,
    /// Its jump at the foot-drop switch.
    pub jump_foot_drop: Jump,
    /// Its jump at the heel-off switch.
    pub jump_heel_off: Jump,
}

/// Jump index ([`Jump`]) above which a torque change across a switch counts as abrupt (the
/// findings' threshold): the switch does at once what the torque around it does in 2 % of the
/// gait cycle. Smooth normative human ankle moments (Schwartz 2008, all five speeds) stay at or
/// below 0.69 at 13 % and 40 % (see the tests): a margin of about three.
pub const JUMP_THRESHOLD: f64 = 2.0;

/// Torque change across an equilibrium switch beyond the local trend, in units of the local
/// per-% change: "the switch does at once what the torque otherwise does in `index` % of the
/// cycle".
///
/// With p the switch (`percent`, where the controller's phase passes it) and d_k = T(k+1) - T(k)
/// the per-% changes of the mean torque T: `change` = T(p + 1.5) - T(p - 1.5) over the 3 % window;
/// the flanks are the d_k within 5 % beyond the window on either side; `trend` = 3 x their
/// median (the change a curve without a switch would make; the median ignores a nearby
/// transient such as the heel-strike load); `excess` = change - trend; `local_slope` = median
/// |d_k| of the flanks (at least a tenth of the typical stance slope); `index` =
/// |excess| / local_slope. A step of height h gives index ~ h / local slope; a smooth curve a
/// small index (see the tests on normative human moments).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Jump {
    /// The switch, in controller phase.
    pub controller_phase: f64,
    /// Where on the true cycle the controller's phase passes it, %.
    pub percent: f64,
    /// Torque change over the 3 % window across the switch.
    pub change_nm: f64,
    /// The change the local trend accounts for.
    pub trend_nm: f64,
    /// `change_nm - trend_nm`.
    pub excess_nm: f64,
    /// The local scale: median |per-% change| of the flanks, with its floor.
    pub local_slope_nm_per_percent: f64,
    /// `|excess_nm| / local_slope_nm_per_percent`.
    pub index: f64,
}

/// Ankle power metrics of the mean stride (W, + generation).
#[derive(Debug, Clone, Serialize)]
pub struct Power {
    /// Peak generation over push-off (40-70 %).
    pub peak_push_off_w: f64,
    /// Where that peak is.
    pub peak_push_off_percent: f64,
    /// Peak absorption (most negative power) over the cycle.
    pub peak_absorption_w: f64,
    /// Net ankle work over the mean stride: positive = net generation.
    pub net_work_j: f64,
}

/// Stride-to-stride SD of the curves, averaged over the cycle.
#[derive(Debug, Clone, Serialize)]
pub struct Variability {
    /// Stride-to-stride SD of the angle, averaged over the cycle.
    pub mean_angle_sd_rad: f64,
    /// The same of the applied torque, N.m.
    pub mean_torque_sd_nm: f64,
    /// The same of the ankle power, W.
    pub mean_power_sd_w: f64,
}

/// The metrics of `cycle` for the run `set` (its `plant_report` left to the caller).
pub fn summarise(set: &str, cycle: &GaitCycle) -> SetSummary {
    SetSummary {
        set: set.to_owned(),
        strides_complete: cycle.strides_complete,
        strides_used: cycle.strides_used,
        stride_duration_s: cycle.stride_duration,
        kinematics: kinematics(cycle),
        kinetics: kinetics(cycle),
        power: power(cycle),
        variability: Variability {
            mean_angle_sd_rad: cycle.angle.mean_sd(),
            mean_torque_sd_nm: cycle.torque.mean_sd(),
            mean_power_sd_w: cycle.power.mean_sd(),
        },
        plant_report: None,
    }
}

fn kinematics(cycle: &GaitCycle) -> Kinematics {
    let angle = &cycle.angle;
    let loading = extremum(angle, 0, 15, Extreme::Min);
    let stance = extremum(angle, 0, STANCE_END, Extreme::Max);
    let terminal = extremum(angle, 30, STANCE_END, Extreme::Max);
    let push_off = extremum(angle, 50, 75, Extreme::Min);
    let swing = extremum(angle, STANCE_END, 100, Extreme::Max);
    let (lowest, highest) = (
        extremum(angle, 0, 100, Extreme::Min),
        extremum(angle, 0, 100, Extreme::Max),
    );
    Kinematics {
        loading_min_angle_rad: loading.value,
        loading_min_angle_percent: loading.percent,
        peak_stance_dorsiflexion_rad: stance.value,
        peak_stance_dorsiflexion_percent: stance.percent,
        terminal_stance_dorsiflexion_rad: terminal.value,
        terminal_stance_dorsiflexion_percent: terminal.percent,
        push_off_plantarflexion_rad: push_off.value,
        push_off_plantarflexion_percent: push_off.percent,
        half_descent_percent: half_descent(angle, terminal, push_off),
        peak_swing_dorsiflexion_rad: swing.value,
        peak_swing_dorsiflexion_percent: swing.percent,
        range_of_motion_rad: highest.value - lowest.value,
        min_swing_foot_clearance_m: cycle
            .foot_clearance
            .as_ref()
            .map(|c| extremum(c, STANCE_END + 5, 95, Extreme::Min).value),
    }
}

fn kinetics(cycle: &GaitCycle) -> Kinetics {
    let torque = &cycle.torque;
    let peak = extremum(torque, 0, 100, Extreme::Max);
    let slope = typical_slope(torque, 0, STANCE_END);
    let switches = cycle.controller_phase.as_ref();
    let at = |s| switch_percent(switches, s);
    Kinetics {
        peak_torque_nm: peak.value,
        peak_torque_percent: peak.percent,
        terminal_stance_peak_torque_nm: extremum(torque, 30, STANCE_END, Extreme::Max).value,
        early_swing_mean_torque_nm: window_mean(torque, STANCE_END, 75),
        typical_stance_slope_nm_per_percent: slope,
        jump_foot_drop: jump(torque, FOOT_DROP, at(FOOT_DROP), slope),
        jump_heel_off: jump(torque, HEEL_OFF, at(HEEL_OFF), slope),
        commanded: cycle.commanded_torque.as_ref().map(|commanded| {
            let slope = typical_slope(commanded, 0, STANCE_END);
            CommandedTorque {
                peak_torque_nm: extremum(commanded, 0, 100, Extreme::Max).value,
                max_tracking_error_nm: max_abs_difference(commanded, torque),
                jump_foot_drop: jump(commanded, FOOT_DROP, at(FOOT_DROP), slope),
                jump_heel_off: jump(commanded, HEEL_OFF, at(HEEL_OFF), slope),
            }
        }),
        peak_heel_force_n: cycle
            .heel_force
            .as_ref()
            .map(|f| extremum(f, 0, 100, Extreme::Max).value),
    }
}

fn power(cycle: &GaitCycle) -> Power {
    let power = &cycle.power;
    let push_off = extremum(power, 40, 70, Extreme::Max);
    let dt = cycle.stride_duration / (POINTS - 1) as f64;
    Power {
        peak_push_off_w: push_off.value,
        peak_push_off_percent: push_off.percent,
        peak_absorption_w: extremum(power, 0, 100, Extreme::Min).value,
        net_work_j: trapezoid(&power.mean) * dt,
    }
}

/// A value of a mean curve and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// The value.
    pub value: f64,
    /// Its percent of the gait cycle.
    pub percent: f64,
}

/// Which extreme [`extremum`] looks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extreme {
    /// The least value.
    Min,
    /// The greatest value.
    Max,
}

/// Extreme of the mean curve over `lo..=hi` % (the first one on ties).
pub fn extremum(curve: &Curve, lo: usize, hi: usize, which: Extreme) -> Extremum {
    let better = |a: f64, b: f64| match which {
        Extreme::Min => a < b,
        Extreme::Max => a > b,
    };
    let mut best = lo;
    for k in lo..=hi.min(POINTS - 1) {
        if better(curve.mean[k], curve.mean[best]) {
            best = k;
        }
    }
    Extremum {
        value: curve.mean[best],
        percent: best as f64,
    }
}

/// Mean of the mean curve over `lo..=hi` %.
pub fn window_mean(curve: &Curve, lo: usize, hi: usize) -> f64 {
    let values = &curve.mean[lo..=hi];
    values.iter().sum::<f64>() / values.len() as f64
}

/// First phase after the terminal-stance peak where the angle is half-way down to the push-off
/// minimum; a continuous measure of how early the ankle leaves dorsiflexion.
fn half_descent(angle: &Curve, peak: Extremum, low: Extremum) -> f64 {
    let level = 0.5 * (peak.value + low.value);
    let (from, to) = (peak.percent as usize, low.percent as usize);
    (from..to)
        .find(|&k| angle.mean[k] >= level && angle.mean[k + 1] < level)
        .map_or(peak.percent, |k| {
            let (a, b) = (angle.mean[k], angle.mean[k + 1]);
            k as f64 + (a - level) / (a - b)
        })
}

/// Median |change per %| over `lo..hi`: robust to the few intervals a jump itself occupies.
pub fn typical_slope(curve: &Curve, lo: usize, hi: usize) -> f64 {
    median(
        curve.mean[lo..=hi]
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .collect(),
    )
}

/// Where on the true cycle (in %) the controller's phase passes `s`: the controller's heel
/// strike is detected from the heel force, so its switches can sit off the nominal percent.
pub fn switch_percent(controller_phase: Option<&Curve>, s: f64) -> f64 {
    let nominal = s * 100.0;
    let Some(phase) = controller_phase else {
        return nominal;
    };
    // Near 0 % and 100 % the mean phase mixes strides before and after the controller's reset.
    (5..95)
        .find(|&k| phase.mean[k] <= s && phase.mean[k + 1] > s)
        .map_or(nominal, |k| {
            let (a, b) = (phase.mean[k], phase.mean[k + 1]);
            k as f64 + (s - a) / (b - a)
        })
}

/// See [`Jump`] for the definition; `stance_slope` is the curve's [`typical_slope`] over stance.
pub fn jump(torque: &Curve, controller_phase: f64, percent: f64, stance_slope: f64) -> Jump {
    let (w, f) = (JUMP_HALF_WINDOW, JUMP_FLANK);
    let flanks = flank_changes(torque, percent, w, f);
    let trend_slope = median(flanks.clone());
    let local_slope = median(flanks.iter().map(|d| d.abs()).collect())
        .max(JUMP_SCALE_FLOOR * stance_slope)
        .max(f64::EPSILON);
    let change = torque.at(percent + w) - torque.at(percent - w);
    let trend = trend_slope * 2.0 * w;
    let excess = change - trend;
    Jump {
        controller_phase,
        percent,
        change_nm: change,
        trend_nm: trend,
        excess_nm: excess,
        local_slope_nm_per_percent: local_slope,
        index: excess.abs() / local_slope,
    }
}

/// The per-% changes d_k = T(k+1) - T(k) of the grid intervals that lie within `flank` % beyond
/// the window `percent` ± `half_window` on either side.
fn flank_changes(curve: &Curve, percent: f64, half_window: f64, flank: f64) -> Vec<f64> {
    let left = (percent - half_window - flank)..=(percent - half_window);
    let right = (percent + half_window)..=(percent + half_window + flank);
    (0..POINTS - 1)
        .filter(|&k| {
            let (a, b) = (k as f64, k as f64 + 1.0);
            (left.contains(&a) && left.contains(&b)) || (right.contains(&a) && right.contains(&b))
        })
        .map(|k| curve.mean[k + 1] - curve.mean[k])
        .collect()
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

fn max_abs_difference(a: &Curve, b: &Curve) -> f64 {
    a.mean
        .iter()
        .zip(&b.mean)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn trapezoid(values: &[f64]) -> f64 {
    values.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::synthetic_table;
    use legsim_gait::analyse;

    fn curve(f: impl Fn(f64) -> f64) -> Curve {
        Curve {
            mean: (0..POINTS).map(|k| f(k as f64)).collect(),
            sd: vec![0.0; POINTS],
        }
    }

    #[test]
    fn extremum_finds_value_and_phase() {
        let c = curve(|p| -(p - 30.0).powi(2));
        assert_eq!(
            extremum(&c, 0, 63, Extreme::Max),
            Extremum {
                value: 0.0,
                percent: 30.0
            }
        );
        assert_eq!(extremum(&c, 40, 63, Extreme::Max).percent, 40.0);
        assert_eq!(extremum(&c, 0, 100, Extreme::Min).percent, 100.0);
    }

    #[test]
    fn a_step_shows_in_the_jump_index_and_a_smooth_curve_does_not() {
        let stepped = analyse(&synthetic_table(20, 5.0), 15).unwrap();
        let smooth = analyse(&synthetic_table(20, 0.0), 15).unwrap();
        let a = summarise("A", &stepped).kinetics;
        let b = summarise("B", &smooth).kinetics;
        assert!(
            (a.jump_heel_off.excess_nm - 5.0).abs() < 0.5,
            "{:?}",
            a.jump_heel_off
        );
        assert!(a.jump_heel_off.index > 3.0, "{:?}", a.jump_heel_off);
        assert!(b.jump_heel_off.index < 0.5, "{:?}", b.jump_heel_off);
        assert!(b.jump_foot_drop.index < 0.5, "{:?}", b.jump_foot_drop);
        // Within a sample of the 1300-sample stride (0.077 %): the cycle is normalised by the
        // samples from heel strike to heel strike, and the synthetic phase (t / 1.3 s) wraps at
        // the sample where it rounds over (measured 39.985 %).
        let percent = a.jump_heel_off.percent;
        assert!((percent - 40.0).abs() < 0.077, "{percent}");
    }

    #[test]
    fn a_quadratic_has_no_jump() {
        let c = curve(|p| 0.01 * p * p);
        assert!(jump(&c, 0.4, 40.0, 1.0).excess_nm.abs() < 1e-9);
    }

    #[test]
    fn switch_follows_the_controller_phase() {
        let late = curve(|p| ((p - 2.0) / 100.0).max(0.0));
        assert!((switch_percent(Some(&late), 0.4) - 42.0).abs() < 1e-9);
        assert_eq!(switch_percent(None, 0.13), 13.0);
    }

    #[test]
    fn summary_of_a_sine_gait() {
        let cycle = analyse(&synthetic_table(20, 0.0), 15).unwrap();
        let k = summarise("A", &cycle).kinematics;
        assert!((k.peak_stance_dorsiflexion_rad - 0.2).abs() < 1e-4);
        assert_eq!(k.peak_stance_dorsiflexion_percent, 25.0);
        assert_eq!(k.push_off_plantarflexion_percent, 75.0);
        assert!(
            (k.half_descent_percent - 50.0).abs() < 0.5,
            "{}",
            k.half_descent_percent
        );
        assert!((k.range_of_motion_rad - 0.4).abs() < 1e-3);
    }
}

#[cfg(test)]
mod normative {
    use super::*;
    use legsim_gait::interpolate;

    /// The ankle moment (N.m for 68 kg) of Schwartz et al. (2008) at one speed, on the 0-100 % grid.
    fn ankle_moment(speed: &str) -> Curve {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/schwartz2008_normative_gait.csv"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let prefix = format!("{speed},moment,ankle,");
        let (xs, ys): (Vec<f64>, Vec<f64>) = text
            .lines()
            .filter(|l| l.starts_with(&prefix))
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (
                    f[5].parse::<f64>().unwrap() * 100.0,
                    f[6].parse::<f64>().unwrap() * 68.0,
                )
            })
            .unzip();
        assert_eq!(xs.len(), 51, "{speed}");
        Curve {
            mean: (0..POINTS)
                .map(|k| interpolate(&xs, &ys, k as f64))
                .collect(),
            sd: vec![0.0; POINTS],
        }
    }

    fn index_at(curve: &Curve, percent: f64) -> f64 {
        jump(
            curve,
            percent / 100.0,
            percent,
            typical_slope(curve, 0, STANCE_END),
        )
        .index
    }

    /// The threshold of finding 5 must not call a smooth human moment abrupt.
    #[test]
    fn smooth_human_moments_stay_below_the_jump_threshold() {
        for speed in ["VerySlow", "Slow", "Free", "Fast", "VeryFast"] {
            let moment = ankle_moment(speed);
            for percent in [13.0, 40.0] {
                let index = index_at(&moment, percent);
                // At most 0.69 (Fast, 40 %): a margin of more than two below the threshold.
                assert!(
                    index < 0.5 * JUMP_THRESHOLD,
                    "{speed} at {percent} %: {index}"
                );
            }
        }
    }
}
