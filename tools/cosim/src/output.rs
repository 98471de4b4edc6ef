//! Writing result files without ever destroying what was there: the one output rule of every
//! command (SECURITY.md, "The output rule").
//!
//! - [`Paths`] holds a command's inputs and outputs and [`Paths::check`] refuses, before
//!   anything runs, an output that is an input or inside one (compared by file identity,
//!   device and inode, after resolving links; a directory input, an unpacked FMU or SSP, counts
//!   as a whole, and a system given as its `.ssd` as its directory), two outputs that are the
//!   same file, an output directory that is not one, and a device, FIFO or terminal as an
//!   output the command reads back.
//! - [`AtomicOutput`] (of `legsim_package::output`, re-exported here) writes to
//!   `NAME.XXXXXX.partial` in the target's directory and renames it to the target on
//!   [`AtomicOutput::commit`]. After a failure, [`AtomicOutput::abandon`]
//!   removes it when it holds nothing; otherwise the partial rows are renamed to the target
//!   when the target did not exist before, else kept beside it under the `.partial` name
//!   (the existing target is left as it was). A killed process leaves the `.partial` file.
//!   A target that exists and is not a regular file is written through ([`open_through`]).
//! - [`write_atomic`] does the same for a document written in one go.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The result file written through a temporary file and a rename; it moved down to the
/// packaging crate, which writes the FMU archives through it.
pub use legsim_package::output::AtomicOutput;
/// A target that exists and is not a regular file, and how it is opened: written through.
pub use legsim_package::output::{is_special, open_through};

/// A file's identity: two paths name the same file exactly when these agree (hard links,
/// symbolic links, `..` and bind mounts included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileId {
    dev: u64,
    ino: u64,
}

#[cfg(unix)]
fn file_id(path: &Path) -> Option<FileId> {
    use std::os::unix::fs::MetadataExt;
    let m = std::fs::metadata(path).ok()?;
    Some(FileId {
        dev: m.dev(),
        ino: m.ino(),
    })
}

#[cfg(not(unix))]
fn file_id(_path: &Path) -> Option<FileId> {
    None // compared by canonical path only
}

/// Where `path` is or would be created: the longest existing prefix canonicalized (links
/// resolved) with the rest appended; relative to the working directory.
fn resolve(path: &Path) -> PathBuf {
    let absolute = std::env::current_dir()
        .map(|cwd| cwd.join(path))
        .unwrap_or_else(|_| path.to_path_buf());
    let mut rest = Vec::new();
    let mut existing = absolute.as_path();
    loop {
        if let Ok(real) = existing.canonicalize() {
            return rest.iter().rev().fold(real, |p: PathBuf, c| p.join(c));
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                existing = parent;
            }
            _ => return absolute,
        }
    }
}

/// An output as it lands on disk: its resolved path, its identity if it exists, and the
/// identities of every existing directory it is inside.
struct Landing {
    path: PathBuf,
    id: Option<FileId>,
    within: Vec<FileId>,
}

fn landing(path: &Path) -> Landing {
    let path = resolve(path);
    let within = path.ancestors().skip(1).filter_map(file_id).collect();
    Landing {
        id: file_id(&path),
        within,
        path,
    }
}

/// What kind of output an entry of [`Paths`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Use {
    /// A file written once (or streamed): a device or FIFO is written through.
    Write,
    /// A file that cannot be a device or FIFO, for the reason given (it is read back after
    /// writing, or other files are written beside it): refused by name.
    Regular(&'static str),
    /// A directory the command writes files into.
    Directory,
}

/// One command's inputs and outputs, each with the option that named it (`--out`, ...), checked
/// together by [`Paths::check`] before anything runs or is written.
#[derive(Debug, Default, Clone)]
pub struct Paths {
    inputs: Vec<(String, PathBuf)>,
    outputs: Vec<(String, PathBuf, Use)>,
}

impl Paths {
    pub fn new() -> Paths {
        Paths::default()
    }

    /// A file or directory the command reads (`what`: the option that named it).
    pub fn input(&mut self, what: impl Into<String>, path: impl AsRef<Path>) -> &mut Paths {
        self.inputs.push((what.into(), path.as_ref().to_path_buf()));
        self
    }

    /// A file the command writes (a device, FIFO or terminal is written through).
    pub fn output(&mut self, what: impl Into<String>, path: impl AsRef<Path>) -> &mut Paths {
        self.push_output(what, path, Use::Write)
    }

    /// A file the command writes and then reads again (a sweep's `runs.csv` before its
    /// Parquet copy, a run's CSV before its OpenSim export): a device or FIFO is refused.
    pub fn output_read_back(
        &mut self,
        what: impl Into<String>,
        path: impl AsRef<Path>,
    ) -> &mut Paths {
        self.push_output(
            what,
            path,
            Use::Regular("this command reads it back after writing it"),
        )
    }

    /// A file the command writes other files beside (`legsim estimate`'s `.ssv` and `.png`):
    /// a device or FIFO is refused, since they would land beside it (`/dev/params.ssv`).
    pub fn output_with_side_files(
        &mut self,
        what: impl Into<String>,
        path: impl AsRef<Path>,
    ) -> &mut Paths {
        self.push_output(
            what,
            path,
            Use::Regular("this command writes other files beside it"),
        )
    }

