//! Step rejection and rollback (`RunOptions::rollback`, `legsim run --rollback`): discarded
//! steps are redone in substeps that do the same coupling as a fine fixed-step run, the
//! minimum step stops the run with every row so far, the coupling tolerance brings a coarse
//! treadmill run closer to a fine reference, and components that cannot roll back are refused.
//! (tests/rollback_no_alloc.rs: the loop with rejections allocates nothing.)

use std::path::Path;

use legsim_cosim::{Coupling, Package, Rollback, RunOptions, RunSummary, run};
use legsim_test_models::fault;
use legsim_test_models::harness::{self, TestFmu};

/// FirstOrder, Gain, Faulty, and two Gains whose descriptions deny FMU state or variable steps.
const FMUS: [TestFmu; 5] = [
    TestFmu::FirstOrder,
    TestFmu::Gain,
    TestFmu::Faulty,
    TestFmu::GainDenying {
        file: "NoState.fmu",
        capability: "canGetAndSetFMUstate",
    },
    TestFmu::GainDenying {
        file: "FixedStep.fmu",
        capability: "canHandleVariableCommunicationStepSize",
    },
];

/// An unpacked SSP directory with the given body of ssd:System, 0..2 s, the FMUs in resources/.
fn system_dir(system_body: &str) -> harness::SystemDir {
    harness::system_dir(&FMUS, system_body, &harness::experiment(2.0))
}

/// A first-order loop (`ode` <-> `gain`) whose state also drives `bad`, the Faulty model, whose
/// output (its own time) feeds a second gain.
const DISCARDING: &str = r#"
<ssd:Elements>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu"/>
  <ssd:Component name="gain" source="resources/Gain.fmu"/>
  <ssd:Component name="bad" source="resources/Faulty.fmu"/>
  <ssd:Component name="echo" source="resources/Gain.fmu"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="ode" startConnector="x" endElement="gain" endConnector="u"/>
  <ssd:Connection startElement="gain" startConnector="y" endElement="ode" endConnector="u"/>
  <ssd:Connection startElement="ode" startConnector="x" endElement="bad" endConnector="u"/>
  <ssd:Connection startElement="bad" startConnector="y" endElement="echo" endConnector="u"/>
</ssd:Connections>"#;

const H: f64 = 0.1;

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = match lines.next() {
        Some(h) => h.split(',').map(String::from).collect(),
        None => Vec::new(),
    };
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Runs and returns the result, the CSV text and its rows.
fn run_system(path: &Path, options: &RunOptions) -> (anyhow::Result<RunSummary>, String) {
    let package = Package::open(path).unwrap();
    let mut out = Vec::new();
    let result = run(&package, options, &mut out);
    (result, String::from_utf8(out).unwrap())
}

/// `bad` discards every step longer than `max_step` from `fail_time` on.
fn discarding(max_step: f64, fail_time: f64, step: f64, coupling: Coupling) -> RunOptions {
    RunOptions {
        params: vec![
            "ode.T=0.5".parse().unwrap(),
            "ode.x0=0.25".parse().unwrap(),
            "gain.g=0.5".parse().unwrap(),
            "gain.b=1".parse().unwrap(),
            format!("bad.mode={}", fault::DISCARD_LONG_STEPS)
                .parse()
                .unwrap(),
            format!("bad.max_step={max_step}").parse().unwrap(),
            format!("bad.fail_time={fail_time}").parse().unwrap(),
        ],
        step: Some(step),
        coupling,
        ..RunOptions::default()
    }
}

fn with_rollback(options: RunOptions, rollback: Rollback) -> RunOptions {
    RunOptions {
        rollback: Some(rollback),
        ..options
    }
}

#[test]
fn discarded_steps_are_redone_like_a_fixed_step_run_at_a_quarter_step() {
    let dir = system_dir(DISCARDING);
    for coupling in [Coupling::Jacobi, Coupling::GaussSeidel] {
        let coarse = with_rollback(discarding(H / 4.0, 0.0, H, coupling), Rollback::default());
        let (result, csv) = run_system(dir.path(), &coarse);
        let summary = result.unwrap();
        let (fine_result, fine_csv) =
            run_system(dir.path(), &discarding(H / 4.0, 0.0, H / 4.0, coupling));
        assert_eq!(fine_result.unwrap().rows, 81);
        let (header, rows) = parse_csv(&csv);
        let (fine_header, fine_rows) = parse_csv(&fine_csv);
        assert_eq!(header, fine_header);
        assert_eq!(rows.len(), 21, "the rows stay on the grid of H");
        for (n, row) in rows.iter().enumerate() {
            // Bit for bit: the substeps start at the fine run's times with its step sizes.
            assert_eq!(row, &fine_rows[4 * n], "{coupling:?}: row {n}");
        }
        // Per macro step: H and H/2 rejected, H/4 accepted, then doubling to H/2 is rejected
        // twice more before the last quarter (what is left) is accepted.
        assert_eq!(
            (summary.rejected_steps, summary.substeps),
            (4 * 20, 4 * 20),
            "{coupling:?}"
        );
    }
}

