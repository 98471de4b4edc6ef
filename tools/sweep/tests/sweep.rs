//! Grid expansion, sharding, merging, resuming, failed runs and a real sweep of the treadmill.

use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

use legsim_cosim::RunOptions;
use legsim_sweep::{Axis, Grid, Metric, Shard, Sweep, merge};
// `$LEGSIM_FMU_DIR/treadmill.ssp` (what `tests/run` packages), else the two FMUs built with the
// test harness and packed with the paper's parameter sets, once per test binary.
use legsim_test_models::harness::{prescribed_limb, treadmill_ssp};

// ---- grid ----

#[test]
fn a_range_includes_hi_and_prints_without_binary_noise() {
    let v = Axis::parse("controller.alpha=0:1:0.1").unwrap().values;
    assert_eq!(v.len(), 11);
    assert_eq!(v[3], 0.3);
    assert_eq!(v[10], 1.0);
    assert_eq!(
        Axis::range(0.0, 0.3, 0.1).unwrap(),
        vec![0.0, 0.1, 0.2, 0.3]
    );
    // HI not on the step: the last value is below it.
    assert_eq!(Axis::range(0.0, 1.0, 0.4).unwrap(), vec![0.0, 0.4, 0.8]);
    assert_eq!(Axis::parse("x.y=5").unwrap().values, vec![5.0]);
    assert_eq!(
        Axis::parse("x.y=1,3,2").unwrap().values,
        vec![1.0, 3.0, 2.0]
    );
    assert_eq!(Axis::range(2.0, 2.0, 0.0).unwrap(), vec![2.0]);
}

#[test]
fn bad_axes_are_refused() {
    for bad in [
        "x.y",
        "x.y=1:0:0.1",
        "x.y=0:1:0",
        "x.y=0:1:-1",
        "x.y=a:1:1",
        "=1",
        "x.y=0:1",
    ] {
        assert!(Axis::parse(bad).is_err(), "{bad}");
    }
    assert!(Grid::parse(&["a.b=1,2", "a.b=3"]).is_err(), "swept twice");
    assert!(Grid::parse::<&str>(&[]).is_err());
}

#[test]
fn the_grid_is_row_major_in_command_line_order() {
    let grid = Grid::parse(&["a.x=1:3:1", "b.y=10,20"]).unwrap();
    assert_eq!(grid.len(), 6);
    let points: Vec<Vec<f64>> = (0..6).map(|i| grid.point(i).unwrap()).collect();
    assert_eq!(
        points,
        vec![
            vec![1.0, 10.0],
            vec![1.0, 20.0],
            vec![2.0, 10.0],
            vec![2.0, 20.0],
            vec![3.0, 10.0],
            vec![3.0, 20.0],
        ]
    );
    assert_eq!(grid.point(6), None);
    assert_eq!(
        grid.assignments(3)
            .unwrap()
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>(),
        ["a.x=2", "b.y=20"]
    );
}

// ---- shards ----

