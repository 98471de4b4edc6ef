//! The packaged ImpedanceController.fmu through the C ABI (the importer of the master) gives,
//! at every communication point, exactly what the controller model gives in-process.

use legsim_import::Component;
use std::path::PathBuf;

use impedance_controller::{Controller, paper_set, vr};
use legsim_import::InstanceOptions;
use legsim_import::fmu::Fmu;
use legsim_model::{Model, VecLogger};

/// The packaged FMU of `tests/run` (LEGSIM_FMU_DIR), or one built and packed for this test.
fn controller_fmu(dir: &std::path::Path) -> PathBuf {
    if let Some(d) = std::env::var_os("LEGSIM_FMU_DIR") {
        let p = PathBuf::from(d).join("ImpedanceController.fmu");
        if p.exists() {
            return p;
        }
    }
    let so = legsim_test_models::harness::build_cdylib(
        "impedance-controller-fmu",
        "impedance_controller_fmu",
    );
    legsim_test_models::harness::pack_fmu::<Controller>(&so, dir)
}

/// A synthetic gait: a sinusoidal ankle angle and a heel load for the first 60 % of a stride.
fn sample(t: f64) -> [f64; 3] {
    let s = (t / 1.3).fract();
    let w = 2.0 * std::f64::consts::PI / 1.3;
    let angle = 0.2 * (w * t).sin();
    let velocity = 0.2 * w * (w * t).cos();
    let heel = if s > 0.05 && s < 0.6 { 650.0 } else { 0.0 };
    [angle, velocity, heel]
}

#[test]
fn packaged_controller_matches_the_model_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&controller_fmu(tmp.path())).expect("open the packaged controller");
    let mut inst = fmu
        .instantiate("controller", &InstanceOptions::default())
        .expect("instantiate");
    let set = paper_set("A_tuned").unwrap();

    let mut model = Controller::new(None);
    set.apply_to(&mut model).unwrap();
    let mut log = VecLogger::default();

    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    for (name, value) in &set.values {
        let v = fmu.description.variable(name).expect("declared variable");
        if name == "n_sections" {
            inst.set_integer(&[v.value_reference], &[*value as i32])
                .unwrap();
        } else {
            inst.set_real(&[v.value_reference], &[*value]).unwrap();
        }
    }
    inst.exit_initialization_mode().unwrap();
    model.exit_initialization_mode(&mut log);

    let h = 1e-3;
    let inputs = [vr::ANKLE_ANGLE, vr::ANKLE_VELOCITY, vr::HEEL_FORCE];
    let outputs = [
        vr::ANKLE_TORQUE,
        vr::PHASE,
        vr::STIFFNESS,
        vr::DAMPING,
        vr::THETA_EQ,
    ];
    let mut got = [0.0; 5];
    let mut strikes = 0;
    let mut last_phase = 0.0;
    for n in 0..5200 {
        let t = n as f64 * h;
        let u = sample(t);
        inst.set_real(&inputs, &u).unwrap();
        inst.get_real(&outputs, &mut got).unwrap();
        for (vr, value) in inputs.iter().zip(u) {
            let set = Controller::info().variables[*vr as usize].set.unwrap();
            set(&mut model, value).unwrap();
        }
        model.calculate_values(&mut log);
        let want = outputs.map(|vr| (Controller::info().variables[vr as usize].get)(&model));
        assert_eq!(got, want, "t = {t}");
        if got[1] < last_phase {
            strikes += 1;
        }
        last_phase = got[1];
        inst.do_step(t, h).unwrap();
        model.do_step(t, h, &mut log);
    }
    assert!(
        strikes >= 3,
        "the run exercises the heel-strike reset ({strikes})"
    );
}

#[test]
fn a_wrong_guid_is_refused_by_the_fmu() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&controller_fmu(tmp.path())).unwrap();
    let inst = legsim_import::fmi2::Instance::instantiate(
        fmu.library.clone(),
        "controller",
        "{00000000-0000-0000-0000-000000000000}",
        None,
        &InstanceOptions::default(),
    );
    assert!(inst.is_err(), "instantiate with a foreign GUID must fail");
}
