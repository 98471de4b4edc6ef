//! The one archive opener: `.fmu` and `.ssp` archives unpacked safely into private temporary
//! directories (no path escapes the directory, entry count and sizes bounded, mode 0700,
//! removed on drop; directories of dead processes swept).

use std::fs;
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::error::ImportError;

/// Limits against hostile or broken archives.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Most entries an archive may have.
    pub max_entries: usize,
    /// Largest uncompressed entry in bytes.
    pub max_entry_bytes: u64,
    /// Largest uncompressed total in bytes.
    pub max_total_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_entries: 10_000,
            max_entry_bytes: 512 << 20,
            max_total_bytes: 2 << 30,
        }
    }
}

/// An unpacked archive; the directory (mode 0700) is removed on drop.
#[derive(Debug)]
pub struct Unpacked {
    dir: tempfile::TempDir,
}

impl Unpacked {
    /// The directory the archive was unpacked into.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// The entry's relative path, or an error for anything that could escape the directory.
pub fn safe_relative_path(name: &str) -> Result<PathBuf, ImportError> {
    Ok(relative_path(name)?)
}

fn relative_path(name: &str) -> Result<PathBuf> {
    if name.contains('\\') || name.contains('\0') {
        bail!("entry {name:?}: backslash or NUL in the name");
    }
    let path = Path::new(name);
    let mut clean = PathBuf::new();
    for component in path.components() {
        match component {
            Component::Normal(part) => clean.push(part),
            Component::CurDir => {}
            Component::ParentDir => bail!("entry {name:?}: '..' in the path"),
            Component::RootDir | Component::Prefix(_) => bail!("entry {name:?}: absolute path"),
        }
    }
    if clean.as_os_str().is_empty() {
        bail!("entry {name:?}: empty path");
    }
    Ok(clean)
}

fn copy_limited(
    reader: &mut impl Read,
    out: &mut impl Write,
    limit: u64,
    name: &str,
) -> Result<u64> {
    // Read one byte past the limit so a lying size header is caught too.
    let copied = io::copy(&mut reader.take(limit + 1), out)?;
    if copied > limit {
        bail!("entry {name:?} is larger than the limit of {limit} bytes");
    }
    Ok(copied)
}

/// Checks every entry's name, type and declared size before anything is written: a zip bomb
/// that declares its size is refused up front; one that lies about it is cut while copying.
fn check_declared<R: io::Read + io::Seek>(
    zip: &mut zip::ZipArchive<R>,
    archive: &Path,
    limits: Limits,
) -> Result<()> {
    // The reader keys entries by name: of duplicates only the last is visible (and would
    // silently win), so they are refused from the central directory's own count.
    if zip.has_duplicate_names() {
        bail!(
            "{}: two entries have the same name; an archive must not contain duplicates",
            archive.display()
        );
    }
    let mut declared_total = 0u64;
    let mut seen = std::collections::HashSet::new();
    for index in 0..zip.len() {
        let entry = zip.by_index_raw(index)?;
        let name = entry.name()?.into_owned();
        // Names equal after `./` and `//` are removed (`a/b` and `./a/b`) are duplicates too.
        let clean = relative_path(&name).with_context(|| archive.display().to_string())?;
        if !seen.insert(clean.clone()) && !entry.is_dir() {
            bail!(
                "{}: entry {name:?} duplicates another entry ({}): an archive must not contain \
                 duplicates",
                archive.display(),
                clean.display()
            );
        }
        if entry.is_symlink() {
            bail!(
                "{}: entry {name:?}: symbolic links are not allowed",
                archive.display()
            );
        }
        let size = entry.size();
        if size > limits.max_entry_bytes {
            bail!(
                "{}: entry {name:?} declares {size} bytes, more than the limit of {} per entry",
                archive.display(),
                limits.max_entry_bytes
            );
        }
        declared_total = declared_total.saturating_add(size);
        if declared_total > limits.max_total_bytes {
            bail!(
                "{}: the entries up to {name:?} declare {declared_total} bytes, more than the \
                 limit of {} in total",
                archive.display(),
                limits.max_total_bytes
            );
        }
    }
    Ok(())
}

/// `archive` opened as a zip whose entries have all passed [`check_declared`] (count, names,
/// types, declared sizes), before anything is read from them.
fn open_checked(
    archive: &Path,
    limits: Limits,
) -> Result<zip::ZipArchive<io::BufReader<fs::File>>> {
    let file =
        fs::File::open(archive).with_context(|| format!("cannot open {}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))
        .with_context(|| format!("{} is not a zip archive", archive.display()))?;
    if zip.len() > limits.max_entries {
        bail!(
            "{}: {} entries, more than the limit of {}",
            archive.display(),
            zip.len(),
            limits.max_entries
        );
    }
    check_declared(&mut zip, archive, limits)?;
    Ok(zip)
}

/// An archive read in place, without unpacking it: its entry names, and one entry at a time
/// read into memory. Opened by [`open`] under the same rules as [`unpack`].
pub struct Archive {
    path: PathBuf,
    zip: zip::ZipArchive<io::BufReader<fs::File>>,
    names: Vec<String>,
    limits: Limits,
}

/// Opens `archive` for reading in place: every entry is checked as [`unpack`] checks it
/// (count, names that could escape, symbolic links, duplicates, declared sizes).
pub fn open(archive: &Path, limits: Limits) -> Result<Archive, ImportError> {
    Ok(open_in_place(archive, limits)?)
}

fn open_in_place(archive: &Path, limits: Limits) -> Result<Archive> {
    let zip = open_checked(archive, limits)?;
    let names = zip
        .file_names()
        .map(|n| n.map(|n| n.into_owned()))
        .collect::<Result<Vec<String>, _>>()
        .with_context(|| format!("{}: unreadable entry names", archive.display()))?;
    Ok(Archive {
        path: archive.to_path_buf(),
        zip,
        names,
        limits,
    })
}

impl Archive {
    /// The entry names as written, in the archive's order (directories end with `/`).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The bytes of the entry called exactly `name`, at most [`Limits::max_entry_bytes`] (an
    /// entry that turns out longer than it declared is refused while reading).
    pub fn read(&mut self, name: &str) -> Result<Vec<u8>, ImportError> {
        Ok(self.read_entry(name)?)
    }

    fn read_entry(&mut self, name: &str) -> Result<Vec<u8>> {
        let context = || format!("{}: entry {name:?}", self.path.display());
        let mut entry = self.zip.by_name(name).with_context(context)?;
        let mut bytes = Vec::new();
        copy_limited(&mut entry, &mut bytes, self.limits.max_entry_bytes, name)
            .with_context(context)?;
        Ok(bytes)
    }
}

/// Unpacks `archive` into a new private temporary directory.
pub fn unpack(archive: &Path, limits: Limits) -> Result<Unpacked, ImportError> {
    Ok(unpack_archive(archive, limits)?)
}

/// [`unpack`] with its context chain, for the readers in this crate.
pub(crate) fn unpack_archive(archive: &Path, limits: Limits) -> Result<Unpacked> {
    let mut zip = open_checked(archive, limits)?;
    let dir = new_tempdir("")?;
    let mut total = 0u64;
    for index in 0..zip.len() {
        let mut entry = zip.by_index(index)?;
        let name = entry.name()?.into_owned();
        let context = || format!("{}: entry {name:?}", archive.display());
        if entry.is_symlink() {
            bail!("{}: symbolic links are not allowed", context());
        }
        let relative = relative_path(&name).with_context(|| archive.display().to_string())?;
        let target = dir.path().join(&relative);
        if entry.is_dir() {
            fs::create_dir_all(&target).with_context(context)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).with_context(context)?;
        }
        let mut out = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
            .with_context(context)?;
        let remaining = limits.max_total_bytes.saturating_sub(total);
        let limit = limits.max_entry_bytes.min(remaining);
        total += copy_limited(&mut entry, &mut out, limit, &name).with_context(context)?;
    }
    Ok(Unpacked { dir })
}

/// A new private (0700) temporary directory named `legsim-<kind><pid namespace>-<pid>-XXXXXX`
/// (`kind` is `""` for unpacked archives, `"sweep-"` for a sweep's staged copies), removed
/// on drop; the directories of either kind that dead processes of this user left behind
/// (SIGKILL) are removed first.
pub fn owned_tempdir(kind: &str) -> Result<tempfile::TempDir, ImportError> {
    Ok(new_tempdir(kind)?)
}

fn new_tempdir(kind: &str) -> Result<tempfile::TempDir> {
    let dir = tempfile::Builder::new()
        .prefix(&owner_prefix(kind))
        .tempdir()
        .context("cannot create a temporary directory")?;
    restrict_permissions(dir.path())?;
    remove_stale_dirs(dir.path());
    Ok(dir)
}

/// `legsim-<kind><pid namespace>-<pid>-`: the owner of a temporary directory, so that a later
/// run can tell the directories of processes that died without cleaning up (SIGKILL) from
/// those of live ones. Outside Linux (no /proc) just `legsim-<kind>`.
fn owner_prefix(kind: &str) -> String {
    match pid_namespace() {
        Some(ns) => format!("legsim-{kind}{ns}-{}-", std::process::id()),
        None => format!("legsim-{kind}"),
    }
}

/// The inode of this process's pid namespace (pids are only comparable within one).
fn pid_namespace() -> Option<u64> {
    let link = fs::read_link("/proc/self/ns/pid").ok()?;
    let text = link.to_str()?;
    text.strip_prefix("pid:[")?.strip_suffix(']')?.parse().ok()
}

/// The (namespace, pid) a directory name of [`owner_prefix`] carries.
fn parse_owner(name: &str) -> Option<(u64, u32)> {
    let rest = name.strip_prefix("legsim-")?;
    let rest = rest.strip_prefix("sweep-").unwrap_or(rest);
    let mut parts = rest.splitn(3, '-');
    let ns = parts.next()?.parse().ok()?;
    let pid = parts.next()?.parse().ok()?;
    parts.next()?;
    Some((ns, pid))
}

/// Removes the temporary directories (beside `ours`) left by legsim processes of this pid
/// namespace that no longer exist, if they belong to the same user as `ours`. Best effort:
/// failures are ignored, the run goes on.
fn remove_stale_dirs(ours: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let (Some(ns), Some(parent), Ok(meta)) =
            (pid_namespace(), ours.parent(), fs::metadata(ours))
        else {
            return;
        };
        let Ok(entries) = fs::read_dir(parent) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            let Some((owner_ns, pid)) = name.to_str().and_then(parse_owner) else {
                continue;
            };
            let path = entry.path();
            let alive = Path::new(&format!("/proc/{pid}")).exists();
            let mine =
                fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir() && m.uid() == meta.uid());
            if owner_ns == ns && !alive && mine && path != ours {
                let _ = fs::remove_dir_all(&path);
            }
        }
    }
    #[cfg(not(unix))]
    let _ = ours;
}

