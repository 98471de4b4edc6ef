//! The paper's reported findings, each tested on the per-set summaries. A finding the model does
//! not reproduce is reported as not reproduced, with the numbers that decided it.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

/// The jump index above which finding 5 calls a switch abrupt (defined with the index).
pub use super::summary::JUMP_THRESHOLD;
use super::summary::SetSummary;

/// Mean early-swing torque (63-75 %) beyond which the ankle is being driven, not just carried:
/// about 2 % of the stance peak torque of the tuned sets.
pub const EARLY_SWING_MIN_NM: f64 = 0.5;

/// Per-run summaries by run name, in name order.
pub type Summaries = BTreeMap<String, SetSummary>;

/// Findings from this id on test features beyond the paper ([`crate::beyond`]), not the
/// paper's results: their verdict reads "shown" or "NOT shown".
pub const FIRST_BEYOND: usize = 8;

/// One finding: what the paper says, the criterion tested, the verdict and its numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// Number of the finding (1-7 the paper's, from [`FIRST_BEYOND`] beyond it).
    pub id: usize,
    /// `paper` (a reported finding) or `beyond_paper` (a feature of this project).
    pub kind: &'static str,
    /// One line that names the finding in the table.
    pub title: &'static str,
    /// The paper's statement (data/paper_parameter_sets.json `reported_findings`).
    pub paper: &'static str,
    /// What the summaries must show for the finding to be reproduced.
    pub criterion: String,
    /// Whether they do.
    pub verdict: Verdict,
    /// The quantities that decided the verdict, per set.
    pub numbers: Vec<Number>,
    /// What else the numbers say (e.g. which part of the criterion failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The outcome of a finding's criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The criterion holds.
    Reproduced,
    /// The criterion fails.
    NotReproduced,
    /// A set the finding compares was not simulated.
    NotEvaluated,
}

impl Verdict {
    fn from_bool(ok: bool) -> Self {
        if ok {
            Self::Reproduced
        } else {
            Self::NotReproduced
        }
    }

    /// The label of a paper finding in the table.
    pub fn label(self) -> &'static str {
        match self {
            Self::Reproduced => "reproduced",
            Self::NotReproduced => "NOT reproduced",
            Self::NotEvaluated => "not evaluated",
        }
    }

    /// The label of a line about a feature beyond the paper.
    pub fn beyond_label(self) -> &'static str {
        match self {
            Self::Reproduced => "shown",
            Self::NotReproduced => "NOT shown",
            Self::NotEvaluated => "not evaluated",
        }
    }
}

/// One quantity that decides a finding, per set.
#[derive(Debug, Clone, Serialize)]
pub struct Number {
    /// What is measured, with its window.
    pub quantity: String,
    /// Its unit (`1` for a plain number).
    pub unit: &'static str,
    /// The value per set.
    pub values: BTreeMap<String, f64>,
}

/// Tests the paper's seven findings on the per-set summaries of `sets`.
pub fn evaluate(sets: &Summaries) -> Vec<Finding> {
    vec![
        loading_plantarflexion(sets),
        terminal_stance_dorsiflexion(sets),
        push_off(sets),
        swing_dorsiflexion(sets),
        torque_jumps(sets),
        terminal_torque_and_power(sets),
        early_swing_torque(sets),
    ]
}

type Metric = fn(&SetSummary) -> f64;

/// The metric for each named set, or `None` if one of them was not simulated.
fn values(sets: &Summaries, names: &[&str], metric: Metric) -> Option<Vec<f64>> {
    names.iter().map(|n| sets.get(*n).map(metric)).collect()
}

