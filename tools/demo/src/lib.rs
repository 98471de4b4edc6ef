//! `legsim-demo`: the paper's treadmill experiment in co-simulation, what `legsim demo` runs.
//!
//! For each tuned set (and, beyond the paper, each [`beyond::VARIANTS`] run of it) the packed
//! treadmill system is co-simulated for a number of strides into `results_<run>.csv`; each
//! results table is then analysed over its last strides ([`legsim_gait::analyse`]), summarised
//! ([`summary`]), reported against the normative gait ([`report`]) and the paper's findings are
//! tested on the summaries ([`findings`]). [`Analysis::write`] writes `summary.json`,
//! `gait_cycle.csv`, `gait_cycle.png`, the OpenSim files of each set ([`opensim`]) and the
//! stride animations ([`animate`]).
//!
//! ```no_run
//! use legsim_demo::{DemoOptions, Results};
//!
//! let options = DemoOptions {
//!     results: Results::Existing,
//!     ..DemoOptions::paper("out".into())
//! };
//! let report = legsim_demo::run(&options)?;
//! print!("{}{}", report.analysis.tables(), report.written.listing());
//! # anyhow::Ok(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod analysis;
pub mod animate;
pub mod beyond;
pub mod export;
pub mod findings;
pub mod opensim;
mod options;
mod output;
pub mod plant_params;
pub mod plot;
pub mod protocol;
pub mod report;
pub mod simulate;
pub mod subject;
pub mod summary;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_gait::{GaitCycle, Table};
use serde::Serialize;

use findings::{Finding, Summaries};

/// The paper's belt speed (data/paper_parameter_sets.json `experiment`), m/s.
pub const BELT_SPEED: f64 = 0.7;
/// The paper's stride period, s.
pub const STRIDE_PERIOD: f64 = 1.3;
/// The co-simulation's communication step, s.
pub const STEP: f64 = 0.001;
/// The paper's subject's mass (`experiment.subject_mass_kg`), kg: passed to the plant
/// explicitly, and the body mass and weight the report normalises the kinetics by.
pub const BODY_MASS: f64 = 68.0;
/// The paper's subject's height (`experiment.subject_height_m`), m: passed to the plant
/// explicitly, and the height of the report's non-dimensional speed.
pub const BODY_HEIGHT: f64 = 1.70;

/// The most strides `strides` and `average_last` accept: 50 times the paper's 20, 1300 s
/// simulated per run (seconds of computing each); more is no better an average, and an
/// unbounded count ran for days.
pub const MAX_STRIDES: usize = 1000;

pub use analysis::{Analysis, analyse};
pub use options::{DemoOptions, Results, paths, prepare, results_path};
pub use output::Written;

/// The analysed demo and the files it wrote.
#[derive(Debug)]
pub struct DemoReport {
    /// Summaries, findings and the console tables.
    pub analysis: Analysis,
    /// The output files.
    pub written: Written,
}

/// The whole demo: [`prepare`], [`analyse`], [`Analysis::write`].
pub fn run(options: &DemoOptions) -> Result<DemoReport> {
    prepare(options)?;
    let analysis = analyse(options)?;
    let written = analysis.write(options)?;
    Ok(DemoReport { analysis, written })
}

/// Synthetic results of the tests, as the master would write them.
#[cfg(test)]
pub(crate) mod test_support {
    use std::path::Path;

    use legsim_gait::{Columns, Table, synthetic};

    /// A synthetic gait (legsim_gait::synthetic): angle a sine of the phase, torque a smooth
    /// hump plus an optional step of `torque_step` N.m from 40 % to the end of stance, power
    /// from the two.
    pub fn synthetic_table(strides: usize, torque_step: f64) -> Table {
        Table::from_columns(synthetic::columns(strides, torque_step)).unwrap()
    }

