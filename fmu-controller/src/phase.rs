//! The time-based gait phase and heel-strike detection.
//!
//! `s = (t - t_strike) / stride_period`, clamped to [0, 1]. A heel strike is the first
//! `heel_force` sample that reaches `heel_strike_threshold` while the detector is armed. The
//! detector disarms at every heel strike and re-arms at a sample below
//! `heel_strike_threshold - heel_strike_hysteresis` taken at least `refractory_time` after
//! that strike, so contact bounces neither reset the phase nor leave the detector armed into
//! mid-stance. The start of the simulation counts as a heel strike (disarmed, like any other).
//!
//! Plain data and `core` f64 arithmetic only.

use serde::{Deserialize, Serialize};

/// Time comparisons within this distance (s) count as reached (see `law::PHASE_SNAP`).
pub const TIME_SNAP: f64 = 1e-9;

legsim_model::parameters! {
    /// The time-based phase and the heel-strike detector; the crate README gives the reasoning
    /// for each default.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct PhaseParameters: DEFAULT {
        /// Duration of one stride (s).
        pub stride_period: f64 = 1.3 => 42, Tunable
            .description("duration of one stride for the time-based phase, > 0")
            .unit("s")
            .min(0.0)
            .above(0.0),
        /// Heel force that marks heel strike (N).
        pub heel_strike_threshold: f64 = 50.0 => 43, Tunable
            .description("heel force that marks heel strike, > 0")
            .unit("N")
            .min(0.0)
            .above(0.0),
        /// Re-arming needs the force below `threshold - hysteresis` (N).
        pub heel_strike_hysteresis: f64 = 20.0 => 44, Tunable
            .description("the detector re-arms only below heel_strike_threshold - heel_strike_hysteresis; >= 0 and < heel_strike_threshold")
            .unit("N")
            .min(0.0),
        /// Shortest time between a heel strike and re-arming (s).
        pub refractory_time: f64 = 0.3 => 45, Tunable
            .description("the detector re-arms no earlier than this after a heel strike (contact bounces); >= 0 and < stride_period")
            .unit("s")
            .min(0.0),
        /// A stride counts as missed once the raw phase passes `1 + missed_strike_margin`
        /// without a heel strike (fraction of a stride).
        pub missed_strike_margin: f64 = 0.1 => 46, Tunable
            .description("a stride counts as missed when the raw phase passes n + missed_strike_margin without a heel strike; in [0, 1]")
            .min(0.0)
            .max(1.0),
    }
}

impl PhaseParameters {
    /// The detector's rules over several variables, checked after every set of parameters:
    /// the re-arm level lies above 0 N only if the hysteresis is below the threshold, and
    /// the refractory time must end within a stride.
    pub fn check_detector(&self) -> Result<(), String> {
        if self.heel_strike_hysteresis >= self.heel_strike_threshold {
            return Err(format!(
                "heel_strike_hysteresis = {} must be < heel_strike_threshold = {} (else the \
                 detector never re-arms)",
                self.heel_strike_hysteresis, self.heel_strike_threshold
            ));
        }
        if self.refractory_time >= self.stride_period {
            return Err(format!(
                "refractory_time = {} s must be < stride_period = {} s",
                self.refractory_time, self.stride_period
            ));
        }
        Ok(())
    }

    fn rearm_level(&self) -> f64 {
        self.heel_strike_threshold - self.heel_strike_hysteresis
    }
}

impl Default for PhaseParameters {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What the detector concluded from one `heel_force` sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detection {
    /// A heel strike: the phase restarts at this sample.
    HeelStrike,
    /// The force fell low enough after the refractory time: the next rising edge counts.
    Rearmed,
    /// Nothing changed (including a non-finite sample, which is ignored).
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseState {
    /// Time of the last heel strike (or of the start), the origin of the phase (s).
    pub last_strike_time: f64,
    /// Whether the next sample at or above the threshold is a heel strike.
    pub armed: bool,
    /// Missed strides already counted since the last heel strike.
    pub misses_this_stride: u32,
    /// Missed strides since the start.
    pub missed_strikes: u32,
}

impl PhaseState {
    /// The state at the start of a simulation, which counts as a heel strike.
    pub fn started_at(time: f64) -> Self {
        PhaseState {
            last_strike_time: time,
            armed: false,
            misses_this_stride: 0,
            missed_strikes: 0,
        }
    }

