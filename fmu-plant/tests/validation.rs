//! Physical validation of the plant through the `Model` trait.
mod common;

use common::Sim;
use legsim_model::{Causality, Model};
use prosthesis_plant::Plant;

const G: f64 = 9.81;
const MASS: f64 = 68.0;
const HEIGHT: f64 = 1.70;
const STRIDE: f64 = 1.3;
const BELT: f64 = 0.7;

/// The hanging foot: no contact, limb held, friction, damping and the range-of-motion stops
/// off (the free foot hangs 65 deg plantarflexed, past the stop).
fn hanging(deflection: f64) -> Sim {
    Sim::new(&[
        ("rig", 2.0),
        ("initial_ankle_angle", deflection),
        ("actuator_viscous_friction", 0.0),
        ("actuator_coulomb_friction", 0.0),
        ("stop_stiffness", 0.0),
    ])
}

/// Compound pendulum about the ankle: foot (Winter's mass fraction and radius of gyration,
/// gait2d's COM point scaled to the height) plus the reflected inertia.
fn analytic_period(reflected_inertia: f64) -> f64 {
    let m = 0.0145 * MASS;
    let k = HEIGHT / 1.8;
    let r = (0.0768f64 * k).hypot(0.0351 * k);
    let i_com = m * (0.475 * 0.152 * HEIGHT).powi(2);
    let inertia = i_com + m * r * r + reflected_inertia;
    2.0 * std::f64::consts::PI * (inertia / (m * G * r)).sqrt()
}

fn upward_crossing_times(sim: &mut Sim, duration: f64, h: f64) -> Vec<f64> {
    let eq = sim.plant.physics().hanging_equilibrium();
    let mut prev = sim.get("ankle_angle") - eq;
    let mut times = vec![];
    while sim.time < duration {
        sim.step(h);
        let x = sim.get("ankle_angle") - eq;
        if prev < 0.0 && x >= 0.0 {
            times.push(sim.time - h * x / (x - prev));
        }
        prev = x;
    }
    times
}

#[test]
fn hanging_foot_swings_with_the_compound_pendulum_period() {
    let mut sim = hanging(0.05);
    let t = upward_crossing_times(&mut sim, 8.0, 1e-3);
    assert!(t.len() >= 3, "too few oscillations: {t:?}");
    let period = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let expected = analytic_period(0.05);
    let err = (period / expected - 1.0).abs();
    println!(
        "pendulum period {period:.5} s, analytic {expected:.5} s, error {:.4} %",
        100.0 * err
    );
    assert!(err < 0.01);
}

#[test]
fn hanging_foot_conserves_energy_without_damping() {
    let mut sim = hanging(0.3);
    let e0 = sim.plant.mechanical_energy();
    let mut rest = hanging(0.0);
    let swing = e0 - rest.plant.mechanical_energy();
    rest.step(1e-3);
    let mut worst: f64 = 0.0;
    while sim.time < 10.0 {
        sim.step(1e-3);
        worst = worst.max((sim.plant.mechanical_energy() - e0).abs());
    }
    println!(
        "energy drift over 10 s: {:.3e} J = {:.4} % of the swing energy {swing:.4} J ({:.2e} of the total {e0:.4} J)",
        worst,
        100.0 * worst / swing,
        worst / e0.abs()
    );
    assert!(worst / swing < 1e-3);
}