#[test]
fn shards_partition_the_runs_exactly() {
    for total in 0..40 {
        for count in 1..8 {
            let mut seen = BTreeSet::new();
            for index in 1..=count {
                let shard = Shard::new(index, count).unwrap();
                for r in shard.runs(total) {
                    assert!(shard.contains(r));
                    assert!(
                        seen.insert(r),
                        "run {r} in two shards ({total} runs, {count} shards)"
                    );
                }
            }
            assert_eq!(seen, (0..total).collect(), "{total} runs, {count} shards");
        }
    }
    assert_eq!("2/3".parse::<Shard>().unwrap(), Shard::new(2, 3).unwrap());
    for bad in ["0/3", "4/3", "1/0", "1", "a/b"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
}

// ---- merge ----

const HEADER: &str = "run,controller.alpha,peak_torque_nm,status,error\n";

fn write(path: &Path, rows: &[&str]) {
    let mut text = HEADER.to_string();
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    fs::write(path, text).unwrap();
}

#[test]
fn merge_sorts_shards_and_checks_them() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, out) = (
        dir.path().join("a.csv"),
        dir.path().join("b.csv"),
        dir.path().join("all.csv"),
    );
    write(&a, &["2,0.3,12,ok,", "0,0.1,10,ok,"]);
    write(&b, &["1,0.2,,failed,\"boom, with comma\"", "3,0.4,13,ok,"]);
    let report = merge(&[a.clone(), b.clone()], &out, None, false).unwrap();
    assert_eq!((report.runs, report.failed), (4, 1));
    assert!(report.missing.is_empty() && report.duplicates.is_empty());
    let text = fs::read_to_string(&out).unwrap();
    let runs: Vec<&str> = text.lines().skip(1).map(|l| &l[..1]).collect();
    assert_eq!(runs, ["0", "1", "2", "3"]);
    assert!(text.starts_with(HEADER));
    assert!(text.contains("\"boom, with comma\""));

    // The expected count reveals trailing missing runs; gaps are missing too.
    let err = merge(&[a.clone(), b.clone()], &out, Some(6), false).unwrap_err();
    assert!(
        format!("{err}").contains("2 of 6 runs are missing: 4, 5"),
        "{err}"
    );
    let report = merge(std::slice::from_ref(&a), &out, None, true).unwrap();
    assert_eq!(report.missing, vec![1]);

    // Identical duplicates collapse; conflicting ones are an error.
    let report = merge(
        &[a.clone(), a.clone()],
        &dir.path().join("x.csv"),
        None,
        true,
    )
    .unwrap();
    assert_eq!(report.duplicates, vec![0, 2]);
    let c = dir.path().join("c.csv");
    write(&c, &["0,0.1,11,ok,"]);
    let err = merge(&[a.clone(), c], &out, None, true).unwrap_err();
    assert!(
        format!("{err}").contains("run 0 has different rows"),
        "{err}"
    );

    // Headers must match.
    let d = dir.path().join("d.csv");
    fs::write(
        &d,
        "run,controller.beta,peak_torque_nm,status,error\n1,1,1,ok,\n",
    )
    .unwrap();
    let err = merge(&[a, d], &out, None, true).unwrap_err();
    assert!(format!("{err}").contains("headers differ"), "{err}");
}

// ---- real sweeps of the treadmill ----

/// 2.7 s: two complete strides of 1.3 s (and the heel strike that closes the second), on the
/// prescribed limb (every point walks).
fn treadmill_sweep(grid: &[&str]) -> Sweep {
    Sweep {
        system: treadmill_ssp(),
        grid: Grid::parse(grid).unwrap(),
        metrics: Metric::ALL.to_vec(),
        average_last: 15,
        base: RunOptions {
            stop_time: Some(2.7),
            step: Some(0.001),
            params: legsim_cosim::params::parse_all(
                prescribed_limb().iter().map(String::as_str),
                "--param",
            )
            .unwrap(),
            ..RunOptions::default()
        },
        jobs: 2,
        shard: Shard::ALL,
        progress: false,
    }
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect()
}

const GRID_2X2: [&str; 2] = [
    "controller.alpha=0.8:1.0:0.2",
    "controller.beta=0.9:1.1:0.2",
];

