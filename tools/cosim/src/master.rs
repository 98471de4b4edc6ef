//! The fixed-step co-simulation master. Setup resolves every name to value references and
//! preallocated buffers; the loop then only moves numbers and calls the FMUs.
//!
//! At each communication point `t = t0 + n*h` the loop runs the coupling stages (each: read
//! the stage's source outputs, copy, set the stage's target inputs), then reads the recorded
//! variables and writes the row for `t`, then steps every instance from `t` by `h`.
//!
//! A recorded output that a stage already read at `t` is taken from that read instead of
//! being read again, when no later set at `t` (of that stage or a later one) is of an input it
//! depends on directly: the FMU would return the same value, so the row is the same, still
//! the values at `t` after all coupling.
#![warn(missing_docs)]

use legsim_import::Component;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use legsim_import::InstanceOptions;

// FMI 2.0 and FMI 3.0 components alike (dispatch on fmiVersion).
use crate::recorder::{Recorded, Recorder};
use crate::ssp::{Package, SystemStructure};
use legsim_import::component::Instance;

mod assignments;
mod buffers;
mod experiment;
mod members;
mod progress;
mod recording;
mod stages;
mod step_control;

pub use assignments::{check_assignments, check_assignments_with};
// The kinds of value a variable takes, which the override typing (crate::params) shares.
pub(crate) use buffers::{Kind, element_count, kind_of};
pub use experiment::{
    MAX_STEPS, MIN_RELATIVE_STEP, MIN_STEP, STEP_FROM_OPTION, STEP_FROM_RULE, check_experiment,
    check_options,
};
pub use step_control::{Rollback, coupling_error};

use members::Member;
use progress::Progress;
use recording::{Recording, Reuse};
use stages::Stage;
use step_control::StepControl;

/// How outputs reach inputs at a communication point. Its names on a command line (with the
/// crate feature `clap`), in config files and in reports are `jacobi` and `gauss-seidel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Every output is read at t before any input at t is set, then all components step
    #[default]
    Jacobi,
    /// Outputs are read after the inputs they depend on directly were set at t (connections
    /// in feedthrough order)
    GaussSeidel,
}

/// What a run may choose beyond the system itself; `Default` runs the system as it is.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The stop time, s; `None`: the SSD's DefaultExperiment, else the FMUs'.
    pub stop_time: Option<f64>,
    /// The communication step, s; `None`: the SSD's DefaultExperiment (or OSP
    /// baseStepSize), else the FMUs'.
    pub step: Option<f64>,
    /// `INSTANCE.NAME=VALUE` (or `SYSTEM_PARAMETER=VALUE`) overrides, set after the bindings
    /// in order (a later one wins).
    pub params: Vec<crate::params::ParamOverride>,
    /// The ParameterSet name to apply where an element has one (crate README "Parameter
    /// sets"); `None`: every binding the SSD writes, in document order.
    pub parameter_set: Option<String>,
    /// `instance.variable` columns; `None`: every output of every component.
    pub record: Option<Vec<String>>,
    /// How outputs reach inputs at a communication point.
    pub coupling: Coupling,
    /// Show a progress bar (only once the run has taken a second, only on a terminal).
    pub progress: bool,
    /// Print FMU log lines to stderr as they arrive (they are always kept for error reports).
    pub echo_log: bool,
    /// Step rejection and rollback (README "Step rejection and rollback"); `None`: the plain
    /// fixed-step loop.
    pub rollback: Option<Rollback>,
    /// Pass connected values as they are, without converting between the connectors' units
    /// (`--no-unit-conversion`); by default a Real connection between two units of one
    /// quantity converts (README "Units").
    pub keep_units: bool,
    /// Another FMU in one component's place (`legsim run --controller`), if any.
    pub substitute: Option<Substitute>,
}