/// The new thigh DOF and its mass properties: with `residual_limb = 1` the hanging rig's thigh
/// swings from the fixed hip with the (locked-knee) shank and the foot, a free double pendulum
/// started from a deflected foot. No damping or friction: the mechanical energy (thigh, shank,
/// foot, rotor) must stay constant to the integrator's O(h) error.
#[test]
fn free_thigh_double_pendulum_conserves_energy() {
    let mut sim = Sim::new(&[
        ("rig", 2.0),
        ("residual_limb", 1.0),
        ("initial_ankle_angle", 0.8),
        ("actuator_viscous_friction", 0.0),
        ("actuator_coulomb_friction", 0.0),
        ("stop_stiffness", 0.0),
    ]);
    assert!(sim.plant.physics().thigh_is_free());
    let e0 = sim.plant.mechanical_energy();
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let (mut thigh_lo, mut thigh_hi) = (f64::MAX, f64::MIN);
    for _ in 0..10_000 {
        sim.step(1e-3);
        let e = sim.plant.mechanical_energy();
        lo = lo.min(e);
        hi = hi.max(e);
        let t = sim.get("thigh_angle");
        thigh_lo = thigh_lo.min(t);
        thigh_hi = thigh_hi.max(t);
    }
    // The swing energy: the energy above the hanging equilibrium at rest.
    let mut rest = Sim::new(&[
        ("rig", 2.0),
        ("residual_limb", 1.0),
        ("stop_stiffness", 0.0),
    ]);
    let e_rest = rest.plant.mechanical_energy();
    rest.step(1e-3);
    let swing = e0 - e_rest;
    println!(
        "free thigh: thigh swings {:.2}..{:.2} deg; energy drift {:.3e} J = {:.4} % of the swing energy {swing:.4} J",
        thigh_lo.to_degrees(),
        thigh_hi.to_degrees(),
        hi - lo,
        100.0 * (hi - lo) / swing
    );
    assert!(thigh_hi - thigh_lo > 0.02, "the thigh moves");
    assert!((hi - lo) < 1e-3 * swing, "drift {} of {swing}", hi - lo);
}

#[test]
fn quiet_standing_carries_the_supported_weight() {
    let mut sim = Sim::new(&[("rig", 1.0)]);
    let (mut sum, mut n) = (0.0, 0);
    while sim.time < 3.0 {
        sim.step(1e-3);
        if sim.time > 2.5 {
            sum += sim.get("grf_y");
            n += 1;
        }
    }
    let supported = (1.0 - 0.5) * MASS * G;
    let grf = sum / n as f64;
    println!("standing grf_y {grf:.2} N vs supported weight {supported:.2} N");
    assert!((grf / supported - 1.0).abs() < 0.02);
    assert!(sim.get("grf_x").abs() < 0.02 * supported);
}

/// Heel strikes and toe offs by a 20 N threshold on the vertical GRF, plus the other
/// measurements of a stiff-ankle walk.
struct Walk {
    strikes: Vec<f64>,
    toe_offs: Vec<f64>,
    flat_speed: Vec<f64>,
    peak_grf: f64,
    ankle: Vec<f64>,
}

const STIFF_K: f64 = 1500.0;
const STIFF_D: f64 = 10.0;

fn stiff_ankle_walk(strides: f64, h: f64) -> Walk {
    let mut sim = Sim::new(&[]);
    let mut w = Walk {
        strikes: vec![],
        toe_offs: vec![],
        flat_speed: vec![],
        peak_grf: 0.0,
        ankle: vec![],
    };
    let mut loaded = sim.get("grf_y") > 20.0;
    while sim.time < strides * STRIDE - 1e-9 {
        sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
        let f = sim.get("grf_y");
        if (f > 20.0) != loaded {
            if loaded {
                w.toe_offs.push(sim.time);
            } else {
                w.strikes.push(sim.time);
            }
            loaded = !loaded;
        }
        if sim.time > STRIDE {
            w.peak_grf = w.peak_grf.max(f / (MASS * G));
            if sim.get("heel_force") > 50.0 && sim.get("toe_force") > 50.0 {
                w.flat_speed.push(sim.get("foot_velocity_x"));
            }
        }
        w.ankle.push(sim.get("ankle_angle"));
    }
    w
}

