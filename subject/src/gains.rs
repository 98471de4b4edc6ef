//! The committed gains: each a gains file written by `legsim subject optimize` (its provenance:
//! cost terms and weights, bounds, seed, generations, final cost), embedded here.

use crate::reflex::Gains;

/// A gains file's gains (the provenance is read by the tools, not here).
#[derive(serde::Deserialize)]
struct File {
    gains: Gains,
}

fn parse(text: &str) -> Gains {
    // The files are committed and checked by this crate's tests; a broken one is a build
    // defect, caught there before it ships.
    serde_json::from_str::<File>(text)
        .map(|f| f.gains)
        .unwrap_or(Gains::PUBLISHED)
}

/// The able-bodied subject's gains for 0.7 m/s (`gains/able_bodied.json`).
pub const ABLE_BODIED_JSON: &str = include_str!("../gains/able_bodied.json");
/// The amputee's gains for 0.7 m/s with an ideal biological ankle (`gains/amputee.json`).
pub const AMPUTEE_JSON: &str = include_str!("../gains/amputee.json");

/// The able-bodied subject's gains for 0.7 m/s.
pub fn able_bodied() -> Gains {
    parse(ABLE_BODIED_JSON)
}

/// The transfemoral amputee's gains for 0.7 m/s (optimised with an ideal biological ankle).
pub fn amputee() -> Gains {
    parse(AMPUTEE_JSON)
}

/// The amputee's gains re-optimised with the paper's controller in the loop, one file per tuned
/// set (`gains/adapted/<set>.json`: from [`amputee`], same cost, the budget in each file) and
/// per variant of the demo (`gains/adapted/<variant>.json`: from its set's).
pub const ADAPTED_JSON: [(&str, &str); 7] = [
    ("A", include_str!("../gains/adapted/A.json")),
    ("B", include_str!("../gains/adapted/B.json")),
    ("C", include_str!("../gains/adapted/C.json")),
    ("D", include_str!("../gains/adapted/D.json")),
    // The demo's variants (a set with a feature beyond the paper), from that set's adapted gains.
    (
        "A_eq_blend",
        include_str!("../gains/adapted/A_eq_blend.json"),
    ),
    (
        "B_eq_blend",
        include_str!("../gains/adapted/B_eq_blend.json"),
    ),
    (
        "B_phase_mode",
        include_str!("../gains/adapted/B_phase_mode.json"),
    ),
];

/// The amputee adapted to the paper's tuned set `set` (`A`..`D`) or to a variant of the demo
/// (`A_eq_blend`, `B_eq_blend`, `B_phase_mode`), if there is such a file.
pub fn adapted_to(set: &str) -> Option<Gains> {
    ADAPTED_JSON
        .iter()
        .find(|(name, _)| *name == set)
        .map(|(_, text)| parse(text))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_gains_files_parse() {
        let adapted = ADAPTED_JSON.map(|(_, text)| text);
        for text in [ABLE_BODIED_JSON, AMPUTEE_JSON].into_iter().chain(adapted) {
            let f: Result<File, _> = serde_json::from_str(text);
            assert!(f.is_ok(), "{:?}", f.err());
        }
    }
}
