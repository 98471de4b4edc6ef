//! The loaded FMI 3.0 binary and the `fmi3*` functions a master calls, against hand-written
//! function types (fmi3FunctionTypes.h; no libclang).

use std::ffi::{CStr, c_char, c_int, c_void};
use std::path::{Path, PathBuf};

use crate::error::ImportError;
use crate::loading::{optional_symbol, symbol};

pub(super) type Fmi3Instance = *mut c_void;
pub(super) type LogMessageCallback =
    unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
pub(super) type InstantiateCoSimulationFn = unsafe extern "C" fn(
    *const c_char, // instanceName
    *const c_char, // instantiationToken
    *const c_char, // resourcePath
    bool,          // visible
    bool,          // loggingOn
    bool,          // eventModeUsed
    bool,          // earlyReturnAllowed
    *const u32,    // requiredIntermediateVariables
    usize,         // nRequiredIntermediateVariables
    *mut c_void,   // instanceEnvironment
    Option<LogMessageCallback>,
    Option<unsafe extern "C" fn()>, // intermediateUpdate (unused: null)
) -> Fmi3Instance;
pub(super) type FreeInstanceFn = unsafe extern "C" fn(Fmi3Instance);
pub(super) type StatusFn = unsafe extern "C" fn(Fmi3Instance) -> c_int;
pub(super) type EnterInitializationModeFn =
    unsafe extern "C" fn(Fmi3Instance, bool, f64, f64, bool, f64) -> c_int;
