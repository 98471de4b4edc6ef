//! One communication step of each packaged FMU through the C ABI, as a master does it:
//! the controller with 3 fmi2SetReal values, fmi2DoStep and 1 fmi2GetReal (target <= 100 ns);
//! the plant with 1 fmi2SetReal, a 1 ms fmi2DoStep and 3 fmi2GetReal (target <= 5 us).
//! Needs the packaged FMUs: `legsim fmu --out target/fmus` (or LEGSIM_FMU_DIR).

use legsim_import::Component;
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use legsim_import::InstanceOptions;
use legsim_import::fmi2::Instance;
use legsim_import::fmu::Fmu;

fn fmu_dir() -> PathBuf {
    std::env::var_os("LEGSIM_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/fmus"))
}

fn started(fmu: &Fmu, name: &str) -> Instance {
    let mut inst = fmu
        .instantiate(name, &InstanceOptions::default())
        .expect("instantiate");
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

fn vrs(fmu: &Fmu, names: &[&str]) -> Vec<u32> {
    names
        .iter()
        .map(|n| fmu.description.variable(n).expect(n).value_reference)
        .collect()
}

fn controller_step(c: &mut Criterion) {
    let fmu = Fmu::open(&fmu_dir().join("ImpedanceController.fmu"))
        .expect("packaged ImpedanceController.fmu (run legsim fmu --out target/fmus)");
    let mut inst = started(&fmu, "controller");
    let inputs = vrs(&fmu, &["ankle_angle", "ankle_velocity", "heel_force"]);
    let torque = vrs(&fmu, &["ankle_torque"]);
    let h = 1e-3;
    // The inputs of one 1.3 s stride, computed before timing: the figure is the FMU's, not
    // the harness's (sin and cos in the timed loop were a fifth of it on an AMD EPYC VM).
    let stride: Vec<[f64; 3]> = (0..1300)
        .map(|i| {
            let s = i as f64 * h * 4.8;
            [0.1 * s.sin(), 0.5 * s.cos(), 0.0]
        })
        .collect();
    let mut t: f64 = 0.0;
    let mut k = 0;
    let mut out = [0.0];
    c.bench_function("controller step (3 set, doStep, 1 get)", |b| {
        b.iter(|| {
            inst.set_real(&inputs, &stride[k]).unwrap();
            inst.do_step(t, h).unwrap();
            inst.get_real(&torque, &mut out).unwrap();
            t += h;
            k = if k + 1 == stride.len() { 0 } else { k + 1 };
            black_box(out[0])
        })
    });
}

fn plant_step(c: &mut Criterion) {
    let fmu = Fmu::open(&fmu_dir().join("ProsthesisPlant.fmu"))
        .expect("packaged ProsthesisPlant.fmu (run legsim fmu --out target/fmus)");
    let mut inst = started(&fmu, "plant");
    let input = vrs(&fmu, &["ankle_torque"]);
    let outputs = vrs(&fmu, &["ankle_angle", "ankle_velocity", "heel_force"]);
    let h = 1e-3;
    let mut t: f64 = 0.0;
    let mut out = [0.0; 3];
    c.bench_function("plant 1 ms step (1 set, doStep, 3 get)", |b| {
        b.iter(|| {
            // A stiff ankle about 0 rad keeps the walking plant in its normal regime.
            let tau = 300.0 * out[0] + 5.0 * out[1];
            inst.set_real(&input, &[tau]).unwrap();
            inst.do_step(t, h).unwrap();
            inst.get_real(&outputs, &mut out).unwrap();
            t += h;
            black_box(out[2])
        })
    });
}

// No plots: criterion's plotters backend would need a system font.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = controller_step, plant_step
}
criterion_main!(benches);