/// Another FMU in the place of one of the system's components, under a mapping of names
/// (README "Another FMU in a component's place"): a partner lab's controller in the
/// treadmill. The system keeps its own names: connections, parameter sets, `--param` and
/// `--record` name the component's variables as the system does, and `names` says what the
/// FMU calls them. A value the system assigns is converted from the replaced FMU's unit of
/// the variable into the new FMU's (`--no-unit-conversion` keeps it). A parameter a binding
/// sets that the FMU lacks is not set, and a connection to one of the `optional` variables it
/// lacks is left out; both are reported ([`RunSummary::substitution`]). Anything else it
/// lacks is an error naming it.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Substitute {
    /// The component replaced (`controller`).
    pub component: String,
    /// The FMU that takes its place.
    pub fmu: std::path::PathBuf,
    /// The system's names of the component's variables -> the FMU's (the others are the same).
    pub names: std::collections::BTreeMap<String, String>,
    /// The system's names of variables whose connections are left out when the FMU lacks them
    /// (the contract's optional `thigh_angle`).
    pub optional: Vec<String>,
}

/// What a completed run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// CSV rows written (one per communication point).
    pub rows: u64,
    /// The time of the first row, s.
    pub start_time: f64,
    /// The time of the last row, s: the last communication point not after the stop time, or
    /// where an FMU ended the run ([`RunSummary::ended`]).
    pub stop_time: f64,
    /// The communication step, s.
    pub step: f64,
    /// Where [`RunSummary::step`] came from: `--step`, the SSD's baseStepSize, the FMUs'
    /// DefaultExperiment stepSize, or fmpy's rule ([`STEP_FROM_RULE`]).
    pub step_from: &'static str,
    /// The CSV header after `time`: `INSTANCE.VARIABLE` per recorded column.
    pub columns: Vec<String>,
    /// Attempted steps that were undone and redone shorter (0 without rollback).
    pub rejected_steps: u64,
    /// Accepted steps shorter than the communication step (0 without rollback).
    pub substeps: u64,
    /// The FMU that asked to end the run before the stop time, if one did.
    pub ended: Option<Ended>,
    /// The connections between different units and the transformation their values went
    /// through, as `from.output -> to.input [unit] -> [unit]: x factor + offset`.
    pub unit_conversions: Vec<String>,
    /// What the substitute FMU changed ([`Substitute`]): parameters not set, connections left
    /// out, values converted.
    pub substitution: Vec<String>,
}

/// An FMU asked to end the simulation (FMI 2.0: `fmi2Discard` from `fmi2DoStep`, then
/// `fmi2Terminated` true; FMI 3.0: `terminateSimulation`). The run stops there as fmpy's does:
/// the rows up to the step, then one row at [`Ended::time`], and every instance terminated.
#[derive(Debug, Clone, PartialEq)]
pub struct Ended {
    /// The instance that asked.
    pub instance: String,
    /// The time of the last row: FMI 2.0's `fmi2LastSuccessfulTime` (the step's start if the
    /// FMU does not answer), FMI 3.0's step end.
    pub time: f64,
}

impl std::fmt::Display for Ended {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "instance '{}' ended the simulation at t = {} s",
            self.instance, self.time
        )
    }
}

/// The first instance (in order) that asked to end the run in its last step.
fn ended_by(instances: &[Instance]) -> Option<Ended> {
    instances.iter().find_map(|i| {
        i.ended().map(|time| Ended {
            instance: i.name().to_owned(),
            time,
        })
    })
}

fn instantiate_all(
    members: &[Member],
    options: &RunOptions,
    start: f64,
    stop: f64,
) -> Result<Vec<Instance>> {
    let instance_options = InstanceOptions {
        logging_on: true,
        echo_log: options.echo_log,
    };
    let mut instances = Vec::with_capacity(members.len());
    for m in members {
        let mut instance = m
            .fmu
            .instantiate(&m.name, &instance_options)
            .with_context(|| format!("instantiating {} ({})", m.name, m.fmu.model_identifier()))?;
        instance.setup_experiment(start, Some(stop))?;
        instances.push(instance);
    }
    Ok(instances)
}

