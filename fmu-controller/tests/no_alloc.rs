//! calculate_values and do_step never touch the heap: several strides with heel strikes,
//! clamping reports, a missed stride, NaN inputs, and the FMU-state clone.

use std::fmt::{self, Write};

use impedance_controller::{Controller, paper_set};
use legsim_fmi2::testing::{CountingAllocator, allocations};
use legsim_model::{Logger, Model, Status};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Formats every message into a fixed stack buffer, like the FMI layer, and counts them.
#[derive(Default)]
struct StackLogger {
    warnings: usize,
    events: usize,
    clamping: usize,
    conditions: usize,
    longest: usize,
}

struct StackBuffer {
    bytes: [u8; 512],
    len: usize,
}

impl Write for StackBuffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.bytes.len() - self.len;
        let n = s.len().min(room);
        self.bytes[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

impl Logger for StackLogger {
    fn log(&mut self, status: Status, category: &'static str, args: fmt::Arguments<'_>) {
        let mut buf = StackBuffer {
            bytes: [0; 512],
            len: 0,
        };
        buf.write_fmt(args).unwrap();
        let text = std::str::from_utf8(&buf.bytes[..buf.len]).unwrap_or("");
        self.longest = self.longest.max(buf.len);
        match status {
            Status::Warning => self.warnings += 1,
            _ => self.events += 1,
        }
        if category == impedance_controller::LOG_CONDITIONS {
            self.conditions += 1;
        }
        if text.contains("clamped") {
            self.clamping += 1;
        }
    }
}

fn set(c: &mut Controller, vr: u32, value: f64) {
    (Controller::info().variables[vr as usize].set.unwrap())(c, value).unwrap();
}

#[test]
fn calculate_values_and_do_step_do_not_allocate() {
    use impedance_controller::vr;
    let mut c = Controller::new(None);
    paper_set("B_optimized").unwrap().apply_to(&mut c).unwrap();
    c.setup_experiment(0.0, None);
    let mut log = StackLogger::default();
    c.exit_initialization_mode(&mut log);
    let h = 0.001;
    let steps = 6500; // five strides of 1.3 s
    let heel_force = |n: usize| {
        let in_stride = n % 1300;
        let skipped = (2600..3900).contains(&n); // the third strike never comes
        if n == 4000 || n == 4001 {
            f64::NAN
        } else if in_stride < 800 && !skipped {
            650.0
        } else {
            0.0
        }
    };

    let before = allocations();
    let mut snapshot = c.clone();
    for n in 0..steps {
        let t = n as f64 * h;
        set(&mut c, vr::ANKLE_ANGLE, 0.1 * (t * 5.0).sin());
        set(&mut c, vr::ANKLE_VELOCITY, 0.5 * (t * 5.0).cos());
        set(&mut c, vr::HEEL_FORCE, heel_force(n));
        c.calculate_values(&mut log);
        let _ = (Controller::info().variables[vr::ANKLE_TORQUE as usize].get)(&c);
        let _ = c.partial_derivative(vr::ANKLE_TORQUE, vr::ANKLE_ANGLE);
        c.do_step(t, h, &mut log);
        if n == 3000 {
            snapshot = c.clone();
        }
    }
    let allocated = allocations() - before;
    assert_eq!(allocated, 0, "heap allocations in the stepping loop");
    assert!(snapshot.time() > 3.0);
    // the run exercised what it claims: 3 strikes + start, clamping, a miss, NaN warnings
    assert!(log.events >= 4, "events {}", log.events);
    assert!(log.clamping >= 8, "clamping warnings {}", log.clamping);
    assert_eq!(c.phase_state().missed_strikes, 1);
    // NaN inputs warn (two samples, at least one line each); clamping and the miss do not
    assert!(log.warnings >= 2, "warnings {}", log.warnings);
    assert!(
        log.conditions > log.clamping,
        "conditions {}",
        log.conditions
    );
    assert!(log.longest < 512, "messages fit the layer's buffer");
}

#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    let allocated = allocations() - before;
    drop(v);
    assert!(allocated >= 1);
}

#[test]
fn state_based_phase_and_blended_equilibria_do_not_allocate() {
    use impedance_controller::vr;
    let mut c = Controller::new(None);
    paper_set("A_tuned").unwrap().apply_to(&mut c).unwrap();
    set(&mut c, vr::PHASE_MODE, 1.0);
    let eq_blend = Controller::info().value_reference("eq_blend").unwrap();
    set(&mut c, eq_blend, 0.05);
    c.setup_experiment(0.0, None);
    let mut log = StackLogger::default();
    c.exit_initialization_mode(&mut log);
    let h = 0.001;
    let before = allocations();
    for n in 0..6500 {
        let t = n as f64 * h;
        let w = std::f64::consts::TAU / 1.3;
        set(&mut c, vr::ANKLE_ANGLE, 0.1 * (t * 5.0).sin());
        set(&mut c, vr::ANKLE_VELOCITY, 0.5 * (t * 5.0).cos());
        set(
            &mut c,
            vr::HEEL_FORCE,
            if n % 1300 < 800 { 650.0 } else { 0.0 },
        );
        let thigh = if n == 4000 {
            f64::NAN
        } else {
            1.65 + 0.37 * (w * t + 0.5).cos()
        };
        set(&mut c, vr::THIGH_ANGLE, thigh);
        c.calculate_values(&mut log);
        let _ = (Controller::info().variables[vr::ANKLE_TORQUE as usize].get)(&c);
        let _ = c.partial_derivative(vr::ANKLE_TORQUE, vr::THIGH_ANGLE);
        c.do_step(t, h, &mut log);
    }
    assert_eq!(
        allocations() - before,
        0,
        "heap allocations in the stepping loop"
    );
    assert!(log.events >= 4, "events {}", log.events);
}
