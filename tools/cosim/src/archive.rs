//! Zip archives: reading them is the importer's (`legsim_import::archive`), writing them the
//! packaging's (`legsim_package::archive`); both are re-exported here for the tools that name
//! them through this crate.

pub use legsim_import::archive::*;
pub use legsim_package::archive::{EntrySource, write_zip};