#[cfg(unix)]
fn restrict_permissions(dir: &Path) -> Result<()> {
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(dir, fs::Permissions::from_mode(0o700))?;
    Ok(())
}

#[cfg(not(unix))]
fn restrict_permissions(_dir: &Path) -> Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;

    /// A stored zip of `(name, bytes)` entries, for the fixtures (the project's writer,
    /// `legsim_cosim::archive::write_zip`, lives with the packaging).
    fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) -> Result<()> {
        let mut zip = zip::ZipWriter::new(fs::File::create(path)?);
        for (name, bytes) in entries {
            zip.start_file(name.as_str(), zip::write::SimpleFileOptions::default())?;
            zip.write_all(bytes)?;
        }
        zip.finish()?;
        Ok(())
    }

    #[test]
    fn directories_of_dead_processes_are_swept_at_the_next_unpack() {
        let Some(ns) = pid_namespace() else {
            return; // no /proc: nothing is swept
        };
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let tmp = std::env::temp_dir();
        let stale = tmp.join(format!("legsim-{ns}-{dead}-sweeptest"));
        // A sweep's staged copies (issue 18, defect 12): swept too.
        let stale_sweep = tmp.join(format!("legsim-sweep-{ns}-{dead}-sweeptest"));
        fs::create_dir_all(stale_sweep.join("w0")).unwrap();
        let live = tmp.join(format!("legsim-{ns}-{}-sweeptest", std::process::id()));
        let foreign = tmp.join(format!("legsim-{}-{dead}-sweeptest", ns + 1));
        for d in [&stale, &live, &foreign] {
            fs::create_dir_all(d.join("binaries")).unwrap();
        }
        let dir = tempfile::tempdir().unwrap();
        let zip_path = dir.path().join("a.zip");
        write_zip(&zip_path, &[("x".into(), b"1".to_vec())]).unwrap();
        let unpacked = unpack(&zip_path, Limits::default()).unwrap();
        let name = unpacked.path().file_name().unwrap().to_str().unwrap();
        assert_eq!(parse_owner(name).unwrap(), (ns, std::process::id()));
        let (stale_gone, live_kept, foreign_kept) =
            (!stale.exists(), live.exists(), foreign.exists());
        for d in [&stale, &live, &foreign] {
            let _ = fs::remove_dir_all(d);
        }
        let stale_sweep_gone = !stale_sweep.exists();
        let _ = fs::remove_dir_all(&stale_sweep);
        assert!(stale_gone, "a dead process's directory is removed");
        assert!(stale_sweep_gone, "a dead sweep's staged copies are removed");
        assert!(live_kept, "a live process's directory stays");
        assert!(foreign_kept, "another pid namespace's directory stays");
    }
}
