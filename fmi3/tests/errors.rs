//! The adapter refuses what the FMI 2.0 layer refuses, through fmi-export's C functions: an
//! out-of-range value, a set of an output, a parameter set that breaks a cross-parameter rule
//! in step mode (rolled back), a wrong communication point, a wrong instantiation token.

use std::ffi::CString;

use fmi::fmi3::binding;
use impedance_controller::Controller;
use legsim_model::Model;

const TOKEN: &str = "{legsim-fmi3-errors}";

legsim_fmi3::export_fmi3!(TestController, Controller, "ImpedanceController", TOKEN);

const OK: binding::fmi3Status = binding::fmi3Status_fmi3OK;
const ERROR: binding::fmi3Status = binding::fmi3Status_fmi3Error;

fn vr(name: &str) -> u32 {
    let vr0 = Controller::info().value_reference(name).expect("declared");
    legsim_fmi3::description::value_reference(vr0 as usize)
}

fn instantiate(token: &str) -> binding::fmi3Instance {
    let name = CString::new("controller").unwrap();
    let token = CString::new(token).unwrap();
    let resources = CString::new("/nonexistent/").unwrap();
    // SAFETY: valid NUL-terminated strings, null optional arrays and callbacks.
    unsafe {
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
    }
}

fn set(instance: binding::fmi3Instance, name: &str, value: f64) -> binding::fmi3Status {
    let vrs = [vr(name)];
    // SAFETY: one value reference, one value, a live instance.
    unsafe { fmi3_set_float64(instance, vrs.as_ptr(), 1, [value].as_ptr(), 1) }
}

fn get(instance: binding::fmi3Instance, name: &str) -> f64 {
    let vrs = [vr(name)];
    let mut value = [f64::NAN];
    // SAFETY: one value reference, one slot, a live instance.
    let status = unsafe { fmi3_get_float64(instance, vrs.as_ptr(), 1, value.as_mut_ptr(), 1) };
    assert_eq!(status, OK, "get {name}");
    value[0]
}

fn step(instance: binding::fmi3Instance, t: f64, h: f64) -> binding::fmi3Status {
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    // SAFETY: four valid out pointers, a live instance.
    unsafe {
        fmi3_do_step(
            instance,
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    }
}

#[test]
fn refusals_match_the_fmi2_layer() {
    assert!(instantiate("{wrong}").is_null(), "a wrong token is refused");
    let c = instantiate(TOKEN);
    assert!(!c.is_null());
    assert_eq!(set(c, "k[0]", 1e9), ERROR, "out of range");
    assert_eq!(set(c, "ankle_torque", 1.0), ERROR, "an output");
    // SAFETY: the live instance.
    unsafe {
        assert_eq!(
            fmi3_enter_initialization_mode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3_exit_initialization_mode(c), OK);
    }
    assert_eq!(step(c, 0.0, 1e-3), OK);
    assert_eq!(step(c, 0.5, 1e-3), ERROR, "not the FMU's time");
    assert_eq!(step(c, 1e-3, 1e-3), OK);
    let threshold = get(c, "heel_strike_threshold");
    let hysteresis = get(c, "heel_strike_hysteresis");
    assert_eq!(
        set(c, "heel_strike_hysteresis", threshold + 1.0),
        ERROR,
        "hysteresis above the threshold"
    );
    assert_eq!(get(c, "heel_strike_hysteresis"), hysteresis, "rolled back");
    assert_eq!(set(c, "heel_strike_hysteresis", threshold / 2.0), OK);
    assert_eq!(get(c, "heel_strike_hysteresis"), threshold / 2.0);
    // SAFETY: the live instance, freed once.
    unsafe {
        assert_eq!(fmi3_terminate(c), OK);
        fmi3_free_instance(c);
    }
}