#[test]
fn stiff_ankle_walk_has_one_stance_per_stride_moving_with_the_belt() {
    let w = stiff_ankle_walk(4.0, 1e-3);
    // Strides 2 to 4 (the first settles), each window opening a quarter stride before its
    // reference heel strike: exactly one heel strike and one toe off in each.
    let after = |v: &[f64]| {
        v.iter()
            .copied()
            .filter(|&t| t > 0.75 * STRIDE && t < 3.75 * STRIDE)
            .collect::<Vec<_>>()
    };
    let (strikes, toe_offs) = (after(&w.strikes), after(&w.toe_offs));
    println!("heel strikes {strikes:?}\ntoe offs {toe_offs:?}");
    assert_eq!(strikes.len(), 3, "heel strikes {strikes:?}");
    assert_eq!(toe_offs.len(), 3, "toe offs {toe_offs:?}");
    for k in 0..2 {
        let period = strikes[k + 1] - strikes[k];
        assert!((period - STRIDE).abs() < 0.01, "stride {period}");
        let stance = (toe_offs[k] - strikes[k]) / STRIDE;
        let winter = 42.0 / 69.0;
        println!(
            "stance fraction {stance:.4} (Winter {winter:.4}, {:+.2} % relative)",
            100.0 * (stance / winter - 1.0)
        );
        // Within 5 % of the reference, relative (the credible-plant issue's limit for the
        // walker's stance fraction; the older 3 % held until the knee got its extension stop:
        // Winter's knee, which the knee controller tracks, reaches -2.7 deg in terminal swing,
        // the prosthetic knee stops at 0, the foot comes down about 8 mm lower and 2.6 % of a
        // stride early: 0.6308, +3.6 %).
        assert!((stance / winter - 1.0).abs() < 0.05, "stance {stance}");
    }
    let speed = w.flat_speed.iter().sum::<f64>() / w.flat_speed.len() as f64;
    println!(
        "foot speed in flat stance {speed:.4} m/s over {} samples; peak grf {:.3} BW",
        w.flat_speed.len(),
        w.peak_grf
    );
    assert!(w.flat_speed.len() > 100);
    assert!((speed / -BELT - 1.0).abs() < 0.02);
    assert!(w.peak_grf > 1.0 && w.peak_grf < 2.0, "peak {}", w.peak_grf);
}

#[test]
fn halving_the_communication_step_changes_the_ankle_little() {
    let coarse = stiff_ankle_walk(2.0, 1e-3);
    let fine = stiff_ankle_walk(2.0, 5e-4);
    let n = coarse.ankle.len().min(fine.ankle.len() / 2);
    let (mut sq, mut lo, mut hi) = (0.0, f64::MAX, f64::MIN);
    for i in 0..n {
        let (a, b) = (coarse.ankle[i], fine.ankle[2 * i + 1]);
        sq += (a - b) * (a - b);
        lo = lo.min(a);
        hi = hi.max(a);
    }
    let rms = (sq / n as f64).sqrt();
    println!(
        "ankle RMS difference {rms:.3e} rad over range {:.4} rad: {:.3} %",
        hi - lo,
        100.0 * rms / (hi - lo)
    );
    assert!(rms < 0.01 * (hi - lo));
}

#[test]
fn outputs_have_no_direct_feedthrough_and_known_units() {
    const UNITS: [&str; 18] = [
        "A",
        "V",
        "J",
        "Ohm",
        "N.m/A",
        "rad",
        "rad/s",
        "N",
        "N.m",
        "W",
        "m",
        "m/s",
        "kg",
        "s",
        "kg.m2",
        "1/s",
        "N.m/rad",
        "N.m.s/rad",
    ];
    let info = Plant::info();
    for (i, v) in info.variables.iter().enumerate() {
        if v.causality == Causality::Output {
            assert!(v.depends_on.is_empty(), "{}", v.name);
        }
        if let Some(u) = v.unit {
            assert!(UNITS.contains(&u), "{}: {u}", v.name);
        }
        assert_eq!(
            info.value_reference(v.name),
            Some(i as u32),
            "duplicate {}",
            v.name
        );
    }
    for name in [
        "ankle_torque",
        "ankle_angle",
        "ankle_velocity",
        "heel_force",
        "toe_force",
        "grf_x",
        "grf_y",
        "ankle_power",
        "applied_torque",
        "foot_clearance",
        "gait_phase",
        "belt_speed",
        "body_mass",
        "body_height",
        "stride_period",
        "limb_length_offset",
    ] {
        assert!(info.value_reference(name).is_some(), "missing {name}");
    }
}

