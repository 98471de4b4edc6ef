//! The state-based gait phase (`phase_mode = 1`): the polar angle of the thigh angle's phase
//! portrait, after Quintero, Villarreal, Lambrecht and Gregg (IEEE T-RO 2018) and Rezazadeh et
//! al. (IEEE Access 2019), with its normalisation adapted every stride.
//!
//! ```text
//! x = (theta_thigh - c) / a                        c, a: mid-range, half-range of the thigh angle
//! Phi(t) = integral from the last heel strike of (theta_thigh - m) dt    m: stride mean
//! y = (Phi - c_Phi) / a_Phi                        c_Phi, a_Phi: mid-range, half-range of Phi
//! s = ((atan2(y, x) - atan2(y_hs, x_hs)) / 2 pi) mod 1     anchored at the heel strike
//! ```
//!
//! Why the integral and not the velocity (Villarreal and Gregg's first portrait): on Winter's
//! stride the integral portrait's angle rises monotonically and is within 0.048 (RMS, 0.083 at
//! most) of the true phase, the velocity portrait's is not monotone (late-swing loop) and is
//! off by 0.097 RMS; and the integral smooths sensor noise where a derivative amplifies it.
//!
//! Adaptation: at every heel strike the stride just finished gives the next stride's `c`, `a`
//! (thigh extrema), `m` (thigh mean) and `c_Phi`, `a_Phi` (extrema of `Phi`, corrected for the
//! drift that the previous `m` left in it), and `Phi` restarts at 0. The first stride uses the
//! parameters `thigh_center`, `thigh_amplitude`, `thigh_mean` (Winter's stride by default) and
//! `Phi` scaled from Winter's stride to `stride_period`. A stride whose extrema are implausible
//! (thigh half-range below [`MIN_AMPLITUDE`]) keeps the previous normalisation. Without heel
//! strikes the portrait keeps cycling on the last normalisation (`Phi` of a periodic gait
//! returns to its start every stride), so a missed strike costs accuracy, not the phase.
//!
//! Plain data and `core` f64 arithmetic (`atan2`) only.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

/// Winter's stride (frames 28-96 of `data/winter2009_stride_kinematics.csv`, thigh segment
/// angle): mid-range (rad), half-range (rad), mean (rad) and the thigh angle at heel strike.
pub const WINTER_THIGH_CENTER: f64 = 1.647_383_5;
pub const WINTER_THIGH_AMPLITUDE: f64 = 0.372_317_0;
pub const WINTER_THIGH_MEAN: f64 = 1.684_394_5;
/// Half-range of `Phi` over Winter's stride per unit thigh half-range and stride period.
pub const WINTER_PHI_AMPLITUDE_RATIO: f64 = 0.155_35;
/// `Phi = 0` at heel strike sits this many half-ranges above the mid-range of `Phi`.
pub const WINTER_PHI_AT_STRIKE: f64 = 0.420_67;
/// Winter's thigh angle at heel strike, frame 28 (109.6 deg).
pub const WINTER_THIGH_AT_STRIKE: f64 = 1.912_881_0;
/// Smallest plausible thigh half-range (rad) for an adapted normalisation.
pub const MIN_AMPLITUDE: f64 = 0.02;
/// Knots of the learned map from the portrait's raw phase to the stride fraction.
pub const MAP_BINS: usize = 24;