fn numbers(
    sets: &Summaries,
    names: &[&str],
    quantity: &str,
    unit: &'static str,
    metric: Metric,
) -> Number {
    let values = names
        .iter()
        .filter_map(|n| sets.get(*n).map(|s| (n.to_string(), metric(s))))
        .collect();
    Number {
        quantity: quantity.into(),
        unit,
        values,
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

const ALL: [&str; 4] = ["A", "B", "C", "D"];

/// A finding before its verdict: its number, title, the paper's statement and the criterion.
pub struct Draft {
    /// Number of the finding.
    pub id: usize,
    /// One line that names it.
    pub title: &'static str,
    /// The paper's statement.
    pub paper: &'static str,
    /// What the summaries must show.
    pub criterion: String,
}

impl Draft {
    /// The finding with its verdict (`None`: a set it compares was not run), numbers and note.
    pub fn decide(
        self,
        verdict: Option<bool>,
        numbers: Vec<Number>,
        note: Option<String>,
    ) -> Finding {
        Finding {
            id: self.id,
            kind: if self.id >= FIRST_BEYOND {
                "beyond_paper"
            } else {
                "paper"
            },
            title: self.title,
            paper: self.paper,
            criterion: self.criterion,
            verdict: verdict.map_or(Verdict::NotEvaluated, Verdict::from_bool),
            numbers,
            note,
        }
    }
}

fn loading_plantarflexion(sets: &Summaries) -> Finding {
    let metric: Metric = |s| deg(s.kinematics.loading_min_angle_rad);
    let draft = Draft {
        id: 1,
        title: "A: least plantarflexion after heel strike",
        paper: "Set A shows less plantarflexion after heel strike (dorsiflexed first equilibrium).",
        criterion: "min angle 0-15 % of A greater (less plantarflexed) than of B, C and D".into(),
    };
    let verdict = values(sets, &ALL, metric).map(|v| v[0] > max(&v[1..]));
    let at: Metric = |s| s.kinematics.loading_min_angle_percent;
    let shown = vec![
        numbers(sets, &ALL, "min angle 0-15 %", "deg", metric),
        numbers(sets, &ALL, "phase of that minimum (info)", "%", at),
    ];
    draft.decide(verdict, shown, None)
}

fn terminal_stance_dorsiflexion(sets: &Summaries) -> Finding {
    let metric: Metric = |s| deg(s.kinematics.terminal_stance_dorsiflexion_rad);
    let draft = Draft {
        id: 2,
        title: "C, D: less terminal-stance dorsiflexion than A, B",
        paper: "Sets C and D show less dorsiflexion in terminal stance than A and B.",
        criterion: "peak angle 30-63 % of C and D both below that of A and B".into(),
    };
    let verdict = values(sets, &ALL, metric).map(|v| max(&v[2..]) < min(&v[..2]));
    draft.decide(
        verdict,
        vec![numbers(sets, &ALL, "peak angle 30-63 %", "deg", metric)],
        None,
    )
}

fn push_off(sets: &Summaries) -> Finding {
    let depth: Metric = |s| deg(s.kinematics.push_off_plantarflexion_rad);
    let descent: Metric = |s| s.kinematics.half_descent_percent;
    let draft = Draft {
        id: 3,
        title: "A: greatest push-off plantarflexion, earliest descent",
        paper: "Set A shows greater push-off plantarflexion and an earlier descent at heel-off (40%).",
        criterion: "min angle 50-75 % of A below B, C, D, and A's half-descent phase \
                    (half-way from the 30-63 % peak to that minimum) earlier than B, C, D"
            .into(),
    };
    let deepest = values(sets, &ALL, depth).map(|v| v[0] < min(&v[1..]));
    let earliest = values(sets, &ALL, descent).map(|v| v[0] < min(&v[1..]));
    let note = match (deepest, earliest) {
        (Some(true), Some(false)) => Some("deepest push-off, but not the earliest descent".into()),
        (Some(false), Some(true)) => Some("earliest descent, but not the deepest push-off".into()),
        _ => None,
    };
    let shown = vec![
        numbers(sets, &ALL, "min angle 50-75 %", "deg", depth),
        numbers(sets, &ALL, "half-descent phase", "%", descent),
    ];
    draft.decide(deepest.zip(earliest).map(|(a, b)| a && b), shown, note)
}

fn swing_dorsiflexion(sets: &Summaries) -> Finding {
    let metric: Metric = |s| deg(s.kinematics.peak_swing_dorsiflexion_rad);
    let draft = Draft {
        id: 4,
        title: "D: no dorsiflexion in swing",
        paper: "Set D shows no dorsiflexion in swing (plantarflexed equilibrium throughout).",
        criterion: "peak angle 63-100 % of D <= 0".into(),
    };
    let verdict = values(sets, &["D"], metric).map(|v| v[0] <= 0.0);
    let mut shown = vec![numbers(sets, &ALL, "peak angle 63-100 %", "deg", metric)];
    let with_clearance: Vec<&str> = ALL
        .into_iter()
        .filter(|n| {
            sets.get(*n)
                .is_some_and(|s| s.kinematics.min_swing_foot_clearance_m.is_some())
        })
        .collect();
    if !with_clearance.is_empty() {
        let clearance: Metric = |s| s.kinematics.min_swing_foot_clearance_m.unwrap_or(f64::NAN);
        shown.push(numbers(
            sets,
            &with_clearance,
            "min swing foot clearance (info)",
            "m",
            clearance,
        ));
    }
    draft.decide(verdict, shown, None)
}

fn torque_jumps(sets: &Summaries) -> Finding {
    let at_13: Metric = |s| s.kinetics.jump_foot_drop.index;
    let at_40: Metric = |s| s.kinetics.jump_heel_off.index;
    let draft = Draft {
        id: 5,
        title: "abrupt torque at switches: A at 13 %, A and B at 40 %",
        paper: "Set A shows an abrupt torque change at 13%; Sets A and B at 40% (equilibrium switches).",
        criterion: format!(
            "jump index (|torque change over the 3 % window at the switch beyond the local \
             trend| / local per-% change) > {JUMP_THRESHOLD} for A at 13 % and for A and B at \
             40 %, and above the index of every set without a switch there"
        ),
    };
    let foot_drop = values(sets, &ALL, at_13).map(|v| v[0] > JUMP_THRESHOLD && v[0] > max(&v[1..]));
    let heel_off = values(sets, &ALL, at_40)
        .map(|v| min(&v[..2]) > JUMP_THRESHOLD && min(&v[..2]) > max(&v[2..]));
    let note = match (foot_drop, heel_off) {
        (Some(true), Some(false)) => Some("13 % switch of A shows; 40 % switches do not".into()),
        (Some(false), Some(true)) => Some("40 % switches show; 13 % switch of A does not".into()),
        _ => None,
    };
    let shown = vec![
        numbers(sets, &ALL, "jump index 13 %", "1", at_13),
        numbers(sets, &ALL, "jump index 40 %", "1", at_40),
        numbers(sets, &ALL, "excess torque 13 %", "N.m", |s| {
            s.kinetics.jump_foot_drop.excess_nm
        }),
        numbers(sets, &ALL, "excess torque 40 %", "N.m", |s| {
            s.kinetics.jump_heel_off.excess_nm
        }),
    ];
    draft.decide(foot_drop.zip(heel_off).map(|(a, b)| a && b), shown, note)
}

fn terminal_torque_and_power(sets: &Summaries) -> Finding {
    let torque: Metric = |s| s.kinetics.terminal_stance_peak_torque_nm;
    let power: Metric = |s| s.power.peak_push_off_w;
    let draft = Draft {
        id: 6,
        title: "A, B: higher terminal-stance torque and push-off power; D lowest power",
        paper: "Sets A and B give higher terminal-stance torque and push-off power; Set D the lowest push-off power.",
        criterion: "peak torque 30-63 % and peak power 40-70 % of A and B above C and D; \
                    peak power of D below A, B, C"
            .into(),
    };
    let torque_ok = values(sets, &ALL, torque).map(|v| min(&v[..2]) > max(&v[2..]));
    let power_ok = values(sets, &ALL, power).map(|v| min(&v[..2]) > max(&v[2..]));
    let d_lowest = values(sets, &ALL, power).map(|v| v[3] < min(&v[..3]));
    let parts = [
        ("A,B torque above C,D", torque_ok),
        ("A,B power above C,D", power_ok),
        ("D lowest power", d_lowest),
    ];
    let failed: Vec<&str> = parts
        .iter()
        .filter(|(_, ok)| *ok == Some(false))
        .map(|(n, _)| *n)
        .collect();
    let note = (!failed.is_empty()).then(|| format!("fails: {}", failed.join("; ")));
    let verdict = torque_ok
        .zip(power_ok)
        .zip(d_lowest)
        .map(|((a, b), c)| a && b && c);
    let shown = vec![
        numbers(sets, &ALL, "peak torque 30-63 %", "N.m", torque),
        numbers(sets, &ALL, "peak power 40-70 %", "W", power),
    ];
    draft.decide(verdict, shown, note)
}

fn early_swing_torque(sets: &Summaries) -> Finding {
    let metric: Metric = |s| s.kinetics.early_swing_mean_torque_nm;
    let draft = Draft {
        id: 7,
        title: "A-C: swing-return torque early in swing",
        paper: "Sets A-C give positive torque early in swing as the ankle returns to the dorsiflexed swing equilibrium.",
        criterion: format!(
            "mean torque 63-75 % of A, B and C a dorsiflexor moment of at least \
             {EARLY_SWING_MIN_NM} N.m (< -{EARLY_SWING_MIN_NM} in the contract's \
             plantarflexor-positive convention)"
        ),
    };
    let verdict = values(sets, &["A", "B", "C"], metric).map(|v| max(&v) < -EARLY_SWING_MIN_NM);
    let note = Some(
        "the paper's 'positive' follows its data source's sign (Winter: moment on the foot, \
         plantarflexor negative); a torque returning the ankle to a dorsiflexed equilibrium \
         is a dorsiflexor moment, negative here"
            .into(),
    );
    draft.decide(
        verdict,
        vec![numbers(sets, &ALL, "mean torque 63-75 %", "N.m", metric)],
        note,
    )
}

/// The findings as a plain-text table: finding, verdict, then the deciding numbers per set.
pub fn table(findings: &[Finding]) -> String {
    let mut out = String::new();
    let width = findings.iter().map(|f| f.title.len()).max().unwrap_or(0);
    let _ = writeln!(out, "{:>2}  {:<width$}  verdict", "#", "finding (paper)");
    for f in findings {
        let label = if f.id >= FIRST_BEYOND {
            f.verdict.beyond_label()
        } else {
            f.verdict.label()
        };
        let _ = writeln!(out, "{:>2}  {:<width$}  {label}", f.id, f.title);
        for n in &f.numbers {
            let _ = writeln!(out, "      {}", format_number(n));
        }
        if let Some(note) = &f.note {
            let _ = writeln!(out, "      note: {note}");
        }
    }
    out
}

fn format_number(n: &Number) -> String {
    let decimals = match n.unit {
        "1" => 2,
        "m" => 3,
        "stride" => 4,
        _ => 1,
    };
    let values: Vec<String> = n
        .values
        .iter()
        .map(|(set, v)| format!("{set} {v:.decimals$}"))
        .collect();
    let unit = if n.unit == "1" {
        String::new()
    } else {
        format!(" ({})", n.unit)
    };
    format!("{}{unit}: {}", n.quantity, values.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::summarise;
    use legsim_gait::{Curve, GaitCycle, POINTS};

    /// A summary built from simple curves: angle `angle(p)`, torque `torque(p)` (p in %).
    fn summary(set: &str, angle: impl Fn(f64) -> f64, torque: impl Fn(f64) -> f64) -> SetSummary {
        let curve = |f: &dyn Fn(f64) -> f64| Curve {
            mean: (0..POINTS).map(|k| f(k as f64)).collect(),
            sd: vec![0.01; POINTS],
        };
        let power = |p: f64| torque(p) * 0.1;
        let cycle = GaitCycle {
            strides_complete: 20,
            strides_used: 15,
            stride_duration: 1.3,
            angle: curve(&angle),
            torque: curve(&torque),
            power: curve(&power),
            commanded_torque: None,
            heel_force: None,
            controller_phase: None,
            foot_clearance: None,
        };
        summarise(set, &cycle)
    }

    fn with_loading_offsets(offsets: [f64; 4]) -> Summaries {
        ALL.iter()
            .zip(offsets)
            .map(|(n, off)| (n.to_string(), summary(n, move |p| off - 0.001 * p, |_| 0.0)))
            .collect()
    }

    #[test]
    fn finding_1_flips_with_the_data() {
        let reproduced = evaluate(&with_loading_offsets([0.0, -0.1, -0.1, -0.1]));
        assert_eq!(reproduced[0].verdict, Verdict::Reproduced);
        let flipped = evaluate(&with_loading_offsets([-0.2, -0.1, -0.1, -0.1]));
        assert_eq!(flipped[0].verdict, Verdict::NotReproduced);
        assert_eq!(flipped[0].numbers[0].values.len(), 4);
    }

    #[test]
    fn missing_sets_are_not_evaluated() {
        let mut sets = with_loading_offsets([0.0; 4]);
        sets.remove("C");
        let findings = evaluate(&sets);
        assert_eq!(findings[0].verdict, Verdict::NotEvaluated);
        assert_eq!(
            findings[3].verdict,
            Verdict::Reproduced,
            "finding 4 needs D only"
        );
    }

    fn stepped(set: &str, step_13: f64, step_40: f64) -> (String, SetSummary) {
        let torque = move |p: f64| {
            let hump = 30.0 * (std::f64::consts::PI * (p / 63.0).min(1.0)).sin().powi(2);
            hump + if p > 13.0 { step_13 } else { 0.0 }
                + if (40.0..63.0).contains(&p) {
                    step_40
                } else {
                    0.0
                }
        };
        (set.into(), summary(set, |_| 0.0, torque))
    }

    #[test]
    fn finding_5_needs_the_steps_where_the_paper_saw_them() {
        let sets: Summaries = [
            stepped("A", 4.0, 8.0),
            stepped("B", 0.0, 6.0),
            stepped("C", 0.0, 0.0),
            stepped("D", 0.0, 0.0),
        ]
        .into_iter()
        .collect();
        let f = &evaluate(&sets)[4];
        assert_eq!(
            f.verdict,
            Verdict::Reproduced,
            "{}",
            table(std::slice::from_ref(f))
        );
        let smooth: Summaries = ALL.iter().map(|n| stepped(n, 0.0, 0.0)).collect();
        let f = &evaluate(&smooth)[4];
        assert_eq!(
            f.verdict,
            Verdict::NotReproduced,
            "{}",
            table(std::slice::from_ref(f))
        );
    }

    #[test]
    fn finding_7_wants_a_dorsiflexor_moment() {
        let swing = |value: f64| move |p: f64| if p >= 63.0 { value } else { 10.0 };
        let sets = |v: f64| -> Summaries {
            ALL.iter()
                .map(|n| (n.to_string(), summary(n, |_| 0.0, swing(v))))
                .collect()
        };
        assert_eq!(evaluate(&sets(-2.0))[6].verdict, Verdict::Reproduced);
        assert_eq!(evaluate(&sets(2.0))[6].verdict, Verdict::NotReproduced);
    }

    #[test]
    fn table_lists_every_finding_with_its_verdict() {
        let text = table(&evaluate(&with_loading_offsets([0.0, -0.1, -0.1, -0.1])));
        assert_eq!(
            text.lines().filter(|l| l.ends_with("reproduced")).count(),
            7,
            "{text}"
        );
        assert!(
            text.contains("min angle 0-15 % (deg): A -0.9, B -6.6"),
            "{text}"
        );
    }
}
