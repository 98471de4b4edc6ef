//! OpenSim inverse-kinematics and inverse-dynamics results as gait data: the joint's
//! coordinate (`ankle_angle_r`, `knee_angle_l`, ...) and its generalized force
//! (`ankle_angle_r_moment`), cut into gait cycles at heel strikes and averaged over them.
//!
//! - **Units:** a storage file's `inDegrees=yes` puts its rotations in degrees; moments are N.m.
//! - **Signs:** an OpenSim generalized force is positive in its coordinate's direction. The
//!   ankle coordinate is dorsiflexion positive in OpenSim's models and in the contract, so the
//!   contract's torque (plantarflexor positive, the moment resisting a positive angle) is minus
//!   the moment. OpenSim's models disagree on the knee (gait2392: flexion negative; Rajagopal
//!   2015 and legsim's export: flexion positive), so a knee whose stride mean is negative is
//!   taken as flexion negative and both its angle and its moment are negated (walking keeps the
//!   knee flexed on average, by about 20 deg).
//! - **Gait cycles:** from heel-strike times (`events`), or where a vertical force column rises
//!   through 20 N (the usual force-plate threshold), e.g. OpenSim's `ground_force_vy`. Each
//!   complete cycle is resampled at the data's own resolution (its mean number of samples per
//!   cycle, at least [`MIN_SAMPLES`]) at equal fractions of the cycle, and the cycles are
//!   averaged; the angular velocity is the periodic derivative over the mean cycle duration.

use std::path::{Path, PathBuf};

use crate::storage::Storage;
use crate::stride::{DataError, GaitData, Joint, periodic_derivative};

/// Fewest samples per resampled gait cycle.
pub const MIN_SAMPLES: usize = 20;

/// Vertical force (N) whose rising crossing is a heel strike.
pub const STRIKE_THRESHOLD: f64 = 20.0;

/// Where to find an OpenSim data set's pieces.
#[derive(Clone, Debug, Default)]
pub struct OpenSimOptions {
    /// `r` or `l`; default: the side whose coordinate the file has (an error if both).
    pub side: Option<String>,
    /// A second storage file with the moments (inverse dynamics), if the data file has none.
    pub moments: Option<PathBuf>,
    /// A storage file with the vertical force that marks heel strikes (e.g. the ground
    /// reaction `.mot`), if the data file has none.
    pub forces: Option<PathBuf>,
    /// The vertical force column; default: the one column whose name ends in `force_vy`.
    pub strike_column: Option<String>,
    /// Heel-strike times (s), instead of a force column.
    pub events: Option<Vec<f64>>,
}

fn load(path: &Path) -> Result<Storage, DataError> {
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse(&text).map_err(|e| DataError::Other(format!("{}: {e}", path.display())))
}

fn parse(text: &str) -> Result<Storage, DataError> {
    Storage::parse(text).map_err(|e| DataError::Other(e.to_string()))
}

