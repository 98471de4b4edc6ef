//! The impedance law: `tau = K(s) (theta - theta_eq(s)) + D(s) theta_dot`, tuned, clamped and
//! saturated.
//!
//! Plain functions of plain data: no allocation and nothing beyond `core` f64 arithmetic, so
//! the same code can run on an embedded target. (`LawParameters` also carries its FMI
//! declaration, `LawParameters::declared`, which the law's functions never call.)

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

/// Coefficients per polynomial: `k[i]` multiplies `s^i`, `i = 0..=8`.
pub const N_COEFFICIENTS: usize = 9;
/// Most equilibrium sections; `section_end` has one entry fewer (the last section ends at 1).
pub const MAX_SECTIONS: usize = 4;

legsim_model::parameters! {
    /// Everything the law needs besides the phase and the measured joint state.
    /// `SET_B_TUNED`, the defaults, is the paper's tuned Set B (Tables I, III, IV and Section
    /// III-B), coefficients reordered from the paper's highest-power-first tables to power
    /// index. Each field states its FMI declaration here too; an array declares one variable
    /// per element, `k[0]` .. `k[8]` (FMI 2.0 has no arrays).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct LawParameters: SET_B_TUNED {
        /// Stance stiffness polynomial, indexed by power (`K(s) = sum k[i] s^i`, so each
        /// coefficient is in N.m/rad: `s` is dimensionless).
        pub k: [f64; N_COEFFICIENTS] =
            [0.32, 199.97, -3424.51, 17340.71, -19977.92, 0.0, 0.0, 0.0, 0.0] => 11.., Tunable
            .description("stance stiffness polynomial coefficient of s^{i} (used for s < stance_end; k[0] is also the swing value)")
            .unit("N.m/rad")
            .min(-COEFFICIENT_LIMIT)
            .max(COEFFICIENT_LIMIT),
        /// Stance damping polynomial, indexed by power (each coefficient in N.m.s/rad).
        pub d: [f64; N_COEFFICIENTS] =
            [0.12, 31.21, -158.46, 261.35, -140.21, 0.0, 0.0, 0.0, 0.0] => 20.., Tunable
            .description("stance damping polynomial coefficient of s^{i} (used for s < stance_end; d[0] is also the swing value)")
            .unit("N.m.s/rad")
            .min(-COEFFICIENT_LIMIT)
            .max(COEFFICIENT_LIMIT),
        /// Gait fraction where stance (the polynomials) ends and the swing constants `k[0]`, `d[0]`
        /// take over.
        pub stance_end: f64 = 0.63 => 29, Tunable
            .description("end of stance as a gait fraction, in (0, 1]: the polynomials apply for s < stance_end, k[0] and d[0] after")
            .min(0.0)
            .max(1.0)
            .above(0.0),
        /// Number of equilibrium sections in use, 1..=4.
        pub n_sections: usize = 3 => 34, Tunable
            .description("number of equilibrium sections, 1..4; section j ends at section_end[j], the last one at 1")
            .min(1.0)
            .max(MAX_SECTIONS as f64),
        /// End of section `j` for `j < n_sections - 1`; later entries are unused.
        pub section_end: [f64; MAX_SECTIONS - 1] = [0.40, 0.63, 1.0] => 35.., Tunable
            .description("end of equilibrium section {i} as a gait fraction, in (0, 1]; used only if {i} < n_sections - 1, then < 1 and increasing")
            .min(0.0)
            .max(1.0)
            .above(0.0),
        /// Equilibrium angle of section `j` (rad); entries `>= n_sections` are unused.
        pub theta_eq: [f64; MAX_SECTIONS] = [-0.1745, -0.2617, 0.0, 0.0] => 38.., Tunable
            .description("equilibrium angle of section {i} (dorsiflexion positive); used only if {i} < n_sections")
            .unit("rad")
            .min(-FRAC_PI_2)
            .max(FRAC_PI_2),
        /// Stiffness scale: `K = max(alpha P_k + gamma, 0)`.
        pub alpha: f64 = 0.5 => 30, Tunable
            .description("stiffness scale: K = max(alpha P_k + gamma, 0), >= 0")
            .min(0.0)
            .max(SCALE_LIMIT),
        /// Damping scale: `D = max(beta P_d, 0)`.
        pub beta: f64 = 0.166 => 31, Tunable
            .description("damping scale: D = max(beta P_d, 0), >= 0")
            .min(0.0)
            .max(SCALE_LIMIT),
        /// Constant stiffness offset.
        pub gamma: f64 = 20.0 => 32, Tunable
            .description("constant stiffness offset: K = max(alpha P_k + gamma, 0)")
            .unit("N.m/rad")
            .min(-GAMMA_LIMIT)
            .max(GAMMA_LIMIT),
        /// Symmetric limit of the commanded torque (N.m).
        pub torque_limit: f64 = DEFAULT_TORQUE_LIMIT => 33, Tunable
            .description("symmetric saturation of ankle_torque, > 0")
            .unit("N.m")
            .min(0.0)
            .above(0.0),
        /// Width (gait fraction) of the smooth equilibrium transition centred on each interior
        /// section end; 0 (the default) is the paper's jump. See [`equilibrium_angle`].
        #[serde(default)]
        pub eq_blend: f64 = 0.0 => 47, Tunable
            .description("width (gait fraction) of a smooth (C1, smoothstep) transition of theta_eq centred on each interior section end, limited to half of each adjoining section; 0 = the paper's jump")
            .min(0.0)
            .max(MAX_EQ_BLEND),
    }
}

