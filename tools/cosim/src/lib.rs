//! `legsim-cosim`: the SSP 1.0 reader and the built-in FMI 2.0 / 3.0 Co-Simulation master behind
//! `legsim run`. See README.md for the supported SSP subset, the coupling schemes and row
//! timing, the parameter-set rules and the failure behaviour. FMUs are opened and called
//! through the importer, `legsim-import`; this crate has no `unsafe`.
#![forbid(unsafe_code)]

pub mod archive;
pub mod interrupt;
pub mod master;
pub mod output;
pub mod params;
pub mod recorder;
pub mod ssp;

pub use master::{
    Coupling, Ended, MAX_STEPS, MIN_RELATIVE_STEP, MIN_STEP, Rollback, RunOptions, RunSummary,
    Substitute, check_assignments, check_assignments_with, check_options, run, run_recorded,
    run_to_file, run_to_output, run_to_output_recorded,
};
pub use recorder::Recorded;
pub use ssp::{Package, SetFile, pack, pack_with_sets, parameters_for, write_ssv};
