//! One model's FMU archive: `modelDescription.xml` at the root, a shared library per platform
//! in `binaries/<platform>/<model identifier>.<so|dll|dylib>` and, optionally,
//! `documentation/index.html`.

use std::path::Path;

use anyhow::Result;
use legsim_model::{Model, Release};

use crate::archive::{EXECUTABLE_MODE, Entry, EntrySource, FILE_MODE, write_entries};

/// The FMI version of an archive: it names the platform directory of its binaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0: `binaries/linux64/`.
    Fmi2,
    /// FMI 3.0: `binaries/x86_64-linux/` (the platform tuple).
    Fmi3,
}

impl FmiVersion {
    /// The directory below `binaries/` of an x86-64 Linux shared library (the other
    /// platforms' are [`crate::platform::Platform::slots`]).
    pub fn platform(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }

    /// The generated `modelDescription.xml` of model `M` in this version.
    pub fn model_description<M: Model>(self, release: &Release<'_>) -> String {
        match self {
            FmiVersion::Fmi2 => legsim_fmi2::description::model_description_xml_for::<M>(release),
            FmiVersion::Fmi3 => legsim_fmi3::description::model_description_xml_for::<M>(release),
        }
    }
}

/// What goes into one FMU archive.
#[derive(Debug, Clone)]
pub struct FmuContents<'a> {
    /// The `modelIdentifier`: the binaries' name in the archive.
    pub model_identifier: &'a str,
    /// The `modelDescription.xml`.
    pub model_description: String,
    /// The shared libraries, one per platform folder, in the order they are written.
    pub binaries: Vec<Binary>,
    /// `documentation/index.html`, if the archive carries one.
    pub documentation: Option<String>,
}

/// One platform's shared library in an archive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binary {
    /// The folder below `binaries/` (`linux64`, `x86_64-windows`, ...).
    pub folder: &'static str,
    /// The file's extension: `so`, `dll` or `dylib`.
    pub extension: &'static str,
    /// The library's bytes.
    pub bytes: Vec<u8>,
}

impl Binary {
    /// The x86-64 Linux library of an archive of `version` (`linux64` or `x86_64-linux`).
    pub fn x86_64_linux(version: FmiVersion, bytes: Vec<u8>) -> Binary {
        Binary {
            folder: version.platform(),
            extension: "so",
            bytes,
        }
    }
}

impl FmuContents<'_> {
    /// The archive's entries, in the order they are written.
    fn entries(self) -> Vec<Entry> {
        let mut entries = vec![Entry {
            name: "modelDescription.xml".into(),
            source: EntrySource::Bytes(self.model_description.into_bytes()),
            mode: FILE_MODE,
        }];
        for binary in self.binaries {
            entries.push(Entry {
                name: format!(
                    "binaries/{}/{}.{}",
                    binary.folder, self.model_identifier, binary.extension
                ),
                source: EntrySource::Bytes(binary.bytes),
                mode: EXECUTABLE_MODE,
            });
        }
        if let Some(html) = self.documentation {
            entries.push(Entry {
                name: "documentation/index.html".into(),
                source: EntrySource::Bytes(html.into_bytes()),
                mode: FILE_MODE,
            });
        }
        entries
    }
}

/// Writes the FMU archive `fmu` (through a temporary file renamed on success: a failed
/// packaging leaves an existing FMU whole).
pub fn write_fmu(contents: FmuContents<'_>, fmu: &Path) -> Result<()> {
    write_entries(fmu, &contents.entries())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries_of(fmu: &Path) -> Vec<(String, Option<u32>, Vec<u8>)> {
        use std::io::Read;
        let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        (0..zip.len())
            .map(|i| {
                let mut entry = zip.by_index(i).unwrap();
                let mut bytes = Vec::new();
                entry.read_to_end(&mut bytes).unwrap();
                (entry.name().unwrap().into_owned(), entry.unix_mode(), bytes)
            })
            .collect()
    }

    fn contents(version: FmiVersion, documentation: Option<String>) -> FmuContents<'static> {
        FmuContents {
            model_identifier: "M",
            model_description: "<xml/>".into(),
            binaries: vec![Binary::x86_64_linux(version, b"\x7fELF".to_vec())],
            documentation,
        }
    }

    #[test]
    fn an_fmu_holds_the_description_the_binary_of_its_platform_and_the_documentation() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join("M.fmu");
        write_fmu(contents(FmiVersion::Fmi2, Some("<html/>".into())), &fmu).unwrap();
        let entries = entries_of(&fmu);
        let names: Vec<&str> = entries.iter().map(|(n, ..)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/M.so",
                "documentation/index.html"
            ]
        );
        // The binary is executable, the documents are not (file-type bits aside).
        let modes: Vec<u32> = entries.iter().map(|(_, m, _)| m.unwrap() & 0o777).collect();
        assert_eq!(modes, [0o644, 0o755, 0o644]);
        assert_eq!(entries[1].2, b"\x7fELF");
        // FMI 3.0 names the platform by its tuple; no documentation, no entry.
        write_fmu(contents(FmiVersion::Fmi3, None), &fmu).unwrap();
        let names: Vec<String> = entries_of(&fmu).into_iter().map(|(n, ..)| n).collect();
        assert_eq!(
            names,
            ["modelDescription.xml", "binaries/x86_64-linux/M.so"]
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_name_the_reader_would_refuse_is_not_written_and_the_old_archive_stays() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.zip");
        std::fs::write(&out, "old").unwrap();
        let entries = [("../evil".to_owned(), EntrySource::Bytes(Vec::new()))];
        let err = crate::archive::write_zip(&out, &entries).unwrap_err();
        assert!(format!("{err:#}").contains(".."), "{err:#}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    }
}
