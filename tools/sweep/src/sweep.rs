//! Running a sweep: every pending run of the shard is an independent co-simulation
//! (`legsim_cosim::run`, the results kept in memory and analysed there), executed on a rayon
//! pool; each finished run appends one flushed row to `runs.csv`.

use std::io::IsTerminal;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use legsim_cosim::params::ParamOverride;
use legsim_cosim::{Package, RunOptions};
use rayon::prelude::*;

use crate::grid::Grid;
use crate::metrics::{self, Metric, Table};
use crate::runs::{self, RunsFile};
use crate::shard::Shard;
use crate::stage::Staged;
use legsim_gait::GaitCycle;

/// The most worker threads a sweep starts (`--jobs`); fewer when there are fewer runs.
pub const MAX_JOBS: usize = 256;

/// A sweep over `grid` of the system at `system`.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// An `.ssp` archive, an unpacked SSP directory or a `SystemStructure.ssd`.
    pub system: PathBuf,
    pub grid: Grid,
    /// The metric columns, in order.
    pub metrics: Vec<Metric>,
    /// Complete strides, counted from the end, the metrics average over.
    pub average_last: usize,
    /// What every run shares: stop time, step, parameter set, coupling, fixed `params`
    /// (applied before the grid's values). `record` and `progress` are set by the sweep.
    pub base: RunOptions,
    /// Worker threads; 0: one per core. At most [`MAX_JOBS`], and never more than the runs.
    pub jobs: usize,
    pub shard: Shard,
    /// Show a progress bar (only when stderr is a terminal).
    pub progress: bool,
}

/// What [`Sweep::run`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepReport {
    /// Runs of the whole grid.
    pub total: usize,
    /// Runs of this shard.
    pub in_shard: usize,
    /// Runs of this shard already `ok` in the output file (not run again).
    pub skipped: usize,
    /// Runs executed now.
    pub ran: usize,
    /// Of those, failed.
    pub failed: usize,
    pub threads: usize,
    pub elapsed: Duration,
}

impl SweepReport {
    /// Executed runs per second of wall time.
    pub fn runs_per_second(&self) -> f64 {
        self.ran as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// One co-simulation of `package` with `options` (recording only what the analysis needs,
/// results kept in memory) and its gait cycle: what a sweep's run and a tuning evaluation do.
pub fn simulate(package: &Package, options: &RunOptions, average_last: usize) -> Result<GaitCycle> {
    let mut options = options.clone();
    options.record = Some(metrics::RECORDED.iter().map(|s| s.to_string()).collect());
    options.progress = false;
    let mut csv = Vec::new();
    legsim_cosim::run(package, &options, &mut csv)?;
    let table = Table::from_csv(csv.as_slice()).context("reading the run's results")?;
    metrics::analyse(&table, average_last).with_context(|| analysis_context(&table))
}

/// Says how long the run was and which options decide its samples: an analysis fails mostly
/// for too few strides, and the user typed a `--stop-time` and a `--step`, not samples.
fn analysis_context(table: &Table) -> String {
    use legsim_gait::Columns;
    let last = table
        .column(metrics::TIME)
        .and_then(|t| t.last().copied())
        .unwrap_or(0.0);
    format!(
        "analysis of the run to t = {last} s in {} samples (--stop-time, --step)",
        table.rows()
    )
}

/// An error chain on one line (the master's errors carry FMU log lines).
pub fn one_line(e: &anyhow::Error) -> String {
    format!("{e:#}")
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" | ")
}

impl Sweep {
    /// The options of run `index`.
    pub fn options(&self, index: usize) -> Result<RunOptions> {
        let mut options = self.base.clone();
        options.params.extend(
            self.grid
                .assignments(index)
                .with_context(|| format!("run {index} is outside the grid"))?,
        );
        Ok(options)
    }

    /// Runs `index` on an opened package and returns its metrics.
    pub fn run_one(&self, package: &Package, index: usize) -> Result<Vec<f64>> {
        // The grid point in the error: it is what the user typed (--grid) and can change.
        let point = || {
            let values = self.grid.assignments(index).unwrap_or_default();
            let texts: Vec<&str> = values.iter().map(ParamOverride::as_str).collect();
            format!("--grid point {}", texts.join(" "))
        };
        let cycle =
            simulate(package, &self.options(index)?, self.average_last).with_context(point)?;
        self.metrics.iter().map(|m| m.value(&cycle)).collect()
    }

