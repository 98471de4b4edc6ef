//! fmi2Get/Set/FreeFMUstate and the serialized form.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod slave_support;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use slave_support::*;

fn get_state(c: fmi2Component, state: &mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: live instance, valid out pointer.
    unsafe { fmi2GetFMUstate(c, state) }
}

fn serialize(c: fmi2Component, state: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0;
    // SAFETY: live instance and state, buffers of the announced size.
    unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), fmi2OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
            fmi2OK
        );
        bytes
    }
}

#[test]
fn get_step_set_returns_to_the_saved_point() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    assert_eq!(set_reals(c, &[U], &[1.0]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(get_state(c, &mut state), fmi2OK);
    assert!(!state.is_null());
    let y_saved = get_real(c, Y).1;
    for i in 1..5 {
        assert_eq!(do_step(c, i as f64 * 0.1, 0.1), fmi2OK);
    }
    assert_ne!(get_real(c, Y).1, y_saved);
    // SAFETY: live instance and state.
    unsafe {
        assert_eq!(fmi2SetFMUstate(c, state), fmi2OK);
    }
    assert_eq!(get_real(c, Y).1, y_saved);
    // Time is part of the state: the next step starts at 0.1 again.
    assert_eq!(do_step(c, 0.1, 0.1), fmi2OK);

    // An existing state object is reused.
    let before = state;
    assert_eq!(get_state(c, &mut state), fmi2OK);
    assert_eq!(state, before);

    // SAFETY: live instance and state; freed once.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
        assert!(state.is_null());
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK, "null state: no-op");
    }
    free(c);
}

#[test]
fn the_state_machine_state_is_restored_too() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(get_state(c, &mut state), fmi2OK);
    assert_eq!(set_reals(c, &[W], &[W_ERROR]), fmi2OK);
    assert_eq!(do_step(c, 0.0, 0.1), fmi2Error);
    // The error state allows fmi2SetFMUstate, which brings back stepComplete.
    // SAFETY: live instance and state.
    unsafe {
        assert_eq!(fmi2SetFMUstate(c, state), fmi2OK);
    }
    assert_eq!(do_step(c, 0.0, 0.1), fmi2OK);
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
    }
    free(c);
}

#[test]
fn serialize_round_trip_across_instances() {
    let rec = Recorder::default();
    let a = initialized(&rec);
    assert_eq!(set_reals(a, &[U, TAU], &[2.0, 0.25]), fmi2OK);
    for i in 0..3 {
        assert_eq!(do_step(a, i as f64 * 0.1, 0.1), fmi2OK);
    }
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(get_state(a, &mut state), fmi2OK);
    let bytes = serialize(a, state);
    assert!(bytes.starts_with(b"LSFMUST1"));

    let b = instantiate(&rec);
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instance, buffer of the given size.
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(b, bytes.as_ptr().cast(), bytes.len(), &mut restored),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(b, restored), fmi2OK);
    }
    assert_eq!(get_real(b, Y), get_real(a, Y));
    assert_eq!(get_real(b, TAU), (fmi2OK, 0.25));
    assert_eq!(do_step(a, 0.3, 0.1), fmi2OK);
    assert_eq!(do_step(b, 0.3, 0.1), fmi2OK);
    assert_eq!(get_real(b, Y), get_real(a, Y));
    assert_eq!(serialize(b, restored), bytes, "deterministic bytes");

    // SAFETY: live instances and states, each freed once.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(a, &mut state), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(b, &mut restored), fmi2OK);
    }
    free(a);
    free(b);
}

#[test]
fn deserialize_validates_header_and_size() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(get_state(c, &mut state), fmi2OK);
    let bytes = serialize(c, state);
    let mut out: fmi2FMUstate = std::ptr::null_mut();
    let attempt = |data: &[u8], out: &mut fmi2FMUstate| {
        // SAFETY: live instance, buffer of the given size.
        unsafe { fmi2DeSerializeFMUstate(c, data.as_ptr().cast(), data.len(), out) }
    };
    assert_eq!(attempt(&bytes[..bytes.len() - 1], &mut out), fmi2Error);
    assert!(rec.contains("size mismatch"));
    let mut bad_magic = bytes.clone();
    bad_magic[0] = b'X';
    assert_eq!(attempt(&bad_magic, &mut out), fmi2Error);
    assert!(rec.contains("bad magic"));
    let mut bad_guid = bytes.clone();
    let guid_start = 8 + 2 + "TestLag".len() + 2 + 1;
    bad_guid[guid_start] ^= 1;
    assert_eq!(attempt(&bad_guid, &mut out), fmi2Error);
    assert!(rec.contains("saved by an FMU with GUID"));
    assert_eq!(attempt(&bytes[..5], &mut out), fmi2Error);
    assert!(out.is_null());
    // A too small buffer for serialization is refused.
    let mut small = [0u8; 4];
    // SAFETY: live instance and state, buffer of the given size.
    unsafe {
        assert_eq!(
            fmi2SerializeFMUstate(c, state, small.as_mut_ptr().cast(), 4),
            fmi2Error
        );
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
    }
    free(c);
}

#[test]
fn a_state_that_cannot_be_read_back_is_not_serialized() {
    let rec = Recorder::default();
    let c = initialized(&rec);
    // serde_json writes NaN as null; the layer notices before the master gets the bytes.
    assert_eq!(set_reals(c, &[W], &[f64::NAN]), fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(get_state(c, &mut state), fmi2OK);
    let mut size = 0;
    // SAFETY: live instance and state.
    unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
    }
    assert!(rec.contains("does not survive serialization"));
    free(c);
}