    /// A directory the command writes files into (created if missing).
    pub fn output_dir(&mut self, what: impl Into<String>, path: impl AsRef<Path>) -> &mut Paths {
        self.push_output(what, path, Use::Directory)
    }

    fn push_output(
        &mut self,
        what: impl Into<String>,
        path: impl AsRef<Path>,
        how: Use,
    ) -> &mut Paths {
        self.outputs
            .push((what.into(), path.as_ref().to_path_buf(), how));
        self
    }

    /// Applies the output rule; the first violation is the error, naming the options and the
    /// paths as typed.
    pub fn check(&self) -> Result<()> {
        let landings: Vec<Landing> = self.outputs.iter().map(|(_, p, _)| landing(p)).collect();
        for ((what, path, how), land) in self.outputs.iter().zip(&landings) {
            for (source_what, source) in &self.inputs {
                if let Some(why) = clash(land, source) {
                    bail!(
                        "{what} {} {why} {}{}: it would be overwritten; choose another output",
                        path.display(),
                        source.display(),
                        named(source_what)
                    );
                }
            }
            check_kind(what, path, *how)?;
        }
        self.check_distinct(&landings)
    }

    /// Two outputs of one command may not be one file (the second would replace the first);
    /// a character device (`/dev/null`, a terminal) loses nothing by being written twice.
    fn check_distinct(&self, landings: &[Landing]) -> Result<()> {
        for (i, (a, la)) in self.outputs.iter().zip(landings).enumerate() {
            for (b, lb) in self.outputs.iter().zip(landings).skip(i + 1) {
                let same = match (la.id, lb.id) {
                    (Some(x), Some(y)) => x == y,
                    _ => la.path == lb.path,
                };
                if same && !is_char_device(&a.1) {
                    bail!(
                        "{} {} and {} {} are the same file: one would replace the other; \
                         choose two outputs",
                        a.0,
                        a.1.display(),
                        b.0,
                        b.1.display()
                    );
                }
            }
        }
        Ok(())
    }
}

/// ` (--data)` after an input's path, when an option named it.
fn named(what: &str) -> String {
    if what.is_empty() {
        String::new()
    } else {
        format!(" ({what})")
    }
}

#[cfg(unix)]
fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

#[cfg(not(unix))]
fn is_char_device(_path: &Path) -> bool {
    false
}

/// An output's own kind against its use: a directory output must be one (or not exist), a file
/// output must not be a directory, and a device or FIFO cannot be read back.
fn check_kind(what: &str, path: &Path, how: Use) -> Result<()> {
    let meta = std::fs::metadata(path).ok();
    let is_dir = meta.as_ref().is_some_and(|m| m.is_dir());
    match how {
        Use::Directory if meta.is_some() && !is_dir => {
            bail!("{what} {} exists and is not a directory", path.display())
        }
        Use::Write | Use::Regular(_) if is_dir => bail!(
            "{what} {} is a directory: name the file to write",
            path.display()
        ),
        Use::Regular(why) if is_special(path) => bail!(
            "{what} {} is not a regular file (a device, FIFO or terminal) and {why}: choose a \
             regular file",
            path.display()
        ),
        _ => Ok(()),
    }
}

/// Why the output landing at `land` destroys the input `source`, if it does: it is the input
/// or one of the files the input stands for ([`input_parts`]), or inside one of its
/// directories.
fn clash(land: &Landing, source: &Path) -> Option<&'static str> {
    for (part, whole) in input_parts(source) {
        let input = landing(&part);
        let same = match (land.id, input.id) {
            (Some(a), Some(b)) => a == b,
            _ => land.path == input.path,
        };
        if same {
            return Some(if part == source {
                "is the input"
            } else {
                "is part of the input"
            });
        }
        if !whole || !std::fs::metadata(&part).is_ok_and(|m| m.is_dir()) {
            continue;
        }
        let inside = match input.id {
            Some(id) => land.within.contains(&id),
            None => land.path.starts_with(&input.path),
        };
        if inside {
            return Some("is inside the input");
        }
    }
    None
}

/// What an input stands for, each with whether everything below it counts (`true`): an
/// unpacked FMU (a directory with `modelDescription.xml`) or any other directory as a whole;
/// an unpacked SSP its `SystemStructure.ssd` and all of `resources/` (results beside them are
/// the usual layout); a system given as its `.ssd` that file and the `resources/` beside it.
fn input_parts(source: &Path) -> Vec<(PathBuf, bool)> {
    let is_dir = std::fs::metadata(source).is_ok_and(|m| m.is_dir());
    let ssd = source.join("SystemStructure.ssd");
    if is_dir && ssd.is_file() && !source.join("modelDescription.xml").exists() {
        return vec![
            (source.to_path_buf(), false),
            (ssd, false),
            (source.join("resources"), true),
        ];
    }
    if !is_dir && is_system_description(source) {
        let dir = match source.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        return vec![(source.to_path_buf(), false), (dir.join("resources"), true)];
    }
    vec![(source.to_path_buf(), true)]
}

