//! The SIL transport: as fast as possible it reproduces the offline co-simulation of the same
//! system exactly; in real time it keeps its deadlines and reports plausible figures.

mod support;

use std::fs;

use legsim_cosim::{Coupling as MasterCoupling, RunOptions};
use legsim_device::runtime::{Coupling, StopReason};
use support::*;

/// The closed loop of the contract as an unpacked SSP directory with the two FMUs at their
/// start values.
fn system_dir(dir: &std::path::Path) -> std::path::PathBuf {
    system_dir_with(dir, None)
}

/// [`system_dir`], each component bound to a parameter set (`.ssv` files: controller, plant).
fn system_dir_with(
    dir: &std::path::Path,
    sets: Option<(&std::path::Path, &std::path::Path)>,
) -> std::path::PathBuf {
    let (c, p) = fmus();
    let root = dir.join("system");
    fs::create_dir_all(root.join("resources")).unwrap();
    fs::copy(c, root.join("resources/ImpedanceController.fmu")).unwrap();
    fs::copy(p, root.join("resources/ProsthesisPlant.fmu")).unwrap();
    if let Some((controller, plant)) = sets {
        fs::copy(controller, root.join("resources/controller.ssv")).unwrap();
        fs::copy(plant, root.join("resources/plant.ssv")).unwrap();
    }
    let component = |name: &str, fmu: &str, connectors: &[(&str, &str)]| {
        let c: String = connectors
            .iter()
            .map(|(n, k)| {
                format!(r#"<ssd:Connector name="{n}" kind="{k}"><ssc:Real/></ssd:Connector>"#)
            })
            .collect();
        let binding = if sets.is_some() {
            format!(
                r#"<ssd:ParameterBindings><ssd:ParameterBinding source="resources/{name}.ssv"/></ssd:ParameterBindings>"#
            )
        } else {
            String::new()
        };
        format!(
            r#"<ssd:Component name="{name}" source="resources/{fmu}" type="application/x-fmu-sharedlibrary"><ssd:Connectors>{c}</ssd:Connectors>{binding}</ssd:Component>"#
        )
    };
    let signals = [
        ("ankle_angle", "input"),
        ("ankle_velocity", "input"),
        ("heel_force", "input"),
        ("ankle_torque", "output"),
    ];
    let plant_signals = signals.map(|(n, k)| (n, if k == "input" { "output" } else { "input" }));
    let connection = |a: &str, ac: &str, b: &str, bc: &str| {
        format!(
            r#"<ssd:Connection startElement="{a}" startConnector="{ac}" endElement="{b}" endConnector="{bc}"/>"#
        )
    };
    let ssd = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="loop">
<ssd:System name="loop"><ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}{}{}{}</ssd:Connections></ssd:System>
</ssd:SystemStructureDescription>"#,
        component("controller", "ImpedanceController.fmu", &signals),
        component("plant", "ProsthesisPlant.fmu", &plant_signals),
        connection("plant", "ankle_angle", "controller", "ankle_angle"),
        connection("plant", "ankle_velocity", "controller", "ankle_velocity"),
        connection("plant", "heel_force", "controller", "heel_force"),
        connection("controller", "ankle_torque", "plant", "ankle_torque"),
    );
    fs::write(root.join("SystemStructure.ssd"), ssd).unwrap();
    root
}

fn master_csv(dir: &std::path::Path, stop: f64, coupling: MasterCoupling) -> String {
    master_csv_of(&system_dir(dir), stop, coupling)
}

