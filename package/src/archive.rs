//! Writing zip archives: the FMUs ([`crate::fmu`]) and the SSP packages of `legsim_cosim`.
//! Reading them is the importer's (`legsim_import::archive`), whose entry-name rule every
//! written name passes, so that what is written here also opens there.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use legsim_import::archive::safe_relative_path;
use zip::write::SimpleFileOptions;

use crate::output::AtomicOutput;

/// Where a zip entry's content comes from.
#[derive(Debug, Clone)]
pub enum EntrySource {
    /// These bytes.
    Bytes(Vec<u8>),
    /// The content of this file, read when the archive is written.
    File(PathBuf),
}

/// The Unix permissions of an ordinary entry (a document, a resource).
pub const FILE_MODE: u32 = 0o644;
/// The Unix permissions of an executable entry (an FMU's shared library).
pub const EXECUTABLE_MODE: u32 = 0o755;

/// One entry of an archive being written.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The name in the archive, `/`-separated and relative.
    pub name: String,
    /// Its content.
    pub source: EntrySource,
    /// Its Unix permissions ([`FILE_MODE`], [`EXECUTABLE_MODE`]).
    pub mode: u32,
}

/// Writes a zip archive at `out` from `(name in archive, content source)` pairs, deflated and
/// with permissions [`FILE_MODE`], in the given order; through a temporary file renamed on
/// success, so that a failure leaves an existing `out` as it was.
pub fn write_zip(out: &Path, entries: &[(String, EntrySource)]) -> Result<()> {
    let entries: Vec<Entry> = entries
        .iter()
        .map(|(name, source)| Entry {
            name: name.clone(),
            source: source.clone(),
            mode: FILE_MODE,
        })
        .collect();
    write_entries(out, &entries)
}

/// [`write_zip`] with each entry's own permissions.
pub fn write_entries(out: &Path, entries: &[Entry]) -> Result<()> {
    let file = AtomicOutput::create(out)?;
    let mut zip = zip::ZipWriter::new(io::BufWriter::new(file.file()));
    let deflated =
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for entry in entries {
        safe_relative_path(&entry.name)?;
        zip.start_file(entry.name.as_str(), deflated.unix_permissions(entry.mode))?;
        match &entry.source {
            EntrySource::Bytes(bytes) => zip.write_all(bytes)?,
            EntrySource::File(path) => {
                let mut f = fs::File::open(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                io::copy(&mut f, &mut zip)?;
            }
        }
    }
    zip.finish()?
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("writing {}", file.temp_path().display()))?;
    file.commit()
}
