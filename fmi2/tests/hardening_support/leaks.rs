//! Instantiate/step/free cycles for valgrind memcheck (`tests/leaks.sh`); as a plain test a
//! short run that checks nothing leaks through a counting allocator is not possible (the
//! test harness allocates concurrently), so here it only has to run and not crash.

use std::ffi::c_int;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_fmi2::{Causality, VarType};

use super::*;
use crate::*;

/// Cycles: `LEGSIM_LEAK_CYCLES`, else `default`.
pub fn cycles(default: usize) -> usize {
    std::env::var("LEGSIM_LEAK_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// One full life of an instance, through every kind of call that allocates in the layer:
/// instantiate (with a resource URI), log, set, step, get, FMU state get/serialize/
/// deserialize/set/free, an illegal call, a refused set, reset, terminate, free. Also a
/// failed instantiation.
pub fn cycle(rec: &Recorder) {
    let c = instantiate(rec);
    to_initialization_mode(c);
    let inputs = vrs_where(Causality::Input, VarType::Real);
    let h = step();
    // SAFETY: live instance, valid buffers.
    unsafe {
        assert!(fmi2ExitInitializationMode(c) <= fmi2Warning);
        for n in 0..5 {
            let t = n as f64 * h;
            let values: Vec<f64> = (0..inputs.len()).map(|k| input_signal(0, k, t)).collect();
            assert_eq!(
                fmi2SetReal(c, inputs.as_ptr(), inputs.len(), values.as_ptr()),
                fmi2OK
            );
            assert!(do_step(c, t, h) <= fmi2Warning);
            let _ = real_outputs(c);
        }
        let bytes = serialized_state(c).unwrap();
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), &mut state),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(c, state), fmi2OK);
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(set_real(c, u32::MAX, 1.0), fmi2Error);
        let mut status = fmi2OK;
        assert_eq!(fmi2GetStatus(c, 0 as c_int, &mut status), fmi2Discard);
        assert_eq!(fmi2Reset(c), fmi2OK);
        to_initialization_mode(c);
        assert!(fmi2ExitInitializationMode(c) <= fmi2Warning);
        assert_eq!(fmi2Terminate(c), fmi2OK);
        // A state left in the instance's hands is not the layer's to free; the master must.
        free(c);
        // A failed instantiation frees what it built.
        let functions = callbacks(rec);
        let bad = fmi2Instantiate(
            c"x".as_ptr(),
            CS,
            c"{bad}".as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            1,
        );
        assert!(bad.is_null());
    }
    rec.clear();
}

pub fn run_cycles(default: usize) -> usize {
    let n = cycles(default);
    let rec = Recorder::default();
    for _ in 0..n {
        cycle(&rec);
    }
    n
}
