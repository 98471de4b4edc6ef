//! How the prosthetic ankle answers a change of one of the paper's equilibria: the closed loop's
//! responsiveness (issue 28: set B, `theta_eq[1]` +-0.1 rad).
//!
//! **The measure**, as the prescribed-limb walker's test has it (fmu-plant/tests/walker.rs,
//! `response_to`): the walk's strides from prosthetic heel strike to heel strike (the wraps of
//! the plant's `gait_phase`), strides [`STRIDES`] (6-10), each normalised to its own duration and
//! binned into [`BINS`] bins of 2 %, the bins averaged over those strides, and the mean of the
//! bins over [`WINDOW`] (40-60 %). The response is that mean with the equilibrium changed minus
//! the mean without. (Each stride on its own duration: the plant's phase divides by the previous
//! stride's, so a shorter stride wraps before 1, and legsim-gait's complete strides would drop it.)
//!
//! **The decomposition** is exact at every instant: the body's segment angles are linear in its
//! coordinates (`neuromuscular_subject::body`): the thigh's `phi = 90 + hip - pitch`, the
//! shank's `phi - knee`, the foot's (the sole to the belt, the plant's `foot_angle`)
//! `phi - knee - 90 + ankle`, so
//!
//! ```text
//! ankle = pitch - hip + knee + foot = -(thigh - 90) + knee + foot
//! ```
//!
//! and the change of the window's mean splits into the trunk's pitch, the hip, the knee and the
//! foot (the thigh's segment angle is the trunk's and the hip's together).
//!
//! All three walks run at one stride period: with `synchronise`, the warm-up's of the unchanged
//! set ([`crate::walk::synchronised_period`]); the equilibrium changes, not the timing.

use serde::Serialize;

use crate::walk::{Trace, WalkOptions, Walker, synchronised_period, walk};
use neuromuscular_subject::reflex::Gains;

/// The strides measured (0-based from the walk's first prosthetic heel strike): the sixth to the
/// tenth after the first, past the start's transient.
pub const STRIDES: std::ops::Range<usize> = 6..11;
/// Bins per stride (2 % each).
pub const BINS: usize = 50;
/// The late-stance window, fractions of the stride.
pub const WINDOW: (f64, f64) = (0.40, 0.60);

/// The window's mean of the ankle and of its parts (deg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LateStance {
    /// The prosthetic ankle (dorsiflexion positive).
    pub ankle: f64,
    /// The trunk's forward pitch.
    pub trunk_pitch: f64,
    /// The prosthetic side's hip flexion (thigh from trunk).
    pub hip: f64,
    /// The thigh's segment angle from vertical, forward positive: `hip - trunk_pitch`.
    pub thigh: f64,
    /// The prosthetic knee's flexion.
    pub knee: f64,
    /// The prosthetic foot's sole angle to the belt, toe up positive.
    pub foot: f64,
}

impl LateStance {
    /// `self - base`, part by part.
    pub fn minus(&self, base: &LateStance) -> LateStance {
        LateStance {
            ankle: self.ankle - base.ankle,
            trunk_pitch: self.trunk_pitch - base.trunk_pitch,
            hip: self.hip - base.hip,
            thigh: self.thigh - base.thigh,
            knee: self.knee - base.knee,
            foot: self.foot - base.foot,
        }
    }
}

/// The walk's strides, heel strike to heel strike (rows `start..end`;
/// [`crate::walk::stride_rows`]).
pub fn strides(trace: &Trace) -> Vec<(usize, usize)> {
    crate::walk::stride_rows(&trace.phase)
}

/// The window's means of `trace` over [`STRIDES`]; `None` if the walk has fewer strides.
pub fn late_stance(trace: &Trace) -> Option<LateStance> {
    let all = strides(trace);
    let used = all.get(STRIDES)?;
    let mean = |values: &dyn Fn(usize) -> f64| {
        let mut bins = [0.0; BINS];
        for &(start, end) in used {
            let mut sum = [0.0; BINS];
            let mut n = [0usize; BINS];
            for row in start..end {
                let fraction = (row - start) as f64 / (end - start) as f64;
                let b = ((fraction * BINS as f64) as usize).min(BINS - 1);
                sum[b] += values(row);
                n[b] += 1;
            }
            for b in 0..BINS {
                bins[b] += sum[b] / n[b].max(1) as f64 / used.len() as f64;
            }
        }
        let (from, to) = (
            (WINDOW.0 * BINS as f64).round() as usize,
            (WINDOW.1 * BINS as f64).round() as usize,
        );
        bins[from..to].iter().sum::<f64>() / (to - from) as f64
    };
    let [hip, knee, ankle] = &trace.angle[0];
    let pitch = &trace.pitch;
    Some(LateStance {
        ankle: mean(&|r| ankle[r]),
        trunk_pitch: mean(&|r| pitch[r]),
        hip: mean(&|r| hip[r]),
        thigh: mean(&|r| hip[r] - pitch[r]),
        knee: mean(&|r| knee[r]),
        foot: mean(&|r| trace.foot_angle[r]),
    })
}

