//! Gait data readers: a generic CSV, Winter's reference stride, the Schwartz normative data and
//! OpenSim's inverse-kinematics and inverse-dynamics results ([`crate::opensim`]).
//!
//! All readers produce one stride in the contract's units (rad, rad/s, N.m, gait fraction) and
//! sign conventions (ankle dorsiflexion / knee flexion positive, torque resisting a positive
//! angle positive). Errors name the CSV line (the header is line 1) and the column.

use std::path::Path;

// The stride and the error every reader produces, here where the readers' callers found them.
pub use crate::stride::{DataError, GaitData, Joint, periodic_derivative};

/// Unit of the `angle` column of the generic format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AngleUnit {
    Rad,
    Deg,
}

/// Which torque of a legsim results CSV the estimate fits (`legsim estimate --torque`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ResultsTorque {
    /// The torque that acts on the ankle joint, what an inverse dynamics of the foot gives:
    /// `plant.applied_torque + plant.stop_torque + J_r d(plant.ankle_velocity)/dt`
    /// ([`joint_torque`]).
    #[default]
    Joint,
    /// `plant.applied_torque` alone: the drive's delivered torque plus the joint friction.
    Applied,
    /// `controller.ankle_torque`: what the controller commanded (its own K, D and theta_eq).
    Command,
}

impl ResultsTorque {
    pub fn name(self) -> &'static str {
        match self {
            ResultsTorque::Joint => "joint",
            ResultsTorque::Applied => "applied",
            ResultsTorque::Command => "command",
        }
    }
}

/// The drive's rotor inertia reflected to the ankle (kg.m^2) as the plant declares it by
/// default: `prosthesis_plant::parameters::Parameters::DEFAULT`'s actuator through the plant's
/// own rule ([`prosthesis_plant::actuator::Actuator::reflected_inertia`]: `reflected_inertia`
/// if positive, else `rotor_inertia * transmission_ratio^2` = 0.05 kg.m^2). The rotor inertia
/// behind it is an assumption of the plant (fmu-plant/README.md, *Reference device*: "not
/// published"); a results CSV does not record the run's value, so a run with another
/// `plant.reflected_inertia` or `plant.rotor_inertia` needs `--reflected-inertia`.
pub fn plant_reflected_inertia() -> f64 {
    prosthesis_plant::parameters::Parameters::DEFAULT
        .actuator()
        .reflected_inertia()
}

/// How to read a data file.
#[derive(Clone, Debug)]
pub struct ReadOptions {
    pub joint: Joint,
    /// Unit of the generic format's `angle` (and `velocity`, per second) columns.
    pub angle_unit: AngleUnit,
    /// Stride duration for differentiating the angle; overrides the format's default.
    pub stride_period: Option<f64>,
    /// Body mass for the per-kg Schwartz moments.
    pub body_mass: Option<f64>,
    /// Schwartz speed group (VerySlow, Slow, Free, Fast, VeryFast).
    pub speed: Option<String>,
    /// OpenSim storage files: side, moments and forces files, heel strikes ([`crate::opensim`]).
    pub opensim: crate::opensim::OpenSimOptions,
    /// legsim results CSVs: the torque to fit.
    pub results_torque: ResultsTorque,
    /// legsim results CSVs: the reflected rotor inertia of the run (kg.m^2) for
    /// [`ResultsTorque::Joint`]; `None`: the plant's default ([`plant_reflected_inertia`]).
    pub reflected_inertia: Option<f64>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            joint: Joint::Ankle,
            angle_unit: AngleUnit::Rad,
            stride_period: None,
            body_mass: None,
            speed: None,
            opensim: crate::opensim::OpenSimOptions::default(),
            results_torque: ResultsTorque::default(),
            reflected_inertia: None,
        }
    }
}

/// Read a data file, detecting its format from the header.
pub fn read_file(path: &Path, opts: &ReadOptions) -> Result<GaitData, DataError> {
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_csv(&text, opts)
}

