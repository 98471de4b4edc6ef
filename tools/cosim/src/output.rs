//! Writing result files without ever destroying what was there: every command's `--out`.
//!
//! The rule (SECURITY.md, "Result files"): a command exits non-zero with a message and never
//! destroys a file it did not create; results written so far stay readable.
//!
//! - [`check_not_input`] refuses an output that is one of the command's inputs (compared as
//!   canonical paths, so `./a.csv`, `a.csv` and a symbolic link to it are the same file).
//! - [`AtomicOutput`] (of `legsim_package::output`, re-exported here) writes to
//!   `NAME.XXXXXX.partial` in the target's directory and renames it to the target on
//!   [`AtomicOutput::commit`]. After a failure, [`AtomicOutput::abandon`]
//!   removes it when it holds nothing; otherwise the partial rows are renamed to the target
//!   when the target did not exist before, else kept beside it under the `.partial` name
//!   (the existing target is left as it was). A killed process leaves the `.partial` file.
//! - [`write_atomic`] does the same for a document written in one go.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The result file written through a temporary file and a rename; it moved down to the
/// packaging crate, which writes the FMU archives through it.
pub use legsim_package::output::AtomicOutput;

/// The canonical form of `path`, also when it does not exist yet (its directory is
/// canonicalized and the file name appended). `None` when the directory does not exist.
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(dir.canonicalize().ok()?.join(name))
}

/// Refuses `out` when it is the same file as one of `inputs` (`what` names the output's
/// option, e.g. `--out`), naming both paths. Inputs that are directories (an unpacked SSP)
/// also refuse their `SystemStructure.ssd` and every file below their `resources/`.
pub fn check_not_input(what: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let Some(target) = canonical(out) else {
        return Ok(()); // its directory does not exist: it cannot be an existing input
    };
    for input in inputs {
        let Some(source) = canonical(input) else {
            continue;
        };
        let clash = if source.is_dir() {
            target == source.join("SystemStructure.ssd")
                || target.starts_with(source.join("resources"))
                || target == source
        } else {
            target == source
        };
        if clash {
            bail!(
                "{what} {} is the input {} (it would be overwritten): choose another output",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Writes `bytes` to `target` through a temporary file in the same directory and a rename:
/// `target` is either left as it was or replaced whole.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<()> {
    let out = AtomicOutput::create(target)?;
    out.file()
        .write_all(bytes)
        .with_context(|| format!("writing {}", out.temp_path().display()))?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs::File;

    #[cfg(unix)]
    #[test]
    fn a_fifo_or_device_target_is_written_through_not_replaced() {
        use std::io::Read;
        use std::os::unix::fs::FileTypeExt;
        // Renaming the temporary file onto /dev/null once made it a regular file on a test
        // machine (`legsim run ... --out /dev/null`, as tools/bench runs it), and every later
        // reader of /dev/null read what had been written to it.
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("rows.fifo");
        assert!(
            std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .unwrap()
                .success()
        );
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                let mut text = String::new();
                File::open(&fifo)
                    .unwrap()
                    .read_to_string(&mut text)
                    .unwrap();
                text
            })
        };
        write_atomic(&fifo, b"time,x\n0,1\n").unwrap();
        // Checked before joining: a replaced FIFO would leave the reader waiting for a writer.
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "the FIFO was replaced: {kind:?}");
        assert_eq!(reader.join().unwrap(), "time,x\n0,1\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // /dev/null stays the device (checked only where it is one).
        let null = Path::new("/dev/null");
        if std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()) {
            let out = AtomicOutput::create(null).unwrap();
            out.file().write_all(b"rows").unwrap();
            out.commit().unwrap();
            let kind = std::fs::metadata(null).unwrap().file_type();
            assert!(kind.is_char_device(), "/dev/null was replaced: {kind:?}");
        }
    }

    #[test]
    fn an_output_equal_to_an_input_is_refused_by_canonical_path() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("v.csv");
        std::fs::write(&input, "x").unwrap();
        let other = dir.path().join("sub/../v.csv");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let err = check_not_input("--out", &other, &[&input]).unwrap_err();
        let text = format!("{err:#}");
        assert!(text.contains("--out") && text.contains("v.csv"), "{text}");
        assert!(check_not_input("--out", &dir.path().join("w.csv"), &[&input]).is_ok());
        // An unpacked SSP: its SSD and resources are inputs, a CSV beside them is not.
        let ssd = dir.path().join("SystemStructure.ssd");
        assert!(check_not_input("--out", &ssd, &[dir.path()]).is_err());
        assert!(check_not_input("--out", &dir.path().join("r.csv"), &[dir.path()]).is_ok());
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_the_partial_rows_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("keep.csv");
        std::fs::write(&target, "old\n").unwrap();
        // Nothing written: the temporary file goes, the old file stays.
        let out = AtomicOutput::create(&target).unwrap();
        assert_eq!(out.abandon(0), None);
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Rows written: kept beside, under a .partial name.
        let out = AtomicOutput::create(&target).unwrap();
        out.file().write_all(b"new\n").unwrap();
        let kept = out.abandon(0).unwrap();
        assert!(kept.to_string_lossy().ends_with(".partial"), "{kept:?}");
        assert_eq!(std::fs::read_to_string(&kept).unwrap(), "new\n");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old\n");
        // A new target: the partial rows go to it.
        let fresh = dir.path().join("fresh.csv");
        let out = AtomicOutput::create(&fresh).unwrap();
        out.file().write_all(b"rows\n").unwrap();
        assert_eq!(out.abandon(0).as_deref(), Some(fresh.as_path()));
        // Only a header: nothing computed, nothing kept.
        let out = AtomicOutput::create(&dir.path().join("h.csv")).unwrap();
        out.file().write_all(b"time,x\\n").unwrap();
        assert_eq!(out.abandon(1), None);
        assert!(!dir.path().join("h.csv").exists());
        assert_eq!(std::fs::read_to_string(&fresh).unwrap(), "rows\n");
        // Success replaces.
        write_atomic(&target, b"done\n").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "done\n");
    }
}
