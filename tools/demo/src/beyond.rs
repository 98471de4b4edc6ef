//! The features beyond the paper in the demo. Each runs as a variant of a tuned set with one
//! controller parameter switched on (both are off by default, so the paper's runs stay the
//! reference), and each gets a line in the findings table:
//! - smooth equilibrium transitions (`eq_blend`): the torque jumps of findings 5 shrink, the
//!   rest of the gait cycle stays within [`BLEND_TOLERANCE`];
//! - the state-based phase (`phase_mode = 1`, the thigh's phase portrait): it tracks the true
//!   gait phase. The demo walks at one stride period, where the time-based phase is right by
//!   construction; the change of stride period within a run, where it is not, is
//!   `tools/legsim/tests/state_phase.rs`.

use std::collections::BTreeMap;

use legsim_gait::{Columns as _, GaitCycle, POINTS, Table, col};

use super::findings::{Draft, Finding, JUMP_THRESHOLD, Number, Summaries};

/// A tuned set run with one controller parameter changed.
pub struct Variant {
    /// Results file `results_<name>.csv`, key in `summary.json`.
    pub name: &'static str,
    /// The tuned set the variant starts from.
    pub set: &'static str,
    /// The controller parameter it changes, `INSTANCE.NAME=VALUE`.
    pub param: &'static str,
}

/// Blend width of the demo's smooth equilibrium transitions, in gait phase: 12 % of the
/// stride, ±6 % around each switch. A narrower blend (0.04, ±2 %) still puts most of the
/// change inside the jump index's 3 % window, so the index would hardly move although the
/// largest 1 ms change shrinks ~30-fold (fmu-controller/tests/eq_blend.rs).
pub const EQ_BLEND_WIDTH: f64 = 0.12;
/// The `--param` of the blended variants ([`EQ_BLEND_WIDTH`]).
pub const EQ_BLEND: &str = "controller.eq_blend=0.12";
/// Half-width (in % of the cycle) around a switch that the blend may change freely: the blend
/// (±6 %), the jump index's window (±1.5 %) and one percent of phase slack.
const BLEND_WINDOW: f64 = EQ_BLEND_WIDTH * 50.0 + 2.5;
/// Largest change of the mean torque outside the blend windows, as a fraction of the set's
/// torque range, for the rest of the cycle to count as unchanged.
pub const BLEND_TOLERANCE: f64 = 0.05;
/// A jump counts as shrunk when its index falls at least by this factor.
const SHRINK: f64 = 2.0;
/// RMS phase error (fraction of a stride) within which the state-based phase tracks the gait.
pub const PHASE_TOLERANCE: f64 = 0.03;

/// The variant runs of the demo, in the order of `summary.json`.
pub const VARIANTS: [Variant; 3] = [
    Variant {
        name: "A_eq_blend",
        set: "A",
        param: EQ_BLEND,
    },
    Variant {
        name: "B_eq_blend",
        set: "B",
        param: EQ_BLEND,
    },
    Variant {
        name: "B_phase_mode",
        set: "B",
        param: "controller.phase_mode=1",
    },
];

/// The variants whose base set is among `sets`.
pub fn variants_of(sets: &[String]) -> impl Iterator<Item = &'static Variant> + '_ {
    VARIANTS.iter().filter(|v| sets.iter().any(|s| s == v.set))
}

/// RMS of the controller's phase minus the gait's (wrapped to ±1/2) over the last
/// `average_last` complete strides; `None` without the columns or a complete stride. The
/// gait's phase is each stride's own time from heel strike to heel strike (as the gait cycle
/// is resampled, [`legsim_gait::resample`]): the plant's `gait_phase` is that on the prescribed
/// limb and a prediction from the previous stride on the neuromuscular subject.
pub fn phase_rms(table: &Table, average_last: usize) -> Option<f64> {
    let gait = table.column(col::GAIT_PHASE)?;
    let estimate = table.column(col::CONTROLLER_PHASE)?;
    let strides = legsim_gait::complete_strides(gait);
    let used = &strides[strides.len().saturating_sub(average_last)..];
    let errors: Vec<f64> = used
        .iter()
        .flat_map(|s| {
            let span = (s.end - s.start) as f64;
            (s.start..s.end).map(move |i| {
                let d = estimate[i] - (i - s.start) as f64 / span;
                d - d.round()
            })
        })
        .collect();
    if errors.is_empty() {
        return None;
    }
    let mean_square = errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64;
    Some(mean_square.sqrt())
}

/// Largest |difference| of the mean torque of `a` and `b` outside ±[`BLEND_WINDOW`] around the
/// `switches` (in %), over the torque range of `a`.
fn change_outside(a: &GaitCycle, b: &GaitCycle, switches: &[f64]) -> f64 {
    let (ta, tb) = (&a.torque.mean, &b.torque.mean);
    let range = ta.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - ta.iter().copied().fold(f64::INFINITY, f64::min);
    let largest = (0..POINTS)
        .filter(|&p| switches.iter().all(|s| (p as f64 - s).abs() > BLEND_WINDOW))
        .map(|p| (ta[p] - tb[p]).abs())
        .fold(0.0, f64::max);
    largest / range
}

fn number(quantity: &str, unit: &'static str, values: &[(&str, Option<f64>)]) -> Number {
    Number {
        quantity: quantity.into(),
        unit,
        values: values
            .iter()
            .filter_map(|(k, v)| v.map(|v| (k.to_string(), v)))
            .collect(),
    }
}