    /// Write `table` in the contract's CSV layout (the master's job in production).
    pub fn write_csv(table: &Table, path: &Path) {
        let mut csv = csv::Writer::from_path(path).unwrap();
        csv.write_record(table.names()).unwrap();
        let columns: Vec<&[f64]> = table
            .names()
            .iter()
            .map(|n| table.column(n).unwrap())
            .collect();
        for row in 0..table.rows() {
            csv.write_record(columns.iter().map(|c| c[row].to_string()))
                .unwrap();
        }
        csv.flush().unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::{synthetic_table, write_csv};
    use super::*;
    use legsim_gait::{POINTS, Stride, complete_strides, heel_strikes, interpolate, resample};

    #[test]
    fn a_run_that_fell_before_a_stride_is_reported_by_its_walk() {
        let dir = tempfile::tempdir().unwrap();
        write_csv(&synthetic_table(6, 0.0), &results_path(dir.path(), "A"));
        // B: the first half stride only, as when the plant ended the run early.
        let full = synthetic_table(6, 0.0);
        let cut: Vec<(String, Vec<f64>)> = full
            .names()
            .iter()
            .map(|n| {
                (
                    n.clone(),
                    legsim_gait::Columns::column(&full, n).unwrap()[..400].to_vec(),
                )
            })
            .collect();
        write_csv(
            &Table::from_columns(cut).unwrap(),
            &results_path(dir.path(), "B"),
        );
        let options = DemoOptions {
            sets: vec!["A".into(), "B".into()],
            results: Results::Existing,
            paper_only: true,
            ..DemoOptions::paper(dir.path().to_owned())
        };
        let analysis = analyse(&options).unwrap();
        assert!(analysis.summaries.contains_key("A") && !analysis.summaries.contains_key("B"));
        assert_eq!(analysis.walks["B"].strides_complete, 0);
        assert_eq!(analysis.walks["A"].strides_complete, 6);
        assert!(analysis.tables().contains("B "));
        analysis.write(&options).unwrap();
    }

    #[test]
    fn analyses_existing_csvs_end_to_end() {
        let dir = tempfile::tempdir().unwrap();
        for (set, step) in [("A", 6.0), ("B", 0.0)] {
            let table = synthetic_table(6, step);
            write_csv(&table, &results_path(dir.path(), set));
        }
        let options = DemoOptions {
            out: dir.path().to_owned(),
            sets: vec!["A".into(), "B".into()],
            strides: 6,
            average_last: 15,
            results: Results::Existing,
            paper_only: false,
            params: vec![],
            controller: None,
        };
        run(&options).unwrap();
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(json["sets"]["A"]["strides_used"], 6);
        // The report on the plant: what the synthetic gait does not record is null.
        let report = &json["sets"]["A"]["plant_report"];
        assert_eq!(report["normative"]["speed_group"], "Slow");
        assert_eq!(report["normative"]["angle_deg"]["points"], 51);
        assert!(report["ankle_angle_deg"]["mean"]["max"].as_f64().unwrap() > 11.0);
        assert!(report["vertical_grf_bw"].is_null());
        assert!(report["limits"]["stop_engaged_percent"].is_null());
        assert!(report["limits"]["drive_limited_percent"].is_null());
        assert_eq!(
            json["metadata"]["normative_reference"]["speed_group"],
            "Slow"
        );
        // Seven findings of the paper, two lines beyond it (no variant results here).
        assert_eq!(json["findings"].as_array().unwrap().len(), 9);
        assert_eq!(json["findings"][0]["verdict"], "not_evaluated");
        assert_eq!(json["findings"][6]["kind"], "paper");
        assert_eq!(json["findings"][7]["kind"], "beyond_paper");
        assert_eq!(json["findings"][7]["verdict"], "not_evaluated");
    }

    #[test]
    fn stride_counts_outside_the_bounds_are_refused_by_option() {
        let mut options = DemoOptions::paper("out".into());
        assert!(options.validate().is_ok());
        options.average_last = 0;
        let e = options.validate().unwrap_err();
        assert_eq!(e.to_string(), "--average-last 0 is outside 1..=1000");
        options.sets.clear();
        assert!(options.validate().is_err());
    }

    #[test]
    fn the_demo_table_feeds_the_shared_analysis() {
        let cycle = legsim_gait::analyse(&synthetic_table(20, 0.0), 15).unwrap();
        assert_eq!(cycle.strides_complete, 20);
        assert_eq!(cycle.strides_used, 15);
        assert_eq!(cycle.angle.mean.len(), POINTS);
        assert!(cycle.controller_phase.is_some());
        assert!(legsim_gait::analyse(&synthetic_table(0, 0.0), 15).is_err());
    }

    #[test]
    fn segments_at_every_wrap() {
        let phase = [0.0, 0.3, 0.6, 0.97, 0.01, 0.4, 0.98, 0.02, 0.5];
        assert_eq!(heel_strikes(&phase), vec![0, 4, 7]);
        assert_eq!(
            complete_strides(&phase),
            vec![Stride { start: 0, end: 4 }, Stride { start: 4, end: 7 }]
        );
        let cycle = resample(&phase, Stride { start: 0, end: 4 });
        assert!((interpolate(&[0.0, 1.0], &[0.0, 2.0], 0.5) - 1.0).abs() < 1e-12);
        assert_eq!(cycle.len(), POINTS);
    }
}
