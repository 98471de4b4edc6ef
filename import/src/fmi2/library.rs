//! The loaded FMU binary and its table of `fmi2*` function pointers.

use std::ffi::{CStr, c_char, c_int, c_void};
use std::path::{Path, PathBuf};

use legsim_fmi2_types::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer, fmi2Real,
    fmi2String, fmi2ValueReference,
};

use crate::error::ImportError;
use crate::loading::{optional_symbol, symbol};

// The status is declared as `c_int` rather than the `fmi2Status` enum so that a misbehaving
// binary returning an out-of-range value cannot produce an invalid Rust enum.
pub(super) type StatusFn = unsafe extern "C" fn(fmi2Component) -> c_int;
pub(super) type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
pub(super) type SetDebugLoggingFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> c_int;
pub(super) type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    c_int,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub(super) type FreeInstanceFn = unsafe extern "C" fn(fmi2Component);
pub(super) type SetupExperimentFn = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> c_int;
pub(super) type GetRealFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> c_int;
pub(super) type GetIntegerFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Integer,
) -> c_int;
pub(super) type SetRealFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> c_int;
pub(super) type SetIntegerFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
) -> c_int;
pub(super) type GetStringFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> c_int;
pub(super) type SetStringFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2String,
) -> c_int;
pub(super) type DoStepFn =
    unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> c_int;
pub(super) type GetBooleanStatusFn =
    unsafe extern "C" fn(fmi2Component, c_int, *mut fmi2Boolean) -> c_int;
pub(super) type GetRealStatusFn =
    unsafe extern "C" fn(fmi2Component, c_int, *mut fmi2Real) -> c_int;
pub(super) type GetStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> c_int;
pub(super) type SetStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> c_int;

/// The functions a co-simulation master calls. FMU-state functions are optional because
/// binaries with `canGetAndSetFMUstate="false"` often leave them out.
#[derive(Clone, Copy)]
pub(super) struct Functions {
    pub get_types_platform: GetVersionFn,
    pub get_version: GetVersionFn,
    pub set_debug_logging: SetDebugLoggingFn,
    pub instantiate: InstantiateFn,
    pub free_instance: FreeInstanceFn,
    pub setup_experiment: SetupExperimentFn,
    pub enter_initialization_mode: StatusFn,
    pub exit_initialization_mode: StatusFn,
    pub terminate: StatusFn,
    pub reset: StatusFn,
    pub get_real: GetRealFn,
    pub get_integer: GetIntegerFn,
    pub get_boolean: GetIntegerFn,
    pub set_real: SetRealFn,
    pub set_integer: SetIntegerFn,
    pub set_boolean: SetIntegerFn,
    pub do_step: DoStepFn,
    /// Optional here (the master calls them only for String variables; some binaries
    /// without any leave them out).
    pub get_string: Option<GetStringFn>,
    pub set_string: Option<SetStringFn>,
    /// Asked only after an `fmi2Discard` of `fmi2DoStep` (whether the FMU ends the run).
    pub get_boolean_status: Option<GetBooleanStatusFn>,
    pub get_real_status: Option<GetRealStatusFn>,
    pub get_fmu_state: Option<GetStateFn>,
    pub set_fmu_state: Option<SetStateFn>,
    pub free_fmu_state: Option<GetStateFn>,
}

/// A loaded FMI 2.0 Co-Simulation binary. Instances keep it alive through an `Arc`.
pub struct Library {
    path: PathBuf,
    pub(super) functions: Functions,
    // Dropped last: the function pointers above are only valid while it is loaded.
    _library: libloading::Library,
}

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Library").field("path", &self.path).finish()
    }
}

