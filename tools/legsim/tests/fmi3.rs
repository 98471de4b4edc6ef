//! The FMI 3.0 variants (`legsim fmu --fmi3`): their descriptions declare exactly the FMI 2.0
//! variables (one declaration, two generators), and the built-in master runs the closed loop
//! of FMI 3.0 components with trajectories identical, bit for bit, to the FMI 2.0 ones.
//!
//! The closed-loop tests need the packaged FMUs of both versions: `tests/run` exports
//! LEGSIM_FMU_DIR (FMI 2.0) and LEGSIM_FMI3_FMU_DIR (FMI 3.0, built with libclang). Without
//! LEGSIM_FMI3_FMU_DIR they say so and pass; with it set, missing files are a failure.

use std::path::Path;

use impedance_controller::Controller;
use legsim_cosim::{Coupling, Package, RunOptions};
use legsim_fmi2::description::model_description_xml;
use legsim_import::{ModelDescription, ScalarType};
use legsim_model::{Causality, Model};
use legsim_model::{DEFAULT_RELEASE, guid};
use legsim_test_models::harness;
use prosthesis_plant::Plant;

fn same_variables<M: Model>() {
    let v2 = ModelDescription::parse(&model_description_xml::<M>()).expect("FMI 2.0 description");
    let xml3 = legsim_fmi3::description::model_description_xml_for::<M>(&DEFAULT_RELEASE);
    let v3 = ModelDescription::parse_fmi3(&xml3).expect("FMI 3.0 description");
    assert_eq!(v3.fmi_version, "3.0");
    assert_eq!(v3.guid, guid::<M>(), "instantiationToken = FMI 2.0 GUID");
    assert_eq!(v3.model_name, v2.model_name);
    assert_eq!(
        v3.co_simulation_identifier().unwrap(),
        v2.co_simulation_identifier().unwrap()
    );
    let time = &v3.variables[0];
    assert_eq!(
        (time.name.as_str(), time.value_reference, time.causality),
        ("time", 0, Causality::Independent)
    );
    assert_eq!(v3.variables.len(), v2.variables.len() + 1);
    for (a, b) in v2.variables.iter().zip(&v3.variables[1..]) {
        assert_eq!(b.name, a.name);
        assert_eq!(b.value_reference, a.value_reference + 1, "{}", a.name);
        assert_eq!(b.scalar_type, a.scalar_type, "{}", a.name);
        assert_eq!(b.causality, a.causality, "{}", a.name);
        assert_eq!(b.variability, a.variability, "{}", a.name);
        assert_eq!(b.unit, a.unit, "{}", a.name);
        assert_eq!(b.start, a.start, "{}", a.name);
        assert_ne!(b.scalar_type, ScalarType::String);
    }
    assert_eq!(v3.outputs.len(), v2.outputs.len());
    for (a, b) in v2.outputs.iter().zip(&v3.outputs) {
        assert_eq!(b.output, a.output + 1);
        let shifted = a
            .dependencies
            .as_ref()
            .map(|d| d.iter().map(|i| i + 1).collect::<Vec<_>>());
        assert_eq!(b.dependencies, shifted, "{}", v2.variables[a.output].name);
    }
}

#[test]
fn fmi3_descriptions_declare_the_fmi2_variables() {
    same_variables::<Controller>();
    same_variables::<Plant>();
}

fn run(ssp: &Path, coupling: Coupling) -> Vec<u8> {
    let package = Package::open(ssp).expect("open the system");
    let options = RunOptions {
        stop_time: Some(4.0),
        step: Some(1e-3),
        parameter_set: Some("A_tuned".into()),
        coupling,
        ..RunOptions::default()
    };
    let mut csv = Vec::new();
    let summary = legsim_cosim::run(&package, &options, &mut csv).expect("co-simulation");
    assert_eq!(summary.rows, 4001);
    csv
}

#[test]
fn closed_loop_is_identical_with_fmi2_and_fmi3_fmus() {
    let Some(fmi3) = harness::packaged_treadmill("LEGSIM_FMI3_FMU_DIR") else {
        eprintln!("skipped: LEGSIM_FMI3_FMU_DIR is not set (tests/run packages the FMI 3.0 FMUs)");
        return;
    };
    let Some(fmi2) = harness::packaged_treadmill("LEGSIM_FMU_DIR") else {
        eprintln!("skipped: LEGSIM_FMU_DIR is not set (tests/run packages the FMI 2.0 FMUs)");
        return;
    };
    for coupling in [Coupling::Jacobi, Coupling::GaussSeidel] {
        let a = run(&fmi2, coupling);
        let b = run(&fmi3, coupling);
        let text = String::from_utf8(b.clone()).unwrap();
        // Not a trivial run: three strides, so the phase resets at heel strikes and the
        // controller's torque changes sign.
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (phase, torque) = (col("controller.phase"), col("controller.ankle_torque"));
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let resets = rows
            .windows(2)
            .filter(|w| w[1][phase] < w[0][phase] - 0.5)
            .count();
        assert!(resets >= 2, "{coupling:?}: {resets} phase resets");
        assert!(rows.iter().any(|r| r[torque] > 1.0) && rows.iter().any(|r| r[torque] < -1.0));
        assert!(
            a == b,
            "{coupling:?}: the FMI 2.0 and FMI 3.0 trajectories differ (first differing byte {:?})",
            a.iter().zip(&b).position(|(x, y)| x != y)
        );
    }
}

#[test]
fn fmi3_instance_refuses_a_wrong_token_by_name() {
    let Some(fmi3) = harness::packaged_treadmill("LEGSIM_FMI3_FMU_DIR") else {
        eprintln!("skipped: LEGSIM_FMI3_FMU_DIR is not set");
        return;
    };
    let fmu_path = fmi3.with_file_name("ImpedanceController.fmu");
    let mut fmu = legsim_import::Fmu::open(&fmu_path).expect("open FMI 3.0 FMU");
    assert_eq!(fmu.fmi_major_version(), 3);
    fmu.description.guid = "{not-the-token}".into();
    let error = match fmu.instantiate("c", &legsim_import::InstanceOptions::default()) {
        Ok(_) => panic!("instantiated with a wrong token"),
        Err(e) => e.to_string(),
    };
    assert!(error.contains("fmi3InstantiateCoSimulation"), "{error}");
}

#[test]
fn a_system_mixing_fmi2_and_fmi3_components_runs_identically() {
    let (Some(fmi3), Some(fmi2)) = (
        harness::packaged_treadmill("LEGSIM_FMI3_FMU_DIR"),
        harness::packaged_treadmill("LEGSIM_FMU_DIR"),
    ) else {
        eprintln!("skipped: LEGSIM_FMI3_FMU_DIR or LEGSIM_FMU_DIR is not set");
        return;
    };
    // The FMI 2.0 system, unpacked, with the FMI 3.0 controller in place of the FMI 2.0 one.
    let dir = tempfile::tempdir().unwrap();
    let archive = std::fs::File::open(&fmi2).unwrap();
    zip::ZipArchive::new(archive)
        .unwrap()
        .extract(dir.path())
        .unwrap();
    std::fs::copy(
        fmi3.with_file_name("ImpedanceController.fmu"),
        dir.path().join("resources/ImpedanceController.fmu"),
    )
    .unwrap();
    let mixed = dir.path().to_path_buf();
    assert!(run(&mixed, Coupling::Jacobi) == run(&fmi2, Coupling::Jacobi));
}