/// Reads the storage text of the data file for `joint` (and the files `o` names).
pub fn read(text: &str, joint: Joint, o: &OpenSimOptions) -> Result<GaitData, DataError> {
    let data = parse(text)?;
    let coordinate = coordinate_name(&data, joint, o.side.as_deref())?;
    let to_rad = if data.in_degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let raw = column(&data, &coordinate, "the data file")?;
    check_units_declared(text, &data, &coordinate, &raw)?;
    let angle: Vec<f64> = raw.iter().map(|a| a * to_rad).collect();
    let moment_name = format!("{coordinate}_moment");
    let moments = match (&o.moments, data.index(&moment_name)) {
        (_, Ok(_)) => None,
        (Some(path), Err(_)) => Some(load(path)?),
        (None, Err(_)) => {
            return Err(DataError::Other(format!(
                "no column `{moment_name}` in the data file: pass the inverse-dynamics results \
                 with --moments FILE.sto"
            )));
        }
    };
    let (moment_time, moment) = match &moments {
        Some(m) => (m.time(), column(m, &moment_name, "the moments file")?),
        None => (data.time(), column(&data, &moment_name, "the data file")?),
    };
    let strikes = heel_strikes(&data, o)?;
    let time = data.time();
    if time.len() < 2 || moment_time.len() < 2 {
        return Err(DataError::Other(
            "the data or the moments file has fewer than two rows".into(),
        ));
    }
    // Cycles inside the data and the moments both (an inverse dynamics often covers a part).
    let first = time[0].max(moment_time[0]);
    let last = time.last().unwrap().min(*moment_time.last().unwrap());
    let inside: Vec<[f64; 2]> = strikes
        .windows(2)
        .filter(|w| w[0] >= first && w[1] <= last)
        .map(|w| [w[0], w[1]])
        .collect();
    let samples = samples_per_cycle(&time, &inside);
    let cycles: Vec<(Vec<f64>, Vec<f64>)> = inside
        .iter()
        .map(|w| {
            (
                resample(&time, &angle, w[0], w[1], samples),
                resample(&moment_time, &moment, w[0], w[1], samples),
            )
        })
        .collect();
    if cycles.is_empty() {
        return Err(DataError::Other(format!(
            "no complete gait cycle between the heel strikes {strikes:?} inside the data's and \
             the moments' time {first} .. {last} s"
        )));
    }
    let durations: Vec<f64> = inside.iter().map(|w| w[1] - w[0]).collect();
    let period = durations.iter().sum::<f64>() / durations.len() as f64;
    let mean = |k: usize| -> Vec<f64> {
        (0..samples)
            .map(|i| {
                cycles
                    .iter()
                    .map(|c| if k == 0 { c.0[i] } else { c.1[i] })
                    .sum::<f64>()
                    / cycles.len() as f64
            })
            .collect()
    };
    let (mut theta, mut tau) = (mean(0), mean(1));
    let sign = coordinate_sign(joint, &theta);
    theta.iter_mut().for_each(|a| *a *= sign);
    // The contract's torque resists a positive angle: minus the generalized force.
    tau.iter_mut().for_each(|m| *m *= -sign);
    let t: Vec<f64> = (0..samples).map(|i| i as f64 / samples as f64).collect();
    let theta_dot = periodic_derivative(&t, &theta, period);
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !period.is_finite() || !finite(&theta) || !finite(&tau) || !finite(&theta_dot) {
        return Err(DataError::Other(format!(
            "the averaged cycle of `{coordinate}` is not finite: values or times too large"
        )));
    }
    Ok(GaitData {
        t,
        theta,
        theta_dot,
        tau,
        format: format!(
            "opensim ({coordinate}{}, {} cycles)",
            if sign < 0.0 {
                ", flexion negative in the file"
            } else {
                ""
            },
            cycles.len()
        ),
        stride_period: Some(period),
        stride_period_source: "mean heel-strike interval".into(),
        torque_source: "minus the coordinate's generalized force (`<coordinate>_moment`)".into(),
    })
}

/// Without `inDegrees` a storage file's rotations are radians (OpenSim's default); a joint
/// angle beyond half a turn is then plainly in degrees (no ankle or knee turns 180 deg), and
/// reading it as radians would be silently wrong by a factor of 57.
fn check_units_declared(
    text: &str,
    data: &Storage,
    coordinate: &str,
    values: &[f64],
) -> Result<(), DataError> {
    let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !data.in_degrees && !Storage::declares_in_degrees(text) && largest > std::f64::consts::PI {
        return Err(DataError::Other(format!(
            "the header has no inDegrees and `{coordinate}` reaches {largest}: in radians that is \
             more than half a turn, so it is in degrees; add inDegrees=yes to the header (or \
             inDegrees=no if it really is radians)"
        )));
    }
    Ok(())
}

/// `ankle_angle_r` etc.: the joint's coordinate on the requested or the only present side.
fn coordinate_name(data: &Storage, joint: Joint, side: Option<&str>) -> Result<String, DataError> {
    let base = match joint {
        Joint::Ankle => "ankle_angle",
        Joint::Knee => "knee_angle",
    };
    if let Some(side) = side {
        if side != "r" && side != "l" {
            return Err(DataError::Other(format!(
                "side must be r or l, got {side:?}"
            )));
        }
        let name = format!("{base}_{side}");
        data.index(&name)
            .map_err(|e| DataError::Other(e.to_string()))?;
        return Ok(name);
    }
    let present: Vec<String> = ["r", "l"]
        .iter()
        .map(|s| format!("{base}_{s}"))
        .filter(|n| data.index(n).is_ok())
        .collect();
    match present.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(DataError::MissingColumn {
            column: format!("{base}_r` or `{base}_l"),
            header: data.labels.join(","),
        }),
        _ => Err(DataError::Other(format!(
            "both {base}_r and {base}_l are present: choose one with --side r|l"
        ))),
    }
}

fn column(data: &Storage, name: &str, which: &str) -> Result<Vec<f64>, DataError> {
    data.column(name)
        .map_err(|e| DataError::Other(format!("{which}: {e}")))
}

