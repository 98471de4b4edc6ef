//! The state-based phase (`phase_mode = 1`) through the packaged FMUs: the plant walks with
//! `stride_period` 1.3 s, then 1.1 s from t = 10 s (a tunable parameter with a continuous
//! phase). The estimated phase must track the plant's own `gait_phase` across the change,
//! where the paper's time-based phase (stride_period 1.3 s) cannot.
//!
//! Loop: the plant's ankle_angle, ankle_velocity, heel_force and thigh_angle go to two
//! controllers, the time-based one (in the loop, the paper's controller) and a state-based
//! one that sees the same samples; a second run puts the state-based controller in the loop.

use legsim_import::Component;
use std::path::{Path, PathBuf};

use impedance_controller::Controller;
use legsim_import::InstanceOptions;
use legsim_import::fmi2::Instance;
use legsim_import::fmu::Fmu;
use legsim_model::Variability;
use prosthesis_plant::Plant;

const H: f64 = 1e-3;
const CHANGE_AT: f64 = 10.0;
const STOP: f64 = 20.0;

/// The packaged FMU of `tests/run` (LEGSIM_FMU_DIR), or one built and packed for this test.
fn packaged<M: legsim_model::Model>(dir: &Path, id: &str, package: &str, lib: &str) -> PathBuf {
    if let Some(d) = std::env::var_os("LEGSIM_FMU_DIR") {
        let p = PathBuf::from(d).join(format!("{id}.fmu"));
        if p.exists() {
            return p;
        }
    }
    let so = legsim_test_models::harness::build_cdylib(package, lib);
    legsim_test_models::harness::pack_fmu::<M>(&so, dir)
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.description
        .variable(name)
        .unwrap_or_else(|| panic!("{} declares {name}", fmu.model_identifier()))
        .value_reference
}

fn started(fmu: &Fmu, name: &str, integers: &[(&str, i32)]) -> Instance {
    let mut inst = fmu
        .instantiate(name, &InstanceOptions::default())
        .expect("instantiate");
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    for &(n, v) in integers {
        inst.set_integer(&[vr(fmu, n)], &[v]).unwrap();
    }
    inst.exit_initialization_mode().unwrap();
    inst
}

/// Phase difference wrapped to [-0.5, 0.5).
fn wrapped(a: f64, b: f64) -> f64 {
    let e = a - b;
    e - e.round()
}