fn resolve(library: &libloading::Library, path: &Path) -> Result<Functions, ImportError> {
    // SAFETY: every type below is the standard's signature of that function (fmi2FunctionTypes.h),
    // with fmi2Status as its C int representation.
    unsafe {
        Ok(Functions {
            get_types_platform: symbol(library, path, "fmi2GetTypesPlatform")?,
            get_version: symbol(library, path, "fmi2GetVersion")?,
            set_debug_logging: symbol(library, path, "fmi2SetDebugLogging")?,
            instantiate: symbol(library, path, "fmi2Instantiate")?,
            free_instance: symbol(library, path, "fmi2FreeInstance")?,
            setup_experiment: symbol(library, path, "fmi2SetupExperiment")?,
            enter_initialization_mode: symbol(library, path, "fmi2EnterInitializationMode")?,
            exit_initialization_mode: symbol(library, path, "fmi2ExitInitializationMode")?,
            terminate: symbol(library, path, "fmi2Terminate")?,
            reset: symbol(library, path, "fmi2Reset")?,
            get_real: symbol(library, path, "fmi2GetReal")?,
            get_integer: symbol(library, path, "fmi2GetInteger")?,
            get_boolean: symbol(library, path, "fmi2GetBoolean")?,
            set_real: symbol(library, path, "fmi2SetReal")?,
            set_integer: symbol(library, path, "fmi2SetInteger")?,
            set_boolean: symbol(library, path, "fmi2SetBoolean")?,
            do_step: symbol(library, path, "fmi2DoStep")?,
            get_string: optional_symbol(library, "fmi2GetString"),
            set_string: optional_symbol(library, "fmi2SetString"),
            get_boolean_status: optional_symbol(library, "fmi2GetBooleanStatus"),
            get_real_status: optional_symbol(library, "fmi2GetRealStatus"),
            get_fmu_state: optional_symbol(library, "fmi2GetFMUstate"),
            set_fmu_state: optional_symbol(library, "fmi2SetFMUstate"),
            free_fmu_state: optional_symbol(library, "fmi2FreeFMUstate"),
        })
    }
}

/// Reads a static C string returned by `fmi2GetVersion`/`fmi2GetTypesPlatform`.
fn static_text(f: GetVersionFn) -> String {
    // SAFETY: both functions take no arguments and return a pointer to a static
    // NUL-terminated string (or null from a broken binary, handled).
    let p = unsafe { f() };
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-null, NUL-terminated, static.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

impl Library {
    /// Loads the binary at `path`, resolves the functions and checks that it reports FMI
    /// version "2.0" and types platform "default".
    pub fn load(path: &Path) -> Result<Library, ImportError> {
        let library = crate::loading::open(path)?;
        let functions = resolve(&library, path)?;
        let lib = Library {
            path: path.to_path_buf(),
            functions,
            _library: library,
        };
        lib.check_version()?;
        Ok(lib)
    }

    fn check_version(&self) -> Result<(), ImportError> {
        let version = self.version();
        if version != legsim_fmi2_types::FMI2_VERSION {
            return Err(ImportError::Version {
                path: self.path.clone(),
                function: "fmi2GetVersion",
                found: version,
                expected: legsim_fmi2_types::FMI2_VERSION.into(),
            });
        }
        let platform = static_text(self.functions.get_types_platform);
        if platform != legsim_fmi2_types::FMI2_TYPES_PLATFORM {
            return Err(ImportError::Version {
                path: self.path.clone(),
                function: "fmi2GetTypesPlatform",
                found: platform,
                expected: legsim_fmi2_types::FMI2_TYPES_PLATFORM.into(),
            });
        }
        Ok(())
    }

    /// What `fmi2GetVersion` returns.
    pub fn version(&self) -> String {
        static_text(self.functions.get_version)
    }

    /// The path the binary was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the optional FMU-state functions are all exported.
    pub fn has_fmu_state(&self) -> bool {
        let f = &self.functions;
        f.get_fmu_state.is_some() && f.set_fmu_state.is_some() && f.free_fmu_state.is_some()
    }
}

pub(super) fn null_state() -> fmi2FMUstate {
    std::ptr::null_mut::<c_void>()
}
