//! The versioning policy of the shipped FMUs: the GUID (a hash of the interface) and the
//! modelDescription `version` change together, and only together.
//!
//! Each model keeps every release it ever made, (version, GUID) oldest first, in its
//! `RELEASES` (fmu-controller/src/releases.rs, fmu-plant/src/releases.rs), and takes its
//! `version` from the newest. The test fails when
//! - the current GUID is not the newest release's (the interface changed: append a release;
//!   the message gives the line), or is an older release's;
//! - the registry gives one version two GUIDs or one GUID two versions (a version bump without
//!   an interface change, or an interface change without a bump);
//! - a released pair changed (the pairs below were released and must stay as they are).
//!
//! Print the current pairs with `cargo test -p legsim --test interface_versions -- --nocapture`.

use legsim_model::Model;
use legsim_model::guid;
use legsim_model::{Released, check_releases};

/// Every (model, version, GUID) released before the registries moved into the models: the
/// registries must still hold them, unchanged.
const RELEASED_BEFORE: &[(&str, &str, &str)] = &[
    (
        "ImpedanceController",
        "0.1.0",
        "{66d8fcf8-79a1-83a7-830c-3d051c3a9dcf}",
    ),
    (
        "ProsthesisPlant",
        "0.1.0",
        "{afaf63dd-bfb0-84dd-83a4-5869b90bacd2}",
    ),
    (
        "ImpedanceController",
        "0.2.0",
        "{a97c3740-8b54-88c2-b790-7a1e2f30de11}",
    ),
    (
        "ProsthesisPlant",
        "0.2.0",
        "{51cce96c-804e-86c0-9cfa-347befdcb274}",
    ),
    (
        "ProsthesisPlant",
        "0.3.0",
        "{11256198-e58f-87d2-b259-4631602b9aea}",
    ),
    (
        "ProsthesisPlant",
        "0.4.0",
        "{7416d8b1-30f0-85b2-82d1-dc5c8b31fdd7}",
    ),
];

fn check<M: Model>(releases: &[Released]) {
    let info = M::info();
    let (id, version, current) = (info.model_identifier, info.version, guid::<M>());
    println!("(\"{id}\", \"{version}\", \"{current}\"),");
    if let Err(problem) = check_releases::<M>(releases) {
        panic!("{problem}");
    }
    for &(_, v, g) in RELEASED_BEFORE.iter().filter(|(m, _, _)| *m == id) {
        assert!(
            releases.iter().any(|r| r.version == v && r.guid == g),
            "{id} {v} ({g}) was released and must stay in its RELEASES unchanged"
        );
    }
}

#[test]
fn controller_version_follows_its_interface() {
    check::<impedance_controller::Controller>(impedance_controller::RELEASES);
}

#[test]
fn plant_version_follows_its_interface() {
    check::<prosthesis_plant::Plant>(prosthesis_plant::RELEASES);
}

/// The policy itself: a changed interface, a reused GUID and a reused version are refused.
#[test]
fn the_registry_check_refuses_what_the_policy_forbids() {
    use impedance_controller::Controller;
    let current = guid::<Controller>();
    let newest = Released {
        version: Controller::info().version,
        guid: Box::leak(current.clone().into_boxed_str()),
    };
    let old = Released {
        version: "0.1.0",
        guid: "{66d8fcf8-79a1-83a7-830c-3d051c3a9dcf}",
    };
    assert!(check_releases::<Controller>(&[old, newest]).is_ok());
    let changed = check_releases::<Controller>(&[old]).unwrap_err();
    assert!(changed.contains("append"), "{changed}");
    let same_guid = Released {
        version: "99.0.0",
        ..newest
    };
    let err = check_releases::<Controller>(&[old, newest, same_guid]).unwrap_err();
    assert!(err.contains("share the GUID"), "{err}");
    let same_version = Released {
        guid: "{00000000-0000-8000-8000-000000000000}",
        ..old
    };
    let err = check_releases::<Controller>(&[old, same_version, newest]).unwrap_err();
    assert!(err.contains("registered twice"), "{err}");
}
