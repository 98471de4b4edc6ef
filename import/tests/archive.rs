//! The archive opener through the public API: names that could escape, the limits, reading in
//! place, the private directory removed on drop.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use legsim_import::archive::{Limits, open, safe_relative_path, unpack};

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
fn traversal_and_absolute_names_are_rejected() {
    assert!(safe_relative_path("../x").is_err());
    assert!(safe_relative_path("a/../../x").is_err());
    assert!(safe_relative_path("/etc/passwd").is_err());
    assert!(safe_relative_path("a\\b").is_err());
    assert_eq!(
        safe_relative_path("./binaries/linux64/X.so").unwrap(),
        PathBuf::from("binaries/linux64/X.so")
    );
}

#[test]
fn oversized_entries_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let zip_path = dir.path().join("big.zip");
    write_zip(&zip_path, &[("big.bin".into(), vec![0u8; 4096])]).unwrap();
    let limits = Limits {
        max_entry_bytes: 1000,
        ..Limits::default()
    };
    let err = unpack(&zip_path, limits).unwrap_err();
    assert!(format!("{err:#}").contains("than the limit"), "{err:#}");
    let ok = unpack(&zip_path, Limits::default()).unwrap();
    assert_eq!(fs::metadata(ok.path().join("big.bin")).unwrap().len(), 4096);
}

#[test]
fn an_archive_is_listed_and_read_in_place_under_the_same_rules() {
    let dir = tempfile::tempdir().unwrap();
    let zip_path = dir.path().join("a.zip");
    let entries = [
        ("d/x.txt".into(), b"hi".to_vec()),
        ("y".into(), vec![0u8; 64]),
    ];
    write_zip(&zip_path, &entries).unwrap();
    let mut archive = open(&zip_path, Limits::default()).unwrap();
    assert_eq!(archive.names(), ["d/x.txt", "y"]);
    assert_eq!(archive.read("d/x.txt").unwrap(), b"hi");
    assert!(archive.read("x.txt").is_err());
    let small = Limits {
        max_entry_bytes: 10,
        ..Limits::default()
    };
    assert!(open(&zip_path, small).is_err());
    write_zip(&zip_path, &[("../x".into(), b"1".to_vec())]).unwrap();
    assert!(open(&zip_path, Limits::default()).is_err());
}

#[test]
fn too_many_entries_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let zip_path = dir.path().join("many.zip");
    let entries: Vec<_> = (0..5).map(|i| (format!("f{i}"), vec![1])).collect();
    write_zip(&zip_path, &entries).unwrap();
    let limits = Limits {
        max_entries: 4,
        ..Limits::default()
    };
    assert!(unpack(&zip_path, limits).is_err());
}

#[test]
fn unpacked_directory_is_private_and_removed() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let zip_path = dir.path().join("a.zip");
    write_zip(&zip_path, &[("d/x.txt".into(), b"hi".to_vec())]).unwrap();
    let unpacked = unpack(&zip_path, Limits::default()).unwrap();
    let path = unpacked.path().to_path_buf();
    let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o700);
    assert_eq!(fs::read_to_string(path.join("d/x.txt")).unwrap(), "hi");
    drop(unpacked);
    assert!(!path.exists());
}
