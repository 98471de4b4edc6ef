//! A result file written without ever destroying what was there: [`AtomicOutput`].
//!
//! It writes to `NAME.XXXXXX.partial` in the target's directory and renames it to the target
//! on [`AtomicOutput::commit`]. After a failure, [`AtomicOutput::abandon`] removes it when it
//! holds nothing; otherwise the partial rows are renamed to the target when the target did not
//! exist before, else kept beside it under the `.partial` name (the existing target is left as
//! it was). A killed process leaves the `.partial` file. The packaging writes every archive
//! through it; the co-simulation tools (`legsim_cosim::output`) their result files.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// A result file being written: a temporary `NAME.XXXXXX.partial` beside the target, renamed
/// to it by [`commit`](Self::commit). Dropped without `commit` or `abandon`, the temporary file
/// is removed. A target that exists and is not a regular file (`/dev/null`, a FIFO, a
/// terminal) is written directly: a rename would replace the device or pipe by a file.
#[derive(Debug)]
pub struct AtomicOutput {
    target: PathBuf,
    existed: bool,
    sink: Sink,
}

#[derive(Debug)]
enum Sink {
    Temporary(tempfile::NamedTempFile),
    /// The target itself: not a regular file.
    Direct(File),
}

/// Whether `target` exists and is something other than a regular file or a directory (after
/// following symlinks): a device, a FIFO, a socket. Such a target is written through, never
/// renamed over, read back or given a sidecar.
pub fn is_special(target: &Path) -> bool {
    std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// How long a FIFO target may have no reader before it is refused (a reader started just
/// before the command, `cat fifo & legsim ...`, may open it a moment later).
pub const FIFO_READER_WAIT: std::time::Duration = std::time::Duration::from_secs(2);

/// Opens an existing non-regular `target` (a device, a FIFO, a terminal) for writing, as it is:
/// never created, truncated or replaced. A FIFO is opened without blocking, so one that nobody
/// reads within [`FIFO_READER_WAIT`] is refused by name instead of hanging the command (a
/// blocking open waits for a reader forever); once open, writes block as usual.
pub fn open_through(target: &Path) -> Result<File> {
    #[cfg(unix)]
    {
        use rustix::fs::OFlags;
        let started = std::time::Instant::now();
        let file = loop {
            match open_nonblocking(target) {
                Err(e) if is_no_reader(&e) && started.elapsed() < FIFO_READER_WAIT => {
                    std::thread::sleep(std::time::Duration::from_millis(10));
                }
                Err(e) if is_no_reader(&e) => bail!(
                    "{} is a FIFO that nobody read within {} s: start its reader first, or \
                     choose another output",
                    target.display(),
                    FIFO_READER_WAIT.as_secs()
                ),
                other => {
                    break other.with_context(|| {
                        format!("cannot open {} for writing", target.display())
                    })?;
                }
            }
        };
        rustix::fs::fcntl_setfl(&file, OFlags::empty())
            .with_context(|| format!("cannot open {} for writing", target.display()))?;
        Ok(file)
    }
    #[cfg(not(unix))]
    std::fs::OpenOptions::new()
        .write(true)
        .open(target)
        .with_context(|| format!("cannot open {} for writing", target.display()))
}

#[cfg(unix)]
fn open_nonblocking(target: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .write(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(target)
}

/// ENXIO: a FIFO opened for writing without blocking while no process has it open to read.
#[cfg(unix)]
fn is_no_reader(e: &std::io::Error) -> bool {
    e.raw_os_error() == Some(rustix::io::Errno::NXIO.raw_os_error())
}

impl AtomicOutput {
    /// Creates the temporary file in the target's directory (created if missing). The target
    /// itself is not touched.
    pub fn create(target: &Path) -> Result<AtomicOutput> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let Some(name) = target.file_name() else {
            bail!("{} is not a file name", target.display());
        };
        if target.is_dir() {
            bail!("{} is a directory", target.display());
        }
        if is_special(target) {
            let file = open_through(target)?;
            return Ok(AtomicOutput {
                target: target.to_path_buf(),
                existed: true,
                sink: Sink::Direct(file),
            });
        }
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let tmp = tempfile::Builder::new()
            .prefix(&format!("{}.", name.to_string_lossy()))
            .suffix(".partial")
            .tempfile_in(&dir)
            .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
        set_permissions(tmp.as_file(), target);
        Ok(AtomicOutput {
            target: target.to_path_buf(),
            existed: std::fs::symlink_metadata(target).is_ok(),
            sink: Sink::Temporary(tmp),
        })
    }

    /// The temporary file, to write the results to.
    pub fn file(&self) -> &File {
        match &self.sink {
            Sink::Temporary(tmp) => tmp.as_file(),
            Sink::Direct(file) => file,
        }
    }

    /// The temporary file's path (where the rows are while the command runs; the target
    /// itself when it is not a regular file).
    pub fn temp_path(&self) -> &Path {
        match &self.sink {
            Sink::Temporary(tmp) => tmp.path(),
            Sink::Direct(_) => &self.target,
        }
    }

    /// The target path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes and renames the temporary file to the target (replacing it).
    pub fn commit(self) -> Result<()> {
        let target = self.target;
        let mut tmp = match self.sink {
            Sink::Temporary(tmp) => tmp,
            Sink::Direct(mut file) => {
                return file
                    .flush()
                    .with_context(|| format!("writing {}", target.display()));
            }
        };
        tmp.flush()
            .with_context(|| format!("writing {}", tmp.path().display()))?;
        tmp.persist(&target)
            .map_err(|e| e.error)
            .with_context(|| format!("cannot rename the results to {}", target.display()))?;
        Ok(())
    }

    /// After a failure: removes the temporary file when it holds no more than `header_lines`
    /// lines (nothing was computed) and returns `None`; otherwise keeps what was written and
    /// returns where: the target when it did not exist before, else the `.partial` file
    /// beside it (the existing target stays as it was). A last line cut short (a full disk
    /// took part of it) is removed first, so the file kept holds complete lines only.
    pub fn abandon(self, header_lines: usize) -> Option<PathBuf> {
        let mut tmp = match self.sink {
            Sink::Temporary(tmp) => tmp,
            Sink::Direct(_) => return None, // written through: nothing to keep or remove
        };
        let _ = tmp.flush();
        cut_to_last_line(tmp.as_file());
        if !has_more_lines(tmp.path(), header_lines) {
            return None; // dropped: removed
        }
        if !self.existed && std::fs::symlink_metadata(&self.target).is_err() {
            return match tmp.persist_noclobber(&self.target) {
                Ok(_) => Some(self.target),
                Err(e) => e.file.keep().ok().map(|(_, path)| path),
            };
        }
        tmp.keep().ok().map(|(_, path)| path)
    }
}

/// Truncates `file` after its last newline (nothing if it ends in one or has none).
fn cut_to_last_line(file: &File) {
    use std::io::{Read, Seek, SeekFrom};
    let Ok(len) = file.metadata().map(|m| m.len()) else {
        return;
    };
    // Read backwards in blocks until a newline: only the cut line's bytes are read.
    let mut reader = file;
    let mut end = len;
    let mut block = [0u8; 4096];
    while end > 0 {
        let start = end.saturating_sub(block.len() as u64);
        let n = (end - start) as usize;
        if reader.seek(SeekFrom::Start(start)).is_err()
            || reader.read_exact(&mut block[..n]).is_err()
        {
            return;
        }
        if let Some(i) = block[..n].iter().rposition(|&b| b == b'\n') {
            let keep = start + i as u64 + 1;
            if keep < len {
                let _ = file.set_len(keep);
            }
            return;
        }
        end = start;
    }
}

/// Whether `path` has more than `lines` lines (a last line without its newline counts).
fn has_more_lines(path: &Path, lines: usize) -> bool {
    use std::io::BufRead;
    let Ok(file) = File::open(path) else {
        return false;
    };
    let mut reader = std::io::BufReader::new(file);
    let mut seen = 0usize;
    let mut line = Vec::new();
    loop {
        line.clear();
        match reader.read_until(b'\n', &mut line) {
            Ok(0) | Err(_) => return false,
            Ok(_) => {
                seen += 1;
                if seen > lines {
                    return true;
                }
            }
        }
    }
}

/// The temporary file is created 0600; give it the existing target's permissions, else the
/// usual 0644 of a result file.
#[cfg(unix)]
fn set_permissions(file: &File, target: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let permissions = std::fs::metadata(target)
        .map(|m| m.permissions())
        .unwrap_or_else(|_| std::fs::Permissions::from_mode(0o644));
    let _ = file.set_permissions(permissions);
}

#[cfg(not(unix))]
fn set_permissions(_file: &File, _target: &Path) {}
