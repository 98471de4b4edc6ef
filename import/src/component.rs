//! A component of the master: an FMI 2.0 or an FMI 3.0 Co-Simulation FMU, chosen by the
//! `fmiVersion` of its modelDescription.xml, behind one API (the master does not care which).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use legsim_model::Status;

use crate::archive::Unpacked;
pub use crate::calls::{Component, InstanceOptions};
use crate::description::{ModelDescription, declared_major_version};
use crate::error::{CallError, ImportError};
use crate::fmi2::SavedState;
use crate::fmu::{self, LIBRARY_EXTENSION, PLATFORM_TUPLE};
use crate::log::LogLine;
use crate::values::Values;
use crate::{fmi2, fmi3};

/// An opened FMU of either version.
pub struct Fmu {
    /// The modelDescription.xml, read and checked (FMI 3.0 in the same shape, see
    /// [`ModelDescription::parse_fmi3`]).
    pub description: ModelDescription,
    kind: Kind,
}

enum Kind {
    Fmi2(Box<fmu::Fmu>),
    Fmi3 {
        root: PathBuf,
        _unpacked: Option<Unpacked>,
        library: Arc<fmi3::Library>,
    },
}

impl Fmu {
    /// Opens an `.fmu` archive or an unpacked FMU directory of FMI 2.0 or 3.0.
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        Ok(Fmu::open_any(path)?)
    }

    fn open_any(path: &Path) -> Result<Fmu> {
        let (root, unpacked) = fmu::unpack_root(path)?;
        let xml = fmu::read_description(path, &root)?;
        if declared_major_version(&xml) != 3 {
            let fmu = fmu::Fmu::from_parts(path, root, unpacked, &xml)?;
            return Ok(Fmu {
                description: fmu.description.clone(),
                kind: Kind::Fmi2(Box::new(fmu)),
            });
        }
        let description =
            ModelDescription::read_fmi3(&xml).with_context(|| path.display().to_string())?;
        refuse_clocks(path, &description)?;
        check_shapes(&description).with_context(|| path.display().to_string())?;
        let library = load_fmi3(&root, &description).with_context(|| path.display().to_string())?;
        Ok(Fmu {
            description,
            kind: Kind::Fmi3 {
                root,
                _unpacked: unpacked,
                library: Arc::new(library),
            },
        })
    }

    /// The Co-Simulation `modelIdentifier` (the binary's name); empty if not declared.
    pub fn model_identifier(&self) -> &str {
        self.description
            .co_simulation_identifier()
            .unwrap_or_default()
    }

    /// The major FMI version: 2 or 3.
    pub fn fmi_major_version(&self) -> u32 {
        match self.kind {
            Kind::Fmi2(_) => 2,
            Kind::Fmi3 { .. } => 3,
        }
    }

    /// A new Co-Simulation instance (the FMU checks the GUID / instantiation token).
    pub fn instantiate(
        &self,
        name: &str,
        options: &InstanceOptions,
    ) -> Result<Instance, ImportError> {
        match &self.kind {
            Kind::Fmi2(f) => f.instantiate(name, options).map(Instance::Fmi2),
            Kind::Fmi3 { root, library, .. } => fmi3::Instance::instantiate(
                library.clone(),
                name,
                &self.description.guid,
                Some(&root.join("resources")),
                options.logging_on,
                options.echo_log,
            )
            .map(Instance::Fmi3),
        }
    }
}

/// An FMU with clocks is refused before its binary is loaded: this importer instantiates for
/// Co-Simulation without event mode, and has no Scheduled Execution.
fn refuse_clocks(path: &Path, description: &ModelDescription) -> Result<()> {
    let clocked = description.clocked_variables();
    if clocked.is_empty() {
        return Ok(());
    }
    let file = path
        .file_name()
        .unwrap_or(path.as_os_str())
        .to_string_lossy();
    bail!(
        "{file}: clocked variables (Clock type, `clocks` attribute) are not supported by \
         legsim's master: it runs Co-Simulation without event mode (no fmi3EnterEventMode, \
         fmi3UpdateDiscreteStates or clock activation) and has no Scheduled Execution; the \
         FMU declares {} ({})",
        clocked.len(),
        clocked.join(", ")
    )
}

/// Every array's sizes can be known before anything runs (a `<Dimension valueReference>`
/// names a variable with a whole `start`): the error names the variable and the dimension.
fn check_shapes(description: &ModelDescription) -> Result<()> {
    for v in description
        .variables
        .iter()
        .filter(|v| !v.dimensions.is_empty())
    {
        description.shape(v)?;
    }
    Ok(())
}

