//! `legsim-device`: the device runtime of legsim. The controller FMU, unchanged, in a
//! fixed-rate loop on absolute deadlines, between a sensor/actuator transport (software in
//! the loop with the plant FMU, UDP to `legsim plant-server`, or replay of recorded data) and
//! a safety layer independent of the FMU; logging through a lock-free ring buffer to a writer
//! thread; a timing report. See README.md for the loop, the timing model, the safety layer,
//! the UDP protocol, the config keys and the report fields.
//!
//! The crate has no `unsafe`: the FMI boundary is the importer's (`legsim-import`), and the
//! operating-system calls go through `nix`, `thread-priority` and `signal-hook`.

#![forbid(unsafe_code)]

pub mod config;
pub mod contract;
pub mod controller;
pub mod device;
pub mod logger;
pub mod mapping;
pub mod plant_server;
pub mod protocol;
pub mod runtime;
pub mod safety;
pub mod timing;
pub mod transport;

pub use config::{DeviceArgs, Settings, TransportConfig};
pub use device::{Report, run_with};
pub use plant_server::PlantServerArgs;