/// Default torque limit (N.m); see the crate README for the reasoning.
pub const DEFAULT_TORQUE_LIMIT: f64 = 150.0;

// Bounds that keep K and D finite for every admissible parameter value: on s in [0, 1],
// |P(s)| <= 9 * COEFFICIENT_LIMIT, so |K| <= SCALE_LIMIT * 9e7 + GAMMA_LIMIT < 1e11. They sit
// orders of magnitude beyond the paper's values (|k_i| <= 3e4, alpha <= 1, gamma = 20).
/// Bound of every polynomial coefficient `|k[i]|`, `|d[i]|`.
pub const COEFFICIENT_LIMIT: f64 = 1e7;
/// Bound of `alpha` and `beta`.
pub const SCALE_LIMIT: f64 = 1e3;
/// Bound of `|gamma|`.
pub const GAMMA_LIMIT: f64 = 1e5;

impl LawParameters {
    /// The ends of the sections in use (the first `n_sections - 1`) must rise strictly and
    /// stay below 1, the end of the last section: a rule over several variables, checked
    /// after every set of parameters. Unused entries are not checked, so they may hold
    /// anything in range (1.0 by default). Section ends need not relate to `stance_end`: the
    /// equilibria and the impedance curves are sectioned independently (the paper's ends
    /// equal it, 0.63; Sup et al. also section the swing phase).
    pub fn check_section_ends(&self) -> Result<(), String> {
        let active = &self.section_end[..self.n_sections.clamp(1, MAX_SECTIONS) - 1];
        let mut previous = 0.0;
        for (j, &end) in active.iter().enumerate() {
            if end <= previous {
                return Err(format!(
                    "section_end[{j}] = {end} must be greater than the previous section end {previous}"
                ));
            }
            if end >= 1.0 {
                return Err(format!(
                    "section_end[{j}] = {end} must be < 1 with n_sections = {} (the last section \
                     ends at 1)",
                    self.n_sections
                ));
            }
            previous = end;
        }
        Ok(())
    }
}

impl Default for LawParameters {
    fn default() -> Self {
        Self::SET_B_TUNED
    }
}