fn initialize(
    system: &SystemStructure,
    members: &[Member],
    instances: &mut [Instance],
    options: &RunOptions,
    notes: &mut Vec<String>,
) -> Result<()> {
    assignments::apply_assignments(system, members, instances, options, notes)?;
    for instance in instances.iter_mut() {
        instance.enter_initialization_mode()?;
    }
    for instance in instances.iter_mut() {
        instance.exit_initialization_mode()?;
    }
    Ok(())
}

/// Everything resolved before the loop.
struct Plan {
    stages: Vec<Stage>,
    recording: Recording,
    start: f64,
    step: f64,
    steps: u64,
}

fn loop_body<W: Write>(
    plan: &mut Plan,
    instances: &mut [Instance],
    recorder: &mut Recorder<W>,
    progress: &mut Progress,
) -> Result<Option<Ended>> {
    for n in 0..=plan.steps {
        let t = plan.start + n as f64 * plan.step;
        stages::couple(&mut plan.stages, instances)?;
        plan.recording.read(instances)?;
        recorder.row_cells(t, plan.recording.values(&plan.stages))?;
        if n == plan.steps {
            break;
        }
        crate::interrupt::check()?;
        for instance in instances.iter_mut() {
            instance.do_step(t, plan.step)?;
        }
        if let Some(ended) = ended_by(instances) {
            record_end(plan, instances, recorder, &ended)?;
            return Ok(Some(ended));
        }
        progress.update(n);
    }
    Ok(None)
}

/// The last row, at the time an FMU ended the run (both loops).
fn record_end<W: Write>(
    plan: &mut Plan,
    instances: &mut [Instance],
    recorder: &mut Recorder<W>,
    ended: &Ended,
) -> Result<()> {
    stages::read_outputs(&mut plan.stages, instances)?;
    plan.recording.read(instances)?;
    Ok(recorder.row_cells(ended.time, plan.recording.values(&plan.stages))?)
}

/// Runs the system in `package` and streams the CSV to `out`. On a failure the rows so far
/// are flushed and the error names instance, function, time, status and the FMU's log.
pub fn run<W: Write>(package: &Package, options: &RunOptions, out: W) -> Result<RunSummary> {
    run_capturing(package, options, out, false).map(|(summary, _)| summary)
}

/// [`run`], keeping the rows as numbers too ([`Recorded`]): what an analysis of the run reads
/// instead of parsing its CSV again (the same bits).
pub fn run_recorded<W: Write>(
    package: &Package,
    options: &RunOptions,
    out: W,
) -> Result<(RunSummary, Recorded)> {
    let (summary, recorded) = run_capturing(package, options, out, true)?;
    Ok((summary, recorded.unwrap_or_default()))
}