pub(super) type GetFn<T> =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut T, usize) -> c_int;
pub(super) type SetFn<T> =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const T, usize) -> c_int;
/// `fmi3GetBinary`: value references, then the sizes and the pointers the FMU fills.
pub(super) type GetBinaryFn = unsafe extern "C" fn(
    Fmi3Instance,
    *const u32,
    usize,
    *mut usize,
    *mut *const u8,
    usize,
) -> c_int;
/// `fmi3SetBinary`: value references, then each value's size and bytes.
pub(super) type SetBinaryFn = unsafe extern "C" fn(
    Fmi3Instance,
    *const u32,
    usize,
    *const usize,
    *const *const u8,
    usize,
) -> c_int;
pub(super) type DoStepFn = unsafe extern "C" fn(
    Fmi3Instance,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> c_int;
pub(super) type GetVersionFn = unsafe extern "C" fn() -> *const c_char;

/// A loaded FMI 3.0 binary and the functions the master calls.
pub struct Library {
    pub(super) path: PathBuf,
    pub(super) instantiate: InstantiateCoSimulationFn,
    pub(super) free_instance: FreeInstanceFn,
    pub(super) enter_initialization_mode: EnterInitializationModeFn,
    pub(super) exit_initialization_mode: StatusFn,
    pub(super) terminate: StatusFn,
    pub(super) get_float64: GetFn<f64>,
    pub(super) set_float64: SetFn<f64>,
    pub(super) get_int32: GetFn<i32>,
    pub(super) set_int32: SetFn<i32>,
    pub(super) get_boolean: GetFn<bool>,
    pub(super) set_boolean: SetFn<bool>,
    /// Optional: called only for String variables (a binary without any may leave them out).
    pub(super) get_string: Option<GetFn<*const c_char>>,
    pub(super) set_string: Option<SetFn<*const c_char>>,
    /// The other types' functions (Float32, Int8 to UInt64 but Int32, Binary): optional like
    /// the String ones, looked up only when a variable of the type is read or set.
    pub(super) others: OtherFunctions,
    pub(super) do_step: DoStepFn,
    // Declared last: dropped after every copy of its function pointers became unreachable.
    _library: libloading::Library,
}

/// The get and set functions of the types beyond Float64, Int32, Boolean and String.
pub(super) struct OtherFunctions {
    pub(super) get_float32: Option<GetFn<f32>>,
    pub(super) set_float32: Option<SetFn<f32>>,
    pub(super) get_int8: Option<GetFn<i8>>,
    pub(super) set_int8: Option<SetFn<i8>>,
    pub(super) get_uint8: Option<GetFn<u8>>,
    pub(super) set_uint8: Option<SetFn<u8>>,
    pub(super) get_int16: Option<GetFn<i16>>,
    pub(super) set_int16: Option<SetFn<i16>>,
    pub(super) get_uint16: Option<GetFn<u16>>,
    pub(super) set_uint16: Option<SetFn<u16>>,
    pub(super) get_uint32: Option<GetFn<u32>>,
    pub(super) set_uint32: Option<SetFn<u32>>,
    pub(super) get_int64: Option<GetFn<i64>>,
    pub(super) set_int64: Option<SetFn<i64>>,
    pub(super) get_uint64: Option<GetFn<u64>>,
    pub(super) set_uint64: Option<SetFn<u64>>,
    pub(super) get_binary: Option<GetBinaryFn>,
    pub(super) set_binary: Option<SetBinaryFn>,
}

impl OtherFunctions {
    /// Looks each function up.
    ///
    /// # Safety
    /// Each type must be the standard's signature of that function (fmi3FunctionTypes.h); the
    /// pointers may be used only while `library` stays loaded.
    unsafe fn load(library: &libloading::Library) -> OtherFunctions {
        // SAFETY: the caller's contract: the types are the standard's signatures.
        unsafe {
            OtherFunctions {
                get_float32: optional_symbol(library, "fmi3GetFloat32"),
                set_float32: optional_symbol(library, "fmi3SetFloat32"),
                get_int8: optional_symbol(library, "fmi3GetInt8"),
                set_int8: optional_symbol(library, "fmi3SetInt8"),
                get_uint8: optional_symbol(library, "fmi3GetUInt8"),
                set_uint8: optional_symbol(library, "fmi3SetUInt8"),
                get_int16: optional_symbol(library, "fmi3GetInt16"),
                set_int16: optional_symbol(library, "fmi3SetInt16"),
                get_uint16: optional_symbol(library, "fmi3GetUInt16"),
                set_uint16: optional_symbol(library, "fmi3SetUInt16"),
                get_uint32: optional_symbol(library, "fmi3GetUInt32"),
                set_uint32: optional_symbol(library, "fmi3SetUInt32"),
                get_int64: optional_symbol(library, "fmi3GetInt64"),
                set_int64: optional_symbol(library, "fmi3SetInt64"),
                get_uint64: optional_symbol(library, "fmi3GetUInt64"),
                set_uint64: optional_symbol(library, "fmi3SetUInt64"),
                get_binary: optional_symbol(library, "fmi3GetBinary"),
                set_binary: optional_symbol(library, "fmi3SetBinary"),
            }
        }
    }
}

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("fmi3::Library")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl Library {
    /// Loads the binary and checks that `fmi3GetVersion` reports 3.x.
    pub fn load(path: &Path) -> Result<Library, ImportError> {
        let library = crate::loading::open(path)?;
        // SAFETY: each type is the standard's signature of that function (fmi3FunctionTypes.h),
        // fmi3Status as C int, fmi3Boolean as C bool, fmi3ValueReference as u32; the pointers
        // are used only while `library` is loaded (both live in the same `Library`, the
        // pointers in instances holding an Arc).
        let lib = unsafe {
            let get_version: GetVersionFn = symbol(&library, path, "fmi3GetVersion")?;
            let version_ptr = get_version();
            let version = if version_ptr.is_null() {
                String::new()
            } else {
                CStr::from_ptr(version_ptr).to_string_lossy().into_owned()
            };
            if !version.starts_with("3.") {
                return Err(ImportError::Version {
                    path: path.to_path_buf(),
                    function: "fmi3GetVersion",
                    found: version,
                    expected: "3.x".into(),
                });
            }
            Library {
                path: path.to_path_buf(),
                instantiate: symbol(&library, path, "fmi3InstantiateCoSimulation")?,
                free_instance: symbol(&library, path, "fmi3FreeInstance")?,
                enter_initialization_mode: symbol(&library, path, "fmi3EnterInitializationMode")?,
                exit_initialization_mode: symbol(&library, path, "fmi3ExitInitializationMode")?,
                terminate: symbol(&library, path, "fmi3Terminate")?,
                get_float64: symbol(&library, path, "fmi3GetFloat64")?,
                set_float64: symbol(&library, path, "fmi3SetFloat64")?,
                get_int32: symbol(&library, path, "fmi3GetInt32")?,
                set_int32: symbol(&library, path, "fmi3SetInt32")?,
                get_boolean: symbol(&library, path, "fmi3GetBoolean")?,
                set_boolean: symbol(&library, path, "fmi3SetBoolean")?,
                do_step: symbol(&library, path, "fmi3DoStep")?,
                get_string: optional_symbol(&library, "fmi3GetString"),
                set_string: optional_symbol(&library, "fmi3SetString"),
                others: OtherFunctions::load(&library),
                _library: library,
            }
        };
        Ok(lib)
    }

    /// The path the binary was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