/// Parse CSV text, detecting its format from the header; an OpenSim storage file (an
/// `endheader` line) goes to [`crate::opensim::read`].
pub fn parse_csv(text: &str, opts: &ReadOptions) -> Result<GaitData, DataError> {
    if crate::storage::Storage::detect(text) {
        return crate::opensim::read(text, opts.joint, &opts.opensim);
    }
    let table = Table::parse(text)?;
    let has = |c: &str| table.header.iter().any(|h| h == c);
    if has(legsim_gait::col::GAIT_PHASE) && has(legsim_gait::col::APPLIED_TORQUE) {
        read_results(text, opts)
    } else if has("ankle_moment_on_foot_Nm") {
        read_winter(&table, opts)
    } else if has("speed") && has("quantity") && has("joint") {
        read_schwartz(&table, opts)
    } else {
        read_generic(&table, opts)
    }
}

/// The CSV as strings, with the file line of every record.
struct Table {
    header: Vec<String>,
    rows: Vec<(u64, Vec<String>)>,
}

impl Table {
    fn parse(text: &str) -> Result<Self, DataError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header = reader.headers()?.iter().map(str::to_owned).collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record?;
            let line = record.position().map_or(0, |p| p.line());
            rows.push((line, record.iter().map(str::to_owned).collect()));
        }
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Result<usize, DataError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| DataError::MissingColumn {
                column: name.to_owned(),
                header: self.header.join(","),
            })
    }

    fn optional_column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    fn number(&self, row: &(u64, Vec<String>), col: usize) -> Result<f64, DataError> {
        let column = self.header[col].clone();
        let raw = row.1.get(col).map(String::as_str).unwrap_or("");
        let value: f64 = raw.parse().map_err(|_| DataError::Parse {
            line: row.0,
            column: column.clone(),
            value: raw.to_owned(),
        })?;
        if !value.is_finite() {
            return Err(DataError::NotFinite {
                line: row.0,
                column,
                value,
            });
        }
        Ok(value)
    }

    fn numbers(&self, col: usize) -> Result<Vec<f64>, DataError> {
        self.rows.iter().map(|r| self.number(r, col)).collect()
    }

    fn lines(&self) -> Vec<u64> {
        self.rows.iter().map(|r| r.0).collect()
    }
}

/// A results CSV of `legsim run` or `legsim demo` (the paper's workflow turned around: the
/// impedance of a co-simulated controller from its run): the mean over every complete stride
/// (the plant's `gait_phase` wraps, as the demo's analysis cuts them) of `plant.ankle_angle`,
/// `plant.ankle_velocity` and the torque `opts.results_torque` names, on 100 points of the true
/// gait cycle. The default is the torque that acts on the ankle joint ([`joint_torque`]).
fn read_results(text: &str, opts: &ReadOptions) -> Result<GaitData, DataError> {
    use legsim_gait::{Columns, col};
    fn other(e: impl std::fmt::Display) -> DataError {
        DataError::Other(format!("results CSV: {e:#}"))
    }
    let table = legsim_gait::Table::from_csv(text.as_bytes()).map_err(other)?;
    let cycle = legsim_gait::analyse(&table, usize::MAX).map_err(other)?;
    let phase = table.require(col::GAIT_PHASE).map_err(other)?;
    let strides = legsim_gait::complete_strides(phase);
    let velocity_column = table.require(ANKLE_VELOCITY).map_err(other)?;
    let velocity = legsim_gait::ensemble(velocity_column, &strides).map_err(other)?;
    let (torque, torque_source) = match opts.results_torque {
        ResultsTorque::Applied => (
            cycle.torque.mean.clone(),
            format!(
                "{} (the drive's delivered torque plus the joint friction; the stops and the \
                 rotor inertia left out)",
                col::APPLIED_TORQUE
            ),
        ),
        ResultsTorque::Command => {
            let command =
                table
                    .require(col::COMMANDED_TORQUE)
                    .map_err(|_| DataError::MissingColumn {
                        column: col::COMMANDED_TORQUE.into(),
                        header: table.names().join(","),
                    })?;
            let mean = legsim_gait::ensemble(command, &strides).map_err(other)?;
            (
                mean.mean,
                format!(
                    "{} (the controller's command, before the drive)",
                    col::COMMANDED_TORQUE
                ),
            )
        }
        ResultsTorque::Joint => {
            let (per_row, source) = joint_torque(&table, opts.reflected_inertia)?;
            let mean = legsim_gait::ensemble(&per_row, &strides).map_err(other)?;
            (mean.mean, source)
        }
    };
    // 0 .. 99 %: the 100 % point is the next stride's 0 %.
    let points = legsim_gait::POINTS - 1;
    Ok(GaitData {
        t: (0..points).map(|i| i as f64 / points as f64).collect(),
        theta: cycle.angle.mean[..points].to_vec(),
        theta_dot: velocity.mean[..points].to_vec(),
        tau: torque[..points].to_vec(),
        format: format!("legsim results ({} strides)", cycle.strides_used),
        stride_period: Some(cycle.stride_duration),
        stride_period_source: "the mean stride of the results (plant.gait_phase)".into(),
        torque_source,
    })
}

