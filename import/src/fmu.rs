//! One FMU: unpacked, its modelDescription read, its binary loaded and checked against it.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::calls::InstanceOptions;
use crate::description::ModelDescription;
use crate::error::ImportError;
use crate::fmi2::{Instance, Library};
use anyhow::{Context, Result, bail};

use crate::archive::{self, Limits, Unpacked};

/// The FMI 2.0 platform folder of `binaries/` for this build (FMI 2.0 section 2.3): `linux64`,
/// `win64`, `darwin64`; on ARM64 Linux, which FMI 2.0 does not name, FMI 3.0's `aarch64-linux`
/// (where `legsim fmu --platforms aarch64-linux` puts the binary).
pub const PLATFORM: &str = if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    "aarch64-linux"
} else if cfg!(target_os = "windows") {
    if cfg!(target_pointer_width = "64") {
        "win64"
    } else {
        "win32"
    }
} else if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(target_pointer_width = "64") {
    "linux64"
} else {
    "linux32"
};

/// The FMI 3.0 platform tuple of this build (FMI 3.0 section 2.5.1.1: `<arch>-<sys>`).
pub const PLATFORM_TUPLE: &str = match (PLATFORM.as_bytes(), cfg!(target_arch = "aarch64")) {
    (b"win64", _) => "x86_64-windows",
    (b"win32", _) => "x86-windows",
    (b"darwin64", true) => "aarch64-darwin",
    (b"darwin64", false) => "x86_64-darwin",
    (b"aarch64-linux", _) => "aarch64-linux",
    (b"linux32", _) => "x86-linux",
    _ => "x86_64-linux",
};

/// The extension of this platform's shared libraries.
pub const LIBRARY_EXTENSION: &str = if cfg!(target_os = "windows") {
    "dll"
} else if cfg!(target_os = "macos") {
    "dylib"
} else {
    "so"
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
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        let (root, unpacked) = unpack_root(path)?;
        let xml = read_description(path, &root)?;
        Ok(Fmu::from_parts(path, root, unpacked, &xml)?)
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
        let unpacked = archive::unpack_archive(path, Limits::default())?;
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
        .join(format!("{identifier}.{LIBRARY_EXTENSION}"));
    if !binary.is_file() {
        bail!(
            "no binary for this platform: {} is missing",
            binary.strip_prefix(root).unwrap_or(&binary).display()
        );
    }
    // Library::load checks fmi2GetVersion == "2.0" and the types platform.
    Ok(Library::load(&binary)?)
}