legsim_model::parameters! {
    /// The parameters: the first stride's normalisation (fixed: the estimator starts with them).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct ThighPhaseParameters: DEFAULT {
        /// Mid-range of the thigh angle (rad) until the first stride has been measured.
        pub thigh_center: f64 = WINTER_THIGH_CENTER => 50, Fixed
            .description("mid-range of thigh_angle over a stride for the first stride of phase_mode = 1 (then measured every stride); default Winter's stride")
            .unit("rad")
            .min(0.0)
            .max(PI),
        /// Half-range of the thigh angle (rad) until then.
        pub thigh_amplitude: f64 = WINTER_THIGH_AMPLITUDE => 51, Fixed
            .description("half-range of thigh_angle over a stride for the first stride of phase_mode = 1 (then measured), > 0; default Winter's stride")
            .unit("rad")
            .min(0.0)
            .max(FRAC_PI_2)
            .above(0.0),
        /// Mean of the thigh angle over a stride (rad) until then.
        pub thigh_mean: f64 = WINTER_THIGH_MEAN => 52, Fixed
            .description("mean of thigh_angle over a stride (the integrand's offset) for the first stride of phase_mode = 1 (then measured); default Winter's stride")
            .unit("rad")
            .min(0.0)
            .max(PI),
    }
}

impl Default for ThighPhaseParameters {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The normalisation of the portrait in use for the current stride.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Normalisation {
    pub center: f64,
    pub amplitude: f64,
    pub mean: f64,
    pub phi_center: f64,
    pub phi_amplitude: f64,
    /// Portrait angle at the heel strike that started the stride (rad).
    pub anchor: f64,
}

/// Extrema and sums of the stride in progress.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct Tracker {
    samples: u32,
    theta_min: f64,
    theta_max: f64,
    phi_min: f64,
    phi_min_time: f64,
    phi_max: f64,
    phi_max_time: f64,
    theta_integral: f64,
}

/// The portrait angle is not linear in the gait phase (on Winter's stride it lags by up to
/// 0.08 in stance). The previous stride shows where each raw-phase knot `k / MAP_BINS` was
/// crossed as a fraction of that stride; the phase is the raw phase through that monotone,
/// piecewise-linear map. It describes the shape of the thigh trajectory, not its timing, so it
/// carries over to a faster or slower stride unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseMap {
    /// Stride fraction at knot k (`knots[0] = 0`, `knots[MAP_BINS] = 1`); identity at first.
    pub knots: [f64; MAP_BINS + 1],
    /// Time since the stride start at which the raw phase crossed knot k in this stride.
    crossed_at: [f64; MAP_BINS + 1],
    /// The next knot to be crossed in this stride.
    next: usize,
}

impl Default for PhaseMap {
    fn default() -> Self {
        let mut knots = [0.0; MAP_BINS + 1];
        for (k, x) in knots.iter_mut().enumerate() {
            *x = k as f64 / MAP_BINS as f64;
        }
        PhaseMap {
            knots,
            crossed_at: [0.0; MAP_BINS + 1],
            next: 1,
        }
    }
}

impl PhaseMap {
    fn apply(&self, raw: f64) -> f64 {
        let x = raw * MAP_BINS as f64;
        let k = (x as usize).min(MAP_BINS - 1);
        let f = x - k as f64;
        self.knots[k] + f * (self.knots[k + 1] - self.knots[k])
    }

    /// Note a committed raw phase `raw` at `elapsed` s into the stride. A raw phase more than
    /// a quarter past the next knot is not a crossing (a portrait just behind its anchor reads
    /// ~1 at the start of a stride).
    fn observe(&mut self, raw: f64, elapsed: f64) {
        while self.next < MAP_BINS {
            let knot = self.next as f64 / MAP_BINS as f64;
            if raw < knot || raw > knot + 0.25 {
                break;
            }
            self.crossed_at[self.next] = elapsed;
            self.next += 1;
        }
    }