/// The plant's ankle velocity column (rad/s, dorsiflexion positive).
pub const ANKLE_VELOCITY: &str = "plant.ankle_velocity";

/// The torque that acts on the ankle joint at every row of a results CSV (plantarflexor
/// positive: the moment of the shank side on the foot, what an inverse dynamics of the foot
/// gives), and a line saying how it was formed.
///
/// In the plant (fmu-plant/src/system.rs, `evaluate_with`; the neuromuscular subject's path,
/// fmu-plant/src/amputee.rs, `torques`, the same) the ankle's equation of motion is
/// `(M_foot + J_r) theta'' + ... = -(applied + stop) + (contact, gravity)`, with
/// `applied = plant.applied_torque` the drive's delivered torque (after the lag and the
/// voltage/current envelope) plus the joint friction, `stop = plant.stop_torque` the
/// range-of-motion stops, and `J_r` the drive's reflected rotor inertia on the ankle's diagonal
/// of the mass matrix (fmu-plant/src/dynamics.rs; `added_inertia` in the subject's). The rotor
/// is spun by the joint: of the drive's torque, `J_r theta''` accelerates the rotor and the rest
/// reaches the foot, so the torque on the foot is
///
/// ```text
/// tau_joint = applied + stop + J_r theta''       (plantarflexor positive)
/// ```
///
/// (an inverse dynamics of the plant's OpenSim model, which leaves the rotor out, returns minus
/// this as the dorsiflexion moment: tests/python/test_opensim.py checks
/// `-(applied + stop) - J_r theta''` against it).
///
/// `theta''` is the central difference of `plant.ankle_velocity` over the rows' times
/// (one-sided at the record's ends, which no complete stride uses), per row before the strides
/// are averaged: `J_r theta''` is a torque at an instant, averaged like the others, while the
/// derivative of the ensemble-mean velocity would mix strides of different durations (the mean
/// over strides of `v_i'(s) / T_i` is not `(mean v_i)'(s) / mean T`) and smooth the heel-strike
/// transients the other columns keep. The velocity is the plant's state (no sensor noise), so
/// the difference needs no filter; at the 1 ms communication step it is second-order accurate.
///
/// Without `plant.stop_torque` (a plant without stops) the stops count as zero, said in the
/// returned line; without `time`, `plant.ankle_velocity` or `plant.applied_torque` the read is
/// refused, naming the column.
pub fn joint_torque<T: legsim_gait::Columns + ?Sized>(
    table: &T,
    reflected_inertia: Option<f64>,
) -> Result<(Vec<f64>, String), DataError> {
    use legsim_gait::col;
    let require = |name: &str| {
        table.column(name).ok_or_else(|| {
            DataError::Other(format!(
                "results CSV: missing column `{name}`, needed for the torque on the ankle joint \
                 (--torque joint, the default); --torque applied or command fits another torque"
            ))
        })
    };
    let time = require(col::TIME)?;
    let velocity = require(ANKLE_VELOCITY)?;
    let applied = require(col::APPLIED_TORQUE)?;
    let stop = table.column(col::STOP_TORQUE);
    let (inertia, inertia_source) = match reflected_inertia {
        Some(j) => (j, "--reflected-inertia".to_owned()),
        None => (
            plant_reflected_inertia(),
            "the plant's default, prosthesis_plant::parameters: rotor_inertia * \
             transmission_ratio^2, an assumption of fmu-plant/README.md, Reference device"
                .to_owned(),
        ),
    };
    if !(inertia.is_finite() && inertia >= 0.0) {
        return Err(DataError::Other(format!(
            "reflected inertia {inertia} kg.m^2 must be finite and >= 0"
        )));
    }
    let n = time.len();
    let acceleration: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n.saturating_sub(1)));
            let dt = time[b] - time[a];
            if b > a && dt > 0.0 {
                (velocity[b] - velocity[a]) / dt
            } else {
                0.0
            }
        })
        .collect();
    let torque = (0..n)
        .map(|i| applied[i] + stop.map_or(0.0, |s| s[i]) + inertia * acceleration[i])
        .collect();
    let stops = if stop.is_some() {
        format!(" + {}", col::STOP_TORQUE)
    } else {
        format!(" ({} not recorded: no stops, taken as 0)", col::STOP_TORQUE)
    };
    Ok((
        torque,
        format!(
            "joint torque = {}{stops} + J_r d({})/dt, J_r = {inertia} kg.m^2 ({inertia_source})",
            col::APPLIED_TORQUE,
            ANKLE_VELOCITY,
        ),
    ))
}