fn master_csv_of(system: &std::path::Path, stop: f64, coupling: MasterCoupling) -> String {
    let package = legsim_cosim::Package::open(system).unwrap();
    let options = RunOptions {
        stop_time: Some(stop),
        step: Some(0.001),
        coupling,
        ..RunOptions::default()
    };
    let mut out = Vec::new();
    legsim_cosim::run(&package, &options, &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

fn device_csv(dir: &std::path::Path, stop: f64, coupling: Coupling) -> std::path::PathBuf {
    device_csv_with(dir, stop, coupling, sil_args())
}

fn device_csv_with(
    dir: &std::path::Path,
    stop: f64,
    coupling: Coupling,
    mut args: legsim_device::DeviceArgs,
) -> std::path::PathBuf {
    let log = dir.join(format!("device_{coupling:?}.csv"));
    args.as_fast_as_possible = true;
    args.duration = Some(stop);
    args.rate = Some(1000.0);
    args.coupling = Some(coupling);
    args.log = Some(log.clone());
    let (stop_flag, reset) = flags();
    let report = legsim_device::run_with(&settings(&args), stop_flag, reset).unwrap();
    assert_eq!(report.iterations, 4000);
    assert_eq!(report.fault_count, 0, "{:?}", report.faults);
    assert_eq!(report.stop_reason, StopReason::Duration);
    assert_eq!(report.log_rows_written, 4000);
    log
}

/// The plant's signals to the controller: the master's column, the device log's.
const PLANT_SIGNALS: [(&str, &str); 3] = [
    ("plant.ankle_angle", "ankle_angle"),
    ("plant.ankle_velocity", "ankle_velocity"),
    ("plant.heel_force", "heel_force"),
];

fn max_difference(
    master: &(Vec<String>, Vec<Vec<f64>>),
    device: &(Vec<String>, Vec<Vec<f64>>),
    pairs: &[(&str, &str)],
) -> f64 {
    let mut worst: f64 = 0.0;
    assert!(device.1.len() <= master.1.len());
    for (m_row, d_row) in master.1.iter().zip(&device.1) {
        for (m, d) in pairs {
            let a = m_row[column(&master.0, m)];
            let b = d_row[column(&device.0, d)];
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

#[test]
fn sil_as_fast_as_possible_equals_the_gauss_seidel_co_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let master = read_csv_text(&master_csv(dir.path(), 4.0, MasterCoupling::GaussSeidel));
    let device = read_csv(&device_csv(dir.path(), 4.0, Coupling::GaussSeidel));
    assert_eq!(device.1.len(), 4000);
    let worst = max_difference(
        &master,
        &device,
        &[
            ("time", "time"),
            ("plant.ankle_angle", "ankle_angle"),
            ("plant.ankle_velocity", "ankle_velocity"),
            ("plant.heel_force", "heel_force"),
            ("controller.ankle_torque", "controller.ankle_torque"),
            ("controller.ankle_torque", "torque_command"),
            ("controller.phase", "controller.phase"),
            ("controller.stiffness", "controller.stiffness"),
            ("controller.theta_eq", "controller.theta_eq"),
        ],
    );
    assert!(worst <= 1e-9, "largest difference {worst}");
    // The run covers heel strikes (the phase resets) and real torques.
    let phase = column(&device.0, "controller.phase");
    let resets = device
        .1
        .windows(2)
        .filter(|w| w[1][phase] < w[0][phase])
        .count();
    assert!(resets >= 2, "{resets} heel strikes");
}

/// treadmill.ssp's default subject, the neuromuscular amputee adapted to set B, through the
/// device's `--parameters` and `--plant-parameters` (the package's own `.ssv` files): the SIL
/// loop as fast as possible is the master's Gauss-Seidel co-simulation of the same system
/// (the same FMU calls in the same order, so the whole body's sensitivity has nothing to grow).
#[test]
fn sil_on_the_neuromuscular_subject_equals_the_co_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = legsim_test_models::harness::treadmill_ssp();
    let unpacked =
        legsim_cosim::archive::unpack(&ssp, legsim_cosim::archive::Limits::default()).unwrap();
    let controller = unpacked.path().join("resources/B_tuned.ssv");
    let plant = unpacked.path().join("resources/subject/B_tuned.ssv");
    let system = system_dir_with(dir.path(), Some((&controller, &plant)));
    let master = read_csv_text(&master_csv_of(&system, 4.0, MasterCoupling::GaussSeidel));
    let mut args = sil_args();
    args.parameters = Some(controller);
    args.plant_parameters = Some(plant);
    let device = read_csv(&device_csv_with(
        dir.path(),
        4.0,
        Coupling::GaussSeidel,
        args,
    ));
    let pairs = [
        ("controller.ankle_torque", "controller.ankle_torque"),
        ("controller.phase", "controller.phase"),
    ];
    let worst = max_difference(
        &master,
        &device,
        &[PLANT_SIGNALS.as_slice(), &pairs].concat(),
    );
    assert_eq!(worst, 0.0, "largest difference {worst}");
    // The whole body walked (the trunk pitches only with subject = 2).
    let pitch = column(&master.0, "plant.trunk_pitch");
    assert!(master.1.iter().any(|r| r[pitch].abs() > 1e-3));
}

#[test]
fn sil_jacobi_equals_the_jacobi_co_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let master = read_csv_text(&master_csv(dir.path(), 4.0, MasterCoupling::Jacobi));
    let device = read_csv(&device_csv(dir.path(), 4.0, Coupling::Jacobi));
    let worst = max_difference(&master, &device, &PLANT_SIGNALS);
    assert!(worst <= 1e-9, "largest difference {worst}");
}

#[test]
fn sil_in_real_time_for_5_s_at_1_khz_reports_plausible_figures() {
    let dir = tempfile::tempdir().unwrap();
    let report_path = dir.path().join("report.json");
    let log = dir.path().join("rt.csv");
    let mut args = sil_args();
    args.duration = Some(5.0);
    args.rate = Some(1000.0);
    args.report = Some(report_path.clone());
    args.log = Some(log.clone());
    let (stop, reset) = flags();
    let report = legsim_device::run_with(&settings(&args), stop, reset).unwrap();
    // Every deadline was either served or counted as missed.
    assert_eq!(report.iterations + report.deadline_misses, 5000);
    assert!(report.iterations > 0);
    assert!(report.overruns <= report.deadline_misses);
    assert_eq!(report.stop_reason, StopReason::Duration);
    // Absolute deadlines cannot end early: 4999 periods after the first deadline.
    assert!(report.elapsed_s >= 4.998, "{}", report.elapsed_s);
    assert!(report.achieved_rate_hz > 0.0 && report.achieved_rate_hz <= 1000.5);
    let j = report.wake_jitter_us;
    assert_eq!(j.samples, report.iterations);
    assert!(0.0 <= j.p50 && j.p50 <= j.p99 && j.p99 <= j.p999 && j.p999 <= j.max);
    let s = report.fmu_step_us;
    assert_eq!(s.samples, report.iterations - 1);
    assert!(0.0 < s.max && s.p50 <= s.p99 && s.p99 <= s.max);
    assert_eq!(report.log_rows_written, report.iterations);
    assert_eq!(report.fault_count, 0, "{:?}", report.faults);

    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(&report_path).unwrap()).unwrap();
    for key in [
        "iterations",
        "achieved_rate_hz",
        "overruns",
        "deadline_misses",
        "faults",
    ] {
        assert!(json.get(key).is_some(), "report has {key}");
    }
    for key in ["p50", "p99", "p999", "max"] {
        assert!(json["wake_jitter_us"][key].is_number());
    }
    for key in ["p50", "p99", "max"] {
        assert!(json["fmu_step_us"][key].is_number());
    }
    let (_, rows) = read_csv(&log);
    assert_eq!(rows.len() as u64, report.iterations);
}

#[test]
fn config_file_keys_and_command_line_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let (c, p) = fmus();
    let config = dir.path().join("device.toml");
    fs::write(
        &config,
        format!(
            "controller = {c:?}\nsil = {p:?}\nrate = 500.0\nduration = 1.0\n\
             as-fast-as-possible = true\ntorque-limit = 20.0\nlog = \"log.csv\"\n\
             coupling = \"gauss-seidel\"\nsafe-mode = \"damping\"\n\n[param]\nstance_end = 0.6\n"
        ),
    )
    .unwrap();
    let args = legsim_device::DeviceArgs {
        config: Some(config),
        torque_limit: Some(10.0),
        ..Default::default()
    };
    let s = settings(&args);
    assert_eq!(s.rate, 500.0);
    assert_eq!(s.safety.torque_limit, 10.0, "the command line wins");
    assert_eq!(
        s.log,
        Some(dir.path().join("log.csv")),
        "relative to the file"
    );
    assert_eq!(s.params.len(), 1);
    let (stop, reset) = flags();
    let report = legsim_device::run_with(&s, stop, reset).unwrap();
    assert_eq!(report.iterations, 500);
    let (header, rows) = read_csv(&dir.path().join("log.csv"));
    let cmd = column(&header, "torque_command");
    assert!(rows.iter().all(|r| r[cmd].abs() <= 10.0));
    assert!(rows.iter().any(|r| r[cmd].abs() == 10.0), "the limit binds");

    let bad = dir.path().join("bad.toml");
    fs::write(&bad, "controler = \"x.fmu\"\n").unwrap();
    let args = legsim_device::DeviceArgs {
        config: Some(bad),
        ..Default::default()
    };
    assert!(
        legsim_device::Settings::resolve(&args).is_err(),
        "unknown keys are refused"
    );
}