/// Finding 8: the blend removes the abrupt torque changes of finding 5 and nothing else.
pub fn smooth_transitions(
    sets: &Summaries,
    variants: &Summaries,
    cycles: &BTreeMap<String, GaitCycle>,
    variant_cycles: &BTreeMap<String, GaitCycle>,
) -> Finding {
    let draft = Draft {
        id: 8,
        title: "beyond: eq_blend 0.12 removes the jumps, keeps the rest",
        paper: "Future work: a continuum of equilibria (Mohammadi and Gregg 2019) so that the \
                equilibrium no longer switches abruptly.",
        criterion: format!(
            "with eq_blend = {EQ_BLEND_WIDTH} the jump index of A at 13 % and of A and B at 40 % is at most \
             {JUMP_THRESHOLD} and at most 1/{SHRINK} of the paper's run, and the mean torque \
             outside ±{BLEND_WINDOW} % of the switches changes by at most \
             {:.0} % of the set's torque range",
            BLEND_TOLERANCE * 100.0
        ),
    };
    let at_13 = |m: &Summaries, k: &str| m.get(k).map(|s| s.kinetics.jump_foot_drop.index);
    let at_40 = |m: &Summaries, k: &str| m.get(k).map(|s| s.kinetics.jump_heel_off.index);
    let pairs = [
        ("A 13 %", at_13(sets, "A"), at_13(variants, "A_eq_blend")),
        ("A 40 %", at_40(sets, "A"), at_40(variants, "A_eq_blend")),
        ("B 40 %", at_40(sets, "B"), at_40(variants, "B_eq_blend")),
    ];
    let outside = |set: &str, variant: &str, switches: &[f64]| {
        Some(change_outside(
            cycles.get(set)?,
            variant_cycles.get(variant)?,
            switches,
        ))
    };
    let change_a = outside("A", "A_eq_blend", &[13.0, 40.0]);
    let change_b = outside("B", "B_eq_blend", &[40.0]);
    let jumps_gone = pairs
        .iter()
        .map(|(_, paper, blended)| {
            paper
                .zip(*blended)
                .map(|(p, b)| b <= JUMP_THRESHOLD && b * SHRINK <= p)
        })
        .collect::<Option<Vec<bool>>>()
        .map(|v| v.iter().all(|ok| *ok));
    let rest_kept = change_a
        .zip(change_b)
        .map(|(a, b)| a.max(b) <= BLEND_TOLERANCE);
    let labels = |i: usize| -> Vec<(&str, Option<f64>)> {
        pairs
            .iter()
            .map(|(k, paper, blended)| (*k, if i == 0 { *paper } else { *blended }))
            .collect()
    };
    let shown = vec![
        number("jump index, paper", "1", &labels(0)),
        number("jump index, eq_blend 0.12", "1", &labels(1)),
        number(
            "largest torque change outside the switches (fraction of range)",
            "1",
            &[("A", change_a), ("B", change_b)],
        ),
    ];
    draft.decide(jumps_gone.zip(rest_kept).map(|(a, b)| a && b), shown, None)
}

/// Finding 9: the state-based phase tracks the true gait phase.
pub fn state_phase(phase_rms: &BTreeMap<String, f64>) -> Finding {
    let draft = Draft {
        id: 9,
        title: "beyond: phase_mode 1 (thigh portrait) tracks the gait phase",
        paper: "Future work: a state-based phase variable (Rezazadeh et al. 2018; Hong et al. \
                2019) instead of the time-based one, which forces the user to keep its pace.",
        criterion: format!(
            "RMS of controller.phase - plant.gait_phase over the averaged strides of B with \
             phase_mode = 1 at most {PHASE_TOLERANCE} of a stride"
        ),
    };
    let state = phase_rms.get("B_phase_mode").copied();
    let time = phase_rms.get("B").copied();
    let shown = vec![number(
        "RMS phase error",
        "stride",
        &[("B time-based", time), ("B phase_mode 1", state)],
    )];
    let note = Some(
        "one stride period here, where the time-based phase is right by construction; with the \
         stride period changed within a run see tools/legsim/tests/state_phase.rs"
            .to_string(),
    );
    draft.decide(state.map(|s| s <= PHASE_TOLERANCE), shown, note)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blend_parameter_and_its_width_agree() {
        assert_eq!(EQ_BLEND, format!("controller.eq_blend={EQ_BLEND_WIDTH}"));
    }

    #[test]
    fn variants_follow_the_sets_run() {
        let names: Vec<_> = variants_of(&["B".into()]).map(|v| v.name).collect();
        assert_eq!(names, ["B_eq_blend", "B_phase_mode"]);
        assert_eq!(variants_of(&["C".into()]).count(), 0);
    }

    #[test]
    fn phase_error_wraps_around_the_heel_strike() {
        let n = 3000;
        let truth: Vec<f64> = (0..n).map(|i| (i as f64 / 1000.0).fract()).collect();
        // An estimate 1 % late: near the wrap it reads 0.995 while the truth reads 0.005.
        let estimate: Vec<f64> = truth.iter().map(|s| (s - 0.01).rem_euclid(1.0)).collect();
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let table = Table::from_columns(vec![
            (col::TIME.into(), time),
            (col::GAIT_PHASE.into(), truth),
            (col::CONTROLLER_PHASE.into(), estimate),
        ])
        .unwrap();
        let rms = phase_rms(&table, 15).unwrap();
        assert!((rms - 0.01).abs() < 1e-9, "{rms}");
    }
}