/// +1 if the file's coordinate has the contract's sign, -1 if it is a flexion-negative knee.
fn coordinate_sign(joint: Joint, theta: &[f64]) -> f64 {
    let mean = theta.iter().sum::<f64>() / theta.len() as f64;
    if joint == Joint::Knee && mean < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// Heel-strike times: the given events, else the rising crossings of the vertical force.
fn heel_strikes(data: &Storage, o: &OpenSimOptions) -> Result<Vec<f64>, DataError> {
    if let Some(events) = &o.events {
        let finite = events.iter().all(|t| t.is_finite());
        if !finite || events.len() < 2 || events.windows(2).any(|w| w[1] <= w[0]) {
            return Err(DataError::Other(format!(
                "--events needs at least two increasing heel-strike times, got {events:?}"
            )));
        }
        // The same plausibility as a given stride period (`check_period`): a human stride.
        if let Some(w) = events
            .windows(2)
            .find(|w| !(w[1] - w[0] > 0.1 && w[1] - w[0] < 10.0))
        {
            return Err(DataError::Other(format!(
                "--events: the stride from {} to {} s lasts {} s, outside (0.1, 10) s (a \
                 human stride; are the times in seconds, each a heel strike of one foot?)",
                w[0],
                w[1],
                w[1] - w[0]
            )));
        }
        return Ok(events.clone());
    }
    let forces = match &o.forces {
        Some(path) => load(path)?,
        None => data.clone(),
    };
    let name = match &o.strike_column {
        Some(name) => name.clone(),
        None => vertical_force_column(&forces)?,
    };
    let force = column(&forces, &name, "the force data")?;
    let time = forces.time();
    let strikes: Vec<f64> = (1..force.len())
        .filter(|&i| force[i - 1] < STRIKE_THRESHOLD && force[i] >= STRIKE_THRESHOLD)
        .map(|i| {
            // Where the force crosses the threshold, linearly between the samples.
            let f = (STRIKE_THRESHOLD - force[i - 1]) / (force[i] - force[i - 1]);
            time[i - 1] + f * (time[i] - time[i - 1])
        })
        .collect();
    if strikes.len() < 2 {
        return Err(DataError::Other(format!(
            "`{name}` rises through {STRIKE_THRESHOLD} N {} time(s): a gait cycle needs two heel \
             strikes (or pass --events)",
            strikes.len()
        )));
    }
    Ok(strikes)
}

fn vertical_force_column(forces: &Storage) -> Result<String, DataError> {
    let found: Vec<&String> = forces
        .labels
        .iter()
        .filter(|l| l.ends_with("force_vy"))
        .collect();
    match found.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(DataError::Other(
            "no heel strikes: pass --events T0,T1,... or a vertical force column (a `*force_vy` \
             column in the data or --forces FILE, or --strike-column NAME)"
                .into(),
        )),
        many => Err(DataError::Other(format!(
            "several vertical force columns ({}): choose one with --strike-column",
            many.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The data's mean number of samples in a cycle `[start, end)`, at least [`MIN_SAMPLES`].
fn samples_per_cycle(time: &[f64], cycles: &[[f64; 2]]) -> usize {
    let total: usize = cycles
        .iter()
        .map(|w| time.iter().filter(|&&t| t >= w[0] && t < w[1]).count())
        .sum();
    (total as f64 / cycles.len().max(1) as f64)
        .round()
        .max(MIN_SAMPLES as f64) as usize
}

/// `values(time)` at `n` equal fractions of the cycle from `start` to `end`, linear between
/// samples (the cycle lies inside `time`: nothing is extrapolated).
fn resample(time: &[f64], values: &[f64], start: f64, end: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            legsim_gait::interpolate(time, values, start + (end - start) * i as f64 / n as f64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three cycles of 1.2 s sampled at 10 ms: angle 10 sin, moment -30 cos, force on over the
    /// first 60 % of each cycle.
    fn storage(knee_sign: f64) -> String {
        let mut s = Storage {
            name: "id".into(),
            in_degrees: true,
            labels: [
                "time",
                "ankle_angle_r",
                "ankle_angle_r_moment",
                "knee_angle_r",
                "knee_angle_r_moment",
                "ground_force_vy",
            ]
            .map(str::to_owned)
            .to_vec(),
            rows: Vec::new(),
        };
        for k in 0..=360 {
            let t = k as f64 * 0.01;
            let phase = (t / 1.2).fract();
            let w = 2.0 * std::f64::consts::PI * phase;
            let force = if phase < 0.6 { 700.0 } else { 0.0 };
            s.rows.push(vec![
                t,
                10.0 * w.sin(),
                -30.0 * w.cos(),
                knee_sign * (20.0 + 5.0 * w.sin()),
                knee_sign * 8.0,
                force,
            ]);
        }
        s.to_text()
    }

    #[test]
    fn reads_degrees_cuts_cycles_at_the_force_and_converts_the_signs() {
        let g = read(&storage(1.0), Joint::Ankle, &OpenSimOptions::default()).unwrap();
        assert_eq!(g.len(), 120, "the data's 10 ms over 1.2 s");
        assert!((g.stride_period.unwrap() - 1.2).abs() < 1e-6);
        // Rising edges at 1.2, 2.4 and 3.6 s (none at 0, where the data starts loaded): two
        // complete cycles.
        assert!(g.format.contains("2 cycles"), "{}", g.format);
        let i = g.len() / 4;
        assert!(
            (g.theta[i] - 10f64.to_radians()).abs() < 1e-3,
            "{}",
            g.theta[i]
        );
        // Moment -30 cos: the contract's torque is +30 cos.
        assert!((g.tau[0] - 30.0).abs() < 0.1, "{}", g.tau[0]);
    }

    #[test]
    fn a_flexion_negative_knee_is_turned_to_the_contract() {
        let pos = read(&storage(1.0), Joint::Knee, &OpenSimOptions::default()).unwrap();
        let neg = read(&storage(-1.0), Joint::Knee, &OpenSimOptions::default()).unwrap();
        for i in 0..pos.len() {
            assert!((pos.theta[i] - neg.theta[i]).abs() < 1e-12);
            assert!((pos.tau[i] - neg.tau[i]).abs() < 1e-12);
        }
        assert!(
            pos.tau[0] < 0.0,
            "flexion moment +8 is an extensor torque of -8"
        );
        assert!(neg.format.contains("flexion negative"));
    }

    #[test]
    fn angles_in_degrees_without_in_degrees_are_refused() {
        // The test storage is in degrees (the ankle reaches 10 deg): without its inDegrees line
        // it would be read as radians.
        let text = storage(1.0);
        assert!(text.contains("inDegrees=yes"));
        let e = read(
            &text.replace("inDegrees=yes\n", ""),
            Joint::Ankle,
            &OpenSimOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("no inDegrees") && e.contains("add inDegrees=yes"),
            "{e}"
        );
        // Stated as radians, it is taken at its word.
        assert!(
            read(
                &text.replace("inDegrees=yes", "inDegrees=no"),
                Joint::Ankle,
                &OpenSimOptions::default()
            )
            .is_ok()
        );
    }

    #[test]
    fn an_empty_file_is_an_error_not_a_panic() {
        let header = "x\nendheader\ntime\tankle_angle_r\tankle_angle_r_moment\n";
        let o = OpenSimOptions {
            events: Some(vec![0.0, 1.0]),
            ..OpenSimOptions::default()
        };
        assert!(read(header, Joint::Ankle, &o).is_err());
    }

    #[test]
    fn events_replace_the_force_and_errors_name_what_is_missing() {
        let mut o = OpenSimOptions {
            events: Some(vec![0.0, 1.2, 2.4, 3.6]),
            ..OpenSimOptions::default()
        };
        assert!(
            read(&storage(1.0), Joint::Ankle, &o)
                .unwrap()
                .format
                .contains("3 cycles")
        );
        o.events = Some(vec![1.0]);
        assert!(read(&storage(1.0), Joint::Ankle, &o).is_err());
        // A 13 s stride is refused as a --stride-period of 13 s is (issue 30, class 4).
        o.events = Some(vec![0.0, 13.0]);
        let e = read(&storage(1.0), Joint::Ankle, &o)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--events") && e.contains("lasts 13 s"), "{e}");
        let no_moment = storage(1.0).replace("ankle_angle_r_moment", "other");
        let e = read(&no_moment, Joint::Ankle, &OpenSimOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ankle_angle_r_moment") && e.contains("--moments"),
            "{e}"
        );
        let no_force = storage(1.0).replace("ground_force_vy", "x");
        let e = read(&no_force, Joint::Ankle, &OpenSimOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("--events"), "{e}");
        let left = OpenSimOptions {
            side: Some("l".into()),
            ..OpenSimOptions::default()
        };
        let e = read(&storage(1.0), Joint::Ankle, &left)
            .unwrap_err()
            .to_string();
        assert!(e.contains("ankle_angle_l"), "{e}");
    }
}
