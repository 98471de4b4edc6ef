//! A random sequence of FMI 2.0 CS calls on one in-process instance of `prosthesis_plant::Plant`
//! (see `legsim_fuzz::fmi_calls`).
#![no_main]
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

use libfuzzer_sys::fuzz_target;

legsim_fmi2::export_fmi2!(prosthesis_plant::Plant);

fuzz_target!(|data: &[u8]| {
    // The exported symbols forward to the generic functions the driver calls.
    // SAFETY: no arguments.
    assert_eq!(
        unsafe { std::ffi::CStr::from_ptr(fmi2GetVersion()) }.to_bytes(),
        b"2.0"
    );
    std::hint::black_box(fmi2DoStep as *const ());
    legsim_fuzz::fmi_calls::run::<prosthesis_plant::Plant>(data);
});