/// The directional derivatives are the structural zeros, and they are true: in mid-stance of
/// a stiff-ankle walk, a 100 N.m change of the torque command moves no output until the
/// next step, and the same change does move the outputs after one step.
#[test]
fn directional_derivatives_are_the_true_zero_feedthrough() {
    let info = Plant::info();
    assert!(info.provides_directional_derivative);
    let mut sim = Sim::new(&[]);
    while sim.time < 0.3 * STRIDE {
        sim.stiff_ankle_step(1e-3, 1500.0, 10.0);
    }
    let outputs: Vec<u32> = (0..info.variables.len() as u32)
        .filter(|&vr| info.variables[vr as usize].causality == Causality::Output)
        .collect();
    let input = info.value_reference("ankle_torque").unwrap();
    let read = |sim: &Sim| -> Vec<f64> {
        outputs
            .iter()
            .map(|&vr| (info.variables[vr as usize].get)(&sim.plant))
            .collect()
    };
    let before = read(&sim);
    let torque = sim.get("ankle_torque");
    sim.set("ankle_torque", torque + 100.0);
    assert_eq!(
        read(&sim),
        before,
        "an output moved with the input at the same instant"
    );
    for &vr in &outputs {
        assert_eq!(sim.plant.partial_derivative(vr, input), Some(0.0));
    }
    let parameter = info.value_reference("body_mass").unwrap();
    assert_eq!(sim.plant.partial_derivative(outputs[0], parameter), None);
    let mut unchanged = sim.clone_sim();
    unchanged.set("ankle_torque", torque);
    sim.step(1e-3);
    unchanged.step(1e-3);
    let moved = read(&sim)
        .iter()
        .zip(read(&unchanged))
        .filter(|(a, b)| *a != b)
        .count();
    assert!(moved > 0, "the torque command has no effect after a step");
}

#[test]
fn ankle_power_and_torque_follow_the_contract_signs() {
    // A plantarflexor command on the hanging foot decreases the ankle angle.
    let mut sim = hanging(0.0);
    sim.set("ankle_torque", 5.0);
    for _ in 0..100 {
        sim.step(1e-3);
    }
    assert!(sim.get("ankle_velocity") < 0.0);
    assert!(sim.get("applied_torque") > 0.0);
    let p = sim.get("ankle_power");
    assert!((p + sim.get("applied_torque") * sim.get("ankle_velocity")).abs() < 1e-12);
    assert!(
        p > 0.0,
        "a plantarflexor torque plantarflexing generates power"
    );
}

#[test]
fn gait_phase_starts_at_zero_and_wraps_once_per_stride() {
    let mut sim = Sim::new(&[]);
    assert_eq!(sim.get("gait_phase"), 0.0);
    for _ in 0..650 {
        sim.step(1e-3);
    }
    assert!((sim.get("gait_phase") - 0.5).abs() < 1e-6);
    for _ in 0..650 {
        sim.step(1e-3);
    }
    assert!(sim.get("gait_phase") < 1e-6 || sim.get("gait_phase") > 1.0 - 1e-6);
}

#[test]
fn state_round_trips_through_serde_and_clone() {
    let mut sim = Sim::new(&[]);
    for _ in 0..300 {
        sim.stiff_ankle_step(1e-3, STIFF_K, STIFF_D);
    }
    let json = serde_json::to_string(&sim.plant).unwrap();
    let mut restored: Plant = serde_json::from_str(&json).unwrap();
    let mut cloned = sim.plant.clone();
    let mut log = legsim_model::VecLogger::default();
    let t = sim.time;
    sim.step(1e-3);
    restored.do_step(t, 1e-3, &mut log);
    cloned.do_step(t, 1e-3, &mut log);
    let vr = Plant::info().value_reference("ankle_angle").unwrap() as usize;
    let get = Plant::info().variables[vr].get;
    assert_eq!(get(&sim.plant), get(&cloned));
    // JSON keeps f64 to the last digit or so; the state must come back to that precision.
    assert!((get(&sim.plant) - get(&restored)).abs() < 1e-9);
}