#[test]
fn without_rollback_the_discard_stops_the_run() {
    let dir = system_dir(DISCARDING);
    let (result, csv) = run_system(dir.path(), &discarding(H / 4.0, 0.0, H, Coupling::Jacobi));
    let e = format!("{:#}", result.unwrap_err());
    assert!(
        e.contains("'bad'") && e.contains("fmi2DoStep") && e.contains("fmi2Discard"),
        "{e}"
    );
    assert!(e.contains("1 rows were written"), "{e}");
    assert_eq!(parse_csv(&csv).1.len(), 1);
}

#[test]
fn below_the_minimum_step_the_run_fails_naming_instance_time_and_step() {
    let dir = system_dir(DISCARDING);
    let options = with_rollback(
        discarding(H / 64.0, 0.5, H, Coupling::Jacobi),
        Rollback {
            min_step: Some(H / 16.0),
            ..Rollback::default()
        },
    );
    let (result, csv) = run_system(dir.path(), &options);
    let e = format!("{:#}", result.unwrap_err());
    for needle in [
        "'bad'",
        "fmi2Discard",
        "t = 0.5 s",
        "step 0.00625 s",
        "minimum step (0.00625 s)",
        "longer than max_step",
        "6 rows were written",
    ] {
        assert!(e.contains(needle), "{needle:?} missing in: {e}");
    }
    let (_, rows) = parse_csv(&csv);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
}

#[test]
fn invalid_minimum_steps_and_tolerances_are_refused() {
    let dir = system_dir(DISCARDING);
    for (rollback, needle) in [
        (
            Rollback {
                min_step: Some(2.0 * H),
                ..Rollback::default()
            },
            "at most the step",
        ),
        (
            Rollback {
                coupling_tolerance: Some(-1e-3),
                ..Rollback::default()
            },
            "must be positive",
        ),
    ] {
        let options = with_rollback(discarding(1.0, 0.0, H, Coupling::Jacobi), rollback);
        let e = format!("{:#}", run_system(dir.path(), &options).0.unwrap_err());
        assert!(e.contains(needle), "{needle:?} missing in: {e}");
    }
}

#[test]
fn without_rejections_rollback_writes_the_plain_runs_bytes() {
    let dir = system_dir(DISCARDING);
    for coupling in [Coupling::Jacobi, Coupling::GaussSeidel] {
        let plain = discarding(1.0, 0.0, H, coupling);
        let (r, expected) = run_system(dir.path(), &plain);
        r.unwrap();
        // A tolerance so loose that nothing is rejected: the coupling at each substep end is
        // the one of the next point, run once.
        for tolerance in [None, Some(1e6)] {
            let rollback = Rollback {
                coupling_tolerance: tolerance,
                ..Rollback::default()
            };
            let (r, csv) = run_system(dir.path(), &with_rollback(plain.clone(), rollback));
            let summary = r.unwrap();
            assert_eq!((summary.rejected_steps, summary.substeps), (0, 0));
            assert_eq!(csv, expected, "{coupling:?}, tolerance {tolerance:?}");
        }
    }
}

/// RMS difference of column `name` between a run at `step` and a reference at `fine`,
/// compared at the coarse run's rows.
fn rms_error(coarse: &str, reference: &str, name: &str, ratio: usize) -> f64 {
    let (header, rows) = parse_csv(coarse);
    let (ref_header, ref_rows) = parse_csv(reference);
    let i = header.iter().position(|h| h == name).unwrap();
    let j = ref_header.iter().position(|h| h == name).unwrap();
    let sum: f64 = rows
        .iter()
        .enumerate()
        .map(|(n, r)| {
            let reference = &ref_rows[ratio * n];
            assert!((reference[0] - r[0]).abs() < 1e-9, "row {n}: times differ");
            (r[i] - reference[j]).powi(2)
        })
        .sum();
    (sum / rows.len() as f64).sqrt()
}

#[test]
fn a_coupling_tolerance_refines_where_the_loop_moves() {
    // The first-order loop alone (bad never discards): Jacobi at H against a fine run.
    let dir = system_dir(DISCARDING);
    let plain = discarding(1.0, 0.0, H, Coupling::Jacobi);
    let tolerant = with_rollback(
        plain.clone(),
        Rollback {
            coupling_tolerance: Some(1e-3),
            ..Rollback::default()
        },
    );
    let fine = discarding(1.0, 0.0, H / 64.0, Coupling::Jacobi);
    let (_, reference) = run_system(dir.path(), &fine);
    let (_, coarse) = run_system(dir.path(), &plain);
    let (r, refined) = run_system(dir.path(), &tolerant);
    let summary = r.unwrap();
    assert!(
        summary.rejected_steps > 0 && summary.substeps > 0,
        "{summary:?}"
    );
    let e_plain = rms_error(&coarse, &reference, "ode.x", 64);
    let e_tol = rms_error(&refined, &reference, "ode.x", 64);
    eprintln!(
        "ode.x: RMS vs H/64: {e_plain:.3e} at H, {e_tol:.3e} with tolerance 1e-3 ({} rejected, \
         {} substeps)",
        summary.rejected_steps, summary.substeps
    );
    assert!(
        e_tol < e_plain / 4.0,
        "RMS error of ode.x vs H/64: {e_tol:.3e} with tolerance 1e-3, {e_plain:.3e} without"
    );
}

