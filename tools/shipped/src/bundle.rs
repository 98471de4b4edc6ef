//! A `legsim` executable with its `treadmill.ssp` inside: what a lab is handed to run the
//! paper's experiment with neither cargo nor the source tree (`legsim fmu --bundle`).
//!
//! Layout: the executable as built, then the package's bytes, then their length (u64,
//! little-endian) and [`MARKER`]. The loader maps only the segments the executable's headers
//! name, so the bytes after them are never loaded; self-contained executables are commonly
//! made so (`deno compile`, zip's self-extracting archives). `strip` or a signing tool would
//! drop or refuse the appended bytes: bundle the final executable.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use anyhow::{Context, Result, bail};

/// The bundle's last bytes.
pub const MARKER: &[u8; 16] = b"legsim-bundle-v1";

/// The trailer: the package's length and the marker.
const TRAILER: u64 = 8 + MARKER.len() as u64;

/// A package larger than this is not a treadmill.ssp (the shipped one is a few MB): a corrupt
/// length is refused before anything is allocated for it.
const MAX_PACKAGE: u64 = 1 << 30;

/// Where the package sits in a bundle: its offset and length; `None` for a plain executable.
fn locate(file: &mut std::fs::File) -> Result<Option<(u64, u64)>> {
    let size = file.metadata()?.len();
    if size < TRAILER {
        return Ok(None);
    }
    file.seek(SeekFrom::Start(size - TRAILER))?;
    let mut trailer = [0u8; TRAILER as usize];
    file.read_exact(&mut trailer)?;
    if &trailer[8..] != MARKER {
        return Ok(None);
    }
    let length = u64::from_le_bytes(trailer[..8].try_into().expect("8 bytes"));
    if length > MAX_PACKAGE || length > size - TRAILER {
        bail!("the bundle's package length ({length} bytes) does not fit the file ({size} bytes)");
    }
    Ok(Some((size - TRAILER - length, length)))
}

/// The package inside the executable `exe`, `None` if it has none.
pub fn package_in(exe: &Path) -> Result<Option<Vec<u8>>> {
    let open = || format!("cannot read {}", exe.display());
    let mut file = std::fs::File::open(exe).with_context(open)?;
    let Some((offset, length)) = locate(&mut file).with_context(open)? else {
        return Ok(None);
    };
    file.seek(SeekFrom::Start(offset)).with_context(open)?;
    let mut package = vec![0u8; length as usize];
    file.read_exact(&mut package).with_context(open)?;
    Ok(Some(package))
}

/// The package inside the running executable, `None` if it has none.
pub fn own_package() -> Result<Option<Vec<u8>>> {
    let exe = std::env::current_exe().context("cannot locate the legsim executable")?;
    package_in(&exe)
}

/// Writes `out`: the executable `exe` (without the package it may already carry) with the
/// package `ssp` inside, executable like `exe`. `out` is replaced whole, never left half
/// written.
pub fn write_bundle(exe: &Path, ssp: &Path, out: &Path) -> Result<()> {
    let read = |p: &Path| std::fs::read(p).with_context(|| format!("cannot read {}", p.display()));
    let mut bytes = read(exe)?;
    let own = {
        let mut file = std::fs::File::open(exe)?;
        locate(&mut file)?
    };
    if let Some((offset, _)) = own {
        bytes.truncate(offset as usize);
    }
    let package = read(ssp)?;
    if package.len() as u64 > MAX_PACKAGE {
        bail!(
            "{} is over {MAX_PACKAGE} bytes: not a treadmill system",
            ssp.display()
        );
    }
    bytes.extend_from_slice(&package);
    bytes.extend_from_slice(&(package.len() as u64).to_le_bytes());
    bytes.extend_from_slice(MARKER);
    // A device or FIFO is written through, and its own mode left alone.
    let special = legsim_package::output::is_special(out);
    legsim_cosim::output::write_atomic(out, &bytes)?;
    if special {
        return Ok(());
    }
    let permissions = std::fs::metadata(exe)?.permissions();
    std::fs::set_permissions(out, permissions)
        .with_context(|| format!("cannot make {} executable", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bundle_holds_its_package_and_a_plain_file_none() {
        let dir = tempfile::tempdir().unwrap();
        let (exe, ssp, out) = (
            dir.path().join("exe"),
            dir.path().join("t.ssp"),
            dir.path().join("bundled"),
        );
        std::fs::write(&exe, b"\x7fELF the executable").unwrap();
        std::fs::write(&ssp, b"PK the package").unwrap();
        assert_eq!(package_in(&exe).unwrap(), None);
        write_bundle(&exe, &ssp, &out).unwrap();
        assert_eq!(package_in(&out).unwrap().unwrap(), b"PK the package");
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.starts_with(b"\x7fELF the executable"));
        // Bundling a bundle replaces its package rather than nesting one in the other.
        std::fs::write(&ssp, b"PK another").unwrap();
        let again = dir.path().join("again");
        write_bundle(&out, &ssp, &again).unwrap();
        assert_eq!(package_in(&again).unwrap().unwrap(), b"PK another");
        let len = b"\x7fELF the executable".len() + b"PK another".len() + TRAILER as usize;
        assert_eq!(std::fs::read(&again).unwrap().len(), len);
    }

    #[test]
    fn a_corrupt_length_is_refused_by_what_it_says() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad");
        let mut bytes = b"short".to_vec();
        bytes.extend_from_slice(&(1u64 << 20).to_le_bytes());
        bytes.extend_from_slice(MARKER);
        std::fs::write(&path, bytes).unwrap();
        let e = package_in(&path).unwrap_err();
        assert!(format!("{e:#}").contains("does not fit the file"), "{e:#}");
    }
}
