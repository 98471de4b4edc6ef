//! OpenSim's storage format (`.sto`, `.mot`): a header of `key=value` lines closed by
//! `endheader`, a tab-separated line of column labels (the first is `time`), then one row of
//! numbers per time. OpenSim writes it from its tools (inverse kinematics and dynamics, the
//! STOFileAdapter) and reads it for motions and external loads; `inDegrees=yes` says that the
//! rotational columns are in degrees.
//!
//! ```
//! use legsim_estimate::storage::Storage;
//! let text = "ik\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\n\
//!             time\tankle_angle_r\n0.0\t5.0\n0.01\t6.0\n";
//! let s = Storage::parse(text).unwrap();
//! assert!(s.in_degrees);
//! assert_eq!(s.column("ankle_angle_r").unwrap(), vec![5.0, 6.0]);
//! let again = Storage::parse(&s.to_text()).unwrap();
//! assert_eq!(again, s);
//! ```

use std::fmt::Write as _;

/// One storage file in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Storage {
    /// The first header line (OpenSim's name of the table).
    pub name: String,
    /// `inDegrees=yes`: rotational columns are in degrees.
    pub in_degrees: bool,
    /// Column labels, `time` first.
    pub labels: Vec<String>,
    /// Rows of `labels.len()` numbers.
    pub rows: Vec<Vec<f64>>,
}

/// A malformed storage file, located by line (1-based) where possible.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StorageError {
    #[error("no `endheader` line: not an OpenSim storage file")]
    NoHeaderEnd,
    #[error("no column labels after `endheader`")]
    NoLabels,
    #[error("the first column is `{0}`, not `time`")]
    NoTime(String),
    #[error("line {line}: {found} values for {expected} columns")]
    Width {
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("line {line}, column `{column}`: cannot parse {value:?} as a number")]
    Parse {
        line: usize,
        column: String,
        value: String,
    },
    #[error("line {line}, column `{column}`: value is not finite")]
    NotFinite { line: usize, column: String },
    #[error(
        "line {line}, column `{column}`: {value:e} is beyond {MAX_MAGNITUDE:e}, no quantity of \
         a gait record"
    )]
    OutOfRange {
        line: usize,
        column: String,
        value: f64,
    },
    #[error("line {line}: time {time} does not increase")]
    TimeOrder { line: usize, time: f64 },
    #[error("missing column `{column}` (columns: {labels})")]
    MissingColumn { column: String, labels: String },
    #[error("line {line}: inDegrees={value:?}: expected yes or no")]
    InDegrees { line: usize, value: String },
    #[error("line {line}: the column `{column}` appears twice")]
    DuplicateColumn { line: usize, column: String },
}

/// The largest magnitude a storage value may have. A gait record's numbers (times in s,
/// angles in degrees or radians, forces in N, moments in N.m) stay far below it; beyond it the
/// averages and derivatives of the estimate overflow (1e300 squared is infinite). An
/// assumption with a margin of six orders of magnitude over a force plate's range.
pub const MAX_MAGNITUDE: f64 = 1e12;

impl Storage {
    /// True if `text` looks like a storage file: an `endheader` line, wherever the header ends
    /// (as [`Storage::parse`] reads it; a line limit here would send a long header to the CSV
    /// reader instead).
    pub fn detect(text: &str) -> bool {
        text.lines()
            .any(|l| l.trim().eq_ignore_ascii_case("endheader"))
    }

    /// Whether the header of `text` (the lines before `endheader`) states `inDegrees`.
    pub fn declares_in_degrees(text: &str) -> bool {
        text.lines()
            .take_while(|l| !l.trim().eq_ignore_ascii_case("endheader"))
            .filter_map(|l| l.split_once('='))
            .any(|(key, _)| key.trim().eq_ignore_ascii_case("inDegrees"))
    }

