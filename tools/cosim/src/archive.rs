//! Writing zip archives (the FMU and SSP packaging); reading them is the importer's
//! (`legsim_import::archive`, re-exported here for the tools that name it through this crate).

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub use legsim_import::archive::*;

/// Writes a zip archive at `out` from `(name in archive, content source)` pairs, deflated,
/// in the given order; through a temporary file renamed on success, so that a failure leaves
/// an existing `out` as it was.
pub fn write_zip(out: &Path, entries: &[(String, EntrySource)]) -> Result<()> {
    let file = crate::output::AtomicOutput::create(out)?;
    let mut zip = zip::ZipWriter::new(io::BufWriter::new(file.file()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, source) in entries {
        safe_relative_path(name)?;
        zip.start_file(name.as_str(), options)?;
        match source {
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

/// Where a zip entry's content comes from.
#[derive(Debug, Clone)]
pub enum EntrySource {
    Bytes(Vec<u8>),
    File(PathBuf),
}