fn read_generic(table: &Table, opts: &ReadOptions) -> Result<GaitData, DataError> {
    let t = table.numbers(table.column("gait_fraction")?)?;
    let lines = table.lines();
    let to_rad = match opts.angle_unit {
        AngleUnit::Rad => 1.0,
        AngleUnit::Deg => std::f64::consts::PI / 180.0,
    };
    let angle_raw = table.numbers(table.column("angle")?)?;
    if opts.angle_unit == AngleUnit::Rad {
        check_radians(&angle_raw, &lines, "angle")?;
    }
    let theta: Vec<f64> = angle_raw.iter().map(|a| a * to_rad).collect();
    let tau = table.numbers(table.column("torque")?)?;
    check_gait_fraction(&t, &lines, "gait_fraction")?;
    let (theta_dot, stride_period, source) = match table.optional_column("velocity") {
        Some(col) => {
            let v: Vec<f64> = table.numbers(col)?.iter().map(|v| v * to_rad).collect();
            (v, None, "velocity column".to_owned())
        }
        None => {
            let period = opts.stride_period.ok_or_else(|| {
                DataError::Other(
                    "no `velocity` column: pass --stride-period S to differentiate the angle"
                        .into(),
                )
            })?;
            check_period(period)?;
            let v = periodic_derivative(&t, &theta, period);
            (v, Some(period), "--stride-period".to_owned())
        }
    };
    check_velocity(&theta_dot, &lines, "velocity")?;
    Ok(GaitData {
        t,
        theta,
        theta_dot,
        tau,
        format: "generic".into(),
        stride_period,
        stride_period_source: source,
        torque_source: "the `torque` column".into(),
    })
}

/// Stride of Winter's Appendix A trial: heel contacts at frames 28 and 97, 69.9 frames/s.
pub const WINTER_STRIDE_PERIOD: f64 = 0.987;

