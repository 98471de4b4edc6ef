mod common;
use common::Sim;

#[test]
#[ignore]
fn explore_walking() {
    let k: f64 = std::env::var("K")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1500.0);
    let d: f64 = std::env::var("D")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let every: usize = std::env::var("EVERY")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let kn: f64 = std::env::var("KNEE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000.0);
    let kd: f64 = std::env::var("KNEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15.0);
    let env = |name: &str, default: f64| -> f64 {
        std::env::var(name)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let mut sim = Sim::new(&[
        ("knee_stiffness", kn),
        ("knee_damping", kd),
        ("socket_stiffness", env("SOCKK", 100_000.0)),
        ("socket_damping", env("SOCKC", 1000.0)),
    ]);
    let mut line = String::new();
    let mut kerr = 0.0f64;
    println!("gait {:?}", sim.plant.physics().gait);
    let h = 1e-3;
    let n = (6.0 * 1.3 / h) as usize;
    let bw = 68.0 * 9.81;
    let (mut peak, mut contact_prev, mut clear_min) = (0.0f64, false, 1.0f64);
    let (mut hs, mut to) = (vec![], vec![]);
    for i in 0..n {
        if std::env::var("MODE").is_ok() {
            let s = sim.get("gait_phase");
            let eq = prosthesis_plant::gait_reference::WINTER.ankle.value_at(s);
            let tq = k * (sim.get("ankle_angle") - eq) + d * sim.get("ankle_velocity");
            sim.set("ankle_torque", tq);
            sim.step(h);
        } else {
            sim.stiff_ankle_step(h, k, d);
        }
        let f = sim.get("grf_y");
        let c = f > 20.0;
        if c && !contact_prev {
            hs.push(sim.time);
        }
        if !c && contact_prev {
            to.push(sim.time);
        }
        contact_prev = c;
        if sim.time > 2.6 {
            peak = peak.max(f / bw);
            if !c {
                clear_min = clear_min.min(sim.get("foot_clearance"));
            }
        }
        if sim.time > 6.5 {
            kerr = kerr.max((sim.get("knee_angle") - sim.get("knee_reference")).abs());
        }
        if i % 13 == 0 && sim.time > 6.5 {
            line += &format!("{:.2} ", f / bw);
        }
        if i % every == 0 && sim.time > 6.5 && std::env::var("V").is_ok() {
            println!(
                "t {:.3} g {:.2} s {:.3} ank {:+.3} tq {:+6.1} knee {:+.3}/{:+.3} hip {:.4}/{:.4} heel {:7.1} toe {:7.1} gx {:7.1} int {:7.1} clr {:+.4} vx {:+.3}",
                sim.time,
                sim.get("grf_y") / bw,
                sim.get("gait_phase"),
                sim.get("ankle_angle"),
                sim.get("applied_torque"),
                sim.get("knee_angle"),
                sim.get("knee_reference"),
                sim.get("hip_height"),
                sim.get("hip_reference"),
                sim.get("heel_force"),
                sim.get("toe_force"),
                sim.get("grf_x"),
                sim.get("intact_force"),
                sim.get("foot_clearance"),
                sim.get("foot_velocity_x"),
            );
        }
    }
    println!("grf/BW every 1%: {line}\nmax knee err {kerr:.3}");
    println!("peak grf {peak:.3} BW, min swing clearance {clear_min:.4}");
    println!("heel strikes {hs:?}\ntoe offs {to:?}");
}

#[test]
#[ignore]
fn time_one_millisecond_step() {
    use legsim_model::Model;
    // WALKER=1: the walker on the VerySlow pattern.
    let walker = [("residual_limb", 1.0), ("gait_pattern", 1.0)];
    let overrides: &[(&str, f64)] = if std::env::var("WALKER").is_ok() {
        &walker
    } else {
        &[]
    };
    let mut sim = Sim::new(overrides);
    let mut log = legsim_model::VecLogger::default();
    let mut times = Vec::with_capacity(13_000);
    let mut t = 0.0;
    for _ in 0..13_000 {
        let tau = 1500.0 * sim.get("ankle_angle") + 10.0 * sim.get("ankle_velocity");
        sim.set("ankle_torque", tau);
        let start = std::time::Instant::now();
        sim.plant.do_step(t, 1e-3, &mut log);
        times.push(start.elapsed().as_nanos() as f64);
        t += 1e-3;
    }
    times.sort_by(f64::total_cmp);
    println!(
        "do_step 1 ms: median {:.2} us, p99 {:.2} us",
        times[times.len() / 2] / 1e3,
        times[times.len() * 99 / 100] / 1e3
    );
}

/// Stride-average vertical GRF of the stiff-ankle walk (strides 2..6) with the intact leg's
/// stiffness and damping from INTACT_K / INTACT_C.
#[test]
#[ignore]
fn explore_intact_leg() {
    let env = |name: &str, default: f64| -> f64 {
        std::env::var(name)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    // Further overrides as SET="name=value,name=value".
    let extra = std::env::var("SET").unwrap_or_default();
    let mut overrides: Vec<(&str, f64)> = vec![
        ("intact_stiffness", env("INTACT_K", 19_000.0)),
        ("intact_damping", env("INTACT_C", 1100.0)),
    ];
    for kv in extra.split(',').filter(|s| !s.is_empty()) {
        let (k, v) = kv.split_once('=').expect("name=value");
        overrides.push((k, v.parse().expect("number")));
    }
    let mut sim = Sim::new(&overrides);
    let bw = 68.0 * 9.81;
    let mut bins = [(0.0f64, 0.0f64, 0.0f64, 0usize); 100];
    let (mut loaded, mut events) = (true, vec![]);
    while sim.time < 6.0 * 1.3 - 1e-9 {
        sim.stiff_ankle_step(1e-3, 1500.0, 10.0);
        let on = sim.get("grf_y") > 20.0;
        if on != loaded {
            events.push((on, sim.time));
            loaded = on;
        }
        if sim.time > 2.0 * 1.3 {
            let b = ((sim.get("gait_phase") * 100.0) as usize).min(99);
            bins[b].0 += sim.get("grf_y") / bw;
            bins[b].1 += sim.get("intact_force") / bw;
            bins[b].2 += sim.get("hip_height") - sim.get("hip_reference");
            if b.is_multiple_of(5)
                && std::env::var("PARTS").is_ok()
                && sim.time > 5.0 * 1.3
                && sim.time < 6.0 * 1.3
            {
                println!(
                    "s {:.3} sock {:+.4} clr {:+.4} kerr {:+.4} ktq {:+.1} ank {:+.3} foot {:+.3} heel {:.0} toe {:.0}",
                    sim.get("gait_phase"),
                    sim.get("socket_compression"),
                    sim.get("foot_clearance"),
                    sim.get("knee_angle") - sim.get("knee_reference"),
                    sim.get("knee_torque"),
                    sim.get("ankle_angle"),
                    sim.get("foot_angle"),
                    sim.get("heel_force"),
                    sim.get("toe_force"),
                );
            }
            bins[b].3 += 1;
        }
    }
    let avg: Vec<f64> = bins.iter().map(|b| b.0 / b.3 as f64).collect();
    let mut line = String::new();
    for (i, b) in bins.iter().enumerate() {
        if i % 2 == 0 {
            line += &format!(
                "{i:3}: grf {:.2} intact {:.2} dy {:+.4}\n",
                b.0 / b.3 as f64,
                b.1 / b.3 as f64,
                b.2 / b.3 as f64
            );
        }
    }
    println!("{line}");
    let strikes: Vec<f64> = events.iter().filter(|e| e.0).map(|e| e.1).collect();
    let offs: Vec<f64> = events.iter().filter(|e| !e.0).map(|e| e.1).collect();
    if let (Some(&hs), Some(&to)) = (
        strikes.iter().rev().nth(1),
        offs.iter()
            .rev()
            .find(|&&t| t > strikes[strikes.len().saturating_sub(2)]),
    ) {
        println!(
            "last strikes {:?} stance fraction {:.4}, strike at phase {:.4}",
            &strikes[strikes.len().saturating_sub(2)..],
            (to - hs) / 1.3,
            (hs / 1.3).fract()
        );
    }
    let argmax = |r: std::ops::Range<usize>| r.max_by(|&a, &b| avg[a].total_cmp(&avg[b])).unwrap();
    let p1 = argmax(0..30);
    let p2 = argmax(30..62);
    let v = (p1..=p2)
        .min_by(|&a, &b| avg[a].total_cmp(&avg[b]))
        .unwrap();
    println!(
        "hump {:.3} @ {p1}, valley {:.3} @ {v}, hump {:.3} @ {p2}",
        avg[p1], avg[v], avg[p2]
    );
}

/// Geometric hip height of the nominal limb (knee reference, Winter's ankle) over the stride
/// vs the hip reference.
#[test]
#[ignore]
fn explore_hip_geometry() {
    use prosthesis_plant::dynamics::{ChainKinematics, NDOF};
    use prosthesis_plant::gait_reference::WINTER;
    let sim = Sim::new(&[]);
    let p = sim.plant.physics();
    let h = |s: f64, ankle: f64| {
        let m = p.gait.motion_at(s.rem_euclid(1.0));
        let q = [0.0, m.knee.value, ankle, m.thigh.value, 0.0];
        let k = ChainKinematics::new(&p.chain(), &q, &[0.0; NDOF]);
        (
            -k.heel.position[1].min(k.toe.position[1]),
            m.hip_height.value,
        )
    };
    for i in (0..100).step_by(2) {
        let s = i as f64 / 100.0;
        let (own, r) = h(s, WINTER.ankle.value_at(s));
        let (stiff, _) = h(s, 0.0);
        let (other, _) = h(s + 0.5, WINTER.ankle.value_at((s + 0.5) % 1.0));
        println!(
            "{i:3} ref {r:.4} own {own:.4} stiff {stiff:.4} other {other:.4} max-ref {:+.4}",
            own.max(other) - r
        );
    }
}