fn load_fmi3(root: &Path, description: &ModelDescription) -> Result<fmi3::Library> {
    let identifier = description.co_simulation_identifier()?;
    if identifier.is_empty() || identifier.contains(['/', '\\']) || identifier.starts_with('.') {
        bail!("modelIdentifier {identifier:?} is not a valid file name");
    }
    let binary = root
        .join("binaries")
        .join(PLATFORM_TUPLE)
        .join(format!("{identifier}.{LIBRARY_EXTENSION}"));
    if !binary.is_file() {
        bail!(
            "no binary for this platform: {} is missing",
            binary.strip_prefix(root).unwrap_or(&binary).display()
        );
    }
    Ok(fmi3::Library::load(&binary)?)
}

/// One instance of either version: the master's component, [`Component`] by static dispatch
/// (no virtual call in the step loop).
pub enum Instance {
    /// An FMI 2.0 instance.
    Fmi2(fmi2::Instance),
    /// An FMI 3.0 instance.
    Fmi3(fmi3::Instance),
}

macro_rules! delegate {
    ($(fn $name:ident(&mut self $(, $arg:ident: $t:ty)*) -> $ret:ty;)*) => {
        $(
            // Across the crate boundary (the master's loop calls these every step).
            #[inline]
            fn $name(&mut self $(, $arg: $t)*) -> $ret {
                match self {
                    Instance::Fmi2(i) => i.$name($($arg),*),
                    Instance::Fmi3(i) => i.$name($($arg),*),
                }
            }
        )*
    };
}

impl Component for Instance {
    delegate! {
        fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError>;
        fn enter_initialization_mode(&mut self) -> Result<(), CallError>;
        fn exit_initialization_mode(&mut self) -> Result<(), CallError>;
        fn terminate(&mut self) -> Result<(), CallError>;
        fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError>;
        fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError>;
        fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError>;
        fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError>;
        fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError>;
        fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError>;
        fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), CallError>;
        fn set_string(&mut self, vrs: &[u32], values: &[String]) -> Result<(), CallError>;
        fn get_values(&mut self, vrs: &[u32], values: &mut Values) -> Result<(), CallError>;
        fn set_values(&mut self, vrs: &[u32], values: &Values) -> Result<(), CallError>;
        fn do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError>;
        fn try_do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError>;
    }

    fn name(&self) -> &str {
        match self {
            Instance::Fmi2(i) => i.name(),
            Instance::Fmi3(i) => i.name(),
        }
    }

    fn recent_log(&self) -> Vec<LogLine> {
        match self {
            Instance::Fmi2(i) => i.recent_log(),
            Instance::Fmi3(i) => i.recent_log(),
        }
    }

    fn ended(&self) -> Option<f64> {
        match self {
            Instance::Fmi2(i) => i.ended(),
            Instance::Fmi3(i) => i.ended(),
        }
    }
}

impl Instance {
    /// The FMI 2.0 instance, or why FMU state calls are refused (the FMI 3.0 importer has no
    /// FMU state support; step control checks this at setup, so this is a second line).
    fn fmi2_for_state(&mut self, function: &'static str) -> Result<&mut fmi2::Instance, CallError> {
        match self {
            Instance::Fmi2(i) => Ok(i),
            Instance::Fmi3(i) => Err(CallError::refused(
                i.name(),
                function,
                0.0,
                "not called: FMI 3.0 components have no FMU state support here",
            )),
        }
    }

    /// `fmi2GetFMUstate`: a new saved state.
    pub fn get_state(&mut self) -> Result<SavedState, CallError> {
        self.fmi2_for_state("fmi2GetFMUstate")?.get_state()
    }

    /// `fmi2GetFMUstate` into an existing state (no allocation in our slave layer).
    pub fn update_state(&mut self, state: &mut SavedState) -> Result<(), CallError> {
        self.fmi2_for_state("fmi2GetFMUstate")?.update_state(state)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&mut self, state: &SavedState) -> Result<(), CallError> {
        self.fmi2_for_state("fmi2SetFMUstate")?.set_state(state)
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&mut self, state: SavedState) -> Result<(), CallError> {
        self.fmi2_for_state("fmi2FreeFMUstate")?.free_state(state)
    }
}