    /// Runs every run of the shard not already `ok` in `out`, appending a row per run.
    /// A failed run is recorded as `failed` and the sweep goes on; the file is sorted by run
    /// index at the end. Errors only for what stops the whole sweep (the system cannot be
    /// opened, the output cannot be written, `out` belongs to another sweep).
    pub fn run(&self, out: &Path) -> Result<SweepReport> {
        let started = Instant::now();
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        if self.jobs > MAX_JOBS {
            bail!(
                "--jobs {} is more than the limit of {MAX_JOBS} worker threads (each stages its \
                 own copy of the FMUs; 0 gives one per core, and never more than the runs)",
                self.jobs
            );
        }
        let total = self.grid.len();
        let shard: Vec<usize> = self.shard.runs(total).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs_for(shard.len()))
            .build()
            .context("cannot start the worker threads")?;
        let threads = pool.current_num_threads();
        let staged = Staged::new(&self.system, threads)
            .with_context(|| format!("cannot open the system {}", self.system.display()))?;
        // Every name of --param and --grid against the FMUs, before the first run and before
        // the output is touched: a misspelt name would fail every run.
        let point = self
            .grid
            .assignments(0)
            .context("run 0 is outside the grid")?;
        legsim_cosim::check_assignments_with(staged.package(0), &self.base, &point, "--grid")
            .context("checking the sweep's parameters before the first run")?;
        let (file, done) =
            RunsFile::open(out, runs::header(&self.grid, &self.metrics), &self.grid)?;
        let pending: Vec<usize> = shard
            .iter()
            .copied()
            .filter(|r| !done.contains(r))
            .collect();
        let bar = self.progress_bar(pending.len() as u64);
        let file = Mutex::new(file);
        let failed = Mutex::new(0usize);
        let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
        pool.install(|| {
            pending.par_iter().for_each(|&index| {
                if write_error.lock().map(|e| e.is_some()).unwrap_or(true) {
                    return; // the output is broken: stop starting runs
                }
                if legsim_cosim::interrupt::requested() {
                    return; // a signal: start no more runs (those running stop too)
                }
                let package = staged.package(rayon::current_thread_index().unwrap_or(0));
                let result = catch_unwind(AssertUnwindSafe(|| self.run_one(package, index)))
                    .unwrap_or_else(|p| Err(anyhow!("the run panicked: {}", panic_text(&p))))
                    .map_err(|e| one_line(&e));
                if result.is_err() {
                    *failed.lock().unwrap_or_else(|e| e.into_inner()) += 1;
                }
                let point = self.grid.point(index).unwrap_or_default();
                let record = runs::record(index, &point, &result, self.metrics.len());
                let mut file = file.lock().unwrap_or_else(|e| e.into_inner());
                if let Err(e) = file.append(&record) {
                    let mut slot = write_error.lock().unwrap_or_else(|e| e.into_inner());
                    slot.get_or_insert(e);
                }
                bar.inc(1);
            });
        });
        bar.finish_and_clear();
        if let Some(e) = write_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
        // Interrupted: the finished runs' rows stay in the file; the interrupted runs were
        // recorded as failed and run again on resume.
        legsim_cosim::interrupt::check()?;
        file.into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .sort()?;
        Ok(SweepReport {
            total,
            in_shard: shard.len(),
            skipped: shard.len() - pending.len(),
            ran: pending.len(),
            failed: failed.into_inner().unwrap_or_else(|e| e.into_inner()),
            threads,
            elapsed: started.elapsed(),
        })
    }

    /// Worker threads for `runs` runs: `jobs` (0: one per core), never more than the runs
    /// (each worker stages its own copy of the FMUs) and at least one.
    fn jobs_for(&self, runs: usize) -> usize {
        let jobs = if self.jobs == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.jobs
        };
        jobs.min(runs).max(1)
    }

    fn progress_bar(&self, len: u64) -> indicatif::ProgressBar {
        if !self.progress || !std::io::stderr().is_terminal() {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::new(len);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs ({per_sec}), {elapsed} elapsed, ~{eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    }
}

pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}