fn read_winter(table: &Table, opts: &ReadOptions) -> Result<GaitData, DataError> {
    let lines = table.lines();
    let frames = table.numbers(table.column("frame")?)?;
    if frames.len() < 2 {
        return Err(DataError::Other("Winter data needs at least 2 rows".into()));
    }
    // The stride_percent column is rounded to whole percent; frames give the exact fraction.
    let (f0, f1) = (frames[0], frames[frames.len() - 1]);
    let t: Vec<f64> = frames.iter().map(|f| (f - f0) / (f1 - f0)).collect();
    check_gait_fraction(&t, &lines, "frame")?;
    let (angle_col, torque_col, torque_sign) = match opts.joint {
        Joint::Ankle => ("ankle_deg", "ankle_moment_on_foot_Nm", -1.0),
        Joint::Knee => ("knee_deg", "knee_moment_on_leg_Nm", 1.0),
    };
    let theta: Vec<f64> = table
        .numbers(table.column(angle_col)?)?
        .iter()
        .map(|a| a.to_radians())
        .collect();
    let tau: Vec<f64> = table
        .numbers(table.column(torque_col)?)?
        .iter()
        .map(|m| torque_sign * m)
        .collect();
    let (period, source) = match opts.stride_period {
        Some(p) => (p, "--stride-period".to_owned()),
        None => (
            WINTER_STRIDE_PERIOD,
            "Winter (2009) Appendix A: heel contacts at frames 28 and 97, 69.9 frames/s".to_owned(),
        ),
    };
    check_period(period)?;
    let theta_dot = periodic_derivative(&t, &theta, period);
    Ok(GaitData {
        t,
        theta,
        theta_dot,
        tau,
        format: "winter2009".into(),
        stride_period: Some(period),
        stride_period_source: source,
        torque_source: format!("{}{torque_col}", if torque_sign < 0.0 { "-" } else { "" }),
    })
}

/// The Schwartz (2008) speed groups.
pub const SCHWARTZ_SPEEDS: [&str; 5] = ["VerySlow", "Slow", "Free", "Fast", "VeryFast"];

fn read_schwartz(table: &Table, opts: &ReadOptions) -> Result<GaitData, DataError> {
    let speed = opts.speed.as_deref().unwrap_or("Free");
    if !SCHWARTZ_SPEEDS.contains(&speed) {
        return Err(DataError::Other(format!(
            "unknown speed {speed:?}; expected one of {SCHWARTZ_SPEEDS:?}"
        )));
    }
    let mass = opts.body_mass.ok_or_else(|| {
        DataError::Other("the Schwartz moments are per kg of body mass: pass --body-mass KG".into())
    })?;
    if !(mass > 0.0 && mass < 500.0) {
        return Err(DataError::Other(format!(
            "implausible --body-mass {mass} kg"
        )));
    }
    let joint = opts.joint.name();
    let angle = schwartz_series(table, speed, joint, "angle")?;
    let moment = schwartz_series(table, speed, joint, "moment")?;
    let power = schwartz_series(table, speed, joint, "power")?;
    if angle.0 != moment.0 || angle.0 != power.0 {
        return Err(DataError::Other(format!(
            "{speed} {joint}: angle, moment and power are not sampled at the same gait fractions"
        )));
    }
    let (t, lines) = (angle.0, angle.2);
    check_gait_fraction(&t, &lines, "gait_fraction")?;
    let theta: Vec<f64> = angle.1.iter().map(|a| a.to_radians()).collect();
    let (period, source) = match opts.stride_period {
        Some(p) => (p, "--stride-period".to_owned()),
        None => {
            let p = stride_period_from_power(&t, &theta, &moment.1, &power.1)?;
            (
                p,
                format!(
                    "least-squares fit of the data's own {joint} power, P = -M dtheta/dt \
                     (Schwartz et al. 2008, {speed})"
                ),
            )
        }
    };
    check_period(period)?;
    let theta_dot = periodic_derivative(&t, &theta, period);
    let tau = moment.1.iter().map(|m| m * mass).collect();
    Ok(GaitData {
        t,
        theta,
        theta_dot,
        tau,
        format: "schwartz2008".into(),
        stride_period: Some(period),
        stride_period_source: source,
        torque_source: format!("{joint} moment (N.m/kg) times --body-mass {mass} kg"),
    })
}