#[test]
fn a_2x2_sweep_of_the_treadmill() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let sweep = treadmill_sweep(&GRID_2X2);
    let report = sweep.run(&out).unwrap();
    assert_eq!(
        (report.total, report.ran, report.failed, report.skipped),
        (4, 4, 0, 0)
    );
    let header = csv::Reader::from_path(&out)
        .unwrap()
        .headers()
        .unwrap()
        .clone();
    assert_eq!(&header[0], "run");
    assert_eq!(&header[1], "controller.alpha");
    assert_eq!(&header[2], "controller.beta");
    assert_eq!(&header[header.len() - 2], "status");
    let rows = rows(&out);
    assert_eq!(rows.len(), 4);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string(), "sorted by run index");
        assert_eq!(r[r.len() - 2], "ok", "{r:?}");
        assert_eq!(r[3], "2", "two complete strides: {r:?}");
        let values: Vec<f64> = r[4..r.len() - 2]
            .iter()
            .map(|v| v.parse().unwrap())
            .collect();
        assert!(values.iter().all(|v| v.is_finite()), "{r:?}");
    }
    assert_eq!((rows[0][1].as_str(), rows[0][2].as_str()), ("0.8", "0.9"));
    assert_eq!((rows[3][1].as_str(), rows[3][2].as_str()), ("1", "1.1"));
    let torque = header.iter().position(|h| h == "peak_torque_nm").unwrap();
    assert_ne!(rows[0][torque], rows[2][torque], "alpha changes the torque");

    // A shard runs its slice only, and the shards merge back into the whole sweep.
    let mut parts = Vec::new();
    for i in 1..=2 {
        let part = dir.path().join(format!("shard{i}.csv"));
        let mut s = treadmill_sweep(&GRID_2X2);
        s.shard = Shard::new(i, 2).unwrap();
        s.jobs = 1;
        let r = s.run(&part).unwrap();
        assert_eq!((r.in_shard, r.ran), (2, 2));
        parts.push(part);
    }
    let merged = dir.path().join("all.csv");
    merge(&parts, &merged, Some(4), false).unwrap();
    assert_eq!(
        fs::read_to_string(&merged).unwrap(),
        fs::read_to_string(&out).unwrap()
    );
}

#[test]
fn a_refused_parameter_fails_its_run_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let report = treadmill_sweep(&["controller.alpha=-1,1"])
        .run(&out)
        .unwrap();
    assert_eq!((report.ran, report.failed), (2, 1));
    let rows = rows(&out);
    let n = rows[0].len();
    assert_eq!(rows[0][n - 2], "failed");
    assert!(
        rows[0][n - 1].contains("alpha"),
        "the error names the parameter: {:?}",
        rows[0]
    );
    assert!(
        rows[0][2..n - 2].iter().all(String::is_empty),
        "no metrics: {:?}",
        rows[0]
    );
    assert_eq!(rows[1][n - 2], "ok");
    assert!(rows[1][n - 1].is_empty());
}

#[test]
fn a_killed_sweep_resumes_without_redoing_finished_runs() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.csv");
    treadmill_sweep(&GRID_2X2).run(&full).unwrap();
    let text = fs::read_to_string(&full).unwrap();
    let lines: Vec<&str> = text.lines().collect();

    // What a kill leaves: the header, run 2 done, run 0 failed, run 3 cut mid-row.
    let partial = dir.path().join("runs.csv");
    let failed0 = format!(
        "0,0.8,0.9,{},failed,killed",
        ",".repeat(Metric::ALL.len() - 1)
    );
    let cut = &lines[4][..lines[4].len() / 2];
    fs::write(
        &partial,
        format!("{}\n{}\n{failed0}\n{cut}", lines[0], lines[3]),
    )
    .unwrap();

    let report = treadmill_sweep(&GRID_2X2).run(&partial).unwrap();
    assert_eq!((report.skipped, report.ran, report.failed), (1, 3, 0));
    assert_eq!(
        fs::read_to_string(&partial).unwrap(),
        text,
        "the same rows as an uninterrupted sweep"
    );

    // Finished: nothing left to do.
    let report = treadmill_sweep(&GRID_2X2).run(&partial).unwrap();
    assert_eq!((report.skipped, report.ran), (4, 0));

    // Another sweep's file is not overwritten.
    let err = treadmill_sweep(&[
        "controller.alpha=0.5:0.7:0.2",
        "controller.beta=0.9:1.1:0.2",
    ])
    .run(&partial)
    .unwrap_err();
    assert!(format!("{err}").contains("another sweep"), "{err}");
    let err = treadmill_sweep(&["controller.gamma=0,1"])
        .run(&partial)
        .unwrap_err();
    assert!(format!("{err}").contains("another header"), "{err}");
}

