//! Another lab's controller (issue 17): the partner FMU, our law under other names with
//! angles in degrees, run through `--mapping` / `--map` against our own controller in a SIL
//! run gives the same torque sequence within rounding; wrong mappings are refused by name
//! before the loop starts.

mod support;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use legsim_device::DeviceArgs;
use legsim_test_models::harness::{self, TestFmu};
use support::*;

fn partner_fmu() -> &'static Path {
    &harness::fmus([TestFmu::PartnerController])[0]
}

/// The partner's names for the contract's, as a lab would write them (`--mapping`).
const MAPPING: &str = r#"# contract name = the partner FMU's variable
ankle_angle = "AnkleAngle"
ankle_velocity = "AnkleVelocity"
heel_force = "HeelLoad"
ankle_torque = "MotorTorque"
phase = "GaitPhase"
stiffness = "Stiffness"
damping = "Damping"
theta_eq = "EqAngle"
stride_period = "StridePeriod"
"#;

/// Parameters in the contract's names and units, the same for both controllers.
const PARAMS: [&str; 2] = ["stride_period=1.25", "theta_eq[1]=-0.08"];

/// A 3 s SIL run as fast as possible; the log's path and the report.
fn run_reported(dir: &Path, name: &str, args: DeviceArgs) -> (PathBuf, legsim_device::Report) {
    let log = dir.join(format!("{name}.csv"));
    let args = DeviceArgs {
        as_fast_as_possible: true,
        duration: Some(3.0),
        rate: Some(1000.0),
        log: Some(log.clone()),
        param: PARAMS.map(|p| p.parse().unwrap()).into(),
        ..args
    };
    let (stop, reset) = flags();
    let report = legsim_device::run_with(&settings(&args), stop, reset).unwrap();
    assert_eq!(report.fault_count, 0, "{name}: {:?}", report.faults);
    assert_eq!(report.log_rows_written, 3000, "{name}");
    (log, report)
}

/// [`run_reported`]'s log.
fn run(dir: &Path, name: &str, args: DeviceArgs) -> PathBuf {
    run_reported(dir, name, args).0
}

#[test]
fn the_partner_controller_under_a_mapping_commands_our_torques() {
    let dir = tempfile::tempdir().unwrap();
    let mapping = dir.path().join("partner.toml");
    fs::write(&mapping, MAPPING).unwrap();
    let ours = read_csv(&run(dir.path(), "ours", sil_args()));
    let theirs_args = DeviceArgs {
        controller: Some(partner_fmu().to_path_buf()),
        mapping: Some(mapping),
        // An option entry beside the file: theta_eq[1] in degrees on the partner's side.
        map: vec!["theta_eq[1]=ThetaEq1".into()],
        ..sil_args()
    };
    let (log, report) = run_reported(dir.path(), "theirs", theirs_args);
    let theirs = read_csv(&log);
    // The report records the mapping applied: each contract signal's FMU variable and scale.
    let signal = |name: &str| {
        report
            .controller_signals
            .iter()
            .find(|s| s.contract == name)
            .unwrap_or_else(|| panic!("{name} not in the report"))
            .clone()
    };
    assert_eq!(signal("heel_force").fmu_variable, "HeelLoad");
    let angle = signal("ankle_angle");
    assert_eq!(angle.fmu_variable, "AnkleAngle");
    assert!(
        (angle.scale - 180.0 / std::f64::consts::PI).abs() < 1e-9,
        "{angle:?}"
    );
    assert_eq!(report.controller_signals.len(), 8);
    let mut worst: f64 = 0.0;
    for name in [
        "ankle_angle",
        "controller.ankle_torque",
        "torque_command",
        "controller.phase",
        "controller.stiffness",
        "controller.damping",
        "controller.theta_eq",
    ] {
        let (a, b) = (column(&ours.0, name), column(&theirs.0, name));
        for (x, y) in ours.1.iter().zip(&theirs.1) {
            worst = worst.max((x[a] - y[b]).abs() / x[a].abs().max(1.0));
        }
    }
    // Degrees and back cost a few ulp of the angles; nothing else differs.
    assert!(worst <= 1e-9, "largest relative difference {worst}");
    // The parameters reached the partner converted: theta_eq[1] = -0.08 rad is shown in the
    // log, and the run has heel strikes at the 1.25 s stride.
    let theta = column(&theirs.0, "controller.theta_eq");
    assert!(theirs.1.iter().any(|r| (r[theta] + 0.08).abs() < 1e-12));
    let torque = column(&theirs.0, "controller.ankle_torque");
    assert!(
        theirs.1.iter().any(|r| r[torque].abs() > 1.0),
        "real torques"
    );
}

