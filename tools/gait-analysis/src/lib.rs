//! `legsim-gait`: the gait-cycle analysis of legsim results, shared by `legsim demo` (its
//! summary, findings and figure) and `legsim sweep` / `legsim tune` (their metrics), so that
//! both compute every number the same way.
//!
//! Strides are segmented at the wraps of the prescribed gait's phase `plant.gait_phase` (the
//! start of a simulation counts as a heel strike); a stride is complete if its phase runs from
//! below 0.05 to above 0.95. Every signal of a stride is resampled on 0..100 % of the gait cycle
//! (101 points) with the phase as abscissa, the next stride's first sample closing the cycle,
//! and the last `average_last` complete strides are averaged into a mean and a sample-SD
//! [`Curve`].
//!
//! The input is anything that hands out named columns ([`Columns`]); [`Table`] is a simple
//! one read from the contract's result CSV (first column `time`, then `<instance>.<variable>`).
//!
//! Beside the cycle: [`normative`] holds the normative ankle of Schwartz et al. (2008) (embedded
//! from `data/`) and sets a mean curve against it; [`report`] reports what the plant did over
//! the same strides (ankle range, the normative comparison, vertical GRF humps, range-of-motion
//! stops and drive envelope).
#![forbid(unsafe_code)]

use anyhow::{Context, Result, bail};

pub mod body_report;
pub mod normative;
pub mod report;
pub mod synthetic;

/// The recorded variables the analysis reads (contract names: `<instance>.<variable>`).
pub mod col {
    pub const TIME: &str = "time";
    /// The prescribed gait's own phase: its wrap is the ground-truth heel strike.
    pub const GAIT_PHASE: &str = "plant.gait_phase";
    pub const ANKLE_ANGLE: &str = "plant.ankle_angle";
    /// The torque that reached the joint (after the actuator), what the paper measured.
    pub const APPLIED_TORQUE: &str = "plant.applied_torque";
    pub const COMMANDED_TORQUE: &str = "controller.ankle_torque";
    pub const ANKLE_POWER: &str = "plant.ankle_power";
    pub const HEEL_FORCE: &str = "plant.heel_force";
    /// The controller's own phase estimate: locates its equilibrium switches on the true cycle.
    pub const CONTROLLER_PHASE: &str = "controller.phase";
    pub const FOOT_CLEARANCE: &str = "plant.foot_clearance";
    /// Vertical ground reaction force on the foot, N, up positive.
    pub const GRF_Y: &str = "plant.grf_y";
    /// Torque of the range-of-motion stops on the foot, N.m; nonzero only while a stop is
    /// engaged. Recorded only by plants that have it (read as optional).
    pub const STOP_TORQUE: &str = "plant.stop_torque";
    /// 1 while the drive's voltage/current envelope cut the delivered motor torque, else 0.
    /// Recorded only by plants that have it (read as optional).
    pub const DRIVE_LIMITED: &str = "plant.drive_limited";
}

/// Points per resampled cycle: one per percent, 0 % and 100 % both included.
pub const POINTS: usize = 101;

/// End of stance (toe-off) in % of the gait cycle, as in the paper: the windows of the demo's
/// summary and of the sweep's metrics split stance from swing here.
pub const STANCE_END: usize = 63;

/// A fall of the phase larger than this between two samples is a wrap (a new stride).
const WRAP_DROP: f64 = 0.5;
/// A stride counts as complete only if its phase starts near 0: a heel strike, not the record's
/// start in mid-stride.
const EDGE_TOLERANCE: f64 = 0.05;

/// Named numeric columns of equal length: what [`analyse`] reads.
pub trait Columns {
    /// Number of rows.
    fn rows(&self) -> usize;
    /// The column `name`, if recorded.
    fn column(&self, name: &str) -> Option<&[f64]>;

    /// No rows at all.
    fn is_empty(&self) -> bool {
        self.rows() == 0
    }

