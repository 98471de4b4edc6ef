//! The neuromuscular amputee (`subject = 2`) with an ideal biological ankle: a test harness
//! plays Schwartz Slow's ankle moment times the body mass plus a stiff PD on Schwartz Slow's
//! ankle angle, both over the plant's `gait_phase` (not a mode of the paper's controller).
//!
//! `cargo test --release -p prosthesis-plant --test amputee -- --ignored --nocapture` (with the
//! paper's controller instead: `legsim subject walk --controller-set B ...`).

mod common;

use common::Sim;
use prosthesis_plant::gait_reference::{Pattern, SCHWARTZ_SLOW_ANKLE_MOMENT};
use prosthesis_plant::walker::nominal_ankle_torque;

const H: f64 = 1e-3;
const MASS: f64 = 68.0;

/// The ideal ankle's torque at the plant's outputs (plantarflexor positive): the plant's
/// nominal biological ankle on Schwartz Slow (its moment times the body mass, 600 N m/rad and
/// 6 N m s/rad about its angle).
fn ideal_ankle(sim: &Sim) -> f64 {
    nominal_ankle_torque(
        Pattern::SchwartzSlow,
        MASS,
        sim.get("gait_phase"),
        sim.get("ankle_angle"),
        sim.get("ankle_velocity"),
    )
}

#[test]
#[ignore]
fn explore_amputee() {
    let secs: f64 = std::env::var("SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let stride: f64 = std::env::var("STRIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.3);
    let pattern: f64 = std::env::var("PATTERN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    let knee_k: f64 = std::env::var("KNEE_K")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000.0);
    let knee_d: f64 = std::env::var("KNEE_D")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15.0);
    let mode: u32 = std::env::var("ANKLE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let quiet = std::env::var("QUIET").is_ok();
    let mut sim = Sim::new(&[
        ("subject", 2.0),
        ("stride_period", stride),
        ("gait_pattern", pattern),
        ("knee_stiffness", knee_k),
        ("knee_damping", knee_d),
    ]);
    let n = (secs / H) as usize;
    for k in 0..n {
        let tau = match mode {
            0 => ideal_ankle(&sim),
            1 => 300.0 * sim.get("ankle_angle") + 5.0 * sim.get("ankle_velocity"),
            _ => MASS * SCHWARTZ_SLOW_ANKLE_MOMENT.value_at(sim.get("gait_phase")),
        };
        sim.set("ankle_torque", tau);
        let status = legsim_model::Model::do_step(&mut sim.plant, sim.time, H, &mut sim.log);
        if status != legsim_model::Status::Ok {
            println!("stopped at {:.3}: {:?}", sim.time, sim.log.messages);
            break;
        }
        sim.time += H;
        if k + 1 == n {
            println!("walked {secs} s");
        }
        if k % 50 == 0 && !quiet {
            println!(
                "t {:5.2} x {:6.3} y {:5.3} pitch {:5.1} phase {:4.2} | P hip {:6.1} knee {:5.1} ank {:6.1} grf {:5.0} | I hip {:6.1} knee {:5.1} ank {:6.1} grf {:5.0} | v {:4.2} tau {:6.1}",
                sim.time,
                sim.get("hip_x"),
                sim.get("hip_height"),
                sim.get("trunk_pitch").to_degrees(),
                sim.get("gait_phase"),
                sim.get("hip_angle").to_degrees(),
                sim.get("knee_angle").to_degrees(),
                sim.get("ankle_angle").to_degrees(),
                sim.get("grf_y"),
                sim.get("intact_hip_angle").to_degrees(),
                sim.get("intact_knee_angle").to_degrees(),
                sim.get("intact_ankle_angle").to_degrees(),
                sim.get("intact_grf_y"),
                sim.get("walking_speed"),
                tau,
            );
        }
    }
}

/// The gains as FMI parameters: they start at the committed amputee gains, and a set one is the
/// one the subject walks with.
#[test]
fn the_gain_parameters_start_at_the_committed_gains_and_reach_the_subject() {
    use neuromuscular_subject::reflex::Gains;
    let committed = neuromuscular_subject::gains::amputee().values();
    let sim = Sim::new(&[("subject", 2.0)]);
    for (name, value) in Gains::PARAMETER_NAMES.iter().zip(committed) {
        assert_eq!(sim.get(name), value, "{name}");
    }
    let walker_gains = |sim: &Sim| sim.plant.amputee().unwrap().walker().subject.gains;
    assert_eq!(walker_gains(&sim).values(), committed);
    let doubled = 2.0 * committed[3];
    let sim = Sim::new(&[("subject", 2.0), (Gains::PARAMETER_NAMES[3], doubled)]);
    assert_eq!(walker_gains(&sim).values()[3], doubled);
    assert_eq!(walker_gains(&sim).values()[4], committed[4]);
}
