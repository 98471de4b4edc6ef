//! After warm-up, the loop body allocates nothing on the loop thread (SIL transport, logging
//! on). The counting allocator sees the Rust side only: the FMUs' shared libraries allocate
//! with their own (system) allocator, which this global allocator does not intercept.

mod support;

use legsim_device::controller::Controller;
use legsim_device::logger;
use legsim_device::runtime::{Coupling, Runtime};
use legsim_device::safety::{FaultCause, SafetyConfig};
use legsim_device::timing::now_ns;
use legsim_device::transport::Sil;

#[global_allocator]
static ALLOCATOR: legsim_fmi2::testing::CountingAllocator = legsim_fmi2::testing::CountingAllocator;

#[test]
fn the_loop_body_does_not_allocate_after_warm_up() {
    let (c, p) = support::fmus();
    let dir = tempfile::tempdir().unwrap();
    let (producer, writer) = logger::start(Some(&dir.path().join("log.csv")), 1 << 14).unwrap();
    let controller = Controller::open(&c, &[], &Default::default(), false).unwrap();
    let plant = Sil::open(&p, &[], false).unwrap();
    let safety = SafetyConfig {
        torque_rate_limit: 5000.0,
        ..SafetyConfig::default()
    };
    let mut rt = Runtime::new(
        controller,
        plant,
        safety,
        1000.0,
        Coupling::GaussSeidel,
        producer,
    );
    for d in 0..100 {
        rt.period(d, now_ns(), 0, 1.0);
    }
    let before = legsim_fmi2::testing::allocations();
    for d in 100..3100 {
        let wake = now_ns();
        rt.period(d, wake, 0, 1.0);
    }
    // The fault path too: latching and logging a fault, and the safe state.
    let mut latched = 0.0;
    for d in 3100..3200 {
        if d == 3150 {
            rt.safety.latch(FaultCause::Watchdog);
        }
        latched = rt.period(d, now_ns(), 0, 0.5);
    }
    let after = legsim_fmi2::testing::allocations();
    assert_eq!(after - before, 0, "allocations in 3100 periods of the loop");
    assert_eq!(latched, 0.0);
    assert_eq!(rt.stats.iterations, 3200);
    drop(rt);
    assert_eq!(writer.finish().unwrap(), 3200);
}