    /// Parses a storage file. Rows must be as wide as the labels, finite, and in increasing
    /// time.
    pub fn parse(text: &str) -> Result<Storage, StorageError> {
        let mut lines = text.lines().enumerate();
        let mut name = String::new();
        let mut in_degrees = false;
        let mut closed = false;
        for (i, line) in lines.by_ref() {
            let line = line.trim();
            if i == 0 && !line.contains('=') {
                name = line.to_owned();
            }
            if line.eq_ignore_ascii_case("endheader") {
                closed = true;
                break;
            }
            if let Some((key, value)) = line.split_once('=')
                && key.trim().eq_ignore_ascii_case("inDegrees")
            {
                // Anything else would silently read degrees as radians (or back).
                in_degrees = match value.trim().to_ascii_lowercase().as_str() {
                    "yes" => true,
                    "no" => false,
                    _ => {
                        return Err(StorageError::InDegrees {
                            line: i + 1,
                            value: value.trim().to_owned(),
                        });
                    }
                };
            }
        }
        if !closed {
            return Err(StorageError::NoHeaderEnd);
        }
        let (label_index, label_line) = lines
            .by_ref()
            .find(|(_, l)| !l.trim().is_empty())
            .ok_or(StorageError::NoLabels)?;
        let labels = split_labels(label_line);
        // A reader picks one of two same-named columns: which one is not the user's choice.
        if let Some(k) = (1..labels.len()).find(|&k| labels[..k].contains(&labels[k])) {
            return Err(StorageError::DuplicateColumn {
                line: label_index + 1,
                column: labels[k].clone(),
            });
        }
        if !labels[0].eq_ignore_ascii_case("time") {
            return Err(StorageError::NoTime(labels[0].clone()));
        }
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let row = parse_row(line, i + 1, &labels)?;
            if let Some(last) = rows.last()
                && row[0] <= last[0]
            {
                return Err(StorageError::TimeOrder {
                    line: i + 1,
                    time: row[0],
                });
            }
            rows.push(row);
        }
        Ok(Storage {
            name,
            in_degrees,
            labels,
            rows,
        })
    }

    /// The index of column `label`.
    pub fn index(&self, label: &str) -> Result<usize, StorageError> {
        self.labels
            .iter()
            .position(|l| l == label)
            .ok_or_else(|| StorageError::MissingColumn {
                column: label.to_owned(),
                labels: self.labels.join(", "),
            })
    }

    /// The values of column `label`, one per row.
    pub fn column(&self, label: &str) -> Result<Vec<f64>, StorageError> {
        let i = self.index(label)?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }

    /// The time column.
    pub fn time(&self) -> Vec<f64> {
        self.rows.iter().map(|r| r[0]).collect()
    }

    /// The file text, as OpenSim's own writer lays it out (version 1 header).
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{}", self.name);
        let _ = writeln!(out, "version=1");
        let _ = writeln!(out, "nRows={}", self.rows.len());
        let _ = writeln!(out, "nColumns={}", self.labels.len());
        let _ = writeln!(
            out,
            "inDegrees={}",
            if self.in_degrees { "yes" } else { "no" }
        );
        let _ = writeln!(out, "endheader");
        let _ = writeln!(out, "{}", self.labels.join("\t"));
        for row in &self.rows {
            // Straight into the text (a String per cell and a join per row took a third of
            // the time of the demo's exports), each number as `{v:.10e}` writes it.
            for (i, &v) in row.iter().enumerate() {
                if i > 0 {
                    out.push('\t');
                }
                crate::scientific::push(&mut out, v);
            }
            out.push('\n');
        }
        out
    }
}

/// Labels are tab-separated (OpenSim's writers); a file without tabs is split on whitespace.
fn split_labels(line: &str) -> Vec<String> {
    let parts: Vec<&str> = if line.contains('\t') {
        line.split('\t').collect()
    } else {
        line.split_whitespace().collect()
    };
    parts.iter().map(|p| p.trim().to_owned()).collect()
}