/// One walk of a response.
#[derive(Debug, Clone, Serialize)]
pub struct Walked {
    /// The equilibrium's change (rad).
    pub change: f64,
    /// When the subject fell or stepped off the belt (s), if it did.
    pub fell_at: Option<f64>,
    /// Strides walked (heel strike to heel strike).
    pub strides: usize,
    /// The window's means, if strides 6-10 were walked.
    pub late_stance: Option<LateStance>,
}

/// The three walks and the response.
#[derive(Debug, Clone, Serialize)]
pub struct Response {
    /// Which `theta_eq[i]` changed.
    pub equilibrium: usize,
    /// The stride period all three walked at (s).
    pub stride_period: f64,
    /// Unchanged, `+delta`, `-delta`.
    pub walks: [Walked; 3],
    /// `+delta` minus unchanged, `-delta` minus unchanged, where all were measured.
    pub up: Option<LateStance>,
    pub down: Option<LateStance>,
}

/// The response of the amputee with `gains` under `options` (the paper's controller with one of
/// its sets) to `theta_eq[equilibrium]` changed by `+delta` and `-delta` (rad).
pub fn respond(gains: &Gains, options: &WalkOptions, equilibrium: usize, delta: f64) -> Response {
    let stride_period = match options.walker {
        Walker::Paper(set) if options.synchronise => synchronised_period(gains, options, set),
        _ => options.stride_period,
    };
    let walks = [0.0, delta, -delta].map(|change| {
        let mut o = WalkOptions {
            stride_period,
            synchronise: false,
            ..*options
        };
        o.equilibrium_change[equilibrium] += change;
        let trace = walk(gains, &o);
        Walked {
            change,
            fell_at: trace.fell_at,
            strides: strides(&trace).len(),
            late_stance: late_stance(&trace),
        }
    });
    let against = |k: usize| Some(walks[k].late_stance?.minus(&walks[0].late_stance?));
    let (up, down) = (against(1), against(2));
    Response {
        equilibrium,
        stride_period,
        walks,
        up,
        down,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of `strides` strides of 1 s at 1 ms whose angles are given functions of the phase.
    fn trace(strides: usize, ankle_offset: f64) -> Trace {
        let mut t = Trace::default();
        for k in 0..strides * 1000 {
            let phase = (k % 1000) as f64 / 1000.0;
            t.time.push(k as f64 * 1e-3);
            t.phase.push(phase);
            let (pitch, hip, knee) = (5.0, 20.0 * phase, 10.0);
            let foot = ankle_offset;
            t.pitch.push(pitch);
            t.angle[0][0].push(hip);
            t.angle[0][1].push(knee);
            t.foot_angle.push(foot);
            t.angle[0][2].push(pitch - hip + knee + foot);
        }
        t
    }

    #[test]
    fn the_window_mean_and_its_parts_add_up() {
        let l = late_stance(&trace(13, 2.0)).expect("strides 6-10");
        // hip = 20 phase: its 40-60 % mean is 20 x the bins' mean phase, 0.4995 (each 2 % bin
        // holds 20 samples, its mean phase its start plus 0.95 %); a sample on a bin's edge may
        // round into its neighbour (0.002 deg here), so to 0.01 deg: another window is 2 deg off.
        assert!((l.hip - 20.0 * 0.4995).abs() < 0.01, "{}", l.hip);
        assert!((l.ankle - (l.trunk_pitch - l.hip + l.knee + l.foot)).abs() < 1e-9);
        assert!((l.thigh - (l.hip - l.trunk_pitch)).abs() < 1e-9);
        let moved = late_stance(&trace(13, 3.0)).unwrap().minus(&l);
        assert!((moved.ankle - 1.0).abs() < 1e-9 && (moved.foot - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_walk_without_the_tenth_stride_is_not_measured() {
        // 12 strides of phase from t = 0: 11 heel strikes (the record's start is not one), 10
        // strides between them, so the eleventh (index 10) is not there.
        assert_eq!(strides(&trace(12, 0.0)).len(), 10);
        assert!(late_stance(&trace(12, 0.0)).is_none());
        assert!(late_stance(&trace(13, 0.0)).is_some());
    }
}