fn run_capturing<W: Write>(
    package: &Package,
    options: &RunOptions,
    out: W,
    capture: bool,
) -> Result<(RunSummary, Option<Recorded>)> {
    let system = &package.structure;
    let members = members::open_members(package, options.substitute.as_ref())?;
    if options.rollback.is_some() {
        step_control::check_components(&members)?;
    }
    let mut substitution = Vec::new();
    let links = stages::resolve_links(system, &members, !options.keep_units, &mut substitution)?;
    let conversions = stages::conversions(&links, &members);
    let stages_of = stages::link_stages(&links, &members, options.coupling)?;
    let stages = stages::build_stages(&links, &stages_of, &members)?;
    let reuse = Reuse {
        links: &links,
        stages_of: &stages_of,
        stages: &stages,
    };
    let recording = recording::build_recording(
        &members,
        options.record.as_deref(),
        &reuse,
        options.keep_units,
    )?;
    let (start, stop, step, step_from) = experiment::experiment(system, &members, options)?;
    let mut control = match &options.rollback {
        Some(r) => {
            let levels = step_control::substep_levels(step, r.min_step)?;
            Some(StepControl::new(
                r, levels, &links, &stages_of, &stages, &members,
            )?)
        }
        None => None,
    };
    let mut plan = Plan {
        stages,
        recording,
        start,
        step,
        steps: experiment::step_count(start, stop, step),
    };
    let mut instances = instantiate_all(&members, options, start, stop)?;
    initialize(system, &members, &mut instances, options, &mut substitution)?;
    let mut recorder = Recorder::new(out, &plan.recording.columns, step)?;
    if capture {
        // The rows at every step and the start, and one where an FMU ends the run; a longer
        // run than 2^21 rows (35 min at 1 ms) grows the columns as it goes.
        let rows = usize::try_from(plan.steps).map_or(0, |steps| steps.saturating_add(2));
        let rows = rows.min(1 << 21);
        recorder = recorder.capturing(&plan.recording.columns, rows);
    }
    let mut progress = Progress::new(options.progress, plan.steps);
    let result = match &mut control {
        None => loop_body(&mut plan, &mut instances, &mut recorder, &mut progress),
        Some(c) => c
            .allocate_states(&mut instances)
            .and_then(|()| c.run(&mut plan, &mut instances, &mut recorder, &mut progress)),
    };
    progress.finish();
    // Freed on success and failure alike; after a failure only the run's error is reported
    // (and an instance frees what is left when it is dropped).
    let freed = control.as_mut().map(|c| c.free_states(&mut instances));
    let flushed = recorder.flush();
    // After a failed write (a full disk) only the rows the writer took whole are counted.
    let rows = recorder.rows_written();
    let ended = match (result, flushed) {
        (Ok(ended), Ok(())) => Ok(ended),
        (Err(e), _) => Err(e),
        (Ok(_), Err(e)) => Err(anyhow::Error::new(e).context("writing the results")),
    }
    .with_context(|| format!("co-simulation stopped; {rows} rows were written"))?;
    freed.transpose()?;
    for instance in &mut instances {
        instance.terminate()?;
    }
    let summary = RunSummary {
        rows,
        start_time: plan.start,
        stop_time: ended
            .as_ref()
            .map_or(plan.start + plan.steps as f64 * plan.step, |e| e.time),
        step: plan.step,
        step_from,
        columns: plan.recording.columns.clone(),
        rejected_steps: control.as_ref().map_or(0, |c| c.rejected_steps),
        substeps: control.as_ref().map_or(0, |c| c.substeps),
        ended,
        unit_conversions: conversions,
        substitution,
    };
    Ok((summary, recorder.take_recorded()))
}

/// Opens `ssp` and runs it, writing the CSV to `out_path` through a temporary file beside it
/// ([`crate::output::AtomicOutput`]): `out_path` is replaced only by a complete run. After a
/// failure the rows so far are in `out_path` when it did not exist before, else in a
/// `.partial` file beside it; the error says where. `out_path` equal to the system is refused.
pub fn run_to_file(ssp: &Path, options: &RunOptions, out_path: &Path) -> Result<RunSummary> {
    crate::output::check_not_input("the output", out_path, &[ssp])?;
    let package = Package::open(ssp)?;
    run_to_output(&package, options, out_path)
}

/// Runs `package` into `out_path` as [`run_to_file`] does.
pub fn run_to_output(
    package: &Package,
    options: &RunOptions,
    out_path: &Path,
) -> Result<RunSummary> {
    to_output(out_path, |out| run(package, options, out))
}

/// [`run_to_output`], keeping the rows as numbers too ([`run_recorded`]).
pub fn run_to_output_recorded(
    package: &Package,
    options: &RunOptions,
    out_path: &Path,
) -> Result<(RunSummary, Recorded)> {
    to_output(out_path, |out| run_recorded(package, options, out))
}

/// `run` into `out_path` through a temporary file: committed if it succeeds, else the rows so
/// far kept where the error says.
fn to_output<T>(out_path: &Path, run: impl FnOnce(&std::fs::File) -> Result<T>) -> Result<T> {
    let out = crate::output::AtomicOutput::create(out_path)?;
    match run(out.file()) {
        Ok(summary) => {
            out.commit()?;
            Ok(summary)
        }
        Err(e) => Err(match out.abandon(1) {
            Some(kept) => e.context(format!("the rows so far are in {}", kept.display())),
            None => e,
        }),
    }
}
