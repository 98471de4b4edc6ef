//! Replays the committed corpus of the fuzz target `ssd_ssv` (`fuzz/corpus/ssd_ssv/`) through
//! the same target body (included from `fuzz/src/ssd_ssv.rs`, the replay loop from
//! `fuzz/src/corpus.rs`) under plain `cargo test`: no cargo-fuzz, no nightly.

use std::path::Path;

#[path = "../../../fuzz/src/corpus.rs"]
mod corpus;
#[path = "../../../fuzz/src/ssd_ssv.rs"]
mod ssd_ssv;

#[test]
fn ssd_ssv_corpus() {
    let root = ssd_ssv::ssd_root();
    corpus::replay("ssd_ssv", |bytes| ssd_ssv::ssd_ssv(bytes, root.path()));
}

/// The seeds are the real example: its SSD parses up to the generated `B_tuned.ssv` binding
/// (not committed, absent from the fuzz root), its `.ssv` parses.
#[test]
fn example_ssd_parses_with_the_fuzz_root() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill");
    let text = std::fs::read_to_string(dir.join("SystemStructure.ssd")).unwrap();
    let root = ssd_ssv::ssd_root();
    let err = legsim_cosim::ssp::parse_ssd(&text, root.path()).unwrap_err();
    assert!(format!("{err:#}").contains("B_tuned.ssv"), "{err:#}");
    legsim_cosim::ssp::parse_ssv(ssd_ssv::GAIT_SSV).unwrap();
}