    /// Feed one new `heel_force` sample taken at `time`.
    ///
    /// A non-finite sample carries no information about contact, so it neither strikes,
    /// re-arms nor disarms; detection resumes with the next finite sample.
    pub fn detect(&mut self, p: &PhaseParameters, time: f64, heel_force: f64) -> Detection {
        if !heel_force.is_finite() {
            return Detection::None;
        }
        if self.armed && heel_force >= p.heel_strike_threshold {
            self.restart_stride(time);
            return Detection::HeelStrike;
        }
        // Snapped like the section ends (law::PHASE_SNAP): with a 1 ms step the refractory time
        // often ends on a communication point exactly, and the master's time representation
        // must not decide whether it is over.
        let refractory_over = time - self.last_strike_time >= p.refractory_time - TIME_SNAP;
        if !self.armed && refractory_over && heel_force < p.rearm_level() {
            self.armed = true;
            return Detection::Rearmed;
        }
        Detection::None
    }

    fn restart_stride(&mut self, time: f64) {
        self.last_strike_time = time;
        self.armed = false;
        self.misses_this_stride = 0;
    }

    /// `(t - t_strike) / stride_period`, unclamped.
    pub fn raw_phase(&self, p: &PhaseParameters, time: f64) -> f64 {
        (time - self.last_strike_time) / p.stride_period
    }

    /// The gait phase `s` in [0, 1], held at 1 while a heel strike is late.
    pub fn phase(&self, p: &PhaseParameters, time: f64) -> f64 {
        self.raw_phase(p, time).clamp(0.0, 1.0)
    }

    /// Count strides that ended without a heel strike up to `time`; returns how many were
    /// newly counted. Stride `n` (n = 1, 2, ...) is missed once the raw phase passes
    /// `n + missed_strike_margin`; the margin keeps a strike that arrives on time up to
    /// sampling and threshold-crossing delays from counting as missed.
    pub fn count_missed_strides(&mut self, p: &PhaseParameters, time: f64) -> u32 {
        let overdue = self.raw_phase(p, time) - p.missed_strike_margin;
        // `as u32` truncates toward zero and saturates, which is floor for overdue >= 0.
        let missed = if overdue >= 1.0 - crate::law::PHASE_SNAP {
            (overdue + crate::law::PHASE_SNAP) as u32
        } else {
            0
        };
        let new = missed.saturating_sub(self.misses_this_stride);
        self.misses_this_stride += new;
        self.missed_strikes = self.missed_strikes.saturating_add(new);
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_samples_are_ignored() {
        let p = PhaseParameters::DEFAULT;
        let mut st = PhaseState::started_at(0.0);
        assert_eq!(st.detect(&p, 0.5, 0.0), Detection::Rearmed);
        assert_eq!(st.detect(&p, 0.6, f64::NAN), Detection::None);
        assert_eq!(st.detect(&p, 0.7, f64::INFINITY), Detection::None);
        assert!(st.armed);
        assert_eq!(st.detect(&p, 0.8, 60.0), Detection::HeelStrike);
    }

    #[test]
    fn missed_strides_count_once_each() {
        let p = PhaseParameters::DEFAULT;
        let mut st = PhaseState::started_at(0.0);
        assert_eq!(st.count_missed_strides(&p, 1.3 * 1.05), 0);
        assert_eq!(st.count_missed_strides(&p, 1.3 * 1.11), 1);
        assert_eq!(st.count_missed_strides(&p, 1.3 * 1.5), 0);
        assert_eq!(st.count_missed_strides(&p, 1.3 * 2.2), 1);
        assert_eq!(st.missed_strikes, 2);
    }
}