fn rms(errors: &[f64]) -> f64 {
    (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()
}

struct Run {
    /// (t, plant gait_phase, time-based phase, state-based phase, torque in the loop)
    rows: Vec<(f64, f64, f64, f64, f64)>,
}

impl Run {
    fn errors(&self, from: f64, to: f64, column: usize) -> Vec<f64> {
        self.rows
            .iter()
            .filter(|r| r.0 >= from && r.0 < to)
            .map(|r| wrapped(if column == 2 { r.2 } else { r.3 }, r.1))
            .collect()
    }
}

/// Jacobi coupling as `legsim run`: outputs at t, then inputs at t, then every FMU steps.
fn run(plant: &Fmu, controller: &Fmu, state_based_in_loop: bool) -> Run {
    let mut p = started(plant, "plant", &[]);
    let mut time_based = started(controller, "time_based", &[("phase_mode", 0)]);
    let mut state_based = started(controller, "state_based", &[("phase_mode", 1)]);
    let sensors = ["ankle_angle", "ankle_velocity", "heel_force", "thigh_angle"];
    let plant_out: Vec<u32> = sensors
        .iter()
        .chain(&["gait_phase"])
        .map(|n| vr(plant, n))
        .collect();
    let controller_in: Vec<u32> = sensors.iter().map(|n| vr(controller, n)).collect();
    let controller_out = [vr(controller, "ankle_torque"), vr(controller, "phase")];
    let torque_in = [vr(plant, "ankle_torque")];
    let stride_period = [vr(plant, "stride_period")];

    let mut y = [0.0; 5];
    let mut a = [0.0; 2];
    let mut b = [0.0; 2];
    let mut rows = Vec::new();
    let steps = (STOP / H).round() as usize;
    for n in 0..steps {
        let t = n as f64 * H;
        if n == (CHANGE_AT / H).round() as usize {
            p.set_real(&stride_period, &[1.1])
                .expect("the plant's stride_period is tunable");
        }
        p.get_real(&plant_out, &mut y).unwrap();
        time_based.set_real(&controller_in, &y[..4]).unwrap();
        state_based.set_real(&controller_in, &y[..4]).unwrap();
        time_based.get_real(&controller_out, &mut a).unwrap();
        state_based.get_real(&controller_out, &mut b).unwrap();
        let torque = if state_based_in_loop { b[0] } else { a[0] };
        assert!(torque.is_finite(), "t = {t}");
        p.set_real(&torque_in, &[torque]).unwrap();
        rows.push((t, y[4], a[1], b[1], torque));
        p.do_step(t, H).unwrap();
        time_based.do_step(t, H).unwrap();
        state_based.do_step(t, H).unwrap();
    }
    Run { rows }
}

#[test]
fn state_based_phase_tracks_a_stride_period_change_the_time_based_one_cannot() {
    let tmp = tempfile::tempdir().unwrap();
    let plant = Fmu::open(&packaged::<Plant>(
        tmp.path(),
        "ProsthesisPlant",
        "prosthesis-plant-fmu",
        "prosthesis_plant_fmu",
    ))
    .unwrap();
    let controller = Fmu::open(&packaged::<Controller>(
        tmp.path(),
        "ImpedanceController",
        "impedance-controller-fmu",
        "impedance_controller_fmu",
    ))
    .unwrap();
    let stride = plant.description.variable("stride_period").unwrap();
    assert_eq!(
        stride.variability,
        Variability::Tunable,
        "needs the plant's tunable stride_period (continuous phase)"
    );

    for state_based_in_loop in [false, true] {
        let r = run(&plant, &controller, state_based_in_loop);
        if let Some(path) = std::env::var_os("LEGSIM_STATE_PHASE_CSV") {
            let mut csv = String::from("t,gait_phase,time_based,state_based,torque\n");
            for row in &r.rows {
                csv += &format!("{},{},{},{},{}\n", row.0, row.1, row.2, row.3, row.4);
            }
            let path = PathBuf::from(path).with_extension(format!("{state_based_in_loop}.csv"));
            std::fs::write(path, csv).unwrap();
        }
        // skip the first stride (the state-based phase starts on Winter's normalisation) and
        // the first two strides after the change (one to measure, one to settle)
        let (before, after) = ((2.6, CHANGE_AT), (CHANGE_AT + 2.2, STOP));
        let time_before = rms(&r.errors(before.0, before.1, 2));
        let time_after = rms(&r.errors(after.0, after.1, 2));
        let state_before = rms(&r.errors(before.0, before.1, 3));
        let state_after = rms(&r.errors(after.0, after.1, 3));
        let state_transition = rms(&r.errors(CHANGE_AT, CHANGE_AT + 2.2, 3));
        let in_loop = if state_based_in_loop {
            "state-based"
        } else {
            "time-based"
        };
        eprintln!(
            "{in_loop} controller in the loop: RMS phase error vs the plant's gait_phase \
             (1.3 s strides t in [2.6, 10) | 1.1 s strides t in [12.2, 20)): time-based \
             {time_before:.4} | {time_after:.4}, state-based {state_before:.4} | \
             {state_after:.4} (first 2.2 s after the change: {state_transition:.4})"
        );
        assert!(
            time_after > 0.06,
            "the time-based phase drifts off at 1.1 s strides ({time_after})"
        );
        assert!(
            state_before < 0.02,
            "the state-based phase tracks ({state_before})"
        );
        assert!(state_after < 0.04, "and keeps tracking ({state_after})");
        // A third of the time-based error or less until plant 0.4.0 (0.0133 vs 0.0783). The
        // knee's extension stop brings the plant's heel strike 2.6 % of a stride before its
        // gait_phase wraps, an offset both estimators, reset at the heel strike, carry (0.0189
        // and 0.0169 before the change, against 0.0071 and 0.0062): 0.0241 vs 0.0688 now.
        assert!(
            state_after < 0.4 * time_after,
            "{state_after} vs {time_after}"
        );
    }
}
