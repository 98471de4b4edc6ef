//! Replays a committed corpus (`fuzz/corpus/<target>/`) through a target body on stable, as
//! plain `cargo test`: the one replay loop of the workspace's corpus tests (which include this
//! file by path: `fmi2/tests/fuzz_corpus.rs`, `import/tests/fuzz_corpus.rs`,
//! `tools/cosim/tests/fuzz_corpus.rs`, `tools/estimate/tests/fuzz_corpus.rs`) and of
//! `fuzz/tests/replay.rs`.
use std::path::{Path, PathBuf};

/// `fuzz/corpus/<target>`, found from the manifest directory of the crate that compiles this
/// file (the repository root is one of its ancestors, or the fuzz crate itself).
pub fn corpus_dir(target: &str) -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .map(|d| d.join("fuzz/corpus").join(target))
        .find(|d| d.is_dir())
        .unwrap_or_else(|| panic!("no fuzz/corpus/{target} above {}", manifest.display()))
}

/// Runs `body` on every file of the corpus of `target` (sorted; at least one), each under
/// `catch_unwind`: an input on which the body panics fails the replay, naming the file.
pub fn replay(target: &str, body: impl Fn(&[u8])) {
    let dir = corpus_dir(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "empty corpus {}", dir.display());
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| body(&bytes)));
        assert!(outcome.is_ok(), "{target}: {} fails", path.display());
    }
}
