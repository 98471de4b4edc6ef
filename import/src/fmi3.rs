//! The FMI 3.0 backend: an FMI 3.0 Co-Simulation binary loaded with libloading against
//! hand-written FMI 3.0 function types (no libclang), behind the same [`crate::Component`]
//! calls as FMI 2.0.
//!
//! - [`Library`]: the loaded binary and the `fmi3*` functions a master needs.
//! - [`Instance`]: one Co-Simulation instance; every call checks its `fmi3Status` and reports a
//!   failure as a [`crate::CallError`] naming the `fmi3*` function.
//!
//! Supported: scalar `Float64`, `Int32`, `Boolean` and `String` variables (`fmi3GetString` /
//! `fmi3SetString` are loaded when exported; a binary without Strings may leave them out);
//! Co-Simulation without event mode, early return or intermediate update; `fmi3DoStep` with
//! `noSetFMUStatePriorToCurrentPoint = true`. An FMU that asks to terminate in `fmi3DoStep`
//! is reported as a failed call. No FMU state.
//!
//! Log messages reach the instance's [`crate::log`] sink through `instanceEnvironment`; an FMU
//! that passes a null environment back (rust-fmi's fmi-export 0.3 does) has its messages
//! dropped.

mod instance;
mod library;

pub use instance::Instance;
pub use library::Library;
