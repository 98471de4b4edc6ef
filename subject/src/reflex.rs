//! The subject's control: Geyer and Herr 2010's spinal reflexes with the supraspinal foot
//! placement and trunk lean targets of Song and Geyer 2015, per biological leg.
//!
//! Stimulations (all feedback delayed: `F_SOL, F_GAS, l_TA` 20 ms; `F_VAS`, knee angle and
//! rate, the contact flag 10 ms; `F_HAM, F_GLU, l_HFL, l_HAM`, trunk pitch and rate, leg load
//! 5 ms; forces in units of the unit's `Fmax`, lengths in `lopt`, `[x]+ = max(x, 0)`):
//!
//! ```text
//! stance  SOL = S0 + G_SOL F_SOL
//!         TA  = S0 + G_TA [l_TA - l_off,TA]+ - G_SOLTA F_SOL
//!         GAS = S0 + G_GAS F_GAS
//!         VAS = S0,VAS + G_VAS F_VAS - k_phi [phi_off - phi_k]+   (while phi_k' < 0)
//!         u   = k_p (theta - theta_ref) + k_d theta'
//!         HAM = S0 + G_HAM F_HAM + S (S0,bal + [u]+)
//!         GLU = S0 + G_GLU F_GLU + K_glu S (S0,bal + [u]+)
//!         HFL = S (S0,bal + [-u]+)                               (the flexor half of the PD)
//! swing   HFL = S0 + G_HFL [l_HFL - l_off,HFL]+ - G_HAMHFL [l_HAM - l_off,HAM]+
//!               + k_lean (theta - theta_ref) + [K_p,a (alpha - alpha_tgt) + K_d,a alpha']+
//!         GLU = S0 + G_GLU,sw F_GLU + [-K_p,a (alpha - alpha_tgt) - K_d,a alpha']+
//!         HAM = S0 + G_HAM,sw F_HAM
//!         TA  = S0 + G_TA [l_TA - l_off,TA]+,        SOL = GAS = VAS = S0
//! target  alpha_tgt = alpha_0 - C_d d - C_v v,   theta_ref = theta_0 - k_x x - k_v x'
//! ```
//!
//! with `S` the leg's load (vertical ground reaction over the HAT's weight, clamped to [0, 1],
//! low-passed at 20 ms as the lab's thigh load sensor), `alpha` the leg angle (the ankle-to-hip
//! line from the forward horizontal: 90 deg vertical, less with the foot ahead; undelayed, as in
//! the lab's swing layer), `d` the hip's lead over the stance ankle, `v` the walking speed over
//! the belt surface, `x, x'` the hip's place and speed in the lab.
//!
//! **Stance and swing.** A leg is in stance while one of its contact points touches the belt
//! (the lab's flag, 10 ms delayed). In double support the trailing leg (the one whose partner
//! touched down last) blends its stance and swing stimulations by its own load,
//! `S stance + (1 - S) swing`, as the lab's stimulation mixing does (GH2010 shifts HFL and GLU
//! by a constant instead).
//!
//! **Sources of the structure and the starting gains**: the stance reflexes, trunk PD, load
//! blend and their hand gains are GH2010's as the Geyer lab wired them
//! (nitishthatte/Neuromuscular-Transfemoral-Prosthesis-Model, `IntactModel/ControlParams.m`);
//! GH2010's swing reflexes (HFL length and lean, HAM-HFL inhibition, late-swing HAM and GLU
//! force feedback) with the starting values SCONE's GH2010 controller gives them
//! (`ControllerGH2010.scone`); the leg placement PD on HFL and GLU (Song and Geyer 2015's M6,
//! gain scales of osim-rl's `loco_reflex_song2019.py`) and the SIMBICON-style target (the
//! lab's `simbicon` constants, 85 deg, 5 deg/m, 5 deg/(m/s)). **The treadmill regulation
//! (`k_x`, `k_v` on the lean target) is a modelling choice no paper sources**: on a belt the
//! subject must hold its place, so its speed is regulated, not emergent.

use crate::anthropometry::Muscle;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Pre-stimulation `S0` (GH2010).
pub const PRE_STIMULATION: f64 = 0.01;

