//! Hostile archives: unpacking an `.fmu` or `.ssp` rejects path traversal, absolute paths,
//! symbolic links, too many entries and zip bombs (a small archive that declares a huge
//! size, and one that lies about its size), and uses a private 0700 temporary directory
//! that is removed afterwards, also after a rejection.

use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use legsim_cosim::Package;
use legsim_import::archive::{Limits, unpack};
use legsim_import::fmu::Fmu;
use zip::write::SimpleFileOptions;

/// The tests look at the temporary directory's `legsim-*` entries, so they run one by one.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn legsim_temp_dirs() -> BTreeSet<PathBuf> {
    fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("legsim-"))
        })
        .collect()
}

enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Deflated(&'a str, &'a [u8]),
    Dir(&'a str),
    Symlink(&'a str, &'a str),
}

fn build_zip(path: &Path, entries: &[Entry<'_>]) {
    let mut zip = zip::ZipWriter::new(fs::File::create(path).unwrap());
    let stored = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let deflated =
        SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for e in entries {
        match *e {
            Entry::File(name, data) => {
                zip.start_file(name, stored).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Deflated(name, data) => {
                zip.start_file(name, deflated).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Dir(name) => zip.add_directory(name, stored).unwrap(),
            Entry::Symlink(name, target) => zip.add_symlink(name, target, stored).unwrap(),
        }
    }
    zip.finish().unwrap();
}

/// Rewrites the uncompressed size of every entry in the local and central headers.
fn patch_uncompressed_size(path: &Path, size: u32) {
    let mut bytes = fs::read(path).unwrap();
    let mut i = 0;
    while i + 4 <= bytes.len() {
        match &bytes[i..i + 4] {
            b"PK\x03\x04" => bytes[i + 22..i + 26].copy_from_slice(&size.to_le_bytes()),
            b"PK\x01\x02" => bytes[i + 24..i + 28].copy_from_slice(&size.to_le_bytes()),
            _ => {}
        }
        i += 1;
    }
    fs::write(path, bytes).unwrap();
}

/// Unpacks and expects a rejection whose message contains `needle`; no directory is left.
fn assert_rejected(path: &Path, limits: Limits, needle: &str) -> String {
    let before = legsim_temp_dirs();
    let err = unpack(path, limits).expect_err("hostile archive accepted");
    let text = format!("{err:#}");
    assert!(text.contains(needle), "{needle:?} not in: {text}");
    let after = legsim_temp_dirs();
    assert!(
        after.is_subset(&before),
        "a rejected unpack left {:?}",
        after.difference(&before).collect::<Vec<_>>()
    );
    text
}

#[test]
fn traversal_and_absolute_names_are_rejected() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    for (i, name) in [
        "../victim.txt",
        "a/../../victim.txt",
        "./../victim.txt",
        "a/b/../../../victim.txt",
        "/tmp/legsim-abs-victim.txt",
        "//tmp/legsim-abs-victim.txt",
        "a\\..\\..\\victim.txt",
        "..",
        "",
    ]
    .iter()
    .enumerate()
    {
        let zip = dir.path().join(format!("t{i}.zip"));
        build_zip(
            &zip,
            &[Entry::File("ok.txt", b"ok"), Entry::File(name, b"pwned")],
        );
        let text = assert_rejected(&zip, Limits::default(), "entry");
        assert!(!victim.exists(), "{name:?} escaped: {text}");
        assert!(!Path::new("/tmp/legsim-abs-victim.txt").exists());
    }
}

#[test]
fn symbolic_links_are_rejected() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let outside = dir.path().join("outside");
    fs::create_dir(&outside).unwrap();
    // A link, then a file written through it.
    let zip = dir.path().join("link.zip");
    build_zip(
        &zip,
        &[
            Entry::Symlink("resources", outside.to_str().unwrap()),
            Entry::File("resources/evil.txt", b"pwned"),
        ],
    );
    assert_rejected(&zip, Limits::default(), "symbolic link");
    assert!(fs::read_dir(&outside).unwrap().next().is_none());
    // A relative link pointing up.
    let zip = dir.path().join("uplink.zip");
    build_zip(
        &zip,
        &[Entry::Symlink(
            "modelDescription.xml",
            "../../../etc/passwd",
        )],
    );
    assert_rejected(&zip, Limits::default(), "symbolic link");
}

#[test]
fn too_many_entries_are_rejected_before_anything_is_written() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("many.zip");
    let names: Vec<String> = (0..101).map(|i| format!("f{i}")).collect();
    let entries: Vec<Entry<'_>> = names.iter().map(|n| Entry::File(n, b"x")).collect();
    build_zip(&zip, &entries);
    let limits = Limits {
        max_entries: 100,
        ..Limits::default()
    };
    assert_rejected(&zip, limits, "more than the limit of 100");
    unpack(&zip, Limits::default()).unwrap();
}