/// Impedance applied at one phase value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Impedance {
    /// K after tuning and clamping (N.m/rad).
    pub stiffness: f64,
    /// D after tuning and clamping (N.m.s/rad).
    pub damping: f64,
    /// Equilibrium angle (rad).
    pub theta_eq: f64,
    /// `alpha P_k + gamma` before clamping; negative when the stiffness was clamped.
    pub stiffness_unclamped: f64,
    /// `beta P_d` before clamping; negative when the damping was clamped.
    pub damping_unclamped: f64,
}

impl Impedance {
    pub fn clamped(&self) -> bool {
        self.stiffness_unclamped < 0.0 || self.damping_unclamped < 0.0
    }
}

/// Commanded torque and whether the limit cut it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Torque {
    pub value: f64,
    pub saturated: bool,
}

/// `sum c[i] s^i` by Horner's scheme, for finite `s`.
///
/// Leading coefficients that are `+0.0` are skipped: Horner's accumulator starts at `+0.0`
/// and stays `+0.0` through them (`+0.0 * s` is `±0.0` for finite `s`, and `±0.0 + +0.0` is
/// `+0.0` in round-to-nearest), so the result has the same bits as the full 9-term scheme while
/// the paper's degree-4 polynomials need 5 multiply-adds instead of 9 on the critical path.
pub fn polynomial(c: &[f64; N_COEFFICIENTS], s: f64) -> f64 {
    let terms = c
        .iter()
        .rposition(|ci| ci.to_bits() != 0)
        .map_or(0, |i| i + 1);
    c[..terms].iter().rev().fold(0.0, |acc, &ci| acc * s + ci)
}

/// The paper's piecewise impedance curve: the polynomial in stance, its constant term in swing
/// (so K(0) = K(1) and the curve is continuous across heel strike).
pub fn stance_polynomial(c: &[f64; N_COEFFICIENTS], stance_end: f64, s: f64) -> f64 {
    if before(s, stance_end) {
        polynomial(c, s)
    } else {
        c[0]
    }
}

/// Phase points within this distance of a section end or of `stance_end` count as having
/// reached it. The phase often lands on an end exactly in exact arithmetic (a 1 ms step and a
/// 1.3 s stride put s = 0.63 at t = 0.819 s), and masters represent that time differently
/// (n*h, accumulated sums, integer nanoseconds); without the snap, the last bit of the time
/// would choose the branch and the result would depend on the master.
pub const PHASE_SNAP: f64 = 1e-9;

/// Whether phase `s` lies before the boundary `end` (see [`PHASE_SNAP`]).
pub fn before(s: f64, end: f64) -> bool {
    s < end - PHASE_SNAP
}

/// Index of the equilibrium section containing `s`: the first `j` with `s` before
/// `section_end[j]`, else the last section (which ends at 1 and also holds `s = 1`).
pub fn section_index(section_end: &[f64; MAX_SECTIONS - 1], n_sections: usize, s: f64) -> usize {
    let last = n_sections.clamp(1, MAX_SECTIONS) - 1;
    section_end[..last]
        .iter()
        .position(|&end| before(s, end))
        .unwrap_or(last)
}

/// Most `eq_blend`: a transition may take at most half the gait cycle.
pub const MAX_EQ_BLEND: f64 = 0.5;

/// Equilibrium angle at phase `s`: `theta_eq[j]` of the section containing `s`, or with
/// `eq_blend > 0` a C1 transition across each interior section end `b`:
///
/// ```text
/// theta_eq(s) = theta_eq[j] + (theta_eq[j+1] - theta_eq[j]) smoothstep((s - b + h) / 2h)
///     for |s - b| < h,  smoothstep(x) = x^2 (3 - 2x),
///     h = min(eq_blend / 2, half the length of each of the two sections that meet at b)
/// ```
///
/// The transition is centred on `b` (it reaches the midpoint there), never overlaps the next
/// one and never leaves [0, 1]; outside the windows the value is the paper's, bit for bit. The
/// heel-strike boundary (last section to section 0) is not blended: the phase itself jumps
/// there.
#[inline]
pub fn equilibrium_angle(p: &LawParameters, s: f64) -> f64 {
    let j = section_index(&p.section_end, p.n_sections, s);
    if p.eq_blend <= 0.0 {
        p.theta_eq[j]
    } else {
        blended_equilibrium(p, j, s)
    }
}