fn parse_row(line: &str, number: usize, labels: &[String]) -> Result<Vec<f64>, StorageError> {
    let cells: Vec<&str> = line.split_whitespace().collect();
    if cells.len() != labels.len() {
        return Err(StorageError::Width {
            line: number,
            found: cells.len(),
            expected: labels.len(),
        });
    }
    cells
        .iter()
        .zip(labels)
        .map(|(cell, label)| {
            let v: f64 = cell.parse().map_err(|_| StorageError::Parse {
                line: number,
                column: label.clone(),
                value: (*cell).to_owned(),
            })?;
            if !v.is_finite() {
                Err(StorageError::NotFinite {
                    line: number,
                    column: label.clone(),
                })
            } else if v.abs() > MAX_MAGNITUDE {
                Err(StorageError::OutOfRange {
                    line: number,
                    column: label.clone(),
                    value: v,
                })
            } else {
                Ok(v)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPENSIM_4: &str = "Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\n\n\
        Units are S.I. units (second, meters, Newtons, ...)\n\
        If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).\n\n\
        endheader\n\
        time\tankle_angle_r\tknee_angle_r\n\
             0.00000000\t      1.5\t     -2.0\n\
             0.01000000\t      2.5\t     -3.0\n\
             0.02000000\t      3.5\t     -4.0\n";

    #[test]
    fn a_garbage_in_degrees_and_a_twice_named_column_are_refused_by_line() {
        let garbage = OPENSIM_4.replace("inDegrees=yes", "inDegrees=maybe");
        assert_eq!(
            Storage::parse(&garbage).unwrap_err().to_string(),
            "line 5: inDegrees=\"maybe\": expected yes or no"
        );
        let no = Storage::parse(&OPENSIM_4.replace("inDegrees=yes", "inDegrees=No")).unwrap();
        assert!(!no.in_degrees);
        let twice = OPENSIM_4.replace("knee_angle_r\n", "ankle_angle_r\n");
        assert_eq!(
            Storage::parse(&twice).unwrap_err().to_string(),
            "line 11: the column `ankle_angle_r` appears twice"
        );
    }

    #[test]
    fn a_value_beyond_any_gait_quantity_is_refused_by_line_and_column() {
        let huge = OPENSIM_4.replace("      2.5\t", "    1e300\t");
        assert_eq!(
            Storage::parse(&huge).unwrap_err().to_string(),
            "line 13, column `ankle_angle_r`: 1e300 is beyond 1e12, no quantity of a gait record"
        );
    }

    #[test]
    fn a_long_header_is_still_a_storage_file() {
        // 200 header lines before endheader: detected as parse reads it, not sent to the CSV
        // reader by a line limit.
        let long = OPENSIM_4.replace(
            "inDegrees=yes\n",
            &format!("inDegrees=yes\n{}", "comment line\n".repeat(200)),
        );
        assert!(Storage::detect(&long));
        assert!(Storage::declares_in_degrees(&long));
        assert_eq!(Storage::parse(&long).unwrap().rows.len(), 3);
        assert!(!Storage::declares_in_degrees(
            &long.replace("inDegrees=yes\n", "")
        ));
    }

    #[test]
    fn reads_what_opensim_4_writes() {
        let s = Storage::parse(OPENSIM_4).unwrap();
        assert_eq!(s.name, "Coordinates");
        assert!(s.in_degrees);
        assert_eq!(s.labels, ["time", "ankle_angle_r", "knee_angle_r"]);
        assert_eq!(s.time(), vec![0.0, 0.01, 0.02]);
        assert_eq!(s.column("knee_angle_r").unwrap(), vec![-2.0, -3.0, -4.0]);
    }

    #[test]
    fn errors_name_the_line_and_the_column() {
        let missing = Storage::parse(OPENSIM_4).unwrap().column("hip_flexion_r");
        assert!(
            matches!(missing, Err(StorageError::MissingColumn { ref column, .. }) if column == "hip_flexion_r")
        );
        let bad = OPENSIM_4.replace("2.5", "2,5");
        assert_eq!(
            Storage::parse(&bad),
            Err(StorageError::Parse {
                line: 13,
                column: "ankle_angle_r".into(),
                value: "2,5".into()
            })
        );
        let short = OPENSIM_4.replace("\t     -3.0", "");
        assert!(matches!(
            Storage::parse(&short),
            Err(StorageError::Width {
                line: 13,
                found: 2,
                expected: 3
            })
        ));
        let backwards = OPENSIM_4.replace("0.02000000", "0.00500000");
        assert!(matches!(
            Storage::parse(&backwards),
            Err(StorageError::TimeOrder { line: 14, .. })
        ));
        assert_eq!(
            Storage::parse("time\tx\n0\t1\n"),
            Err(StorageError::NoHeaderEnd)
        );
        assert!(matches!(
            Storage::parse(&OPENSIM_4.replace("time\t", "frame\t")),
            Err(StorageError::NoTime(_))
        ));
        assert!(matches!(
            Storage::parse(&OPENSIM_4.replace("1.5", "nan")),
            Err(StorageError::NotFinite { line: 12, .. })
        ));
    }

    #[test]
    fn detects_a_storage_file_but_not_a_csv() {
        assert!(Storage::detect(OPENSIM_4));
        assert!(!Storage::detect("gait_fraction,angle,torque\n0,0,0\n"));
    }
}