/// Declares the gains once: the struct, its published values and its view as a vector.
macro_rules! gains {
    ($($(#[$doc:meta])* $name:ident = $default:expr),* $(,)?) => {
        /// The reflex and supraspinal gains: what the optimisation tunes.
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Gains {
            $($(#[$doc])* pub $name: f64,)*
        }

        impl Gains {
            /// The published starting point (module docs): GH2010's stance gains as the lab set
            /// them, SCONE's GH2010 swing values, Song's placement scales, the lab's SIMBICON
            /// target; the treadmill terms are assumptions.
            pub const PUBLISHED: Gains = Gains { $($name: $default,)* };
            /// The gains' names, in the order of [`Gains::values`].
            pub const NAMES: [&'static str; COUNT] = [$(stringify!($name),)*];
            /// The gains as a model's parameters name them (`gain_<name>`), in the same order.
            pub const PARAMETER_NAMES: [&'static str; COUNT] =
                [$(concat!("gain_", stringify!($name)),)*];
            /// Each gain's reader, in the order of [`Gains::NAMES`].
            pub const GET: [fn(&Gains) -> f64; COUNT] = [$(|g: &Gains| g.$name,)*];
            /// Each gain's writer, in the order of [`Gains::NAMES`].
            pub const SET: [fn(&mut Gains, f64); COUNT] = [$(|g: &mut Gains, x: f64| g.$name = x,)*];

            /// The gains as a vector, in the order of [`Gains::NAMES`].
            pub fn values(&self) -> [f64; COUNT] {
                [$(self.$name,)*]
            }

            /// The gains from a vector in the order of [`Gains::NAMES`].
            pub fn from_values(v: &[f64; COUNT]) -> Gains {
                let mut i = 0;
                $(let $name = v[i]; i += 1;)*
                let _ = i;
                Gains { $($name,)* }
            }
        }
    };
}

/// Number of gains.
pub const COUNT: usize = 28;

gains! {
    /// SOL force feedback `G_SOL` (per Fmax).
    sol_force = 1.2,
    /// TA length feedback `G_TA`.
    ta_length = 1.1,
    /// SOL-to-TA inhibition `G_SOLTA` (per SOL Fmax).
    sol_ta = 0.4,
    /// GAS force feedback `G_GAS`.
    gas_force = 1.1,
    /// VAS force feedback `G_VAS`.
    vas_force = 1.5,
    /// VAS pre-stimulation `S0,VAS`.
    vas_prestimulation = 0.08,
    /// Knee over-extension inhibition of VAS `k_phi` (per rad).
    knee_overextension = 2.0,
    /// HAM force feedback in stance `G_HAM`.
    ham_force = 0.30,
    /// GLU force feedback in stance `G_GLU`.
    glu_force = 0.5,
    /// Trunk PD position gain `k_p` (per rad).
    trunk_position = 1.0 / (30.0 * DEG),
    /// Trunk PD speed gain `k_d` (s/rad).
    trunk_speed = 0.2,
    /// GLU's share of the trunk PD `K_glu`.
    glu_share = 0.7,
    /// Balance pre-stimulation `S0,bal` of the stance hip muscles.
    balance_prestimulation = 0.05,
    /// HFL length feedback in swing `G_HFL`.
    hfl_length = 0.35,
    /// Its offset `l_off,HFL` (lopt).
    hfl_length_offset = 0.6,
    /// HAM length inhibition of HFL in swing `G_HAMHFL`.
    ham_hfl = 4.0,
    /// Its offset `l_off,HAM` (lopt).
    ham_length_offset = 0.85,
    /// HFL trunk-lean term in swing `k_lean` (per rad).
    hfl_lean = 1.15,
    /// HAM force feedback in swing.
    ham_swing_force = 0.65,
    /// GLU force feedback in swing.
    glu_swing_force = 0.4,
    /// Leg placement position gain `K_p,a` (per rad).
    placement_position = 1.0,
    /// Leg placement speed gain `K_d,a` (s/rad).
    placement_speed = 0.1,
    /// Target leg angle at rest `alpha_0` (rad).
    leg_angle = 85.0 * DEG,
    /// Foot placement on the hip's lead `C_d` (rad/m).
    placement_lead = 5.0 * DEG,
    /// Foot placement on the speed `C_v` (rad s/m).
    placement_velocity = 5.0 * DEG,
    /// Trunk lean target `theta_0` (rad, forward).
    trunk_lean = 6.0 * DEG,
    /// Lean target per metre behind the belt's middle `k_x` (rad/m).
    belt_position = 0.1,
    /// Lean target per m/s of backward drift `k_v` (rad s/m).
    belt_velocity = 0.1,
}

/// TA's length offset `l_off,TA = 1 - 0.5 w` (GH2010).
pub const TA_LENGTH_OFFSET: f64 = 1.0 - 0.5 * crate::muscle::WIDTH;
/// The knee angle below which VAS is inhibited while extending, `phi_off` (10 deg flexion, GH2010).
pub const KNEE_OFFSET: f64 = 10.0 * DEG;
/// The lean target's limits around `theta_0` from the treadmill regulation (an assumption).
pub const LEAN_REGULATION_LIMIT: f64 = 10.0 * DEG;

/// What one leg's reflexes read (already delayed).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegSignals {
    /// Unit forces over Fmax, in [`Muscle`] order.
    pub force: [f64; 7],
    /// Fibre lengths over lopt, in [`Muscle`] order.
    pub fibre: [f64; 7],
    /// Knee flexion (rad) and its rate (rad/s).
    pub knee: f64,
    /// Knee flexion rate (rad/s).
    pub knee_rate: f64,
    /// In stance (a contact point on the belt).
    pub stance: bool,
    /// Load `S` in [0, 1].
    pub load: f64,
    /// Leg angle `alpha` (rad) and rate (undelayed).
    pub leg_angle: f64,
    /// Leg angle rate (rad/s).
    pub leg_angle_rate: f64,
}

/// What the trunk and the supraspinal layer read.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodySignals {
    /// Trunk pitch (rad, forward) and its rate, delayed.
    pub pitch: f64,
    /// Trunk pitch rate (rad/s).
    pub pitch_rate: f64,
    /// Speed over the belt surface (m/s).
    pub speed: f64,
    /// Hip position in the lab (m) and its speed.
    pub position: f64,
    /// Hip speed in the lab (m/s).
    pub lab_speed: f64,
}

/// The lean target with the treadmill regulation.
pub fn lean_target(g: &Gains, body: &BodySignals) -> f64 {
    let regulation = (-g.belt_position * body.position - g.belt_velocity * body.lab_speed)
        .clamp(-LEAN_REGULATION_LIMIT, LEAN_REGULATION_LIMIT);
    g.trunk_lean + regulation
}

/// The leg's target angle for a foot placed against the other leg's stance ankle.
pub fn leg_angle_target(g: &Gains, body: &BodySignals, stance_lead: f64) -> f64 {
    g.leg_angle - g.placement_lead * stance_lead - g.placement_velocity * body.speed
}

/// The stance stimulations of one leg.
pub fn stance(g: &Gains, leg: &LegSignals, body: &BodySignals, theta_ref: f64) -> [f64; 7] {
    let f = &leg.force;
    let s0 = PRE_STIMULATION;
    let mut out = [s0; 7];
    out[Muscle::Sol as usize] += g.sol_force * f[Muscle::Sol as usize];
    out[Muscle::Ta as usize] += g.ta_length
        * (leg.fibre[Muscle::Ta as usize] - TA_LENGTH_OFFSET).max(0.0)
        - g.sol_ta * f[Muscle::Sol as usize];
    out[Muscle::Gas as usize] += g.gas_force * f[Muscle::Gas as usize];
    let overextension = if leg.knee < KNEE_OFFSET && leg.knee_rate < 0.0 {
        g.knee_overextension * (KNEE_OFFSET - leg.knee)
    } else {
        0.0
    };
    out[Muscle::Vas as usize] =
        g.vas_prestimulation + g.vas_force * f[Muscle::Vas as usize] - overextension;
    let u = g.trunk_position * (body.pitch - theta_ref) + g.trunk_speed * body.pitch_rate;
    let extend = ((g.balance_prestimulation + u.max(0.0)) * leg.load).clamp(0.0, 1.0);
    let flex = ((g.balance_prestimulation - u.min(0.0)) * leg.load).clamp(0.0, 1.0);
    out[Muscle::Ham as usize] += g.ham_force * f[Muscle::Ham as usize] + extend;
    out[Muscle::Glu as usize] += g.glu_force * f[Muscle::Glu as usize] + g.glu_share * extend;
    out[Muscle::Hfl as usize] = flex;
    out
}

/// The swing stimulations of one leg toward the target leg angle `alpha_tgt`.
pub fn swing(
    g: &Gains,
    leg: &LegSignals,
    body: &BodySignals,
    theta_ref: f64,
    alpha_tgt: f64,
) -> [f64; 7] {
    let s0 = PRE_STIMULATION;
    let mut out = [s0; 7];
    let placement =
        g.placement_position * (leg.leg_angle - alpha_tgt) + g.placement_speed * leg.leg_angle_rate;
    out[Muscle::Hfl as usize] += g.hfl_length
        * (leg.fibre[Muscle::Hfl as usize] - g.hfl_length_offset).max(0.0)
        - g.ham_hfl * (leg.fibre[Muscle::Ham as usize] - g.ham_length_offset).max(0.0)
        + g.hfl_lean * (body.pitch - theta_ref)
        + placement.max(0.0);
    out[Muscle::Glu as usize] +=
        g.glu_swing_force * leg.force[Muscle::Glu as usize] + (-placement).max(0.0);
    out[Muscle::Ham as usize] += g.ham_swing_force * leg.force[Muscle::Ham as usize];
    out[Muscle::Ta as usize] +=
        g.ta_length * (leg.fibre[Muscle::Ta as usize] - TA_LENGTH_OFFSET).max(0.0);
    out
}

/// A leg's stimulations from its phase: stance alone, swing alone, or, for the trailing leg of
/// a double support, blended by its load. Clamped to `[S0, 1]`.
pub fn mix(
    stance: &[f64; 7],
    swing: &[f64; 7],
    in_stance: bool,
    trailing: bool,
    load: f64,
) -> [f64; 7] {
    let w = match (in_stance, trailing) {
        (true, false) => 1.0,
        (true, true) => load.clamp(0.0, 1.0),
        (false, _) => 0.0,
    };
    let mut out = [0.0; 7];
    for i in 0..7 {
        out[i] = (w * stance[i] + (1.0 - w) * swing[i]).clamp(PRE_STIMULATION, 1.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trunk_leaning_too_far_forward_drives_the_stance_hip_extensors() {
        let g = Gains::PUBLISHED;
        let leg = LegSignals {
            load: 1.0,
            stance: true,
            fibre: [1.0; 7],
            ..Default::default()
        };
        let forward = BodySignals {
            pitch: 20.0 * DEG,
            ..Default::default()
        };
        let back = BodySignals {
            pitch: -10.0 * DEG,
            ..Default::default()
        };
        let a = stance(&g, &leg, &forward, 6.0 * DEG);
        let b = stance(&g, &leg, &back, 6.0 * DEG);
        assert!(a[Muscle::Glu as usize] > b[Muscle::Glu as usize]);
        assert!(a[Muscle::Ham as usize] > b[Muscle::Ham as usize]);
        assert!(b[Muscle::Hfl as usize] > a[Muscle::Hfl as usize]);
        // unloaded, the balance terms vanish
        let unloaded = LegSignals { load: 0.0, ..leg };
        assert_eq!(
            stance(&g, &unloaded, &forward, 6.0 * DEG)[Muscle::Hfl as usize],
            0.0
        );
    }

    #[test]
    fn a_leg_behind_its_target_is_flexed_forward() {
        let g = Gains::PUBLISHED;
        let behind = LegSignals {
            leg_angle: 100.0 * DEG,
            fibre: [1.0; 7],
            ..Default::default()
        };
        let ahead = LegSignals {
            leg_angle: 70.0 * DEG,
            ..behind
        };
        let body = BodySignals::default();
        let target = 80.0 * DEG;
        let s_behind = swing(&g, &behind, &body, 0.0, target);
        let s_ahead = swing(&g, &ahead, &body, 0.0, target);
        assert!(s_behind[Muscle::Hfl as usize] > s_ahead[Muscle::Hfl as usize]);
        assert!(s_ahead[Muscle::Glu as usize] > s_behind[Muscle::Glu as usize]);
    }

    #[test]
    fn the_trailing_leg_hands_over_with_its_load() {
        let st = [0.5; 7];
        let sw = [0.1; 7];
        assert_eq!(mix(&st, &sw, true, false, 0.2), st);
        assert_eq!(mix(&st, &sw, false, false, 0.9), sw);
        let m = mix(&st, &sw, true, true, 0.25);
        assert!((m[0] - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_faster_walker_places_its_foot_further_ahead() {
        let g = Gains::PUBLISHED;
        let slow = BodySignals {
            speed: 0.5,
            ..Default::default()
        };
        let fast = BodySignals {
            speed: 1.5,
            ..Default::default()
        };
        assert!(leg_angle_target(&g, &fast, 0.0) < leg_angle_target(&g, &slow, 0.0));
    }
}
