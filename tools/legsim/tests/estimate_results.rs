//! `legsim estimate --data results.csv` on a run of the controller (issue 29): set B worn by
//! the subject adapted to it, on the treadmill as `legsim demo` runs `B_adapted`, estimated
//! back with set B's sections, and the stance K, D and theta_eq compared with set B's tuned
//! parameters (the controller's own law, `impedance_controller::law`).
//!
//! Three torques of the same run: the controller's command (`--torque command`: its own K, D
//! and theta_eq, up to the phase the controller keeps against the strides the estimate cuts),
//! the torque on the ankle joint (the default: the drive's envelope, friction, the stops and
//! the rotor's inertia in the way) and the drive's applied torque. tools/estimate/README.md
//! ("A run of the controller") has the table this test prints and why it is not zero.

use std::path::Path;
use std::process::Command;

use impedance_controller::law::{N_COEFFICIENTS, stance_polynomial};
use legsim_test_models::harness;

const LEGSIM: &str = env!("CARGO_BIN_EXE_legsim");

/// Strides simulated: half the demo's 20 (test time); the estimate averages every complete
/// one (the first, from the start posture, is not: its phase starts at 0.85).
const STRIDES: f64 = 10.0;

/// The demo's closing margin (tools/demo/src/protocol.rs, `CLOSING_MARGIN`): the last stride's
/// closing heel strike is recorded.
const CLOSING_MARGIN: f64 = 0.05;

/// The stance sections of set B (the paper's: 0-0.40, 0.40-0.63).
const STANCE_SECTIONS: [(f64, f64); 2] = [(0.0, 0.40), (0.40, 0.63)];

/// Set B's tuned law, as the controller evaluates it.
struct Tuned {
    k: [f64; N_COEFFICIENTS],
    d: [f64; N_COEFFICIENTS],
    alpha: f64,
    beta: f64,
    gamma: f64,
    stance_end: f64,
    theta_eq: [f64; 3],
}

impl Tuned {
    fn set_b() -> Tuned {
        let set = impedance_controller::paper::paper_set("B_tuned").expect("set B_tuned");
        let v = |name: &str| {
            set.value(name)
                .unwrap_or_else(|| panic!("B_tuned: no {name}"))
        };
        Tuned {
            k: std::array::from_fn(|i| v(&format!("k[{i}]"))),
            d: std::array::from_fn(|i| v(&format!("d[{i}]"))),
            alpha: v("alpha"),
            beta: v("beta"),
            gamma: v("gamma"),
            stance_end: v("stance_end"),
            theta_eq: std::array::from_fn(|j| v(&format!("theta_eq[{j}]"))),
        }
    }

    /// `K = max(alpha P_k + gamma, 0)`, `D = max(beta P_d, 0)` (fmu-controller/src/law.rs).
    fn stiffness(&self, s: f64) -> f64 {
        (self.alpha * stance_polynomial(&self.k, self.stance_end, s) + self.gamma).max(0.0)
    }

    fn damping(&self, s: f64) -> f64 {
        (self.beta * stance_polynomial(&self.d, self.stance_end, s)).max(0.0)
    }
}

/// An estimate's params.json: K and D by power of the gait fraction, theta_eq per section.
struct Estimated {
    k: Vec<f64>,
    d: Vec<f64>,
    theta_eq: Vec<f64>,
    stance_end: f64,
    rmse: f64,
    torque_source: String,
}