#[inline(never)]
fn blended_equilibrium(p: &LawParameters, j: usize, s: f64) -> f64 {
    let theta = p.theta_eq[j];
    let last = p.n_sections.clamp(1, MAX_SECTIONS) - 1;
    // the section's own ends: 0 / 1 stand for no boundary on that side
    let start = if j == 0 { 0.0 } else { p.section_end[j - 1] };
    let end = if j == last { 1.0 } else { p.section_end[j] };
    if j < last {
        let h = blend_half_width(p, j);
        if s > end - h {
            return blend(theta, p.theta_eq[j + 1], (s - (end - h)) / (2.0 * h));
        }
    }
    if j > 0 {
        let h = blend_half_width(p, j - 1);
        if s < start + h {
            return blend(p.theta_eq[j - 1], theta, (s - (start - h)) / (2.0 * h));
        }
    }
    theta
}

/// Half-width of the transition at interior section end `b = section_end[k]`.
fn blend_half_width(p: &LawParameters, k: usize) -> f64 {
    let last = p.n_sections.clamp(1, MAX_SECTIONS) - 1;
    let b = p.section_end[k];
    let before = if k == 0 { 0.0 } else { p.section_end[k - 1] };
    let after = if k + 1 == last {
        1.0
    } else {
        p.section_end[k + 1]
    };
    (0.5 * p.eq_blend)
        .min(0.5 * (b - before))
        .min(0.5 * (after - b))
}

/// `from + (to - from) smoothstep(x)`, `x` clamped to [0, 1].
fn blend(from: f64, to: f64, x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    from + (to - from) * (x * x * (3.0 - 2.0 * x))
}

/// Tuned and clamped K, D and the equilibrium at phase `s`.
///
/// Negative impedance would make the joint actively unstable, and the published stiffness and
/// damping polynomials do dip below zero (see `known_facts_about_the_published_numbers`), so
/// both are clamped at zero; the unclamped values are kept for reporting.
pub fn impedance(p: &LawParameters, s: f64) -> Impedance {
    let stiffness_unclamped = p.alpha * stance_polynomial(&p.k, p.stance_end, s) + p.gamma;
    let damping_unclamped = p.beta * stance_polynomial(&p.d, p.stance_end, s);
    Impedance {
        stiffness: stiffness_unclamped.max(0.0),
        damping: damping_unclamped.max(0.0),
        theta_eq: equilibrium_angle(p, s),
        stiffness_unclamped,
        damping_unclamped,
    }
}

/// `K (theta - theta_eq) + D theta_dot`, limited to `|tau| <= torque_limit`.
pub fn torque(imp: &Impedance, theta: f64, theta_dot: f64, torque_limit: f64) -> Torque {
    let raw = imp.stiffness * (theta - imp.theta_eq) + imp.damping * theta_dot;
    if raw > torque_limit {
        Torque {
            value: torque_limit,
            saturated: true,
        }
    } else if raw < -torque_limit {
        Torque {
            value: -torque_limit,
            saturated: true,
        }
    } else {
        Torque {
            value: raw,
            saturated: false,
        }
    }
}