#[test]
fn parameters_from_an_ssv_reach_the_controller() {
    let dir = tempfile::tempdir().unwrap();
    let ssv = dir.path().join("set.ssv");
    fs::write(
        &ssv,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
  <ssv:Parameters>
    <ssv:Parameter name="torque_limit"><ssv:Real value="5.0"/></ssv:Parameter>
    <ssv:Parameter name="n_sections"><ssv:Integer value="2"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#,
    )
    .unwrap();
    let log = dir.path().join("log.csv");
    let mut args = sil_args();
    args.parameters = Some(ssv);
    args.as_fast_as_possible = true;
    args.duration = Some(0.5);
    args.log = Some(log.clone());
    let (stop, reset) = flags();
    legsim_device::run_with(&settings(&args), stop, reset).unwrap();
    let (header, rows) = read_csv(&log);
    let tau = column(&header, "controller.ankle_torque");
    assert!(rows.iter().all(|r| r[tau].abs() <= 5.0));
    assert!(rows.iter().any(|r| r[tau].abs() == 5.0));

    let mut args = sil_args();
    args.param = vec!["no_such_parameter=1".parse().unwrap()];
    let (stop, reset) = flags();
    let err = legsim_device::run_with(&settings(&args), stop, reset).unwrap_err();
    assert!(format!("{err:#}").contains("no_such_parameter"), "{err:#}");

    // Typed as `legsim run --param` types it: by the variable's declared type, the
    // `controller.` prefix of the treadmill's name taken.
    for (text, why) in [
        ("controller.torque_limit=fast", "\"fast\" is not a Real"),
        ("n_sections=2.5", "2.5 is not an Integer"),
    ] {
        let mut args = sil_args();
        args.param = vec![text.parse().unwrap()];
        let (stop, reset) = flags();
        let err = legsim_device::run_with(&settings(&args), stop, reset).unwrap_err();
        let err = format!("{err:#}");
        assert!(err.contains(text) && err.contains(why), "{err}");
    }
}