#[test]
fn unpacked_systems_and_bare_ssds_sweep_like_the_archive() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("ssp.csv");
    treadmill_sweep(&GRID_2X2).run(&reference).unwrap();
    let unpacked =
        legsim_cosim::archive::unpack(&treadmill_ssp(), legsim_cosim::archive::Limits::default())
            .unwrap();
    let renamed = unpacked.path().join("renamed.ssd");
    fs::copy(unpacked.path().join("SystemStructure.ssd"), &renamed).unwrap();
    for system in [unpacked.path().to_path_buf(), renamed] {
        let out = dir.path().join("other.csv");
        let _ = fs::remove_file(&out);
        let mut sweep = treadmill_sweep(&GRID_2X2);
        sweep.system = system.clone();
        sweep.run(&out).unwrap();
        assert_eq!(
            fs::read_to_string(&out).unwrap(),
            fs::read_to_string(&reference).unwrap(),
            "{}",
            system.display()
        );
    }
}

#[test]
fn every_worker_gets_its_own_unpacked_fmu_binaries() {
    let staged = legsim_sweep::stage::Staged::new(&treadmill_ssp(), 2).unwrap();
    assert_eq!(staged.workers(), 2);
    let binary = |w: usize| {
        let p = staged.package(w);
        let c = &p.structure.components[0];
        let fmu = p.component_path(c).unwrap();
        assert!(fmu.is_dir(), "unpacked: {}", fmu.display());
        let so = fmu.join("binaries/linux64");
        let entry = fs::read_dir(&so).unwrap().next().unwrap().unwrap().path();
        assert!(!entry.is_symlink());
        fs::canonicalize(entry).unwrap()
    };
    assert_ne!(binary(0), binary(1), "a copy per worker, not a shared file");
}

/// A `runs.csv` none of whose rows a resume may trust is refused by line before anything runs
/// (issue 30, class 3), and left as it was.
#[test]
fn a_resume_refuses_rows_it_cannot_trust_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    let header = legsim_sweep::runs::header(
        &Grid::parse(&["controller.alpha=1,2"]).unwrap(),
        &[Metric::ALL[0]],
    );
    let head = header.join(",");
    let grid = || Grid::parse(&["controller.alpha=1,2"]).unwrap();
    for (rows, says) in [
        ("0,1,,ok,", "line 2: run 0 is `ok` but its"),
        ("0,1,abc,ok,", "\"abc\", not a finite number"),
        ("0,1,NaN,ok,", "\"NaN\", not a finite number"),
        ("0,1,inf,ok,", "not a finite number"),
        (
            "0,1,5,ok,\n1,2,6,ok,\n0,1,5,ok,",
            "line 4: run 0 has a second row (the first at line 2)",
        ),
        (
            "0,1,,failed,boom\n0,1,5,ok,",
            "line 3: run 0 has a second row",
        ),
        ("x,1,5,ok,", "line 2"),
    ] {
        let text = format!("{head}\n{rows}\n");
        fs::write(&path, &text).unwrap();
        let e = match legsim_sweep::runs::RunsFile::open(&path, header.clone(), &grid()) {
            Ok(_) => panic!("{rows:?}: opened"),
            Err(e) => format!("{e:#}"),
        };
        assert!(e.contains(says), "{rows:?}: {e}");
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            text,
            "{rows:?}: left as it was"
        );
    }
    // A good file: its ok row is kept, its failed row runs again.
    fs::write(&path, format!("{head}\n0,1,5,ok,\n1,2,,failed,boom\n")).unwrap();
    let (_, done) = legsim_sweep::runs::RunsFile::open(&path, header.clone(), &grid()).unwrap();
    assert_eq!(done, BTreeSet::from([0]));
}
