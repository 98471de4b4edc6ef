//! `do_step` must not touch the heap.
mod common;

use common::Sim;
use legsim_fmi2::testing::{CountingAllocator, allocations};

// Counts per thread, so the harness's other threads (output capture) do not count.
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn do_step_is_heap_free() {
    heap_free(&[]);
}

/// The walker (thigh and hip x as DOFs, the hip drive's feedforward evaluated every substep).
#[test]
fn walker_do_step_is_heap_free() {
    heap_free(&[("residual_limb", 1.0), ("gait_pattern", 1.0)]);
}

/// The neuromuscular amputee (subject = 2): body, units, delays and reflexes every substep.
#[test]
fn neuromuscular_subject_do_step_is_heap_free() {
    use legsim_model::Model;
    let mut sim = Sim::new(&[("subject", 2.0)]);
    sim.step(1e-3);
    let mut log = legsim_model::VecLogger::default();
    let mut plant = sim.plant.clone();
    let before = allocations();
    let mut t = sim.time;
    for i in 0..1000 {
        let h = if i % 3 == 0 { 7e-4 } else { 1e-3 };
        assert_eq!(
            plant.do_step(t, h, &mut log),
            legsim_model::Status::Ok,
            "{:?}",
            log.messages
        );
        t += h;
    }
    let after = allocations();
    assert_eq!(after - before, 0, "do_step allocated");
    std::hint::black_box(plant);
}

fn heap_free(overrides: &[(&str, f64)]) {
    use legsim_model::Model;
    let mut sim = Sim::new(overrides);
    sim.step(1e-3);
    let mut log = legsim_model::VecLogger::default();
    let mut plant = sim.plant.clone();
    let before = allocations();
    let mut t = sim.time;
    for i in 0..1500 {
        // Vary the step size too: any h is split into substeps.
        let h = if i % 3 == 0 { 7e-4 } else { 1e-3 };
        assert_eq!(plant.do_step(t, h, &mut log), legsim_model::Status::Ok);
        t += h;
    }
    let copy = plant.clone();
    let after = allocations();
    assert_eq!(after - before, 0, "do_step allocated");
    std::hint::black_box(copy);
}