/// Exact `(d tau / d theta, d tau / d theta_dot)`: `(K, D)` inside the limit, zero where the
/// limit holds the torque constant.
pub fn torque_sensitivity(imp: &Impedance, torque: &Torque) -> (f64, f64) {
    if torque.saturated {
        (0.0, 0.0)
    } else {
        (imp.stiffness, imp.damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_matches_power_sum() {
        let c = [1.0, -2.0, 3.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.25];
        let s: f64 = 0.37;
        let direct: f64 = c
            .iter()
            .enumerate()
            .map(|(i, ci)| ci * s.powi(i as i32))
            .sum();
        assert!((polynomial(&c, s) - direct).abs() < 1e-14);
    }

    #[test]
    fn skipping_leading_zeros_keeps_every_bit() {
        let full =
            |c: &[f64; N_COEFFICIENTS], s: f64| c.iter().rev().fold(0.0, |acc, &ci| acc * s + ci);
        let sets = [
            LawParameters::SET_B_TUNED.k,
            LawParameters::SET_B_TUNED.d,
            [0.0; N_COEFFICIENTS],
            [-0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.5, 0.0, -0.0, 2.0, 0.0, 0.0, -0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0],
        ];
        for c in &sets {
            for i in 0..=1000 {
                for s in [i as f64 / 1000.0, -(i as f64) / 700.0, i as f64 * 1e3] {
                    assert_eq!(
                        polynomial(c, s).to_bits(),
                        full(c, s).to_bits(),
                        "{c:?} at {s}"
                    );
                }
            }
        }
    }

    #[test]
    fn blended_equilibrium_is_c1_and_the_paper_outside_the_windows() {
        let mut p = LawParameters::SET_B_TUNED;
        p.eq_blend = 0.06;
        let n = 100_000;
        let ds = 1.0 / n as f64;
        let mut max_step: f64 = 0.0;
        let mut max_slope_change: f64 = 0.0;
        let mut previous_slope = 0.0;
        for i in 0..n {
            let s = i as f64 * ds;
            let (a, b) = (equilibrium_angle(&p, s), equilibrium_angle(&p, s + ds));
            let slope = (b - a) / ds;
            max_step = max_step.max((b - a).abs());
            if i > 0 {
                max_slope_change = max_slope_change.max((slope - previous_slope).abs());
            }
            previous_slope = slope;
            let outside = (s - 0.40).abs() >= 0.03 && (s - 0.63).abs() >= 0.03;
            let mut paper = p;
            paper.eq_blend = 0.0;
            if outside {
                assert_eq!(
                    a.to_bits(),
                    equilibrium_angle(&paper, s).to_bits(),
                    "s = {s}"
                );
            }
        }
        // the largest jump is 0.2617 rad at 0.63: with a 0.06-wide smoothstep the steepest
        // slope is 1.5 * 0.2617 / 0.06 = 6.5 rad per unit phase
        assert!(max_step < 6.6 * ds, "{max_step}");
        // C1: the slope changes by O(ds) between neighbouring samples (no kink)
        assert!(max_slope_change < 1e3 * ds, "{max_slope_change}");
        assert!((equilibrium_angle(&p, 0.40) - 0.5 * (-0.1745 - 0.2617)).abs() < 1e-15);
    }

    #[test]
    fn blend_windows_never_overlap() {
        let mut p = LawParameters::SET_B_TUNED;
        p.n_sections = 4;
        p.section_end = [0.1, 0.15, 0.9];
        p.theta_eq = [0.0, 1.0, 2.0, 3.0];
        p.eq_blend = MAX_EQ_BLEND;
        let mut previous = equilibrium_angle(&p, 0.0);
        assert_eq!(previous, 0.0);
        for i in 1..=10_000 {
            let theta = equilibrium_angle(&p, i as f64 / 10_000.0);
            assert!(theta >= previous, "monotone between increasing equilibria");
            previous = theta;
        }
        assert_eq!(previous, 3.0);
        assert_eq!(equilibrium_angle(&p, 0.125), 1.0);
    }

    #[test]
    fn section_lookup_uses_only_active_ends() {
        let ends = [0.4, 0.63, 1.0];
        assert_eq!(section_index(&ends, 3, 0.0), 0);
        assert_eq!(section_index(&ends, 3, 0.3999), 0);
        assert_eq!(section_index(&ends, 3, 0.4), 1);
        assert_eq!(section_index(&ends, 3, 0.63), 2);
        assert_eq!(section_index(&ends, 3, 1.0), 2);
        assert_eq!(section_index(&ends, 1, 0.1), 0);
        assert_eq!(section_index(&[0.1, 0.2, 0.3], 4, 1.0), 3);
    }
}