#[test]
fn stiff_ankle_stance_grf_has_two_humps_and_a_valley() {
    // Stride average of grf_y over strides 2..4 in 1 % bins.
    let mut sim = Sim::new(&[]);
    let mut bins = [(0.0f64, 0usize); 100];
    while sim.time < 4.0 * STRIDE - 1e-9 {
        sim.stiff_ankle_step(1e-3, STIFF_K, STIFF_D);
        if sim.time > STRIDE {
            let b = ((sim.get("gait_phase") * 100.0) as usize).min(99);
            bins[b].0 += sim.get("grf_y") / (MASS * G);
            bins[b].1 += 1;
        }
    }
    let avg: Vec<f64> = bins.iter().map(|(s, n)| s / *n as f64).collect();
    let argmax = |r: std::ops::Range<usize>| r.max_by(|&a, &b| avg[a].total_cmp(&avg[b])).unwrap();
    let p1 = argmax(0..30);
    let p2 = argmax(30..62);
    let v = (p1..=p2)
        .min_by(|&a, &b| avg[a].total_cmp(&avg[b]))
        .unwrap();
    println!(
        "stride-average grf_y: peak {:.3} BW at {p1} %, valley {:.3} at {v} %, peak {:.3} at {p2} %",
        avg[p1], avg[v], avg[p2]
    );
    assert!(v > p1 && v < p2, "no valley between the humps");
    // Two humps above body weight with a mid-stance valley below both (Winter at 1.43 m/s:
    // about 1.1-1.2 BW humps at 12 % and 48 %, valley 0.7 BW; this stride is slower, 1.3 s
    // instead of 0.99 s, so the body's vertical accelerations and the valley's depth are
    // smaller). The model: 1.28 BW at 7 %, valley 0.87, 1.15 BW at 46 % (README, "Vertical
    // ground reaction"); the loading hump is the one above the normative value.
    assert!(avg[v] < avg[p1] - 0.15 && avg[v] < avg[p2] - 0.15);
    assert!(avg[v] > 0.6 && avg[v] < 0.95, "valley {}", avg[v]);
    assert!(
        (1.05..=1.35).contains(&avg[p1]) && (1.05..=1.25).contains(&avg[p2]),
        "peaks {} {}",
        avg[p1],
        avg[p2]
    );
    assert!(p1 <= 15 && p2 >= 40, "hump phases {p1} {p2}");
}

#[test]
fn stride_period_is_tunable_with_a_continuous_phase() {
    // Two strides at 1.3 s, then 1.1 s mid-stance: the phase keeps its value and advances at
    // the new rate; the walk goes on with one heel strike per new stride.
    let mut sim = Sim::new(&[]);
    let h = 1e-3;
    while sim.time < 2.3 * STRIDE - 1e-9 {
        sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
    }
    let before = sim.get("gait_phase");
    sim.set("stride_period", 1.1);
    assert_eq!(
        sim.get("gait_phase"),
        before,
        "setting the period moves the phase"
    );
    sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
    let rate = (sim.get("gait_phase") - before) / h;
    assert!((rate - 1.0 / 1.1).abs() < 1e-6, "phase rate {rate}");
    let (mut wraps, mut strikes) = (vec![], vec![]);
    let (mut prev, mut loaded) = (sim.get("gait_phase"), true);
    let end = sim.time + 4.0 * 1.1;
    while sim.time < end {
        sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
        let s = sim.get("gait_phase");
        if s < prev {
            wraps.push(sim.time);
        }
        prev = s;
        let on = sim.get("grf_y") > 20.0;
        if on && !loaded {
            strikes.push(sim.time);
        }
        loaded = on;
    }
    println!("phase wraps {wraps:?}\nheel strikes {strikes:?}");
    assert_eq!(wraps.len(), 4);
    for w in wraps.windows(2) {
        assert!((w[1] - w[0] - 1.1).abs() < 2e-3, "wraps {wraps:?}");
    }
    // Heel strikes settle onto the new stride (the gait's scaling follows within a stride).
    assert!(strikes.len() >= 3, "heel strikes {strikes:?}");
    let last = &strikes[strikes.len() - 2..];
    assert!(
        (last[1] - last[0] - 1.1).abs() < 0.02,
        "heel strikes {strikes:?}"
    );
}

#[test]
fn belt_speed_is_tunable_and_the_stance_foot_follows_the_new_belt() {
    // One stride at 0.7 m/s, then 0.9 m/s: after two strides of adaptation (the gait shape's
    // lag is one stride) the flat stance foot moves with the new belt.
    let mut sim = Sim::new(&[]);
    let h = 1e-3;
    while sim.time < STRIDE - 1e-9 {
        sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
    }
    sim.set("belt_speed", 0.9);
    let mut flat = vec![];
    while sim.time < 5.0 * STRIDE - 1e-9 {
        sim.stiff_ankle_step(h, STIFF_K, STIFF_D);
        if sim.time > 3.0 * STRIDE && sim.get("heel_force") > 50.0 && sim.get("toe_force") > 50.0 {
            flat.push(sim.get("foot_velocity_x"));
        }
    }
    let speed = flat.iter().sum::<f64>() / flat.len() as f64;
    println!(
        "after 0.7 -> 0.9 m/s: foot speed in flat stance {speed:.4} m/s over {} samples",
        flat.len()
    );
    assert!(flat.len() > 100);
    assert!((speed / -0.9 - 1.0).abs() < 0.02, "foot speed {speed}");
}
