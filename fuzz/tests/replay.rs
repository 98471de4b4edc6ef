//! Replays every committed corpus (`fuzz/corpus/<target>/`) through the target bodies of this
//! crate on stable: `cargo test --manifest-path fuzz/Cargo.toml`. The workspace's own
//! `cargo test` replays each corpus once with the same loop (`src/corpus.rs`):
//! fmi2/tests/fuzz_corpus.rs, tools/cosim/tests/fuzz_corpus.rs,
//! tools/estimate/tests/fuzz_corpus.rs. This test checks that the fuzz crate itself builds and
//! runs its bodies without cargo-fuzz.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

#[test]
fn all_corpora() {
    use legsim_fuzz::corpus::replay;
    use legsim_fuzz::*;
    replay(
        "fmi_calls_controller",
        fmi_calls::run::<impedance_controller::Controller>,
    );
    replay("fmi_calls_plant", fmi_calls::run::<prosthesis_plant::Plant>);
    replay("model_description", model_description::model_description);
    let root = ssd_ssv::ssd_root();
    replay("ssd_ssv", |b| ssd_ssv::ssd_ssv(b, root.path()));
    replay("estimate_csv", estimate_csv::estimate_csv);
}
