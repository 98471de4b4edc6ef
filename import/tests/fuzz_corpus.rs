//! Replays the committed fuzz corpus of `fuzz/` for the target `model_description` (the
//! importer's FMI 2.0 description reader) through the same target body under plain
//! `cargo test`: no cargo-fuzz, no nightly. The body and the replay loop are included from
//! `fuzz/src/` by path, so a corpus entry that once crashed the fuzzer fails here too.

#[path = "../../fuzz/src/corpus.rs"]
mod corpus;
#[path = "../../fuzz/src/model_description.rs"]
mod model_description;

#[test]
fn model_description_corpus() {
    corpus::replay("model_description", model_description::model_description);
}
