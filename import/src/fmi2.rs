//! The FMI 2.0 backend: any FMI 2.0 Co-Simulation binary loaded with libloading and wrapped
//! safely, behind the same [`crate::Component`] calls as FMI 3.0.
//!
//! - [`Library`]: the loaded shared library and the table of `fmi2*` functions a master needs
//!   (the FMU-state functions are optional).
//! - [`Instance`]: one instantiated slave; every call checks its `fmi2Status` and reports a
//!   failure as a [`crate::CallError`] with instance, function, simulation time, status and
//!   the instance's recent log lines. Beyond [`crate::Component`] it has what only FMI 2.0
//!   offers here: `fmi2SetDebugLogging`, `fmi2Reset` and the FMU state ([`SavedState`]).
//!
//! # The logger callback and C varargs
//! `fmi2CallbackLogger` is a C variadic function, which stable Rust cannot define. The importer
//! defines a callback with the fixed signature `(env, instanceName, status, category, message,
//! arg0)` and passes it as the variadic type. On the supported ABI (x86-64 System V, and
//! AArch64 Linux) the first variadic pointer argument arrives where a sixth fixed pointer
//! argument would. So when the format is exactly `"%s"` (what the Rust slave layer and most
//! FMUs send), the message is `arg0`; any other format is recorded as the format string itself
//! (its `%` directives unexpanded, marked with a note), because its arguments cannot be read
//! safely.

mod callback;
mod instance;
mod library;

pub use instance::{Instance, SavedState};
pub use library::Library;