#[test]
fn components_that_cannot_roll_back_are_refused_at_setup() {
    for (file, needle) in [
        ("NoState.fmu", "canGetAndSetFMUstate"),
        ("FixedStep.fmu", "canHandleVariableCommunicationStepSize"),
    ] {
        let body = format!(
            r#"<ssd:Elements>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu"/>
  <ssd:Component name="limited" source="resources/{file}"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="ode" startConnector="x" endElement="limited" endConnector="u"/>
</ssd:Connections>"#
        );
        let dir = system_dir(&body);
        let plain = RunOptions {
            step: Some(H),
            ..RunOptions::default()
        };
        let (r, _) = run_system(dir.path(), &plain);
        r.unwrap();
        let options = with_rollback(plain, Rollback::default());
        let (r, csv) = run_system(dir.path(), &options);
        let e = format!("{:#}", r.unwrap_err());
        assert!(
            e.contains("component limited") && e.contains(needle),
            "{needle:?} missing in: {e}"
        );
        assert!(csv.is_empty(), "refused before any row");
    }
}

#[test]
fn fmi3_components_are_refused_at_setup() {
    // tests/run packages the FMI 3.0 FMUs (libclang) and sets LEGSIM_FMI3_FMU_DIR.
    let Some(ssp) = harness::packaged_treadmill("LEGSIM_FMI3_FMU_DIR") else {
        eprintln!("skipped: LEGSIM_FMI3_FMU_DIR is not set (tests/run packages the FMI 3.0 FMUs)");
        return;
    };
    let options = RunOptions {
        stop_time: Some(0.1),
        step: Some(1e-3),
        rollback: Some(Rollback::default()),
        ..RunOptions::default()
    };
    let (r, csv) = run_system(&ssp, &options);
    let e = format!("{:#}", r.unwrap_err());
    assert!(
        e.contains("component controller is FMI 3.0") && e.contains("FMU state"),
        "{e}"
    );
    assert!(csv.is_empty());
}

#[test]
fn a_coupling_tolerance_brings_a_coarse_treadmill_run_close_to_a_fine_one() {
    // The packaged treadmill system (LEGSIM_FMU_DIR, as tests/run sets it), else the two FMUs
    // built (debug) and packed with the paper's sets.
    let ssp = harness::treadmill_ssp();
    // Two strides (2.7 s) at 10 ms against 0.5 ms, the default set, Jacobi.
    let options = |step: f64, tolerance: Option<f64>| RunOptions {
        stop_time: Some(2.7),
        step: Some(step),
        rollback: tolerance.map(|t| Rollback {
            coupling_tolerance: Some(t),
            ..Rollback::default()
        }),
        ..RunOptions::default()
    };
    let (r, reference) = run_system(&ssp, &options(5e-4, None));
    r.unwrap();
    let (r, coarse) = run_system(&ssp, &options(1e-2, None));
    r.unwrap();
    let (r, refined) = run_system(&ssp, &options(1e-2, Some(1e-2)));
    let summary = r.unwrap();
    assert_eq!(summary.rows, 271);
    assert!(summary.rejected_steps > 0, "{summary:?}");
    // Required improvement per column. With the plant's drive envelope (plant 0.3.0) the
    // coarse run is already much closer in torque than it was with an ideal torque source
    // (1.07 vs 6.8 N m), so the torque's gain is smaller than the angle's.
    for (column, unit, factor) in [
        ("plant.ankle_angle", "rad", 5.0),
        ("controller.ankle_torque", "N m", 1.5),
    ] {
        let plain = rms_error(&coarse, &reference, column, 20);
        let tolerant = rms_error(&refined, &reference, column, 20);
        eprintln!(
            "{column}: RMS vs 0.5 ms: {plain:.4} {unit} at 10 ms, {tolerant:.4} {unit} with \
             tolerance 1e-2 ({} rejected, {} substeps)",
            summary.rejected_steps, summary.substeps
        );
        assert!(
            tolerant < plain / factor,
            "{column}: RMS error vs 0.5 ms: {tolerant:.4} {unit} with tolerance 1e-2, \
             {plain:.4} {unit} without (measured on plant 0.3.0: 0.0029 vs 0.034 rad, 0.53 vs \
             1.07 N m)"
        );
    }
}
