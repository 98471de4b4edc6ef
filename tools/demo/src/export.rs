//! `gait_cycle.csv`: the curves behind the figure, for other tools (one row per percent).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};

use legsim_gait::{Curve, GaitCycle, POINTS, col};

/// The recorded variables of a cycle that have a curve, under their results-CSV names.
fn channels(cycle: &GaitCycle) -> Vec<(&'static str, &Curve)> {
    let optional = [
        (col::COMMANDED_TORQUE, cycle.commanded_torque.as_ref()),
        (col::HEEL_FORCE, cycle.heel_force.as_ref()),
        (col::CONTROLLER_PHASE, cycle.controller_phase.as_ref()),
        (col::FOOT_CLEARANCE, cycle.foot_clearance.as_ref()),
    ];
    let required = [
        (col::ANKLE_ANGLE, &cycle.angle),
        (col::APPLIED_TORQUE, &cycle.torque),
        (col::ANKLE_POWER, &cycle.power),
    ];
    required
        .into_iter()
        .chain(optional.into_iter().filter_map(|(n, c)| c.map(|c| (n, c))))
        .collect()
}

/// Columns `percent`, then `<set>.<instance>.<variable>.mean` and `.sd` (SI units).
pub fn write_gait_cycle_csv(path: &Path, cycles: &BTreeMap<String, GaitCycle>) -> Result<()> {
    let mut header = vec!["percent".to_string()];
    let mut columns: Vec<&[f64]> = Vec::new();
    for (set, cycle) in cycles {
        for (name, curve) in channels(cycle) {
            header.push(format!("{set}.{name}.mean"));
            header.push(format!("{set}.{name}.sd"));
            columns.push(&curve.mean);
            columns.push(&curve.sd);
        }
    }
    // Into memory, then replaced whole (a failed write never leaves a truncated file).
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record(&header)?;
    for k in 0..POINTS {
        let row = std::iter::once(k.to_string()).chain(columns.iter().map(|c| c[k].to_string()));
        csv.write_record(row)?;
    }
    let bytes = csv
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("cannot write {}", path.display()))?;
    legsim_cosim::output::write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::synthetic_table;
    use legsim_gait::{Columns as _, Table, analyse};

    #[test]
    fn writes_mean_and_sd_per_set_and_variable() {
        let cycles: BTreeMap<String, GaitCycle> = [(
            "A".to_string(),
            analyse(&synthetic_table(3, 0.0), 15).unwrap(),
        )]
        .into();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gait_cycle.csv");
        write_gait_cycle_csv(&path, &cycles).unwrap();
        let table = Table::read_csv(&path).unwrap();
        assert_eq!(table.rows(), POINTS);
        let angle = table.column("A.plant.ankle_angle.mean").unwrap();
        assert_eq!(angle, &cycles["A"].angle.mean[..]);
        assert!(table.column("A.controller.phase.sd").is_some());
        assert!(table.column("A.plant.heel_force.mean").is_none());
    }
}
