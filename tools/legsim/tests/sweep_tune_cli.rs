//! `legsim sweep --plot`, `legsim sweep plot` and `legsim tune` as processes on the real
//! treadmill system: the figures are written, the tuning finds a better point than its start
//! within the bounds and writes its history and a parameter set that reproduces the best run,
//! and bad input gives a clear message and a non-zero exit status.

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use legsim_test_models::harness;

const LEGSIM: &str = env!("CARGO_BIN_EXE_legsim");
/// Three complete strides of 1.3 s.
const STOP: &str = "4";

/// legsim with the figures' embedded font (no `LEGSIM_FONT` from the caller's environment).
fn legsim(args: &[&str]) -> Output {
    Command::new(LEGSIM)
        .args(args)
        .env_remove("LEGSIM_FONT")
        .output()
        .unwrap()
}

fn ok(output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(output.status.success(), "legsim failed: {stderr}");
    stderr
}

fn failed(output: &Output) -> String {
    assert!(!output.status.success(), "legsim should have failed");
    String::from_utf8_lossy(&output.stderr).to_string()
}

fn is_png(path: &Path) -> bool {
    fs::read(path).is_ok_and(|b| b.len() > 10_000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_sweep_draws_a_heat_map_and_a_line() {
    let ssp = harness::treadmill_ssp();
    let ssp = ssp.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs.csv");
    let heat = dir.path().join("heat.png");
    let stderr = ok(&legsim(&[
        "sweep",
        ssp,
        "--grid",
        "controller.alpha=0.8,1.2",
        "--grid",
        "controller.beta=-1,1",
        "--grid",
        "controller.gamma=15",
        "--stop-time",
        "2.7",
        "--out",
        runs.to_str().unwrap(),
        "--plot",
        heat.to_str().unwrap(),
        "--plot-metric",
        "peak_torque_nm",
        "--parquet",
        dir.path().join("runs.parquet").to_str().unwrap(),
    ]));
    assert!(stderr.contains("peak_torque_nm of 4 runs"), "{stderr}");
    let parquet = fs::read(dir.path().join("runs.parquet")).unwrap();
    assert!(parquet.starts_with(b"PAR1") && parquet.ends_with(b"PAR1"));
    assert!(is_png(&heat));
    // beta = -1 is refused by the controller: two failed cells, drawn grey.
    let (_, rows) = csv_rows(&runs);
    assert_eq!(
        rows.iter().filter(|r| r.contains(&"failed".into())).count(),
        2
    );

    let line = dir.path().join("line.png");
    let one = dir.path().join("one.csv");
    ok(&legsim(&[
        "sweep",
        ssp,
        "--grid",
        "controller.alpha=0.8:1.2:0.2",
        "--stop-time",
        "2.7",
        "--metric",
        "range_of_motion_rad",
        "--out",
        one.to_str().unwrap(),
    ]));
    ok(&legsim(&[
        "sweep",
        "plot",
        one.to_str().unwrap(),
        "--out",
        line.to_str().unwrap(),
    ]));
    assert!(is_png(&line));

    let e = failed(&legsim(&[
        "sweep",
        "plot",
        one.to_str().unwrap(),
        "--metric",
        "nope",
        "--out",
        line.to_str().unwrap(),
    ]));
    assert!(e.contains("no metric column \"nope\""), "{e}");
    let e = failed(&legsim(&[
        "sweep",
        ssp,
        "--grid",
        "a.x=1,2",
        "--grid",
        "a.y=1,2",
        "--grid",
        "a.z=1,2",
        "--out",
        dir.path().join("x.csv").to_str().unwrap(),
        "--plot",
        heat.to_str().unwrap(),
    ]));
    assert!(e.contains("this sweep varies 3"), "{e}");
}

/// Issue 17: without `--metric` (every metric computed) `--plot` drew `strides_used`, the
/// same in every run; it draws the peak push-off power, which the runs differ in.
#[test]
fn a_sweep_plot_without_a_metric_draws_push_off_power() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs.csv");
    let png = dir.path().join("alpha.png");
    let stderr = ok(&legsim(&[
        "sweep",
        ssp.to_str().unwrap(),
        "--grid",
        "controller.alpha=0.8,1.2",
        "--stop-time",
        "2.7",
        "--out",
        runs.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]));
    assert!(
        stderr.contains("peak_push_off_power_w of 2 runs"),
        "{stderr}"
    );
    assert!(is_png(&png));
    let (header, rows) = csv_rows(&runs);
    let power = header
        .iter()
        .position(|h| h == "peak_push_off_power_w")
        .unwrap();
    assert_ne!(rows[0][power], rows[1][power], "the drawn metric varies");
    // `legsim sweep plot` of the same file, without --metric: the same default.
    let stderr = ok(&legsim(&[
        "sweep",
        "plot",
        runs.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]));
    assert!(
        stderr.contains("peak_push_off_power_w of 2 runs"),
        "{stderr}"
    );
}

#[test]
fn tune_with_max_iters_0_evaluates_the_start_only() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune");
    let stderr = ok(&legsim(&[
        "tune",
        ssp.to_str().unwrap(),
        "--tune",
        "controller.alpha=0.5:1.5:1",
        "--tune",
        "controller.beta=0.5:1.5:1",
        "--param",
        "controller.gamma=15",
        "--stop-time",
        STOP,
        "--average-last",
        "2",
        "--max-iters",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (header, rows) = csv_rows(&out.join("history.csv"));
    assert_eq!(rows.len(), 1, "{stderr}");
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows[0][column("controller.alpha")], "1");
    assert_eq!(rows[0][column("controller.beta")], "1");
    assert!(
        stderr.contains("the start evaluated, no search"),
        "{stderr}"
    );
}

#[test]
fn tune_improves_on_its_start_within_the_bounds() {
    let ssp = harness::treadmill_ssp();
    let ssp = ssp.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune");
    let output = legsim(&[
        "tune",
        ssp,
        "--tune",
        "controller.alpha=0.5:1.5:1",
        "--tune",
        "controller.beta=0.5:1.5:1",
        // A fixed parameter for the parameter set to carry. Not gamma = 0: the early-stance
        // stiffness is then near zero, the foot flops, and the objective over 3 strides is
        // too rough for a 6-iteration search to be expected to improve on its start.
        "--param",
        "controller.gamma=15",
        "--target",
        "winter",
        "--stop-time",
        STOP,
        "--average-last",
        "2",
        "--max-iters",
        "6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = ok(&output);
    assert!(stderr.contains("iterations"), "{stderr}");
    let (header, rows) = csv_rows(&out.join("history.csv"));
    assert_eq!(
        header,
        [
            "eval",
            "controller.alpha",
            "controller.beta",
            "objective",
            "rmse_angle_rad",
            "rmse_torque_nm",
            "best_objective",
            "status",
            "error"
        ]
    );
    assert!(rows.len() >= 3, "{rows:?}");
    let num = |s: &str| s.parse::<f64>().unwrap();
    // The search starts where --tune says and the best-so-far never gets worse.
    assert_eq!((num(&rows[0][1]), num(&rows[0][2])), (1.0, 1.0));
    let best: Vec<f64> = rows.iter().map(|r| num(&r[6])).collect();
    assert!(best.windows(2).all(|w| w[1] <= w[0]), "{best:?}");
    for r in &rows {
        assert_eq!(r[7], "ok", "{r:?}");
        for v in [num(&r[1]), num(&r[2])] {
            assert!((0.5..=1.5).contains(&v), "outside the bounds: {r:?}");
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("tune.json")).unwrap()).unwrap();
    let best_objective = json["best"]["objective"].as_f64().unwrap();
    assert!(best_objective < num(&rows[0][3]), "no improvement: {json}");
    assert_eq!(*best.last().unwrap(), best_objective);
    assert_eq!(
        json["objective_history"].as_array().unwrap().len(),
        rows.len()
    );

    // The parameter set holds the fixed and the tuned values, and reproduces the best run.
    let ssv = fs::read_to_string(out.join("tuned_controller.ssv")).unwrap();
    assert!(ssv.contains(r#"name="tuned""#), "{ssv}");
    assert!(
        ssv.contains(r#"<ssv:Parameter name="gamma"><ssv:Real value="15.0"/>"#),
        "{ssv}"
    );
    let alpha = json["best"]["params"]["controller.alpha"].as_f64().unwrap();
    let beta = json["best"]["params"]["controller.beta"].as_f64().unwrap();
    let again = dir.path().join("again");
    ok(&legsim(&[
        "tune",
        ssp,
        "--tune",
        &format!("controller.alpha={}:{}:{alpha}", alpha - 0.1, alpha + 0.1),
        "--param",
        &format!("controller.beta={beta}"),
        "--param",
        "controller.gamma=15",
        "--stop-time",
        STOP,
        "--average-last",
        "2",
        "--max-iters",
        "0",
        "--out",
        again.to_str().unwrap(),
    ]));
    let (_, rows) = csv_rows(&again.join("history.csv"));
    // The start is the best point (up to the rounding of the bound scaling).
    assert!((num(&rows[0][1]) - alpha).abs() < 1e-12, "{rows:?}");
    let objective = num(&rows[0][2]);
    assert!(
        (objective - best_objective).abs() <= 1e-6 * best_objective,
        "the best point evaluates to {objective} again, not {best_objective}"
    );

    // Bound in the SSD as an alternative parameter set, tuned_controller.ssv gives the
    // metrics of the best parameters given on the command line.
    let unpacked =
        legsim_import::archive::unpack(Path::new(ssp), legsim_import::archive::Limits::default())
            .unwrap();
    let root = unpacked.path();
    fs::copy(
        out.join("tuned_controller.ssv"),
        root.join("resources/tuned_controller.ssv"),
    )
    .unwrap();
    let ssd_path = root.join("SystemStructure.ssd");
    let ssd = fs::read_to_string(&ssd_path).unwrap();
    let first = r#"<ssd:ParameterBinding source="resources/B_tuned.ssv"/>"#;
    assert!(ssd.contains(first));
    let bound = ssd.replacen(
        first,
        &format!(r#"{first}<ssd:ParameterBinding source="resources/tuned_controller.ssv"/>"#),
        1,
    );
    fs::write(&ssd_path, bound).unwrap();
    let metrics = |args: &[&str], file: &str| {
        let path = dir.path().join(file);
        let mut all = vec!["sweep"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--stop-time", STOP, "--out", path.to_str().unwrap()]);
        ok(&legsim(&all));
        let (header, rows) = csv_rows(&path);
        let first = header.iter().position(|h| h == "strides_used").unwrap();
        rows[0][first..].to_vec()
    };
    let (a, b) = (
        format!("controller.alpha={alpha}"),
        format!("controller.beta={beta}"),
    );
    let with_set = metrics(
        &[
            root.to_str().unwrap(),
            "--parameter-set",
            "tuned",
            "--grid",
            &a,
        ],
        "with_set.csv",
    );
    let by_hand = metrics(
        &[
            ssp,
            "--grid",
            &a,
            "--grid",
            &b,
            "--param",
            "controller.gamma=15",
        ],
        "by_hand.csv",
    );
    assert_eq!(with_set, by_hand);
}

#[test]
fn tune_on_the_papers_criterion() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crit");
    ok(&legsim(&[
        "tune",
        ssp.to_str().unwrap(),
        "--tune",
        "controller.theta_eq[1]=-0.1:0.2",
        "--target",
        "criterion",
        "--dorsiflexion-deg",
        "8",
        "--clearance",
        "0.01",
        "--stop-time",
        STOP,
        "--average-last",
        "2",
        "--max-iters",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (header, rows) = csv_rows(&out.join("history.csv"));
    assert_eq!(
        header[3..5],
        ["peak_stance_dorsiflexion_rad", "min_swing_foot_clearance_m"]
    );
    assert!(rows.len() >= 2);
    let ssv = fs::read_to_string(out.join("tuned_controller.ssv")).unwrap();
    assert!(ssv.contains(r#"name="theta_eq[1]""#), "{ssv}");
}

#[test]
fn tune_refuses_bad_input_clearly() {
    let ssp = harness::treadmill_ssp();
    let ssp = ssp.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let out = out.to_str().unwrap();
    let e = failed(&legsim(&[
        "tune",
        ssp,
        "--tune",
        "controller.alpha=2:1",
        "--out",
        out,
    ]));
    assert!(e.contains("HI must be above LO"), "{e}");
    let e = failed(&legsim(&[
        "tune",
        ssp,
        "--tune",
        "controller.alpha=0:1",
        "--tune",
        "controller.alpha=0:2",
        "--out",
        out,
    ]));
    assert!(e.contains("tuned twice"), "{e}");
    // A parameter the system does not have: refused before the first evaluation (issue 18).
    let e = failed(&legsim(&[
        "tune",
        ssp,
        "--tune",
        "controller.no_such=0:1",
        "--stop-time",
        STOP,
        "--max-iters",
        "1",
        "--out",
        out,
    ]));
    assert!(
        e.contains("before the first evaluation") && e.contains("no variable \"no_such\""),
        "{e}"
    );
    assert!(!Path::new(out).join("history.csv").exists(), "{e}");
    let e = failed(&legsim(&[
        "tune",
        "/nonexistent.ssp",
        "--tune",
        "controller.alpha=0:1",
        "--out",
        out,
    ]));
    assert!(e.contains("cannot open the system"), "{e}");
}

/// A misspelt name in `--grid` or `--tune` is reported as that option, as typed.
#[test]
fn a_bad_grid_or_tune_name_is_reported_by_its_option() {
    let ssp = harness::treadmill_ssp();
    let ssp = ssp.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs.csv");
    let tuned = dir.path().join("tune");
    for (args, option) in [
        (
            vec![
                "sweep",
                ssp,
                "--grid",
                "controller.alpah=0.5,1",
                "--out",
                runs.to_str().unwrap(),
            ],
            "--grid controller.alpah=0.5",
        ),
        (
            vec![
                "tune",
                ssp,
                "--tune",
                "controller.alpah=0.5:1.5:1",
                "--out",
                tuned.to_str().unwrap(),
            ],
            "--tune controller.alpah=1",
        ),
    ] {
        let output = legsim(&args);
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(!output.status.success(), "{stderr}");
        assert!(stderr.contains(option), "{option}: {stderr}");
        assert!(!stderr.contains("--param"), "{stderr}");
    }
}

/// A tuned parameter the search leaves on a bound is said to be there.
#[test]
fn a_tuned_value_on_its_bound_is_reported() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune");
    let output = legsim(&[
        "tune",
        ssp.to_str().unwrap(),
        "--tune",
        "controller.alpha=0.5:1.0:0.9",
        "--tune",
        "controller.beta=0.5:1.5:1",
        "--param",
        "controller.gamma=15",
        "--target",
        "winter",
        "--stop-time",
        STOP,
        "--average-last",
        "2",
        "--max-iters",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    ok(&output);
    assert!(
        stdout.contains("controller.alpha = 1  (on its upper bound 1"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("controller.beta = 0.6000000000000001  (on"),
        "{stdout}"
    );
    // tune.json names it too (issue 33, item 4).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tune.json")).unwrap()).unwrap();
    let active = json["active_bounds"].as_array().unwrap();
    assert!(
        active
            .iter()
            .any(|a| a["name"] == "controller.alpha" && a["bound"] == "upper" && a["limit"] == 1.0),
        "{active:?}"
    );
    assert!(
        !active.iter().any(|a| a["name"] == "controller.beta"),
        "{active:?}"
    );
}

/// One protocol (issue 33, item 2): a one-point sweep of set B on the demo's own treadmill
/// runs what the demo runs on the same subject (the paper's protocol by default, printed with
/// each parameter; a sweep's subject is the plant's prescribed limb, the demo's with
/// `plant.subject=0`), so its push-off power equals the demo's to the bit; `--protocol none`
/// runs the system's own defaults, which differ.
#[test]
fn a_sweep_point_of_set_b_is_the_demos_run_of_set_b() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let demo = out.to_str().unwrap();
    ok(&legsim(&[
        "demo",
        "--no-build",
        "--paper-only",
        "--set",
        "B",
        "--param",
        "plant.subject=0",
        "--out",
        demo,
    ]));
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let demo_power = summary["sets"]["B"]["power"]["peak_push_off_w"]
        .as_f64()
        .unwrap();
    let ssp = out.join("treadmill.ssp");
    let sweep_power = |protocol: &str| {
        let runs = dir.path().join(format!("runs_{protocol}.csv"));
        let o = legsim(&[
            "sweep",
            ssp.to_str().unwrap(),
            "--parameter-set",
            "B_tuned",
            "--grid",
            "controller.beta=0.166",
            "--protocol",
            protocol,
            "--out",
            runs.to_str().unwrap(),
        ]);
        let e = ok(&o);
        let (header, rows) = csv_rows(&runs);
        let column = header
            .iter()
            .position(|h| h == "peak_push_off_power_w")
            .unwrap();
        (rows[0][column].parse::<f64>().unwrap(), e)
    };
    let (power, said) = sweep_power("auto");
    assert_eq!(power, demo_power, "the sweep's B against the demo's");
    assert!(
        said.contains("the paper's protocol") && said.contains("plant.variability=1"),
        "{said}"
    );
    let (own, said) = sweep_power("none");
    assert!(!said.contains("the paper's protocol"), "{said}");
    assert_ne!(
        own, demo_power,
        "the system's own defaults are another protocol"
    );
}