impl Estimated {
    fn read(path: &Path) -> Estimated {
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let list = |key: &str| -> Vec<f64> {
            doc[key]
                .as_array()
                .unwrap_or_else(|| panic!("{key} in {}", path.display()))
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        Estimated {
            k: list("k"),
            d: list("d"),
            theta_eq: list("theta_eq"),
            stance_end: doc["stance_end"].as_f64().unwrap(),
            rmse: doc["rmse"].as_f64().unwrap(),
            torque_source: doc["options"]["torque_source"].as_str().unwrap().to_owned(),
        }
    }

    fn polynomial(&self, c: &[f64], s: f64) -> f64 {
        let s = if s < self.stance_end { s } else { 0.0 };
        c.iter().rev().fold(0.0, |acc, ci| acc * s + ci)
    }

    fn stiffness(&self, s: f64) -> f64 {
        self.polynomial(&self.k, s)
    }

    fn damping(&self, s: f64) -> f64 {
        self.polynomial(&self.d, s)
    }
}

/// The mean of `f` over the estimate's samples (gait fractions i/100) in `[from, to)`.
fn section_mean(f: impl Fn(f64) -> f64, (from, to): (f64, f64)) -> f64 {
    let s: Vec<f64> = (0..100)
        .map(|i| i as f64 / 100.0)
        .filter(|&s| s >= from - 1e-9 && s < to - 1e-9)
        .collect();
    s.iter().map(|&s| f(s)).sum::<f64>() / s.len() as f64
}

/// Per stance section: (K, D, theta_eq) estimated minus tuned.
type Errors = [[f64; 3]; 2];

fn errors(truth: &Tuned, est: &Estimated, name: &str) -> Errors {
    println!("{name}: {} (RMSE {:.3} N.m)", est.torque_source, est.rmse);
    println!("  section    K tuned  K est   D tuned  D est   theta_eq tuned  theta_eq est");
    let mut out = [[0.0; 3]; 2];
    for (j, &section) in STANCE_SECTIONS.iter().enumerate() {
        let k = (
            section_mean(|s| truth.stiffness(s), section),
            section_mean(|s| est.stiffness(s), section),
        );
        let d = (
            section_mean(|s| truth.damping(s), section),
            section_mean(|s| est.damping(s), section),
        );
        let q = (truth.theta_eq[j], est.theta_eq[j]);
        println!(
            "  {:.2}-{:.2}  {:>7.2}  {:>6.2}  {:>6.3}  {:>6.3}  {:>14.4}  {:>12.4}",
            section.0, section.1, k.0, k.1, d.0, d.1, q.0, q.1
        );
        out[j] = [k.1 - k.0, d.1 - d.0, q.1 - q.0];
    }
    println!(
        "  swing theta_eq: tuned {:.4}, estimated {:.4} rad",
        truth.theta_eq[2], est.theta_eq[2]
    );
    out
}

fn run(args: &[&str]) -> String {
    let out = Command::new(LEGSIM).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "legsim {args:?} failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn set_b_is_estimated_back_from_its_run_on_the_treadmill() {
    let ssp = harness::treadmill_ssp();
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results_B.csv");
    // The demo's B_adapted: the system's default binding, B_tuned on both components (the
    // controller's set and the subject adapted to it, at its own stride).
    let stride = prosthesis_plant::amputee::adapted_stride("B").unwrap();
    let stop = format!("{}", (STRIDES + CLOSING_MARGIN) * stride);
    run(&[
        "run",
        ssp.to_str().unwrap(),
        "--parameter-set",
        "B_tuned",
        "--stop-time",
        &stop,
        "--out",
        results.to_str().unwrap(),
    ]);
    let estimate = |torque: &str| {
        let out = dir.path().join(format!("{torque}.json"));
        let stdout = run(&[
            "estimate",
            "--data",
            results.to_str().unwrap(),
            "--set",
            "B",
            "--torque",
            torque,
            "--no-plot",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(stdout.contains("torque: "), "{stdout}");
        Estimated::read(&out)
    };
    let truth = Tuned::set_b();
    let command = errors(&truth, &estimate("command"), "command");
    compare_agrees(&truth, &results, dir.path());
    let joint = errors(&truth, &estimate("joint"), "joint");
    let applied = errors(&truth, &estimate("applied"), "applied");

    // The controller's own command: its K, D and theta_eq up to the phase the controller keeps
    // (tools/estimate/README.md). Measured on this run, stance sections 0-0.40 and 0.40-0.63:
    // theta_eq off by 0.0065 and 0.0102 rad, K's section means by 1.7 and 4.5 N.m/rad (of 35.6
    // and 82.0), D's by 1.3 and 0.6 N.m.s/rad (of 0.23 and 0.02: D is weakly identified). The
    // bounds are about twice the largest of each.
    for (j, e) in command.iter().enumerate() {
        assert!(
            e[2].abs() < 0.025,
            "command, section {j}: theta_eq off by {}",
            e[2]
        );
        assert!(e[0].abs() < 9.0, "command, section {j}: K off by {}", e[0]);
        assert!(e[1].abs() < 2.5, "command, section {j}: D off by {}", e[1]);
    }
    // The joint torque carries the drive, the stops and the rotor: its estimate is further from
    // the controller's law than the command's in the stance equilibria (summed), and the
    // command's is no further than the applied torque's.
    let off = |e: &Errors| e.iter().map(|s| s[2].abs()).sum::<f64>();
    println!(
        "sum |theta_eq error| over stance: command {:.4}, applied {:.4}, joint {:.4} rad",
        off(&command),
        off(&applied),
        off(&joint)
    );
    assert!(
        off(&command) < off(&joint),
        "command {command:?} joint {joint:?}"
    );
    assert!(
        off(&command) <= off(&applied),
        "command {command:?} applied {applied:?}"
    );
}

/// `legsim estimate --compare B_tuned`: its per-section table (the controller's law through
/// `impedance_controller::law::impedance`) agrees with this test's own evaluation of the tuned
/// law, and the figure is drawn.
fn compare_agrees(truth: &Tuned, results: &Path, dir: &Path) {
    let out = dir.join("compare.json");
    let stdout = run(&[
        "estimate",
        "--data",
        results.to_str().unwrap(),
        "--set",
        "B",
        "--torque",
        "command",
        "--compare",
        "B_tuned",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.contains("against B_tuned"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let rows = doc["compare"]["sections"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "set B's three sections");
    let est = Estimated::read(&out);
    for (j, &section) in STANCE_SECTIONS.iter().enumerate() {
        let v = |key: &str| rows[j][key].as_f64().unwrap();
        let pairs = [
            (
                v("k_reference"),
                section_mean(|s| truth.stiffness(s), section),
            ),
            (
                v("d_reference"),
                section_mean(|s| truth.damping(s), section),
            ),
            (v("theta_eq_reference"), truth.theta_eq[j]),
            (
                v("k_estimated"),
                section_mean(|s| est.stiffness(s), section),
            ),
            (v("theta_eq_estimated"), est.theta_eq[j]),
        ];
        for (i, (cli, here)) in pairs.iter().enumerate() {
            assert!(
                (cli - here).abs() <= 1e-9 * here.abs().max(1.0),
                "section {j}, value {i}: --compare {cli} vs {here}"
            );
        }
    }
    let png = std::fs::read(out.with_extension("png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000);
}

#[test]
fn the_results_torque_options_are_refused_on_other_data() {
    let winter = harness::workspace_root().join("data/winter2009_reference_every3.csv");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("params.json");
    for extra in [["--torque", "command"], ["--reflected-inertia", "0.05"]] {
        let o = Command::new(LEGSIM)
            .args(["estimate", "--data", winter.to_str().unwrap(), "--set", "B"])
            .args(extra)
            .args(["--no-plot", "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} accepted on Winter's data");
        assert!(
            stderr.contains(extra[0]) && stderr.contains("legsim results CSV only"),
            "{extra:?}: {stderr}"
        );
        assert!(!out.exists(), "{extra:?}: params.json written");
    }
}
