//! The nominal path of a communication step (set inputs, step, get outputs) does not touch
//! the heap: a counting global allocator sees no allocation in it.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod slave_support;

use std::sync::atomic::{AtomicUsize, Ordering};

use legsim_fmi2::testing::{CountingAllocator, allocations};
use legsim_fmi2::types::fmi2Status::*;
use slave_support::*;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Counts messages without allocating (the recording logger of the other tests would).
/// Same fixed-argument trick as `slave_support::callbacks`, see there.
unsafe extern "C" fn count_message(
    env: legsim_fmi2::types::fmi2ComponentEnvironment,
    _instance: legsim_fmi2::types::fmi2String,
    _status: std::ffi::c_int,
    _category: legsim_fmi2::types::fmi2String,
    _format: legsim_fmi2::types::fmi2String,
    message: legsim_fmi2::types::fmi2String,
) {
    // SAFETY: env is the AtomicUsize of the test; message is NUL-terminated.
    unsafe {
        let counter = &*env.cast::<AtomicUsize>();
        if std::ffi::CStr::from_ptr(message)
            .to_bytes()
            .starts_with(b"100% done")
        {
            counter.fetch_add(1, Ordering::Relaxed);
        }
    }
}

#[test]
fn set_step_get_do_not_allocate() {
    let rec = Recorder::default();
    let mut functions = callbacks(&rec);
    let counter = AtomicUsize::new(0);
    functions.logger = Some(as_variadic(count_message));
    functions.componentEnvironment = std::ptr::from_ref(&counter).cast_mut().cast();
    let guid = guid();
    // SAFETY: valid strings and callbacks; the instance is used below and freed at the end.
    let c = unsafe {
        fmi2Instantiate(
            c"quiet".as_ptr(),
            legsim_fmi2::types::fmi2Type::fmi2CoSimulation as std::ffi::c_int,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    // SAFETY: live instance; only the model's own category is enabled, so the logging path
    // (stack buffer) is part of the measurement.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let cats = [c"logLag".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(c, legsim_fmi2::types::fmi2True, 1, cats.as_ptr()),
            fmi2OK
        );
    }
    let vrs = [U, W, TAU];
    let inputs = [1.0, 0.5, 0.4];
    let out_vrs = [Y, Z];
    let mut outputs = [0.0; 2];
    let probe = allocations();
    drop(std::hint::black_box(Box::new(1u8)));
    assert_eq!(allocations(), probe + 1, "the counter sees allocations");
    let before = allocations();
    for i in 0..1000 {
        // SAFETY: arrays of the given lengths.
        unsafe {
            assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 3, inputs.as_ptr()), fmi2OK);
            assert_eq!(fmi2DoStep(c, i as f64 * 0.01, 0.01, 1), fmi2OK);
            assert_eq!(
                fmi2GetReal(c, out_vrs.as_ptr(), 2, outputs.as_mut_ptr()),
                fmi2OK
            );
        }
    }
    let counted = allocations() - before;
    assert_eq!(counted, 0, "heap allocations on the nominal path");
    assert_eq!(
        counter.load(Ordering::Relaxed),
        1000,
        "one message per step, from the stack"
    );
    free(c);
}