#[test]
fn an_entry_declaring_a_huge_size_is_rejected_up_front() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("declared.zip");
    build_zip(&zip, &[Entry::Deflated("big.bin", &[0u8; 1000])]);
    // 4 GiB - 2 declared for a 1000-byte entry: beyond the 512 MiB entry limit.
    patch_uncompressed_size(&zip, u32::MAX - 1);
    assert!(fs::metadata(&zip).unwrap().len() < 4096);
    assert_rejected(&zip, Limits::default(), "declares");
}

#[test]
fn declared_sizes_beyond_the_total_limit_are_rejected_up_front() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("total.zip");
    let names: Vec<String> = (0..4).map(|i| format!("part{i}.bin")).collect();
    let entries: Vec<Entry<'_>> = names
        .iter()
        .map(|n| Entry::Deflated(n, &[0u8; 10]))
        .collect();
    build_zip(&zip, &entries);
    patch_uncompressed_size(&zip, 400 << 20);
    // Each entry under the entry limit, together over the total.
    let limits = Limits {
        max_entry_bytes: 512 << 20,
        max_total_bytes: 1 << 30,
        ..Limits::default()
    };
    assert_rejected(&zip, limits, "declare");
}

#[test]
fn an_entry_lying_about_its_size_is_cut_at_the_limit() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("liar.zip");
    // 8 MiB of zeros deflate to a few kB; the headers then claim 100 bytes.
    let zeros = vec![0u8; 8 << 20];
    build_zip(&zip, &[Entry::Deflated("bomb.bin", &zeros)]);
    assert!(fs::metadata(&zip).unwrap().len() < 64 << 10);
    patch_uncompressed_size(&zip, 100);
    let limits = Limits {
        max_entry_bytes: 1 << 20,
        ..Limits::default()
    };
    let before = legsim_temp_dirs();
    let result = unpack(&zip, limits);
    // Either the reader stops at the declared size (and the CRC fails) or the limit cuts
    // it: never more than the limit is written, and nothing is left behind.
    let err = result.expect_err("a lying entry was accepted");
    let text = format!("{err:#}");
    assert!(!text.is_empty());
    assert!(legsim_temp_dirs().is_subset(&before));
}

#[test]
fn a_real_bomb_within_declared_sizes_is_cut_by_the_total_limit() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("bomb.zip");
    let zeros = vec![0u8; 4 << 20];
    build_zip(
        &zip,
        &[
            Entry::Deflated("a.bin", &zeros),
            Entry::Deflated("b.bin", &zeros),
            Entry::Deflated("c.bin", &zeros),
        ],
    );
    let limits = Limits {
        max_entry_bytes: 8 << 20,
        max_total_bytes: 10 << 20,
        ..Limits::default()
    };
    assert_rejected(&zip, limits, "limit");
}

#[test]
fn duplicate_entries_and_non_zip_files_are_rejected() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("dup.zip");
    // The zip writer refuses duplicates, so write two names that collide after cleaning.
    build_zip(
        &zip,
        &[Entry::File("a/x.txt", b"1"), Entry::File("a/./x.txt", b"2")],
    );
    assert_rejected(&zip, Limits::default(), "x.txt");
    let not_zip = dir.path().join("not.fmu");
    fs::write(&not_zip, b"MZ this is not a zip").unwrap();
    assert_rejected(&not_zip, Limits::default(), "not a zip");
    let empty = dir.path().join("empty.fmu");
    fs::write(&empty, b"").unwrap();
    assert_rejected(&empty, Limits::default(), "not a zip");
}

