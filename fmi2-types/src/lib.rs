//! The FMI 2.0 C types (fmi2TypesPlatform.h, fmi2FunctionTypes.h), written out by hand so the
//! default build needs no libclang/bindgen.
//!
//! One declaration for both sides of the boundary: the export shell (`legsim-fmi2`, which
//! re-exports this crate as `legsim_fmi2::types`) and the importer (`legsim-import`). The names
//! are the standard's, so the lints on Rust naming are off.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]
#![warn(missing_docs)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// An instance, opaque to the master.
pub type fmi2Component = *mut c_void;
/// The master's pointer passed back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// A saved FMU state, opaque to the master.
pub type fmi2FMUstate = *mut c_void;
/// A variable's value reference.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`: `double`.
pub type fmi2Real = f64;
/// `fmi2Integer`: `int`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`: `int`, [`fmi2True`] or [`fmi2False`].
pub type fmi2Boolean = c_int;
/// `fmi2Char`: `char`.
pub type fmi2Char = c_char;
/// `fmi2String`: a NUL-terminated C string.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`: `char`, the serialized FMU state's element.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// fmi2Status, in the order of the standard (its numeric values are part of the ABI).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum fmi2Status {
    /// All well.
    fmi2OK = 0,
    /// Something is not right, but the computation goes on.
    fmi2Warning = 1,
    /// The call's result is not usable (a step may be retried smaller).
    fmi2Discard = 2,
    /// The call failed; the instance needs a reset or a state restored.
    fmi2Error = 3,
    /// The instance is unusable.
    fmi2Fatal = 4,
    /// An asynchronous step is still running (never returned here).
    fmi2Pending = 5,
}

/// `fmi2Type`, the interface an instance is created for.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum fmi2Type {
    /// Model Exchange.
    fmi2ModelExchange = 0,
    /// Co-Simulation.
    fmi2CoSimulation = 1,
}

/// `fmi2StatusKind`, what a `fmi2Get*Status` call asks for.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum fmi2StatusKind {
    /// The status of an asynchronous `fmi2DoStep`.
    fmi2DoStepStatus = 0,
    /// What a pending step is doing.
    fmi2PendingStatus = 1,
    /// The end time of the last successful step.
    fmi2LastSuccessfulTime = 2,
    /// Whether the slave asks to end the simulation.
    fmi2Terminated = 3,
}

/// `void logger(env, instanceName, status, category, message, ...)`: C variadic, printf-style.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// `void* allocateMemory(size_t nobj, size_t size)`.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `void freeMemory(void* obj)`.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `void stepFinished(env, status)`, for asynchronous `fmi2DoStep` (unused here).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`, the master's callbacks given to `fmi2Instantiate`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The logger (may be null).
    pub logger: fmi2CallbackLogger,
    /// The allocator (unused by this project's FMUs).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// The deallocator (unused by this project's FMUs).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// The asynchronous step's callback (unused).
    pub stepFinished: fmi2StepFinished,
    /// Passed back as the logger's first argument.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What `fmi2GetVersion` returns.
pub const FMI2_VERSION: &str = "2.0";
/// What `fmi2GetTypesPlatform` returns for the default types platform.
pub const FMI2_TYPES_PLATFORM: &str = "default";
