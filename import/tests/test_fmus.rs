//! The importer against the test FMUs of test-fmus/: load, instantiate, step, log capture,
//! error reports, FMU state.

use legsim_import::Component;
use std::sync::Arc;

use legsim_import::fmi2::{Instance, Library};
use legsim_import::{InstanceOptions, ModelDescription};
use legsim_model::Status;
use legsim_test_models::{Faulty, FirstOrder, Gain, fault, harness};

fn library(package: &str, lib: &str) -> Arc<Library> {
    let so = harness::build_cdylib(package, lib);
    Arc::new(Library::load(&so).expect("loads"))
}

fn first_order() -> Arc<Library> {
    library("legsim-test-fmu-first-order", "legsim_test_fmu_first_order")
}

fn faulty() -> Arc<Library> {
    library("legsim-test-fmu-faulty", "legsim_test_fmu_faulty")
}

fn ready(lib: Arc<Library>, name: &str, guid: &str) -> Instance {
    let mut i = Instance::instantiate(lib, name, guid, None, &InstanceOptions::default())
        .expect("instantiates");
    i.setup_experiment(0.0, Some(1.0)).unwrap();
    i
}

#[test]
fn loads_and_reports_version() {
    let lib = first_order();
    assert_eq!(lib.version(), "2.0");
    assert!(lib.has_fmu_state());
}