/// (gait fractions, mean values, CSV lines) of one quantity.
type Series = (Vec<f64>, Vec<f64>, Vec<u64>);

/// One Schwartz quantity, in file order.
fn schwartz_series(
    table: &Table,
    speed: &str,
    joint: &str,
    quantity: &str,
) -> Result<Series, DataError> {
    let (cs, cq, cj) = (
        table.column("speed")?,
        table.column("quantity")?,
        table.column("joint")?,
    );
    let (cf, cm) = (table.column("gait_fraction")?, table.column("mean")?);
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for row in &table.rows {
        let field = |c: usize| row.1.get(c).map(String::as_str).unwrap_or("");
        if field(cs) == speed && field(cq) == quantity && field(cj) == joint {
            out.0.push(table.number(row, cf)?);
            out.1.push(table.number(row, cm)?);
            out.2.push(row.0);
        }
    }
    if out.0.is_empty() {
        return Err(DataError::Other(format!(
            "no {quantity} rows for speed {speed:?}, joint {joint:?}"
        )));
    }
    Ok(out)
}

/// Stride period T that best explains the recorded joint power: with the plantarflexor-positive
/// (flexion-resisting) moment M, generated power is `P = -M (dtheta/dt) / T`.
fn stride_period_from_power(
    t: &[f64],
    theta: &[f64],
    moment: &[f64],
    power: &[f64],
) -> Result<f64, DataError> {
    let dtheta_ds = periodic_derivative(t, theta, 1.0);
    let x: Vec<f64> = dtheta_ds.iter().zip(moment).map(|(v, m)| -v * m).collect();
    let xy: f64 = x.iter().zip(power).map(|(x, p)| x * p).sum();
    let xx: f64 = x.iter().map(|x| x * x).sum();
    let inv_period = xy / xx;
    if !(inv_period.is_finite() && inv_period > 0.0) {
        return Err(DataError::Other(
            "cannot infer the stride period from the power column; pass --stride-period".into(),
        ));
    }
    Ok(1.0 / inv_period)
}

fn check_period(period: f64) -> Result<(), DataError> {
    if period.is_finite() && period > 0.1 && period < 10.0 {
        Ok(())
    } else {
        Err(DataError::Other(format!(
            "stride period {period} s is outside (0.1, 10) s"
        )))
    }
}

fn check_gait_fraction(t: &[f64], lines: &[u64], column: &str) -> Result<(), DataError> {
    for (i, &ti) in t.iter().enumerate() {
        if !(0.0..=1.0).contains(&ti) {
            let hint = if ti > 1.0 && ti <= 100.0 {
                " (percent? gait_fraction must be in [0, 1])"
            } else {
                " (must be in [0, 1])"
            };
            return Err(DataError::Invalid {
                line: lines[i],
                column: column.into(),
                message: format!("gait fraction {ti} out of range{hint}"),
            });
        }
        if i > 0 && ti <= t[i - 1] {
            return Err(DataError::Invalid {
                line: lines[i],
                column: column.into(),
                message: format!(
                    "gait fraction {ti} does not increase (previous row {})",
                    t[i - 1]
                ),
            });
        }
    }
    Ok(())
}

fn check_radians(angle: &[f64], lines: &[u64], column: &str) -> Result<(), DataError> {
    match angle.iter().position(|a| a.abs() > std::f64::consts::TAU) {
        Some(i) => Err(DataError::Invalid {
            line: lines[i],
            column: column.into(),
            message: format!(
                "angle {} exceeds 2*pi rad: degrees? pass --angle-unit deg",
                angle[i]
            ),
        }),
        None => Ok(()),
    }
}

