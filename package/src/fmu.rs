//! One model's FMU archive: `modelDescription.xml` at the root, the shared library in
//! `binaries/<platform>/<model identifier>.so` and, optionally, `documentation/index.html`.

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
    /// The directory below `binaries/` of an x86-64 Linux shared library.
    pub fn platform(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }

    /// The generated `modelDescription.xml` of model `M` in this version.
    pub fn model_description<M: Model>(self, release: &Release<'_>) -> String {
        match self {
            FmiVersion::Fmi2 => fmi2::description::model_description_xml_for::<M>(release),
            FmiVersion::Fmi3 => legsim_fmi3::description::model_description_xml_for::<M>(release),
        }
    }
}

/// What goes into one FMU archive.
#[derive(Debug, Clone)]
pub struct FmuContents<'a> {
    /// The `modelIdentifier`: the binary's name in the archive.
    pub model_identifier: &'a str,
    /// The FMI version, which names the binaries' platform directory.
    pub version: FmiVersion,
    /// The `modelDescription.xml`.
    pub model_description: String,
    /// The shared library's bytes.
    pub binary: Vec<u8>,
    /// `documentation/index.html`, if the archive carries one.
    pub documentation: Option<String>,
}

impl FmuContents<'_> {
    /// The archive's entries, in the order they are written.
    fn entries(self) -> Vec<Entry> {
        let binary = format!(
            "binaries/{}/{}.so",
            self.version.platform(),
            self.model_identifier
        );
        let mut entries = vec![
            Entry {
                name: "modelDescription.xml".into(),
                source: EntrySource::Bytes(self.model_description.into_bytes()),
                mode: FILE_MODE,
            },
            Entry {
                name: binary,
                source: EntrySource::Bytes(self.binary),
                mode: EXECUTABLE_MODE,
            },
        ];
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
