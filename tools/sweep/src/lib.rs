//! `legsim-sweep`: parallel parameter sweeps of an SSP system through the built-in
//! co-simulation master (`legsim_cosim`). See README.md for the grid syntax, the run order,
//! sharding, resuming and the `runs.csv` format.
//!
//! - [`grid`]: `INSTANCE.NAME=LO:HI:STEP` axes and their cartesian product, in a fixed order.
//! - [`shard`]: `I/N` slices of the runs (round robin on the run index).
//! - [`metrics`]: gait metrics of one run's results, as the demo's analysis defines them.
//! - [`parquet`]: `runs.csv` as an Apache Parquet file.
//! - [`plot`]: a heat map (two parameters) or a line (one) of a metric of `runs.csv`.
//! - [`resume`]: the fixed options recorded beside `runs.csv`, checked before resuming.
//! - [`runs`]: the `runs.csv` table: writing, resuming, merging shards.
//! - [`stage`]: per-worker copies of the system with the FMUs unpacked once.
//! - [`sweep`]: running the pending runs in parallel.
//! - [`tune`]: Nelder-Mead tuning of parameters against a reference gait or a criterion.
//! - [`tuned`]: a tuning's outputs: its history, the tuned parameter sets, `tune.json`.
#![forbid(unsafe_code)]

pub mod grid;
pub mod metrics;
pub mod parquet;
pub mod plot;
pub mod resume;
pub mod runs;
pub mod shard;
pub mod stage;
pub mod sweep;
pub mod tune;
pub mod tuned;

pub use grid::{Axis, Grid};
pub use metrics::Metric;
pub use runs::{MergeReport, merge};
pub use shard::Shard;
pub use sweep::{MAX_JOBS, Sweep, SweepReport};