#[test]
fn missing_binary_is_a_clear_load_error() {
    let err = Library::load(std::path::Path::new("/nonexistent/X.so")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/X.so"), "{err}");
}

#[test]
fn a_library_without_fmi2_symbols_names_the_missing_one() {
    // Any shared library that is not an FMU: libc is always there.
    let libc = [
        "/lib/x86_64-linux-gnu/libc.so.6",
        "/usr/lib/x86_64-linux-gnu/libc.so.6",
        "/lib/aarch64-linux-gnu/libc.so.6",
    ]
    .into_iter()
    .find(|p| std::path::Path::new(p).exists());
    let Some(libc) = libc else { return };
    let err = Library::load(std::path::Path::new(libc)).unwrap_err();
    assert!(err.to_string().contains("does not export fmi2"), "{err}");
}

#[test]
fn steps_the_first_order_model_exactly() {
    let guid = legsim_model::guid::<FirstOrder>();
    let mut i = ready(first_order(), "ode", &guid);
    let vr = |n: &str| FirstOrder::info_vr(n);
    i.set_real(&[vr("T")], &[0.5]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.set_real(&[vr("u")], &[1.0]).unwrap();
    let h = 0.1;
    for n in 0..10 {
        assert_eq!(i.do_step(n as f64 * h, h).unwrap(), Status::Ok);
    }
    let mut x = [0.0];
    i.get_real(&[vr("x")], &mut x).unwrap();
    let expected = 1.0 - (-1.0f64 / 0.5).exp();
    assert!((x[0] - expected).abs() < 1e-12, "{} vs {expected}", x[0]);
    i.terminate().unwrap();
}

#[test]
fn wrong_guid_fails_instantiation_with_the_fmu_log() {
    let err = Instance::instantiate(
        first_order(),
        "ode",
        "{not-the-guid}",
        None,
        &InstanceOptions::default(),
    )
    .err()
    .expect("fails");
    let text = err.to_string();
    assert!(text.contains("fmi2Instantiate"), "{text}");
    assert!(text.contains("ode"), "{text}");
}

#[test]
fn an_error_status_reports_instance_function_time_status_and_log() {
    let guid = legsim_model::guid::<Faulty>();
    let mut i = ready(faulty(), "bad", &guid);
    i.set_integer(&[Faulty::info_vr("mode")], &[fault::ERROR])
        .unwrap();
    i.set_real(&[Faulty::info_vr("fail_time")], &[0.3]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let h = 0.1;
    let mut failure = None;
    for n in 0..10 {
        if let Err(e) = i.do_step(n as f64 * h, h) {
            failure = Some(e);
            break;
        }
    }
    let e = failure.expect("fails");
    assert_eq!(e.instance, "bad");
    assert_eq!(e.function, "fmi2DoStep");
    assert!((e.time - 0.3).abs() < 1e-9, "{}", e.time);
    assert_eq!(e.status, Some(Status::Error));
    assert!(
        e.log.iter().any(|l| l.message.contains("injected error")),
        "{:?}",
        e.log
    );
    let text = e.to_string();
    assert!(
        text.contains("fmi2Error") && text.contains("injected error"),
        "{text}"
    );
}

#[test]
fn discard_is_an_error_for_do_step_and_a_status_for_try_do_step() {
    let guid = legsim_model::guid::<Faulty>();
    let mut i = ready(faulty(), "d", &guid);
    i.set_integer(&[Faulty::info_vr("mode")], &[fault::DISCARD])
        .unwrap();
    i.set_real(&[Faulty::info_vr("fail_time")], &[0.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.try_do_step(0.0, 0.1).unwrap(), Status::Discard);
    let mut j = ready(faulty(), "d2", &guid);
    j.set_integer(&[Faulty::info_vr("mode")], &[fault::DISCARD])
        .unwrap();
    j.set_real(&[Faulty::info_vr("fail_time")], &[0.0]).unwrap();
    j.enter_initialization_mode().unwrap();
    j.exit_initialization_mode().unwrap();
    let e = j.do_step(0.0, 0.1).unwrap_err();
    assert_eq!(e.status, Some(Status::Discard));
}

#[test]
fn a_panic_inside_do_step_becomes_an_error_with_its_message_logged() {
    let guid = legsim_model::guid::<Faulty>();
    let mut i = ready(faulty(), "p", &guid);
    i.set_integer(&[Faulty::info_vr("mode")], &[fault::PANIC])
        .unwrap();
    i.set_real(&[Faulty::info_vr("fail_time")], &[0.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let e = i.do_step(0.0, 0.1).unwrap_err();
    assert!(e.status >= Some(Status::Error), "{e}");
    assert!(
        e.log.iter().any(|l| l.message.contains("injected panic")),
        "{e}"
    );
}

#[test]
fn fmu_state_round_trips() {
    let guid = legsim_model::guid::<FirstOrder>();
    let mut i = ready(first_order(), "s", &guid);
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.set_real(&[FirstOrder::info_vr("u")], &[1.0]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    let saved = i.get_state().unwrap();
    let mut x1 = [0.0];
    i.get_real(&[FirstOrder::info_vr("x")], &mut x1).unwrap();
    i.do_step(0.1, 0.1).unwrap();
    i.set_state(&saved).unwrap();
    let mut x = [0.0];
    i.get_real(&[FirstOrder::info_vr("x")], &mut x).unwrap();
    assert_eq!(x, x1);
    i.free_state(saved).unwrap();
}

#[test]
fn many_instances_keep_separate_logs() {
    let guid = legsim_model::guid::<Faulty>();
    let lib = faulty();
    let mut a = ready(lib.clone(), "a", &guid);
    let mut b = ready(lib, "b", &guid);
    // An illegal call (an output set) makes the layer log to that instance only.
    let _ = a.set_real(&[Faulty::info_vr("y")], &[1.0]);
    assert!(!a.recent_log().is_empty());
    assert!(b.recent_log().is_empty(), "{:?}", b.recent_log());
    b.enter_initialization_mode().unwrap();
}

#[test]
fn the_generated_description_reads_back() {
    let d = ModelDescription::parse(&legsim_fmi2::description::model_description_xml::<Gain>())
        .unwrap();
    assert_eq!(d.fmi_version, "2.0");
    assert_eq!(d.co_simulation_identifier().unwrap(), "Gain");
    assert_eq!(d.guid, legsim_model::guid::<Gain>());
    let y = d.variable_index("y").unwrap();
    let u = d.variable_index("u").unwrap();
    assert_eq!(d.direct_input_dependencies(y), vec![u]);
    let d =
        ModelDescription::parse(&legsim_fmi2::description::model_description_xml::<FirstOrder>())
            .unwrap();
    let x = d.variable_index("x").unwrap();
    assert!(d.direct_input_dependencies(x).is_empty());
    assert_eq!(d.variable("T").unwrap().unit.as_deref(), Some("s"));
}

trait Vr {
    fn info_vr(name: &str) -> u32;
}

impl<M: legsim_model::Model> Vr for M {
    fn info_vr(name: &str) -> u32 {
        M::info().value_reference(name).expect("declared")
    }
}

#[test]
fn this_builds_platform_folders_are_the_standards_names() {
    use legsim_import::fmu::{LIBRARY_EXTENSION, PLATFORM, PLATFORM_TUPLE};
    #[cfg(all(target_os = "linux", target_arch = "x86_64"))]
    assert_eq!(
        (PLATFORM, PLATFORM_TUPLE, LIBRARY_EXTENSION),
        ("linux64", "x86_64-linux", "so")
    );
    #[cfg(all(target_os = "linux", target_arch = "aarch64"))]
    assert_eq!(
        (PLATFORM, PLATFORM_TUPLE, LIBRARY_EXTENSION),
        ("aarch64-linux", "aarch64-linux", "so")
    );
    #[cfg(all(target_os = "windows", target_arch = "x86_64"))]
    assert_eq!(
        (PLATFORM, PLATFORM_TUPLE, LIBRARY_EXTENSION),
        ("win64", "x86_64-windows", "dll")
    );
}