/// Joint velocities beyond this (rad/s) are taken as a unit mix-up (deg/s, or time vs fraction).
const MAX_JOINT_VELOCITY: f64 = 40.0;

fn check_velocity(v: &[f64], lines: &[u64], column: &str) -> Result<(), DataError> {
    match v.iter().position(|x| x.abs() > MAX_JOINT_VELOCITY) {
        Some(i) => Err(DataError::Invalid {
            line: lines[i],
            column: column.into(),
            message: format!(
                "joint velocity {} rad/s is implausible (> {MAX_JOINT_VELOCITY}): \
                 wrong angle unit or stride period?",
                v[i]
            ),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A results CSV as the master writes it: the synthetic gait of legsim-gait, 4 strides.
    fn results_csv() -> String {
        let mut columns = legsim_gait::synthetic::columns(4, 0.0);
        let angle = columns[2].1.clone();
        let velocity: Vec<f64> = (0..angle.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(angle.len() - 1));
                (angle[b] - angle[a]) / ((b - a) as f64 * legsim_gait::synthetic::STEP)
            })
            .collect();
        columns.push(("plant.ankle_velocity".into(), velocity));
        let mut text = columns
            .iter()
            .map(|c| c.0.as_str())
            .collect::<Vec<_>>()
            .join(",");
        for i in 0..columns[0].1.len() {
            text.push('\n');
            let row: Vec<String> = columns.iter().map(|c| c.1[i].to_string()).collect();
            text.push_str(&row.join(","));
        }
        text
    }

    #[test]
    fn a_results_csv_is_read_as_its_mean_stride() {
        let opts = ReadOptions::default();
        let d = parse_csv(&results_csv(), &opts).unwrap();
        assert_eq!(d.len(), 100);
        assert!(
            d.format.starts_with("legsim results (4 strides)"),
            "{}",
            d.format
        );
        assert!((d.stride_period.unwrap() - legsim_gait::synthetic::PERIOD).abs() < 1e-9);
        for i in 0..100 {
            let s = d.t[i];
            let w = std::f64::consts::TAU;
            assert!(
                (d.theta[i] - 0.2 * (w * s).sin()).abs() < 1e-3,
                "angle at {s}"
            );
            let rate = 0.2 * w / legsim_gait::synthetic::PERIOD * (w * s).cos();
            assert!((d.theta_dot[i] - rate).abs() < 2e-2, "velocity at {s}");
            let tau = legsim_gait::synthetic::torque(s, 0.0);
            assert!(
                (d.tau[i] - tau).abs() < 0.5,
                "torque at {s}: {} vs {tau}",
                d.tau[i]
            );
        }
    }

    /// A results table of `rows` rows at 1 ms: velocity `sin(w t)`, applied torque `2 + t`,
    /// and (optionally) a stop torque of 5 N.m on the rows 10..20.
    fn torque_table(rows: usize, with_stop: bool) -> legsim_gait::Table {
        let w = 3.0;
        let t: Vec<f64> = (0..rows).map(|i| i as f64 * 1e-3).collect();
        let mut columns = vec![
            ("time".to_owned(), t.clone()),
            (
                ANKLE_VELOCITY.to_owned(),
                t.iter().map(|t| (w * t).sin()).collect(),
            ),
            (
                legsim_gait::col::APPLIED_TORQUE.to_owned(),
                t.iter().map(|t| 2.0 + t).collect(),
            ),
        ];
        if with_stop {
            columns.push((
                legsim_gait::col::STOP_TORQUE.to_owned(),
                (0..rows)
                    .map(|i| if (10..20).contains(&i) { 5.0 } else { 0.0 })
                    .collect(),
            ));
        }
        legsim_gait::Table::from_columns(columns).unwrap()
    }

    #[test]
    fn the_joint_torque_adds_the_stops_and_the_rotors_inertial_torque() {
        let (rows, w, j) = (100, 3.0, 0.05);
        let (tau, source) = joint_torque(&torque_table(rows, true), None).unwrap();
        assert_eq!(j, plant_reflected_inertia(), "the plant's declared default");
        assert!(source.contains("plant.stop_torque") && source.contains("0.05 kg.m^2"));
        for (i, tau) in tau.iter().enumerate().take(rows - 1).skip(1) {
            let t = i as f64 * 1e-3;
            let stop = if (10..20).contains(&i) { 5.0 } else { 0.0 };
            // The central difference of sin(w t) over 2 ms: w cos(w t) to (w h)^2 / 6.
            let expected = 2.0 + t + stop + j * w * (w * t).cos();
            assert!(
                (tau - expected).abs() < 1e-6,
                "row {i}: {tau} vs {expected}"
            );
        }
        // A given inertia replaces the default; zero leaves applied + stop.
        let (tau, source) = joint_torque(&torque_table(rows, true), Some(0.0)).unwrap();
        assert!(source.contains("--reflected-inertia"), "{source}");
        assert!((tau[15] - (2.0 + 0.015 + 5.0)).abs() < 1e-12);
    }

    #[test]
    fn a_missing_stop_column_is_said_and_a_missing_velocity_refused() {
        let (_, source) = joint_torque(&torque_table(50, false), None).unwrap();
        assert!(
            source.contains("plant.stop_torque not recorded"),
            "{source}"
        );
        let table = legsim_gait::Table::from_columns(vec![
            ("time".to_owned(), vec![0.0, 1e-3, 2e-3]),
            (
                legsim_gait::col::APPLIED_TORQUE.to_owned(),
                vec![1.0, 1.0, 1.0],
            ),
        ])
        .unwrap();
        let err = joint_torque(&table, None).unwrap_err().to_string();
        assert!(err.contains("plant.ankle_velocity"), "{err}");
        // The command source needs the controller's column, and says so.
        let opts = ReadOptions {
            results_torque: ResultsTorque::Command,
            ..ReadOptions::default()
        };
        let err = parse_csv(&results_csv(), &opts).unwrap_err().to_string();
        assert!(err.contains("controller.ankle_torque"), "{err}");
    }

    #[test]
    fn the_results_torque_sources_differ_as_their_columns_do() {
        // The synthetic results have no stop torque: the joint torque is the applied torque
        // plus the rotor's J_r theta'', whose stride mean is zero over a periodic velocity.
        let read = |results_torque| {
            let opts = ReadOptions {
                results_torque,
                ..ReadOptions::default()
            };
            parse_csv(&results_csv(), &opts).unwrap()
        };
        let (joint, applied) = (read(ResultsTorque::Joint), read(ResultsTorque::Applied));
        assert!(joint.torque_source.starts_with("joint torque"));
        assert!(applied.torque_source.starts_with("plant.applied_torque"));
        let diff: Vec<f64> = joint
            .tau
            .iter()
            .zip(&applied.tau)
            .map(|(a, b)| a - b)
            .collect();
        let mean = diff.iter().sum::<f64>() / diff.len() as f64;
        let largest = diff.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        assert!(largest > 1e-3, "the rotor term is there: {largest}");
        assert!(mean.abs() < 0.05 * largest, "mean {mean} of {largest}");
    }

    #[test]
    fn derivative_of_a_sine_is_second_order() {
        let n = 200;
        let t: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let w = std::f64::consts::TAU;
        let y: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
        let d = periodic_derivative(&t, &y, 2.0);
        for (ti, di) in t.iter().zip(&d) {
            assert!((di - w * (w * ti).cos() / 2.0).abs() < 1e-3);
        }
    }
}
