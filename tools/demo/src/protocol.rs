//! The paper's treadmill protocol, one definition for `legsim demo`, `legsim sweep` and
//! `legsim tune`: the subject (68 kg, 1.70 m) on the belt at 0.7 m/s, the stride period of
//! controller and plant, the plant's seeded stride-to-stride variability, 20 strides at a 1 ms
//! communication step, the metrics over the last 15. A sweep point and the demo's run of a set
//! agree to the bit when their parameters agree.
//!
//! [`Protocol::params`] are the overrides every run of the protocol gets before the command's
//! own `--param` (which win), each with where it comes from, so that an output can record the
//! protocol in full.

use legsim_cosim::params::ParamOverride;
use legsim_cosim::ssp::SystemStructure;

use super::{BELT_SPEED, BODY_HEIGHT, BODY_MASS, STEP, STRIDE_PERIOD};

/// Strides the demo runs per set.
pub const STRIDES: usize = 20;
/// Complete strides, counted from the end, the metrics average.
pub const AVERAGE_LAST: usize = 15;
/// Extra simulated time past the last stride, in strides, so that its closing heel strike (the
/// wrap of `plant.gait_phase` that completes the stride) is recorded even with rounding of the
/// phase.
pub const CLOSING_MARGIN: f64 = 0.05;

/// One override of the protocol and its source.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Applied {
    /// `INSTANCE.NAME=VALUE`.
    pub assignment: ParamOverride,
    /// Where the value comes from.
    pub source: &'static str,
}

/// The protocol of one run: its stride period (the paper's 1.3 s; the subject's own when
/// synchronised) and strides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    /// The controller's and the plant's `stride_period` (s).
    pub stride_period: f64,
    /// Strides simulated.
    pub strides: usize,
}

impl Protocol {
    /// The paper's: 20 strides of 1.3 s.
    pub const PAPER: Protocol = Protocol {
        stride_period: STRIDE_PERIOD,
        strides: STRIDES,
    };

    /// The overrides of every run, in order.
    pub fn params(&self) -> Vec<Applied> {
        let p = |assignment: ParamOverride, source| Applied { assignment, source };
        vec![
            p(
                ParamOverride::new("controller.stride_period", self.stride_period),
                "the paper's stride period (the subject's own when synchronised)",
            ),
            p(
                ParamOverride::new("plant.stride_period", self.stride_period),
                "the controller's stride period: the plant's gait runs at it",
            ),
            p(
                ParamOverride::new("plant.belt_speed", BELT_SPEED),
                "the paper's belt speed (data/paper_parameter_sets.json experiment)",
            ),
            p(
                ParamOverride::new("plant.body_mass", BODY_MASS),
                "the paper's subject (experiment.subject_mass_kg)",
            ),
            p(
                ParamOverride::new("plant.body_height", BODY_HEIGHT),
                "the paper's subject (experiment.subject_height_m)",
            ),
            // Seeded: the same run every time, so that the mean +- SD bands over the analysed
            // strides mean what the paper's do.
            p(
                ParamOverride::new("plant.variability", 1),
                "stride-to-stride variability, seeded",
            ),
        ]
    }

    /// The assignments of [`Protocol::params`].
    pub fn assignments(&self) -> Vec<ParamOverride> {
        self.params().into_iter().map(|a| a.assignment).collect()
    }

    /// Stop time of a run: its strides and the heel strike that closes the last.
    pub fn stop_time(&self) -> f64 {
        (self.strides as f64 + CLOSING_MARGIN) * self.stride_period
    }

    /// The communication step (s).
    pub fn step(&self) -> f64 {
        STEP
    }
}

/// Whether `system` is the paper's treadmill (a `controller` and a `plant` of the shipped
/// FMUs), which the protocol's parameters name.
pub fn is_treadmill(system: &SystemStructure) -> bool {
    let has = |name: &str, fmu: &str| {
        system
            .components
            .iter()
            .any(|c| c.name == name && c.source.ends_with(fmu))
    };
    has("controller", "ImpedanceController.fmu") && has("plant", "ProsthesisPlant.fmu")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_protocol_is_twenty_strides_of_the_paper_with_variability() {
        let p = Protocol::PAPER;
        assert!((p.stop_time() - 20.05 * 1.3).abs() < 1e-12);
        let a = p.assignments();
        let has = |text: &str| a.iter().any(|o| o.as_str() == text);
        assert!(has("plant.variability=1"));
        assert!(has("controller.stride_period=1.3"));
        assert!(p.params().iter().all(|x| !x.source.is_empty()));
    }
}
