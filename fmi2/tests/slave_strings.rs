//! String variables through the C ABI of the slave layer (the `Strings` test model exported
//! in this test binary): get and set, start texts, the pointer lifetime, and what is refused
//! (null, non-UTF-8, wrong type, a refused text rolls the whole call back).
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

use std::ffi::{CStr, CString, c_int};

use legsim_fmi2::testing::{LogRecorder, callbacks};
use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_test_models::Strings;

legsim_fmi2::export_fmi2!(Strings);

const PREFIX: u32 = 0;
const BANNER: u32 = 1;
const LABEL: u32 = 2;
const MESSAGE: u32 = 3;
const LENGTH: u32 = 4;
const U: u32 = 6;

fn instantiate(recorder: &LogRecorder) -> fmi2Component {
    let functions = callbacks(recorder);
    let guid = CString::new(legsim_fmi2::description::guid::<Strings>()).unwrap();
    // SAFETY: valid strings and callbacks that outlive the call (they are copied).
    let c = unsafe {
        fmi2Instantiate(
            c"s".as_ptr(),
            fmi2Type::fmi2CoSimulation as c_int,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            fmi2False,
            fmi2True,
        )
    };
    assert!(!c.is_null());
    c
}

fn initialize(c: fmi2Component) {
    // SAFETY: c is a live instance.
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
}

/// The texts of `vrs`, copied out at once (the pointers live until the next call).
fn get(c: fmi2Component, vrs: &[u32]) -> (fmi2Status, Vec<String>) {
    let mut pointers = vec![std::ptr::null(); vrs.len()];
    // SAFETY: arrays of `vrs.len()` elements.
    let status = unsafe { fmi2GetString(c, vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr()) };
    let texts = pointers
        .iter()
        .filter(|p| !p.is_null())
        // SAFETY: non-null pointers the FMU returned, valid until the next call.
        .map(|&p| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string())
        .collect();
    (status, texts)
}

fn set(c: fmi2Component, vrs: &[u32], values: &[fmi2String]) -> fmi2Status {
    assert_eq!(vrs.len(), values.len());
    // SAFETY: arrays of equal length; the texts are NUL-terminated or null.
    unsafe { fmi2SetString(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
}

fn free(c: fmi2Component) {
    // SAFETY: c is live and not used afterwards.
    unsafe { fmi2FreeInstance(c) }
}

#[test]
fn texts_start_compute_and_are_set() {
    let rec = LogRecorder::default();
    let c = instantiate(&rec);
    // Before initialization only the start texts exist.
    assert_eq!(
        get(c, &[PREFIX, LABEL]),
        (fmi2OK, vec!["id: ".into(), "none".into()])
    );
    let (status, _) = get(c, &[MESSAGE]);
    assert_eq!(status, fmi2Error);
    assert!(rec.contains("`message` (vr 3) has no value before fmi2EnterInitializationMode"));
    assert_eq!(set(c, &[PREFIX], &[c"p/".as_ptr()]), fmi2OK);
    initialize(c);
    let all = [PREFIX, BANNER, LABEL, MESSAGE];
    let expected: Vec<String> = ["p/", "<p/>", "none", "p/none"].map(String::from).into();
    assert_eq!(get(c, &all), (fmi2OK, expected));
    assert_eq!(set(c, &[LABEL], &[c"Grüße, \"x\"".as_ptr()]), fmi2OK);
    assert_eq!(get(c, &[MESSAGE]).1, ["p/Grüße, \"x\""]);
    let mut length = 0;
    // SAFETY: one vr, one value.
    assert_eq!(
        unsafe { fmi2GetInteger(c, &LENGTH, 1, &mut length) },
        fmi2OK
    );
    assert_eq!(length, 12, "characters, not bytes");
    free(c);
}

#[test]
fn bad_texts_and_types_are_refused_and_roll_the_call_back() {
    let rec = LogRecorder::default();
    let c = instantiate(&rec);
    initialize(c);
    let long = CString::new("x".repeat(legsim_test_models::MAX_PREFIX + 1)).unwrap();
    assert_eq!(
        set(c, &[LABEL, PREFIX], &[c"new".as_ptr(), long.as_ptr()]),
        fmi2Error
    );
    assert!(rec.contains("`prefix` (vr 0) = \"xxxx"), "{}", rec.dump());
    assert!(
        rec.contains("longer than 64; nothing set"),
        "{}",
        rec.dump()
    );
    assert_eq!(
        get(c, &[LABEL]).1,
        ["none"],
        "the label set first was rolled back"
    );
    assert_eq!(set(c, &[LABEL], &[std::ptr::null()]), fmi2Error);
    assert!(rec.contains("`label` (vr 2): the value is a null pointer; nothing set"));
    let latin1 = [0x47u8, 0xfc, 0];
    assert_eq!(set(c, &[LABEL], &[latin1.as_ptr().cast()]), fmi2Error);
    assert!(rec.contains("`label` (vr 2): the value is not UTF-8; nothing set"));
    assert_eq!(set(c, &[MESSAGE], &[c"x".as_ptr()]), fmi2Error);
    assert!(rec.contains("`message` (vr 3) cannot be set in state stepComplete: it is an output"));
    assert_eq!(set(c, &[U], &[c"1".as_ptr()]), fmi2Error);
    assert!(rec.contains("`u` (vr 6) is of type Real; nothing set"));
    assert_eq!(get(c, &[U]).0, fmi2Error);
    assert!(rec.contains("fmi2GetString: `u` (vr 6) is of type Real"));
    let mut value = 0.0;
    // SAFETY: one vr, one value.
    assert_eq!(unsafe { fmi2GetReal(c, &LABEL, 1, &mut value) }, fmi2Error);
    assert!(rec.contains("`label` (vr 2) is of type String"));
    // Still usable after every refusal.
    // SAFETY: c is live.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, fmi2True) }, fmi2OK);
    assert_eq!(get(c, &[MESSAGE]).1, ["id: none"]);
    free(c);
}