    /// End of a stride of `duration` s: adopt its crossings if every knot was crossed in
    /// order, then start recording the next stride.
    fn finish_stride(&mut self, duration: f64) {
        if self.next == MAP_BINS && duration > 0.0 {
            let mut knots = self.knots;
            let mut previous = 0.0;
            let mut ok = true;
            for (knot, crossed_at) in knots[1..MAP_BINS]
                .iter_mut()
                .zip(&self.crossed_at[1..MAP_BINS])
            {
                let x = crossed_at / duration;
                ok &= x > previous && x < 1.0;
                *knot = x;
                previous = x;
            }
            if ok {
                self.knots = knots;
            }
        }
        self.next = 1;
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ThighPhaseState {
    pub normalisation: Normalisation,
    /// `Phi` at `committed_time`, the last sample taken into the state.
    pub phi: f64,
    pub committed_time: f64,
    /// Start of the stride in progress (the last heel strike).
    pub stride_start: f64,
    /// Output phase at the last committed sample (holds the end of a stride, see `phase`).
    pub committed_phase: f64,
    tracker: Tracker,
    /// Raw portrait phase to stride fraction.
    pub map: PhaseMap,
}

impl ThighPhaseState {
    /// The state at the start, which counts as a heel strike: the parameters' normalisation,
    /// `Phi` scaled from Winter's stride to `stride_period`.
    pub fn started_at(p: &ThighPhaseParameters, stride_period: f64, time: f64) -> Self {
        let phi_amplitude = WINTER_PHI_AMPLITUDE_RATIO * p.thigh_amplitude * stride_period;
        let center = p.thigh_center;
        let amplitude = p.thigh_amplitude;
        let phi_center = -WINTER_PHI_AT_STRIKE * phi_amplitude;
        // Winter's thigh at heel strike (109.6 deg): the start is assumed to be a heel strike.
        let theta_hs = WINTER_THIGH_AT_STRIKE - WINTER_THIGH_CENTER + center;
        let normalisation = Normalisation {
            center,
            amplitude,
            mean: p.thigh_mean,
            phi_center,
            phi_amplitude,
            anchor: 0.0,
        };
        let mut state = ThighPhaseState {
            normalisation,
            phi: 0.0,
            committed_time: time,
            stride_start: time,
            committed_phase: 0.0,
            tracker: Tracker::default(),
            map: PhaseMap::default(),
        };
        state.normalisation.anchor = state.angle(theta_hs, 0.0);
        state
    }

    /// Portrait angle of thigh angle `theta` and integral `phi`.
    fn angle(&self, theta: f64, phi: f64) -> f64 {
        let n = &self.normalisation;
        let x = (theta - n.center) / n.amplitude;
        let y = (phi - n.phi_center) / n.phi_amplitude;
        y.atan2(x)
    }

    /// `Phi` at `time` with the sample `theta` (held since the last committed sample).
    pub fn phi_at(&self, time: f64, theta: f64) -> f64 {
        if theta.is_finite() {
            self.phi + (time - self.committed_time) * (theta - self.normalisation.mean)
        } else {
            self.phi
        }
    }

    /// The phase in [0, 1] at `time` with the thigh sample `theta`.
    ///
    /// Near the end of a stride the portrait may wrap to 0 a little before the heel strike;
    /// the phase then holds at 1 (as the time-based phase does while a strike is late) until
    /// the strike, or until the portrait has reached 0.25, which means the strike was missed.
    /// Likewise, just after the strike a portrait slightly behind its anchor holds the phase
    /// at 0 instead of wrapping back to the end of the stride.
    pub fn phase(&self, time: f64, theta: f64) -> f64 {
        if !theta.is_finite() {
            return self.committed_phase;
        }
        let s = self.map.apply(self.raw_phase(time, theta));
        if self.committed_phase > 0.5 && s < 0.25 {
            1.0
        } else if self.committed_phase < 0.5 && s > 0.75 {
            0.0
        } else {
            s
        }
    }

    /// The portrait's polar angle from the anchor as a fraction of a turn, in [0, 1].
    pub fn raw_phase(&self, time: f64, theta: f64) -> f64 {
        let raw = (self.angle(theta, self.phi_at(time, theta)) - self.normalisation.anchor) / TAU;
        let s = raw - raw.floor();
        if s.is_finite() {
            s.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Take the sample `theta` at `time` into the state (called once per communication
    /// point, when the step that follows it starts). `phase` is the output at that sample.
    pub fn commit(&mut self, time: f64, theta: f64, phase: f64) {
        if !theta.is_finite() {
            return;
        }
        let phi = self.phi_at(time, theta);
        let dt = time - self.committed_time;
        let t = &mut self.tracker;
        if t.samples == 0 {
            *t = Tracker {
                samples: 0,
                theta_min: theta,
                theta_max: theta,
                phi_min: phi,
                phi_min_time: time,
                phi_max: phi,
                phi_max_time: time,
                theta_integral: 0.0,
            };
        }
        t.samples = t.samples.saturating_add(1);
        t.theta_min = t.theta_min.min(theta);
        t.theta_max = t.theta_max.max(theta);
        if phi < t.phi_min {
            t.phi_min = phi;
            t.phi_min_time = time;
        }
        if phi > t.phi_max {
            t.phi_max = phi;
            t.phi_max_time = time;
        }
        t.theta_integral += dt * theta;
        let raw = self.raw_phase(time, theta);
        self.map.observe(raw, time - self.stride_start);
        self.phi = phi;
        self.committed_time = time;
        self.committed_phase = phase;
    }

    /// A heel strike at `time` with the thigh at `theta`: the finished stride's extrema become
    /// the normalisation, `Phi` restarts at 0 and the portrait is anchored at this sample.
    pub fn heel_strike(&mut self, time: f64, theta: f64) {
        let mut t = self.tracker;
        if theta.is_finite() {
            // the last interval of the stride ends at this sample
            t.theta_integral += (time - self.committed_time) * theta;
        }
        let duration = time - self.stride_start;
        let amplitude = 0.5 * (t.theta_max - t.theta_min);
        if t.samples >= 10 && duration > 0.0 && amplitude >= MIN_AMPLITUDE {
            let n = &mut self.normalisation;
            let mean = t.theta_integral / duration;
            // Phi was integrated with the old mean; without that drift it would have been
            // Phi + (old - new) (t - stride_start) at each extremum.
            let drift = n.mean - mean;
            let phi_max = t.phi_max + drift * (t.phi_max_time - self.stride_start);
            let phi_min = t.phi_min + drift * (t.phi_min_time - self.stride_start);
            let phi_amplitude = 0.5 * (phi_max - phi_min);
            if phi_amplitude > 0.0 {
                n.center = 0.5 * (t.theta_max + t.theta_min);
                n.amplitude = amplitude;
                n.mean = mean;
                n.phi_center = 0.5 * (phi_max + phi_min);
                n.phi_amplitude = phi_amplitude;
            }
        }
        self.map.finish_stride(duration);
        self.phi = 0.0;
        self.committed_time = time;
        self.stride_start = time;
        self.committed_phase = 0.0;
        self.tracker = Tracker::default();
        if theta.is_finite() {
            self.normalisation.anchor = self.angle(theta, 0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thigh trajectory with Winter's shape: a fundamental and a second harmonic.
    fn thigh(s: f64, center: f64, amplitude: f64) -> f64 {
        let w = TAU * s;
        center + amplitude * (0.93 * (w + 0.55).cos() + 0.12 * (2.0 * w + 1.0).cos())
    }

    fn error(a: f64, b: f64) -> f64 {
        let e = a - b;
        e - e.round()
    }

    /// Drive the estimator like the controller does (strike, then sample/commit every h).
    fn run(periods: &[(f64, usize)], center: f64, amplitude: f64) -> Vec<(f64, f64)> {
        let h = 0.001;
        let p = ThighPhaseParameters::DEFAULT;
        let mut st = ThighPhaseState::started_at(&p, 1.3, 0.0);
        let mut out = Vec::new();
        let mut t = 0.0;
        for &(period, strides) in periods {
            let n = (period / h).round() as usize;
            for _ in 0..strides {
                for i in 0..n {
                    let s = i as f64 / n as f64;
                    let theta = thigh(s, center, amplitude);
                    if i == 0 && t > 0.0 {
                        st.heel_strike(t, theta);
                    }
                    let phase = st.phase(t, theta);
                    out.push((s, phase));
                    st.commit(t, theta, phase);
                    t += h;
                }
            }
        }
        out
    }

    #[test]
    fn tracks_a_synthetic_thigh_across_a_period_change() {
        // 1.3 s strides, then 1.0 s strides, with a thigh unlike the defaults (offset and
        // smaller): after one stride of adaptation the phase follows the thigh.
        let trace = run(&[(1.3, 4), (1.0, 4)], 1.55, 0.3);
        let n1 = 1300 * 4;
        let rms = |r: &[(f64, f64)]| {
            (r.iter().map(|(s, e)| error(*s, *e).powi(2)).sum::<f64>() / r.len() as f64).sqrt()
        };
        let steady = rms(&trace[1300..n1]);
        let after_change = rms(&trace[n1 + 1000..]);
        assert!(steady < 0.06, "steady {steady}");
        assert!(after_change < 0.06, "after the change {after_change}");
        // the time-based phase at 1.3 s over a 1.0 s stride would be off by 0.115 RMS
        let time_based: Vec<(f64, f64)> = (0..1000)
            .map(|i| (i as f64 / 1000.0, i as f64 * 0.001 / 1.3))
            .collect();
        assert!(rms(&time_based) > 0.1);
        assert!(trace.iter().all(|&(_, s)| (0.0..=1.0).contains(&s)));
    }

    #[test]
    fn adaptation_learns_center_amplitude_and_mean() {
        let h = 0.001;
        let mut st = ThighPhaseState::started_at(&ThighPhaseParameters::DEFAULT, 1.3, 0.0);
        let mut t = 0.0;
        for stride in 0..3 {
            for i in 0..1100 {
                let theta = thigh(i as f64 / 1100.0, 1.5, 0.25);
                if i == 0 && stride > 0 {
                    st.heel_strike(t, theta);
                }
                let phase = st.phase(t, theta);
                st.commit(t, theta, phase);
                t += h;
            }
        }
        let n = st.normalisation;
        let samples: Vec<f64> = (0..1100)
            .map(|i| thigh(i as f64 / 1100.0, 1.5, 0.25))
            .collect();
        let max = samples.iter().copied().fold(f64::MIN, f64::max);
        let min = samples.iter().copied().fold(f64::MAX, f64::min);
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        assert!((n.center - 0.5 * (max + min)).abs() < 1e-3, "{n:?}");
        assert!((n.amplitude - 0.5 * (max - min)).abs() < 1e-3, "{n:?}");
        assert!((n.mean - mean).abs() < 1e-3, "{n:?}");
        // Phi's half-range: that of a sinusoid of this amplitude over 1.1 s, within 10 %
        let sinusoid = n.amplitude * 1.1 / TAU;
        assert!((n.phi_amplitude / sinusoid - 1.0).abs() < 0.1, "{n:?}");
    }

    #[test]
    fn non_finite_samples_hold_the_phase_and_leave_the_state() {
        let mut st = ThighPhaseState::started_at(&ThighPhaseParameters::DEFAULT, 1.3, 0.0);
        st.commit(0.001, 1.9, 0.3);
        let before = st;
        assert_eq!(st.phase(0.002, f64::NAN), 0.3);
        st.commit(0.002, f64::NAN, 0.5);
        assert_eq!(st, before);
    }

    #[test]
    fn start_is_phase_zero_on_winters_heel_strike_posture() {
        let st = ThighPhaseState::started_at(&ThighPhaseParameters::DEFAULT, 1.3, 0.0);
        let s = st.phase(0.0, WINTER_THIGH_AT_STRIKE);
        assert!(s.abs() < 1e-12, "{s}");
    }
}
