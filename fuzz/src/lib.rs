//! Bodies of the legsim fuzz targets, shared by the cargo-fuzz binaries (`fuzz_targets/`) and
//! the plain `cargo test` corpus replays, which include these files by path
//! (`fmi2/tests/fuzz_corpus.rs`, `tools/cosim/tests/fuzz_corpus.rs`,
//! `tools/estimate/tests/fuzz_corpus.rs`) or through this crate (`fuzz/tests/replay.rs`), all
//! with the one replay loop of [`corpus`]. Nothing here depends on libFuzzer.
pub mod corpus;
pub mod estimate_csv;
pub mod fmi_calls;
pub mod model_description;
pub mod ssd_ssv;
