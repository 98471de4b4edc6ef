//! Replays the committed corpus of the fuzz target `estimate_csv` (`fuzz/corpus/estimate_csv/`)
//! through the same target body (included from `fuzz/src/estimate_csv.rs`, the replay loop
//! from `fuzz/src/corpus.rs`) under plain `cargo test`: no cargo-fuzz, no nightly.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

#[path = "../../../fuzz/src/corpus.rs"]
mod corpus;
#[path = "../../../fuzz/src/estimate_csv.rs"]
mod estimate_csv;

#[test]
fn estimate_csv_corpus() {
    corpus::replay("estimate_csv", estimate_csv::estimate_csv);
}
