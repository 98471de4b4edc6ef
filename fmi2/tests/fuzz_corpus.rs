//! Replays the committed fuzz corpora of `fuzz/` (targets `fmi_calls_controller`,
//! `fmi_calls_plant`; `model_description`'s is the importer's, import/tests/fuzz_corpus.rs)
//! through the same target bodies under plain
//! `cargo test`: no cargo-fuzz, no nightly. The bodies and the replay loop are included from
//! `fuzz/src/` by path, so a corpus entry that once crashed the fuzzer fails here too.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

use std::path::Path;

#[path = "../../fuzz/src/corpus.rs"]
mod corpus;
#[path = "../../fuzz/src/fmi_calls.rs"]
mod fmi_calls;

use corpus::replay;

#[test]
fn fmi_calls_controller_corpus() {
    replay(
        "fmi_calls_controller",
        fmi_calls::run::<impedance_controller::Controller>,
    );
}

#[test]
fn fmi_calls_plant_corpus() {
    replay("fmi_calls_plant", fmi_calls::run::<prosthesis_plant::Plant>);
}

/// Found by `fmi_calls_plant` (a libFuzzer timeout): `fmi2DoStep` on the plant with a long but
/// finite communication step runs `ceil(h / max_substep)` internal substeps, saturated at
/// `u32::MAX` (`fmu-plant/src/integrator.rs` `substeps`, called from `Physics::advance` in
/// `fmu-plant/src/system.rs`), so one call with `h = 1e6` s takes 5e9 physics evaluations and
/// never returns in practice. The layer (`step_arguments_valid`) only requires `h` finite and
/// > 0. The plant now refuses a step that needs more than 1e7 substeps with `fmi2Error`.
#[test]
fn plant_do_step_with_a_huge_step_returns_promptly() {
    use legsim_fmi2::slave as s;
    use legsim_fmi2::types::*;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        // A well-formed run: instantiate, initialize, then one step of 1e6 s.
        let guid =
            std::ffi::CString::new(legsim_fmi2::description::guid::<prosthesis_plant::Plant>())
                .unwrap();
        let functions = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        // SAFETY: valid arguments; the instance is live until freed.
        let status = unsafe {
            let c = s::instantiate::<prosthesis_plant::Plant>(
                c"hang".as_ptr(),
                fmi2Type::fmi2CoSimulation as std::ffi::c_int,
                guid.as_ptr(),
                c"".as_ptr(),
                &functions,
                fmi2False,
                fmi2False,
            );
            assert!(!c.is_null());
            assert_eq!(
                s::setup_experiment::<prosthesis_plant::Plant>(c, 0, 0.0, 0.0, 0, 0.0),
                fmi2Status::fmi2OK
            );
            assert_eq!(
                s::enter_initialization_mode::<prosthesis_plant::Plant>(c),
                fmi2Status::fmi2OK
            );
            assert!(
                s::exit_initialization_mode::<prosthesis_plant::Plant>(c)
                    <= fmi2Status::fmi2Warning
            );
            let st = s::do_step::<prosthesis_plant::Plant>(c, 0.0, 1e6, fmi2True);
            s::free_instance::<prosthesis_plant::Plant>(c);
            st
        };
        let _ = tx.send(status);
    });
    let status = rx.recv_timeout(std::time::Duration::from_secs(10));
    assert!(
        status.is_ok(),
        "fmi2DoStep(h = 1e6) on the plant did not return within 10 s"
    );
}

fn regression(target: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions")
        .join(target)
        .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Found by `fmi_calls_controller`: after a DoStep with h = f64::MAX (accepted: only `h`
/// and `t` finite are checked, `fmi2/src/slave.rs` `step_arguments_valid`, not `t + h`) the
/// FMU time overflows; `fmi2GetReal` then returns `phase = NaN` with `fmi2OK` after
/// `heel_force = 1.8e308`. Ignored until fixed.
#[test]
fn regression_controller_phase_nan_after_huge_step() {
    fmi_calls::run::<impedance_controller::Controller>(&regression(
        "fmi_calls_controller",
        "phase_nan_after_huge_step",
    ));
}

/// Found by `fmi_calls_plant`: in initialization mode, `fmi2SetReal` of
/// `ankle_torque = 1e-300, friction_coefficient = 1.8e308, contact_stiffness = 1e308` returns
/// `fmi2OK` and `fmi2GetReal` then returns `grf_x = inf` with `fmi2OK` (no finite bound on
/// these parameters). Fixed: every plant parameter now has finite bounds, and the set is
/// refused with fmi2Error.
#[test]
fn regression_plant_grf_inf_after_huge_contact_parameters() {
    fmi_calls::run::<prosthesis_plant::Plant>(&regression(
        "fmi_calls_plant",
        "grf_inf_after_huge_contact_stiffness",
    ));
}
