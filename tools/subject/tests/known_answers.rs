//! The subject's known answers at 0.7 m/s (issue: "A subject who walks by itself"), each printing
//! its figures, on the committed gains (`subject/gains/*.json`), and the optimisation's
//! reproducibility.
//!
//! `cargo test --release -p legsim-subject --test known_answers -- --nocapture`

use legsim_subject::gait::{Evaluation, SideGait, evaluate};
use legsim_subject::optimize::{GainsFile, Settings, optimize};
use legsim_subject::walk::{WalkOptions, Walker, walk};
use neuromuscular_subject::gains;
use neuromuscular_subject::reflex::Gains;

/// Schwartz Slow's stance fraction and the tolerance of the known answer.
const STANCE: f64 = 0.62;
const STANCE_TOLERANCE: f64 = 0.05;

/// A committed gains file walked for 60 s on the walk its optimisation scored (subject, belt,
/// first stride estimate), the first 5 s left out.
fn walk_60s(json: &str, walker: Walker) -> Evaluation {
    let file: GainsFile = serde_json::from_str(json).expect("a gains file");
    let options = WalkOptions {
        duration: 60.0,
        ..file.provenance.settings.walk
    };
    assert_eq!(
        options.walker, walker,
        "the file was optimised for this walker"
    );
    evaluate(&walk(&file.gains, &options), 5.0).expect("normative data")
}

fn print_side(name: &str, s: &SideGait) {
    let h = &s.grf;
    println!(
        "{name}: {} strides of {:.3} s, stance {:.3}, GRF {:.2} BW @ {}% / valley {:.2} @ {}% / {:.2} BW @ {}%, \
         peak {:.2} BW; within 2 SD: hip {:.0} %, knee {:.0} %, ankle {:.0} % (RMS {:.1} / {:.1} / {:.1} deg)",
        s.strides,
        s.stride_time,
        s.stance_fraction,
        h.first_hump.value,
        h.first_hump.percent,
        h.valley.value,
        h.valley.percent,
        h.second_hump.value,
        h.second_hump.percent,
        s.peak_grf,
        s.angles[0].within_2sd_percent,
        s.angles[1].within_2sd_percent,
        s.angles[2].within_2sd_percent,
        s.angles[0].rms_difference,
        s.angles[1].rms_difference,
        s.angles[2].rms_difference,
    );
}

/// Stance within 5 % of Schwartz Slow's 0.62.
fn assert_slow_stance(side: &SideGait) {
    assert!(
        (side.stance_fraction - STANCE).abs() <= STANCE_TOLERANCE * STANCE,
        "stance {:.3}",
        side.stance_fraction
    );
}

fn humps_in_range(s: &SideGait) -> bool {
    let h = &s.grf;
    let inside = |v: f64| (1.0..=1.35).contains(&v);
    inside(h.first_hump.value)
        && inside(h.second_hump.value)
        && h.valley.value < h.first_hump.value
        && h.valley.value < h.second_hump.value
}

#[test]
fn able_bodied_walks_slow_normal_gait_for_a_minute() {
    let e = walk_60s(gains::ABLE_BODIED_JSON, Walker::AbleBodied);
    println!(
        "able-bodied, 0.7 m/s, 60 s: fell {:?}, drift {:.3} m, speed {:.3} m/s, stance asymmetry {:?}",
        e.fell_at, e.drift, e.mean_speed, e.stance_asymmetry
    );
    for (name, side) in ["right", "left"].iter().zip(&e.sides) {
        print_side(name, side.as_ref().expect("strides on both sides"));
    }
    assert!(e.fell_at.is_none(), "no fall");
    assert!(e.drift <= 0.3, "drift {:.3} m", e.drift);
    for side in e.sides.iter().flatten() {
        for (j, c) in side.angles.iter().enumerate() {
            assert!(
                c.within_2sd_percent >= 80.0,
                "joint {j} within 2 SD {:.0} %",
                c.within_2sd_percent
            );
        }
        assert!(
            humps_in_range(side),
            "two humps in [1.0, 1.35] BW with a valley below both: {:?}",
            side.grf
        );
        assert_slow_stance(side);
    }
}

#[test]
fn amputee_with_an_ideal_ankle_walks_for_a_minute() {
    let e = walk_60s(gains::AMPUTEE_JSON, Walker::Amputee);
    println!(
        "amputee (subject = 2), ideal ankle, 0.7 m/s, 60 s: fell {:?}, drift {:.3} m, speed {:.3} m/s, \
         stance-time asymmetry (prosthetic - intact) / mean {:?}",
        e.fell_at, e.drift, e.mean_speed, e.stance_asymmetry
    );
    for (name, side) in ["prosthetic", "intact"].iter().zip(&e.sides) {
        print_side(name, side.as_ref().expect("strides on both sides"));
    }
    assert!(e.fell_at.is_none(), "no fall");
    assert!(e.drift <= 0.3, "drift {:.3} m", e.drift);
    let prosthetic = e.sides[0].as_ref().unwrap();
    assert!(
        prosthetic.angles[2].within_2sd_percent >= 80.0,
        "prosthetic ankle within 2 SD"
    );
    assert!(
        humps_in_range(prosthetic),
        "prosthetic-side GRF humps: {:?}",
        prosthetic.grf
    );
    for side in e.sides.iter().flatten() {
        assert_slow_stance(side);
    }
}

#[test]
fn the_same_seed_gives_the_same_gains_bit_for_bit() {
    // The CI smoke of `legsim subject optimize`: a tiny budget, run twice, and another seed.
    let mut settings = Settings::paper(7);
    settings.walk.duration = 3.0;
    settings.warm_up = 1.0;
    settings.generations = 2;
    settings.population = 6;
    let run = |s: &Settings| optimize(&Gains::PUBLISHED, s, |_, _| {}).unwrap();
    let a = run(&settings);
    let b = run(&settings);
    let bits = |g: &Gains| g.values().map(f64::to_bits);
    assert_eq!(bits(&a.gains), bits(&b.gains));
    assert_eq!(
        a.provenance.cost.total.to_bits(),
        b.provenance.cost.total.to_bits()
    );
    let c = run(&Settings {
        seed: 8,
        ..settings
    });
    assert_ne!(
        bits(&a.gains),
        bits(&c.gains),
        "another seed searches elsewhere"
    );
    println!(
        "seed 7: cost {:.4} -> {:.4} in {} walks; seed 8: {:.4}",
        a.provenance.start_cost.total,
        a.provenance.cost.total,
        a.provenance.evaluations,
        c.provenance.cost.total
    );
}

/// Every committed gains file of the amputee reproduces its recorded cost: one walk of its own
/// settings (the walk, the synchronisation, the controller's set, the substep, the weights)
/// scores exactly what the search wrote (optimised gains are reproducible from their
/// provenance). Bit for bit: the walk is deterministic.
#[test]
fn committed_gains_reproduce_their_recorded_cost() {
    use legsim_subject::optimize::{GainsFile, score};
    let files = gains::ADAPTED_JSON
        .iter()
        .map(|(set, text)| (format!("adapted/{set}"), *text))
        .chain([("amputee".to_owned(), gains::AMPUTEE_JSON)]);
    for (name, text) in files {
        let file: GainsFile = serde_json::from_str(text).unwrap();
        let terms = score(&file.gains, &file.provenance.settings);
        println!("{name}: cost {:.4}", terms.total);
        assert_eq!(
            terms.total, file.provenance.cost.total,
            "{name}: the walk of its provenance scores {} (recorded {})",
            terms.total, file.provenance.cost.total
        );
    }
}
