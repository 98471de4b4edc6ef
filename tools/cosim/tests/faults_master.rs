//! The master on the Faulty test FMU: an fmi2Error, an fmi2Discard or a panic inside
//! fmi2DoStep at a chosen time stops the run cleanly; the CSV file holds every row up to the
//! failure and the error names instance, function, time and status.

use std::fs;

use legsim_cosim::{RunOptions, run_to_file};
use legsim_test_models::fault;
use legsim_test_models::harness::{self, TestFmu};

fn system() -> harness::SystemDir {
    harness::system_dir(
        &[TestFmu::FirstOrder, TestFmu::Faulty],
        harness::FAULTY_SYSTEM,
        &harness::experiment(5.0),
    )
}

/// Runs with the fault at `fail_time`, step `h`; returns the error and the CSV rows' times.
fn run_with(mode: i32, fail_time: f64, h: f64) -> (String, Vec<f64>, String) {
    let dir = system();
    let csv = dir.path().join("out.csv");
    let options = RunOptions {
        params: vec![
            format!("bad.mode={mode}").parse().unwrap(),
            format!("bad.fail_time={fail_time}").parse().unwrap(),
        ],
        step: Some(h),
        ..RunOptions::default()
    };
    let err = run_to_file(dir.path(), &options, &csv).expect_err("the fault must stop the run");
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,ode.x,bad.y");
    let times = lines
        .map(|l| {
            let fields: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
            assert_eq!(fields.len(), 3, "{l}");
            fields[0]
        })
        .collect();
    (format!("{err:#}"), times, text)
}

fn expected_times(fail_time: f64, h: f64) -> Vec<f64> {
    // Rows 0, h, ..., fail_time: the row at the failing step's start is written before it.
    let n = (fail_time / h).round() as usize;
    (0..=n)
        .map(|i| (i as f64 * h * 1e6).round() / 1e6)
        .collect()
}

fn assert_names(e: &str, needles: &[&str]) {
    for needle in needles {
        assert!(e.contains(needle), "{needle:?} missing in: {e}");
    }
}

/// The message's `at t = X s` is the failing communication point (printed as the master
/// computed it, `t0 + n*h`, so 0.30000000000000004 for 3 * 0.1).
fn assert_time(e: &str, expected: f64) {
    let at = e
        .find(" at t = ")
        .unwrap_or_else(|| panic!("no time in: {e}"))
        + 8;
    let end = at + e[at..].find(" s").unwrap();
    let t: f64 = e[at..end].parse().unwrap();
    assert!(
        (t - expected).abs() < 1e-9,
        "time {t} instead of {expected} in: {e}"
    );
}

#[test]
fn error_at_a_given_time() {
    for (fail_time, h) in [(0.0, 0.1), (0.3, 0.1), (1.25, 0.05), (4.9, 0.1)] {
        let (e, times, _) = run_with(fault::ERROR, fail_time, h);
        assert_eq!(times, expected_times(fail_time, h), "fail at {fail_time}");
        let rows = format!("{} rows", times.len());
        assert_names(
            &e,
            &[
                "instance 'bad'",
                "fmi2DoStep",
                "fmi2Error",
                "injected error",
                &rows,
            ],
        );
        assert_time(&e, fail_time);
    }
}

#[test]
fn discard_at_a_given_time() {
    let (e, times, _) = run_with(fault::DISCARD, 0.7, 0.1);
    assert_eq!(times, expected_times(0.7, 0.1));
    assert_names(
        &e,
        &["instance 'bad'", "fmi2DoStep", "fmi2Discard", "8 rows"],
    );
    assert_time(&e, 0.7);
}

#[test]
fn panic_inside_do_step() {
    let (e, times, _) = run_with(fault::PANIC, 2.0, 0.25);
    assert_eq!(times, expected_times(2.0, 0.25));
    assert_names(
        &e,
        &[
            "instance 'bad'",
            "fmi2DoStep",
            "fmi2Error",
            "injected panic",
            "9 rows",
        ],
    );
    assert_time(&e, 2.0);
}

#[test]
fn rows_up_to_the_failure_are_complete_and_increasing() {
    let (_, times, text) = run_with(fault::ERROR, 3.0, 0.001);
    assert_eq!(times.len(), 3001);
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    assert!(text.ends_with('\n'), "the last row is complete");
}

#[test]
fn no_fault_runs_to_the_end() {
    let dir = system();
    let csv = dir.path().join("ok.csv");
    let options = RunOptions {
        params: vec!["bad.mode=0".parse().unwrap()],
        step: Some(0.5),
        ..RunOptions::default()
    };
    let summary = run_to_file(dir.path(), &options, &csv).unwrap();
    assert_eq!(summary.rows, 11);
}