    /// The column `name`, or an error naming it.
    fn require(&self, name: &str) -> Result<&[f64]> {
        self.column(name)
            .with_context(|| format!("results table has no column `{name}`"))
    }
}

/// Sample range of one stride: `start` is its heel strike, `end` the next stride's heel strike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stride {
    pub start: usize,
    pub end: usize,
}

/// Mean and SD per gait-cycle percent.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
}

impl Curve {
    /// Mean value at a fractional percent (linear between grid points, clamped to 0-100).
    pub fn at(&self, percent: f64) -> f64 {
        let p = percent.clamp(0.0, (POINTS - 1) as f64);
        let k = (p.floor() as usize).min(POINTS - 2);
        let f = p - k as f64;
        self.mean[k] * (1.0 - f) + self.mean[k + 1] * f
    }

    pub fn mean_sd(&self) -> f64 {
        self.sd.iter().sum::<f64>() / self.sd.len() as f64
    }

    /// Greatest mean value over the percents `lo..=hi`.
    pub fn max_over(&self, lo: usize, hi: usize) -> f64 {
        self.mean[lo..=hi]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Least mean value over the percents `lo..=hi`.
    pub fn min_over(&self, lo: usize, hi: usize) -> f64 {
        self.mean[lo..=hi]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

/// Everything the summary and the figure need from one results table.
#[derive(Debug, Clone)]
pub struct GaitCycle {
    pub strides_complete: usize,
    pub strides_used: usize,
    pub stride_duration: f64,
    pub angle: Curve,
    pub torque: Curve,
    pub power: Curve,
    pub commanded_torque: Option<Curve>,
    pub heel_force: Option<Curve>,
    pub controller_phase: Option<Curve>,
    pub foot_clearance: Option<Curve>,
}

/// Segment, resample and average the last `average_last` complete strides of `table`.
pub fn analyse<T: Columns + ?Sized>(table: &T, average_last: usize) -> Result<GaitCycle> {
    if table.is_empty() {
        bail!("the results table has no rows");
    }
    let phase = table.require(col::GAIT_PHASE)?;
    let time = table.require(col::TIME)?;
    let complete = complete_strides(phase);
    if complete.is_empty() {
        bail!(
            "no complete stride in the results ({} samples)",
            table.rows()
        );
    }
    let used = last_strides(&complete, average_last);
    let curve = |name| ensemble(table.require(name)?, used);
    let optional = |name| table.column(name).map(|v| ensemble(v, used)).transpose();
    Ok(GaitCycle {
        strides_complete: complete.len(),
        strides_used: used.len(),
        stride_duration: mean_duration(time, used),
        angle: curve(col::ANKLE_ANGLE)?,
        torque: curve(col::APPLIED_TORQUE)?,
        power: curve(col::ANKLE_POWER)?,
        commanded_torque: optional(col::COMMANDED_TORQUE)?,
        heel_force: optional(col::HEEL_FORCE)?,
        controller_phase: optional(col::CONTROLLER_PHASE)?,
        foot_clearance: optional(col::FOOT_CLEARANCE)?,
    })
}

/// The last `average_last` (at least one) of the `complete` strides: the ones [`analyse`]
/// averages.
pub fn last_strides(complete: &[Stride], average_last: usize) -> &[Stride] {
    &complete[complete.len().saturating_sub(average_last.max(1))..]
}

/// Stride boundaries: the first sample (the start counts as a heel strike) and every wrap.
pub fn heel_strikes(phase: &[f64]) -> Vec<usize> {
    let wraps = phase
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[1] < w[0] - WRAP_DROP)
        .map(|(i, _)| i + 1);
    (!phase.is_empty())
        .then_some(0)
        .into_iter()
        .chain(wraps)
        .collect()
}

/// Strides between consecutive heel strikes whose phase really runs from ~0 to ~1.
pub fn complete_strides(phase: &[f64]) -> Vec<Stride> {
    heel_strikes(phase)
        .windows(2)
        .map(|w| Stride {
            start: w[0],
            end: w[1],
        })
        .filter(|s| s.end - s.start >= 2)
        // Heel strike to heel strike is the whole stride, however far the phase got: the
        // neuromuscular subject's gait_phase is its stride's prediction from the previous one
        // (a shorter stride wraps before 1, a longer one holds at 0.999), so an end test on the
        // phase dropped every stride shorter than its predecessor by 5 % (5 of A's 20 adapted).
        .filter(|s| phase[s.start] < EDGE_TOLERANCE)
        .collect()
}

/// One stride of `values` on the 0-100 % grid of its own duration, heel strike to heel strike
/// (Winter 2009's normalisation; the rows are equally spaced in time): sample `i` at
/// `(i - start) / (end - start)`, the next stride's first sample closing the cycle at 100 %.
/// On a gait phase that runs linearly from 0 to 1 over each stride (the prescribed limb's) this
/// is the phase itself.
pub fn resample(values: &[f64], stride: Stride) -> Vec<f64> {
    let end = stride.end.min(values.len() - 1);
    let span = (end - stride.start) as f64;
    let xs: Vec<f64> = (stride.start..=end)
        .map(|i| (i - stride.start) as f64 / span)
        .collect();
    let ys = &values[stride.start..=end];
    (0..POINTS)
        .map(|k| interpolate(&xs, ys, k as f64 / (POINTS - 1) as f64))
        .collect()
}

/// Linear interpolation on increasing `xs`, linear extrapolation past either end.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.len() == 1 {
        return ys[0];
    }
    let upper = xs.partition_point(|&v| v < x).clamp(1, xs.len() - 1);
    let (x0, x1, y0, y1) = (xs[upper - 1], xs[upper], ys[upper - 1], ys[upper]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// Per-percent mean and sample SD over the strides.
pub fn ensemble(values: &[f64], strides: &[Stride]) -> Result<Curve> {
    if strides.is_empty() {
        bail!("no stride to average");
    }
    let cycles: Vec<Vec<f64>> = strides.iter().map(|&s| resample(values, s)).collect();
    let n = cycles.len() as f64;
    let mean: Vec<f64> = (0..POINTS)
        .map(|k| cycles.iter().map(|c| c[k]).sum::<f64>() / n)
        .collect();
    let sd = (0..POINTS)
        .map(|k| sample_sd(cycles.iter().map(|c| c[k]), mean[k], n))
        .collect();
    Ok(Curve { mean, sd })
}

fn sample_sd(values: impl Iterator<Item = f64>, mean: f64, n: f64) -> f64 {
    if n < 2.0 {
        return 0.0;
    }
    (values.map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

fn mean_duration(time: &[f64], strides: &[Stride]) -> f64 {
    let total: f64 = strides.iter().map(|s| time[s.end] - time[s.start]).sum();
    total / strides.len() as f64
}

/// Column-major numeric table read from a result CSV; every column has the same length.
#[derive(Debug, Clone, Default)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// From named columns of equal length.
    pub fn from_columns(columns: Vec<(String, Vec<f64>)>) -> Result<Table> {
        let len = columns.first().map_or(0, |(_, c)| c.len());
        if let Some((name, _)) = columns.iter().find(|(_, c)| c.len() != len) {
            bail!("column {name} has a different length from the others");
        }
        let (names, columns) = columns.into_iter().unzip();
        Ok(Table { names, columns })
    }

    /// Reads the result CSV file at `path` ([`Table::from_csv`]); errors name the file.
    pub fn read_csv(path: &std::path::Path) -> Result<Table> {
        let file =
            std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        Table::from_csv(file).with_context(|| format!("cannot read {}", path.display()))
    }

    /// Reads a result CSV (a header, then numeric rows; `true`/`false` count as 1/0).
    pub fn from_csv(reader: impl std::io::Read) -> Result<Table> {
        // No trimming pass over every field: a field is parsed as it is and trimmed only when
        // that fails (results files have no spaces; other tools' CSVs may). Reading dominated
        // `legsim demo`'s instructions (it reads each results file three times).
        let mut csv = csv::ReaderBuilder::new().from_reader(reader);
        let names: Vec<String> = csv.headers()?.iter().map(|h| h.trim().to_owned()).collect();
        let mut columns = vec![Vec::new(); names.len()];
        let mut record = csv::ByteRecord::new();
        let mut row = 0;
        while csv.read_byte_record(&mut record)? {
            if record.len() != names.len() {
                bail!(
                    "row {} has {} fields, the header {}",
                    row + 2,
                    record.len(),
                    names.len()
                );
            }
            for (col, bytes) in record.iter().enumerate() {
                let value = match std::str::from_utf8(bytes).map(parse_field) {
                    Ok(Some(v)) => v,
                    _ => bail!(
                        "row {}, column {}: `{}` is not a number",
                        row + 2,
                        names[col],
                        String::from_utf8_lossy(bytes).trim()
                    ),
                };
                columns[col].push(value);
            }
            row += 1;
        }
        Ok(Table { names, columns })
    }

    /// The column names in file order, `time` first in a result CSV.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

impl Columns for Table {
    fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    fn column(&self, name: &str) -> Option<&[f64]> {
        let index = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[index])
    }
}

/// A results field as a number: `true`/`false` as 1/0, surrounding spaces allowed.
fn parse_field(field: &str) -> Option<f64> {
    field.parse().ok().or_else(|| match field.trim() {
        "true" => Some(1.0),
        "false" => Some(0.0),
        trimmed => trimmed.parse().ok(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;
    use synthetic::{PERIOD, STEP};

    fn synthetic_table(strides: usize, torque_step: f64) -> Table {
        Table::from_columns(synthetic::columns(strides, torque_step)).unwrap()
    }

    #[test]
    fn segments_at_every_wrap() {
        let phase = [0.0, 0.3, 0.6, 0.97, 0.01, 0.4, 0.98, 0.02, 0.5];
        assert_eq!(heel_strikes(&phase), vec![0, 4, 7]);
        let strides = complete_strides(&phase);
        assert_eq!(
            strides,
            vec![Stride { start: 0, end: 4 }, Stride { start: 4, end: 7 }]
        );
    }

    #[test]
    fn a_stride_shorter_than_its_prediction_is_complete_and_spans_the_whole_cycle() {
        // The neuromuscular subject's gait phase predicts each stride from the previous one: a
        // shorter stride wraps at 0.6, a longer one holds at 0.999.
        let phase = [0.0, 0.2, 0.4, 0.6, 0.0, 0.3, 0.999, 0.999, 0.999, 0.0];
        let strides = complete_strides(&phase);
        assert_eq!(
            strides,
            vec![Stride { start: 0, end: 4 }, Stride { start: 4, end: 9 }]
        );
        let values: Vec<f64> = (0..phase.len()).map(|i| i as f64).collect();
        let short = resample(&values, strides[0]);
        assert_eq!(
            (short[0], short[POINTS / 2], short[POINTS - 1]),
            (0.0, 2.0, 4.0)
        );
        // The held samples count: 50 % of the long stride is half its duration.
        let long = resample(&values, strides[1]);
        assert_eq!(
            (long[0], long[POINTS / 2], long[POINTS - 1]),
            (4.0, 6.5, 9.0)
        );
    }

    #[test]
    fn a_stride_starting_mid_cycle_is_not_complete() {
        let phase = [0.5, 0.7, 0.99, 0.0, 0.5, 0.99, 0.0];
        assert_eq!(complete_strides(&phase), vec![Stride { start: 3, end: 6 }]);
    }

    #[test]
    fn resampling_puts_100_percent_on_the_next_heel_strike() {
        let phase = [0.0, 0.25, 0.5, 0.75, 0.0];
        let values = [0.0, 1.0, 2.0, 3.0, 4.0];
        let stride = Stride { start: 0, end: 4 };
        assert_eq!(complete_strides(&phase), vec![stride]);
        let cycle = resample(&values, stride);
        assert_eq!(cycle.len(), POINTS);
        assert!((cycle[50] - 2.0).abs() < 1e-12);
        assert!((cycle[100] - 4.0).abs() < 1e-12);
        assert!((cycle[10] - 0.4).abs() < 1e-12);
    }

    #[test]
    fn averages_the_last_strides_of_a_periodic_gait() {
        let table = synthetic_table(20, 0.0);
        let cycle = analyse(&table, 15).unwrap();
        assert_eq!(cycle.strides_complete, 20);
        assert_eq!(cycle.strides_used, 15);
        assert!((cycle.stride_duration - PERIOD).abs() < 2.0 * STEP);
        let expected_peak = 0.2 * (TAU * 0.25).sin();
        assert!((cycle.angle.mean[25] - expected_peak).abs() < 1e-4);
        assert!(
            cycle.angle.mean_sd() < 1e-3,
            "a periodic gait has no stride variability"
        );
        assert!(cycle.commanded_torque.is_none());
        assert!((cycle.angle.max_over(0, 100) - expected_peak).abs() < 1e-4);
        assert!((cycle.angle.min_over(0, 100) + expected_peak).abs() < 1e-4);
    }

    #[test]
    fn fewer_strides_than_requested_uses_all() {
        let cycle = analyse(&synthetic_table(3, 0.0), 15).unwrap();
        assert_eq!(cycle.strides_used, 3);
    }

    #[test]
    fn no_complete_stride_is_an_error() {
        let table = synthetic_table(0, 0.0);
        assert!(analyse(&table, 15).is_err());
        let empty = Table::from_columns(vec![]).unwrap();
        let e = analyse(&empty, 15).unwrap_err();
        assert!(e.to_string().contains("no rows"), "{e}");
    }

    #[test]
    fn a_missing_column_is_named() {
        let table = Table::from_csv("time,plant.gait_phase\n0,0\n".as_bytes()).unwrap();
        let e = analyse(&table, 15).unwrap_err();
        assert!(e.to_string().contains("no complete stride"), "{e}");
        let e = table.require("plant.ankle_angle").unwrap_err();
        assert!(e.to_string().contains("`plant.ankle_angle`"), "{e}");
    }

    #[test]
    fn reads_a_result_csv() {
        let table =
            Table::from_csv("time,a.b,c.d\n0,0.5,true\n0.001,1e-3,false\n".as_bytes()).unwrap();
        assert_eq!(table.rows(), 2);
        assert_eq!(table.column("a.b"), Some(&[0.5, 0.001][..]));
        assert_eq!(table.column("c.d"), Some(&[1.0, 0.0][..]));
        assert!(Table::from_csv("time\nabc\n".as_bytes()).is_err());
        assert!(Table::from_csv("time,x\n0\n".as_bytes()).is_err());
    }

    #[test]
    fn reads_columns_by_name() {
        let text = "time,plant.ankle_angle\n0,0.1\n0.001,0.2\n";
        let table = Table::from_csv(text.as_bytes()).unwrap();
        assert_eq!(table.rows(), 2);
        assert_eq!(table.column("plant.ankle_angle"), Some(&[0.1, 0.2][..]));
        assert!(table.require("plant.heel_force").is_err());
    }

    #[test]
    fn rejects_non_numbers() {
        assert!(Table::from_csv("time\nabc\n".as_bytes()).is_err());
    }

    #[test]
    fn a_file_that_cannot_be_read_is_named() {
        let e = Table::read_csv(std::path::Path::new("/nonexistent/results.csv")).unwrap_err();
        assert!(
            format!("{e:#}").contains("cannot open /nonexistent/results.csv"),
            "{e:#}"
        );
    }

    #[test]
    fn curve_interpolates_between_percent_points() {
        let curve = Curve {
            mean: (0..POINTS).map(|k| k as f64).collect(),
            sd: vec![0.0; POINTS],
        };
        assert!((curve.at(12.5) - 12.5).abs() < 1e-12);
        assert_eq!(curve.at(150.0), 100.0);
    }
}
