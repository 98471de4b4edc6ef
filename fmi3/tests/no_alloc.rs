//! The FMI 3.0 path through fmi-export and the adapter, called through its C functions in
//! process: after the first step, `fmi3SetFloat64` / `fmi3GetFloat64` / `fmi3DoStep` over three
//! strides with heel strikes touch the heap not once (logging off), and the outputs are those
//! of the core stepped directly.

use std::ffi::CString;

use fmi::fmi3::binding;
use impedance_controller::Controller;
use legsim_fmi2::testing::{CountingAllocator, allocations};
use legsim_model::{Logger, Model, Status};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const TOKEN: &str = "{legsim-fmi3-test}";

legsim_fmi3::export_fmi3!(TestController, Controller, "ImpedanceController", TOKEN);

fn vr(name: &str) -> u32 {
    let vr0 = Controller::info().value_reference(name).expect("declared");
    legsim_fmi3::description::value_reference(vr0 as usize)
}

fn gait(t: f64) -> [f64; 3] {
    let w = 2.0 * std::f64::consts::PI / 1.3;
    let s = (t / 1.3).fract();
    [
        0.2 * (w * t).sin(),
        0.2 * w * (w * t).cos(),
        if s > 0.05 && s < 0.6 { 650.0 } else { 0.0 },
    ]
}

/// The reference core's logger: drops messages (a `VecLogger` would allocate).
struct Quiet;

impl Logger for Quiet {
    fn log(&mut self, _: Status, _: &'static str, _: std::fmt::Arguments<'_>) {}
}

#[test]
fn step_set_get_do_not_allocate_and_match_the_core() {
    let name = CString::new("controller").unwrap();
    let token = CString::new(TOKEN).unwrap();
    let resources = CString::new("/nonexistent/").unwrap();
    // SAFETY: valid NUL-terminated strings, null optional arrays and callbacks, as FMI 3.0
    // allows; the instance is used only below and freed at the end.
    let instance = unsafe {
        fmi3_instantiate_co_simulation(
            name.as_ptr(),
            token.as_ptr(),
            resources.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!instance.is_null());
    let ok = binding::fmi3Status_fmi3OK;
    // SAFETY: a live instance from above.
    unsafe {
        assert_eq!(
            fmi3_enter_initialization_mode(instance, false, 0.0, 0.0, false, 0.0),
            ok
        );
        assert_eq!(fmi3_exit_initialization_mode(instance), ok);
    }
    let inputs = [vr("ankle_angle"), vr("ankle_velocity"), vr("heel_force")];
    let outputs = [vr("ankle_torque"), vr("phase")];

    let mut core = legsim_model::rules::model_with_start_values::<Controller>(None).unwrap();
    let mut log = Quiet;
    core.setup_experiment(0.0, None);
    core.exit_initialization_mode(&mut log);

    let h = 1e-3;
    let mut before = 0;
    let mut resets = 0;
    let mut last_phase = 0.0;
    for n in 0..3900 {
        let t = n as f64 * h;
        if n == 10 {
            before = allocations();
        }
        let u = gait(t);
        let mut y = [0.0; 2];
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: buffers of the given lengths, four valid out pointers, a live instance.
        unsafe {
            assert_eq!(
                fmi3_set_float64(instance, inputs.as_ptr(), 3, u.as_ptr(), 3),
                ok
            );
            assert_eq!(
                fmi3_get_float64(instance, outputs.as_ptr(), 2, y.as_mut_ptr(), 2),
                ok
            );
            let status = fmi3_do_step(
                instance,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(status, ok);
        }
        // The core through the FMI 2.0 layer's sequence: set inputs, refresh, step.
        let info = Controller::info();
        for (name, value) in ["ankle_angle", "ankle_velocity", "heel_force"]
            .iter()
            .zip(u)
        {
            let var = &info.variables[info.value_reference(name).unwrap() as usize];
            (var.set.unwrap())(&mut core, value).unwrap();
        }
        core.calculate_values_inputs_only(&mut log);
        let torque =
            (info.variables[info.value_reference("ankle_torque").unwrap() as usize].get)(&core);
        let phase = (info.variables[info.value_reference("phase").unwrap() as usize].get)(&core);
        core.do_step(t, h, &mut log);
        assert_eq!(y, [torque, phase], "t = {t}");
        if phase < last_phase - 0.5 {
            resets += 1;
        }
        last_phase = phase;
        assert!(!terminate && !early && (last - (t + h)).abs() < 1e-12);
    }
    let allocated = allocations() - before;
    // SAFETY: the live instance, freed once.
    unsafe { fmi3_free_instance(instance) };
    assert!(resets >= 2, "{resets} heel strikes");
    assert_eq!(allocated, 0, "heap allocations in set/get/doStep");
}