/// `legsim device` with the partner and `extra` arguments: (status, stderr).
fn device_command(extra: &[&str]) -> (Option<i32>, String) {
    let (_, plant) = fmus();
    let out = Command::new(binary())
        .arg("device")
        .arg("--controller")
        .arg(partner_fmu())
        .arg("--sil")
        .arg(plant)
        .args(["--as-fast-as-possible", "--duration", "0.01"])
        .args(extra)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn without_a_mapping_the_missing_contract_names_are_named() {
    let (code, stderr) = device_command(&[]);
    assert_ne!(code, Some(0));
    assert!(
        stderr.contains("no variable \"ankle_angle\" (map it: --map ankle_angle=FMU_NAME)"),
        "{stderr}"
    );
}

#[test]
fn wrong_mappings_are_refused_by_name() {
    let all = MAPPING
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once(" = "))
        .map(|(c, f)| format!("{c}={}", f.trim_matches('"')))
        .collect::<Vec<_>>();
    let with = |extra: &str| {
        let mut args: Vec<String> = all
            .iter()
            .flat_map(|m| ["--map".into(), m.clone()])
            .collect();
        args.extend(["--map".into(), extra.into()]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        device_command(&refs)
    };
    let (code, stderr) = with("stride_period=StridePeriod");
    assert_eq!(code, Some(0), "the full mapping runs: {stderr}");
    for (entry, needle) in [
        (
            "ankle_angel=AnkleAngle",
            "\"ankle_angel\" is not a signal or parameter of the contract",
        ),
        ("heel_force=HeelForce", "no variable \"HeelForce\""),
        (
            "heel_force=ThetaEq1",
            "\"ThetaEq1\" is a parameter, but heel_force is an input",
        ),
        (
            "phase=TorqueLimit",
            "\"TorqueLimit\" is a parameter, but phase is an output",
        ),
        (
            "torque_limit=ThetaEq1",
            "\"ThetaEq1\" is in deg, but torque_limit is in N.m",
        ),
        (
            "heel_force=MotorTorque",
            "\"MotorTorque\" is already the FMU variable of",
        ),
        (
            "n_sections=TorqueLimit",
            "\"TorqueLimit\" is of type Real, but n_sections is an Integer",
        ),
    ] {
        let (code, stderr) = with(entry);
        assert_ne!(code, Some(0), "{entry}");
        assert!(stderr.contains(needle), "{entry}: {stderr}");
    }
}

#[test]
fn the_config_file_takes_a_mapping_file_and_a_map_table() {
    let dir = tempfile::tempdir().unwrap();
    // Relative to the config's directory, as every path in it.
    fs::write(dir.path().join("partner.toml"), MAPPING).unwrap();
    let (_, plant) = fmus();
    let config = dir.path().join("device.toml");
    let text = format!(
        "controller = {:?}\nsil = {:?}\nmapping = \"partner.toml\"\n\n[map]\n\"theta_eq[1]\" = \"ThetaEq1\"\n\n[param]\n\"theta_eq[1]\" = -0.08\n",
        partner_fmu(),
        plant
    );
    fs::write(&config, text).unwrap();
    let args = DeviceArgs {
        config: Some(config.clone()),
        as_fast_as_possible: true,
        duration: Some(0.5),
        // The command line wins over the file's [map] entry: a wrong one is refused.
        map: vec!["theta_eq[1]=TorqueLimit".into()],
        ..DeviceArgs::default()
    };
    let (stop, reset) = flags();
    let e = format!(
        "{:#}",
        legsim_device::run_with(&settings(&args), stop, reset).unwrap_err()
    );
    assert!(
        e.contains("\"TorqueLimit\" is in N.m, but theta_eq[1] is in rad"),
        "{e}"
    );
    let args = DeviceArgs {
        map: Vec::new(),
        ..args
    };
    let (stop, reset) = flags();
    let report = legsim_device::run_with(&settings(&args), stop, reset).unwrap();
    assert_eq!(report.fault_count, 0, "{:?}", report.faults);
    assert_eq!(report.iterations, 500);
}