/// A system given as its SSD: the reader takes `resources/` from its directory.
fn is_system_description(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd"))
}

/// Refuses `out` when it is one of `inputs` or inside one (`what` names the output's option,
/// e.g. `--out`), naming both paths: [`Paths::check`] with one output.
pub fn check_not_input(what: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let mut paths = Paths::new();
    for input in inputs {
        paths.input("", input);
    }
    paths.output(what, out).check()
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
        std::fs::write(&ssd, "<ssd/>").unwrap();
        assert!(check_not_input("--out", &ssd, &[dir.path()]).is_err());
        assert!(check_not_input("--out", &dir.path().join("r.csv"), &[dir.path()]).is_ok());
    }

    #[test]
    fn a_line_cut_short_is_not_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("cut.csv");
        let out = AtomicOutput::create(&target).unwrap();
        // 5000 bytes of rows, the last cut: the backwards read crosses a 4 KiB block.
        let rows: String = (0..500).map(|k| format!("{k:08}\n")).collect::<String>();
        out.file().write_all(rows.as_bytes()).unwrap();
        out.file().write_all(b"12,3.4").unwrap();
        assert_eq!(out.abandon(1).as_deref(), Some(target.as_path()));
        assert_eq!(std::fs::read_to_string(&target).unwrap(), rows);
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

    /// `mkfifo PATH` (a FIFO in a private temporary directory).
    #[cfg(unix)]
    fn mkfifo(path: &Path) {
        let ok = std::process::Command::new("mkfifo")
            .arg(path)
            .status()
            .unwrap()
            .success();
        assert!(ok, "mkfifo {}", path.display());
    }

    #[cfg(unix)]
    #[test]
    fn outputs_are_compared_with_inputs_by_file_identity() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("data.csv");
        std::fs::write(&input, "x").unwrap();
        let hard = dir.path().join("hard.csv");
        std::fs::hard_link(&input, &hard).unwrap();
        let soft = dir.path().join("soft.csv");
        std::os::unix::fs::symlink(&input, &soft).unwrap();
        for out in [&input, &hard, &soft] {
            let err = Paths::new()
                .input("--data", &input)
                .output("--out", out)
                .check()
                .unwrap_err();
            let text = format!("{err:#}");
            assert!(
                text.contains("--out") && text.contains("(--data)"),
                "{text}"
            );
        }
        // An unpacked FMU is an input as a whole.
        let fmu = dir.path().join("unpacked");
        std::fs::create_dir_all(fmu.join("binaries/linux64")).unwrap();
        std::fs::write(fmu.join("modelDescription.xml"), "<m/>").unwrap();
        for inside in ["modelDescription.xml", "binaries/linux64/M.so", "new.csv"] {
            let out = fmu.join(inside);
            assert!(check_not_input("--out", &out, &[&fmu]).is_err(), "{inside}");
        }
        // A system given as its SSD stands for the resources beside it.
        let ssd = dir.path().join("SystemStructure.ssd");
        std::fs::write(&ssd, "<ssd/>").unwrap();
        std::fs::create_dir(dir.path().join("resources")).unwrap();
        let ssv = dir.path().join("resources/set.ssv");
        assert!(check_not_input("--out", &ssv, &[&ssd]).is_err());
        assert!(check_not_input("--out", &ssd, &[&ssd]).is_err());
        assert!(check_not_input("--out", &dir.path().join("r.csv"), &[&ssd]).is_ok());
    }

    #[test]
    fn two_outputs_of_one_command_may_not_be_one_file() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("x");
        let err = Paths::new()
            .output("--log", &log)
            .output("--report", dir.path().join("./x"))
            .check()
            .unwrap_err();
        let text = format!("{err:#}");
        assert!(
            text.contains("--log") && text.contains("--report"),
            "{text}"
        );
        assert!(
            Paths::new()
                .output("--log", &log)
                .output("--report", dir.path().join("y"))
                .check()
                .is_ok()
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_where_it_would_be_read_back_or_is_not_read() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("p");
        mkfifo(&fifo);
        let err = Paths::new()
            .output_read_back("--out", &fifo)
            .check()
            .unwrap_err();
        assert!(format!("{err:#}").contains("reads it back"), "{err:#}");
        assert!(Paths::new().output("--out", &fifo).check().is_ok());
        assert!(Paths::new().output_dir("--out", &fifo).check().is_err());
        // Nobody reads it: refused after the wait, not a hang.
        let started = std::time::Instant::now();
        let err = AtomicOutput::create(&fifo).unwrap_err();
        assert!(format!("{err:#}").contains("nobody read"), "{err:#}");
        assert!(started.elapsed() < legsim_package::output::FIFO_READER_WAIT * 3);
        // A directory is not a file output.
        let err = Paths::new()
            .output("--out", dir.path())
            .check()
            .unwrap_err();
        assert!(format!("{err:#}").contains("is a directory"), "{err:#}");
    }
}