#[test]
fn the_directory_is_private_and_removed() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("ok.zip");
    build_zip(
        &zip,
        &[
            Entry::Dir("d/"),
            Entry::File("d/x.txt", b"hi"),
            Entry::Deflated("e/f/g.txt", b"deep"),
        ],
    );
    let unpacked = unpack(&zip, Limits::default()).unwrap();
    let path = unpacked.path().to_path_buf();
    assert!(path.starts_with(std::env::temp_dir()));
    let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o700, "{mode:o}");
    assert_eq!(fs::read_to_string(path.join("d/x.txt")).unwrap(), "hi");
    assert_eq!(fs::read_to_string(path.join("e/f/g.txt")).unwrap(), "deep");
    drop(unpacked);
    assert!(!path.exists());
}

#[test]
fn fmu_and_ssp_opening_go_through_the_same_checks() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("Evil.fmu");
    build_zip(
        &fmu,
        &[
            Entry::File("modelDescription.xml", b"<fmiModelDescription/>"),
            Entry::File("../../evil.so", b"\x7fELF"),
        ],
    );
    let e = format!("{:#}", Fmu::open(&fmu).unwrap_err());
    assert!(e.contains("'..'"), "{e}");
    let ssp = dir.path().join("evil.ssp");
    build_zip(
        &ssp,
        &[Entry::Symlink("SystemStructure.ssd", "/etc/passwd")],
    );
    let e = format!("{:#}", Package::open(&ssp).unwrap_err());
    assert!(e.contains("symbolic link"), "{e}");
    // An FMU whose modelIdentifier tries to leave binaries/.
    let fmu = dir.path().join("Escape.fmu");
    let md = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="x" guid="{x}">
  <CoSimulation modelIdentifier="../../../tmp/x"/>
  <ModelVariables/>
  <ModelStructure/>
</fmiModelDescription>"#;
    build_zip(&fmu, &[Entry::File("modelDescription.xml", md.as_bytes())]);
    let e = format!("{:#}", Fmu::open(&fmu).unwrap_err());
    assert!(
        e.contains("modelIdentifier") || e.contains("not a valid"),
        "{e}"
    );
    // A component source that leaves the package.
    let sys = dir.path().join("sys");
    fs::create_dir(&sys).unwrap();
    fs::write(
        sys.join("SystemStructure.ssd"),
        r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="s">
<ssd:System name="s"><ssd:Elements>
  <ssd:Component name="c" source="resources/../../outside.fmu"/>
</ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#,
    )
    .unwrap();
    let opened = Package::open(&sys);
    let e = match opened {
        Err(e) => format!("{e:#}"),
        Ok(p) => format!(
            "{:#}",
            p.component_path(&p.structure.components[0]).unwrap_err()
        ),
    };
    assert!(e.contains(".."), "{e}");
}

/// Renames every occurrence of `from` in the archive's headers to `to` (same length): the
/// zip writer refuses duplicate names, the reader must refuse them too.
fn patch_name(path: &Path, from: &str, to: &str) {
    assert_eq!(from.len(), to.len());
    let mut bytes = fs::read(path).unwrap();
    let n = from.len();
    let mut i = 0;
    while i + n <= bytes.len() {
        if &bytes[i..i + n] == from.as_bytes() {
            bytes[i..i + n].copy_from_slice(to.as_bytes());
        }
        i += 1;
    }
    fs::write(path, bytes).unwrap();
}

/// Issue 18, defect 8: of two `SystemStructure.ssd` entries the last one used to win
/// silently (the second with another stop time); duplicates are refused, also when they
/// differ only by `./`.
#[test]
fn duplicate_entries_are_rejected() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let zip = dir.path().join("dup.ssp");
    build_zip(
        &zip,
        &[
            Entry::File("SystemStructure.ssd", b"<first/>"),
            Entry::File("SystemStructure.ssX", b"<second/>"),
        ],
    );
    patch_name(&zip, "SystemStructure.ssX", "SystemStructure.ssd");
    assert_rejected(&zip, Limits::default(), "same name");
    let err = Package::open(&zip).expect_err("a duplicate SSD accepted");
    assert!(format!("{err:#}").contains("duplicate"), "{err:#}");

    let dotted = dir.path().join("dotted.fmu");
    build_zip(
        &dotted,
        &[
            Entry::File("a/model.txt", b"one"),
            Entry::File("./a/model.txt", b"two"),
        ],
    );
    assert_rejected(&dotted, Limits::default(), "duplicates another entry");
}
