//! One FMU: unpacked, its modelDescription read, its binary loaded and checked against it.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::InstanceOptions;
use crate::description::ModelDescription;
use crate::error::ImportError;
use crate::fmi2::{Instance, Library};
use anyhow::{Context, Result, bail};

use crate::archive::{self, Limits, Unpacked};

/// The platform folder of `binaries/` for this build.
pub const PLATFORM: &str = if cfg!(target_pointer_width = "64") {
    "linux64"
} else {
    "linux32"
};

/// An FMI 2.0 FMU: its description and its loaded binary (the unpacked directory lives as
/// long as the `Fmu`).
#[derive(Debug)]
pub struct Fmu {
    root: PathBuf,
    _unpacked: Option<Unpacked>,
    /// The modelDescription.xml, read and checked.
    pub description: ModelDescription,
    /// The binary, shared by every instance.
    pub library: Arc<Library>,
}

impl Fmu {
    /// Opens an `.fmu` archive (unpacked into a private temporary directory, removed when the
    /// `Fmu` is dropped) or an already unpacked FMU directory.
    pub fn open(path: &Path) -> Result<Fmu> {
        let (root, unpacked) = unpack_root(path)?;
        let xml = read_description(path, &root)?;
        Fmu::from_parts(path, root, unpacked, &xml)
    }

    /// [`Fmu::open`] after [`unpack_root`] and [`read_description`] (the master reads the
    /// description first to dispatch on fmiVersion).
    pub(crate) fn from_parts(
        path: &Path,
        root: PathBuf,
        unpacked: Option<Unpacked>,
        xml: &str,
    ) -> Result<Fmu> {
        let description =
            ModelDescription::parse(xml).with_context(|| path.display().to_string())?;
        let library =
            load_checked(&root, &description).with_context(|| path.display().to_string())?;
        Ok(Fmu {
            root,
            _unpacked: unpacked,
            description,
            library: Arc::new(library),
        })
    }

    /// The Co-Simulation `modelIdentifier` (the binary's name); empty if not declared.
    pub fn model_identifier(&self) -> &str {
        self.description
            .co_simulation_identifier()
            .unwrap_or_default()
    }

    /// The FMU's `resources/` directory (passed to instances as `fmuResourceLocation`).
    pub fn resources(&self) -> PathBuf {
        self.root.join("resources")
    }

    /// A new instance; the FMU itself checks the GUID (`fmi2Instantiate` fails on a mismatch).
    pub fn instantiate(
        &self,
        name: &str,
        options: &InstanceOptions,
    ) -> Result<Instance, ImportError> {
        let resources = self.resources();
        Instance::instantiate(
            self.library.clone(),
            name,
            &self.description.guid,
            Some(&resources),
            options,
        )
    }
}

/// The FMU's root directory: `path` itself, or the archive unpacked into a private temporary
/// directory (removed when the returned [`Unpacked`] is dropped).
pub(crate) fn unpack_root(path: &Path) -> Result<(PathBuf, Option<Unpacked>)> {
    Ok(if path.is_dir() {
        (path.to_path_buf(), None)
    } else {
        let unpacked = archive::unpack(path, Limits::default())?;
        (unpacked.path().to_path_buf(), Some(unpacked))
    })
}

/// The text of `root/modelDescription.xml`.
pub(crate) fn read_description(path: &Path, root: &Path) -> Result<String> {
    fs::read_to_string(root.join("modelDescription.xml"))
        .with_context(|| format!("{}: no readable modelDescription.xml", path.display()))
}

fn load_checked(root: &Path, description: &ModelDescription) -> Result<Library> {
    if description.fmi_version != "2.0" {
        bail!(
            "fmiVersion {:?}: only FMI 2.0 is supported",
            description.fmi_version
        );
    }
    let identifier = description.co_simulation_identifier()?;
    if identifier.is_empty() || identifier.contains(['/', '\\']) || identifier.starts_with('.') {
        bail!("modelIdentifier {identifier:?} is not a valid file name");
    }
    let binary = root
        .join("binaries")
        .join(PLATFORM)
        .join(format!("{identifier}.so"));
    if !binary.is_file() {
        bail!(
            "no binary for this platform: {} is missing",
            binary.strip_prefix(root).unwrap_or(&binary).display()
        );
    }
    // Library::load checks fmi2GetVersion == "2.0" and the types platform.
    Ok(Library::load(&binary)?)
}
