//! `legsim run SYSTEM.ssp` (or `legsim run MODEL.fmu`): the built-in co-simulation master (see
//! tools/cosim/README.md).

use std::path::{Path, PathBuf};

use legsim_cosim::output::Paths;
use legsim_cosim::{Coupling, Package, Rollback, RunOptions};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The system: an .ssp archive, an unpacked SSP directory or a SystemStructure.ssd; or one
    /// FMU (.fmu, or an unpacked FMU directory) run alone on its DefaultExperiment.
    pub system: PathBuf,
    #[command(flatten)]
    pub run: crate::run_args::RunArgs,
    /// Columns to record, INSTANCE.VARIABLE separated by commas (default: every output); an
    /// FMI 3.0 array `NAME` records every element, `NAME[i,j]` one (indices from 1).
    #[arg(long, value_name = "A.B,C.D")]
    pub record: Option<Vec<String>>,
    #[arg(long, value_enum, default_value = "jacobi")]
    pub coupling: Coupling,
    /// The result CSV (default: standard output).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Also write the run as OpenSim files into DIR: the plant's model (STEM.osim), its motion
    /// (STEM_motion.mot) and ground reaction (STEM_grf.mot, STEM_grf.xml), STEM the stem of
    /// --out (which it needs).
    #[arg(long, value_name = "DIR", requires = "out")]
    pub opensim: Option<PathBuf>,
    /// Print the FMUs' log messages to stderr as they arrive.
    #[arg(long)]
    pub verbose: bool,
    /// Undo (fmi2SetFMUstate) and redo with half the step any step an FMU discards; the rows
    /// stay on the --step grid (tools/cosim/README.md, "Step rejection and rollback").
    #[arg(long)]
    pub rollback: bool,
    /// Also reject steps whose coupling-error estimate exceeds 1 at rtol = atol = TOL
    /// (implies --rollback).
    #[arg(long, value_name = "TOL")]
    pub coupling_tolerance: Option<f64>,
    /// The smallest substep of --rollback in s (default: step / 1024; rounded down to
    /// step / 2^k). Implies --rollback.
    #[arg(long, value_name = "H")]
    pub min_step: Option<f64>,
    /// Pass connected values as they are: no conversion between two connectors' units of one
    /// quantity (rad into deg, ...) from their FMUs' unit definitions, and no refusal of a
    /// connection between different quantities.
    #[arg(long)]
    pub no_unit_conversion: bool,
}

/// Another lab's controller FMU in the system's `controller` (tools/cosim/README.md, "Another
/// FMU in a component's place"), under the device's name mapping.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct PartnerArgs {
    /// Run this controller FMU in the place of the system's `controller` component: the system
    /// keeps the contract's names (connections, parameter sets, --param, --record, the CSV's
    /// columns); --mapping / --map say what the FMU calls them, its units are converted.
    #[arg(long, value_name = "FILE.fmu")]
    pub controller: Option<PathBuf>,
    /// The controller's names for the contract's: a TOML table `contract_name = "FMU_NAME"`
    /// (the file `legsim device --mapping` takes).
    #[arg(long, value_name = "FILE.toml", requires = "controller")]
    pub mapping: Option<PathBuf>,
    /// One contract name's FMU name, CONTRACT=FMU_NAME (repeatable; after --mapping).
    #[arg(
        long = "map",
        value_name = "CONTRACT=FMU_NAME",
        requires = "controller"
    )]
    pub map: Vec<String>,
}

impl PartnerArgs {
    /// The controller FMU and the mapping file among a command's inputs (the output rule).
    pub fn inputs(&self, paths: &mut Paths) {
        if let Some(fmu) = &self.controller {
            paths.input("--controller", fmu);
        }
        if let Some(file) = &self.mapping {
            paths.input("--mapping", file);
        }
    }

    /// The substitute of `--controller`, its mapping read and checked against its
    /// modelDescription as the device checks it; `None` without `--controller`.
    pub fn substitute(&self) -> anyhow::Result<Option<legsim_cosim::Substitute>> {
        use anyhow::Context;
        let Some(fmu) = &self.controller else {
            return Ok(None);
        };
        let mut mapping = legsim_device::mapping::NameMapping::default();
        if let Some(file) = &self.mapping {
            mapping.insert_file(file)?;
        }
        for entry in &self.map {
            mapping.insert_option(entry)?;
        }
        let description = legsim_import::Fmu::open(fmu)
            .with_context(|| format!("--controller {}", fmu.display()))?
            .description
            .clone();
        mapping
            .check(&description, &CONTRACT_SIGNALS)
            .with_context(|| format!("--controller {}", fmu.display()))?;
        Ok(Some(legsim_cosim::Substitute {
            component: "controller".to_owned(),
            fmu: fmu.clone(),
            names: mapping
                .pairs()
                .map(|(c, f)| (c.to_owned(), f.to_owned()))
                .collect(),
            // docs/CONTRACT.md: thigh_angle is read with phase_mode = 1 only.
            optional: vec!["thigh_angle".to_owned()],
        }))
    }
}

/// The controller's signals the treadmill connects (docs/CONTRACT.md, ImpedanceController).
const CONTRACT_SIGNALS: [&str; 5] = [
    "ankle_angle",
    "ankle_velocity",
    "heel_force",
    "thigh_angle",
    "ankle_torque",
];

fn options(args: &Args) -> anyhow::Result<RunOptions> {
    Ok(RunOptions {
        record: args.record.as_deref().map(record_columns),
        coupling: args.coupling,
        progress: true,
        echo_log: args.verbose,
        rollback: rollback(args),
        keep_units: args.no_unit_conversion,
        ..args.run.batch_options()?
    })
}

/// `--rollback`, or implied by `--coupling-tolerance` or `--min-step`.
fn rollback(args: &Args) -> Option<Rollback> {
    let on = args.rollback || args.coupling_tolerance.is_some() || args.min_step.is_some();
    on.then_some(Rollback {
        coupling_tolerance: args.coupling_tolerance,
        min_step: args.min_step,
    })
}

/// The OpenSim files of `--opensim DIR` are named after `--out`'s stem.
/// The `--record` values split at their commas, except a comma inside an array element's
/// brackets (`s.A[1,2]` is one column).
fn record_columns(values: &[String]) -> Vec<String> {
    let mut columns = Vec::new();
    for value in values {
        let (mut depth, mut start) = (0usize, 0);
        for (i, c) in value.char_indices() {
            match c {
                '[' => depth += 1,
                ']' => depth = depth.saturating_sub(1),
                ',' if depth == 0 => {
                    columns.push(value[start..i].to_owned());
                    start = i + 1;
                }
                _ => {}
            }
        }
        columns.push(value[start..].to_owned());
    }
    columns
}

fn opensim_stem(out: &Path) -> String {
    out.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("run")
        .to_owned()
}

/// The run's inputs and outputs under the output rule: `--out` is read back by the OpenSim
/// export, whose four files go into `--opensim`.
fn run_paths(args: &Args) -> Paths {
    let mut paths = Paths::new();
    paths.input("the system", &args.system);
    args.run.partner.inputs(&mut paths);
    let Some(out) = &args.out else {
        return paths;
    };
    match &args.opensim {
        Some(dir) => {
            paths
                .output_read_back("--out", out)
                .output_dir("--opensim", dir);
            for (what, file) in
                legsim_demo::opensim::Written::in_dir(dir, &opensim_stem(out)).files()
            {
                paths.output(format!("{what} in --opensim,"), file);
            }
        }
        None => {
            paths.output("--out", out);
        }
    }
    paths
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let options = options(&args)?;
    legsim_cosim::check_options(&options)?;
    run_paths(&args).check()?;
    let package = Package::open(&args.system)?;
    let summary = match &args.out {
        // A temporary file beside --out, renamed to it when the run completes; after a
        // failure the rows so far are kept (the error says where) and an existing --out is
        // left as it was.
        Some(path) => legsim_cosim::run_to_output(&package, &options, path)?,
        None => legsim_cosim::run(&package, &options, std::io::stdout().lock())?,
    };
    for line in summary.unit_conversions.iter().chain(&summary.substitution) {
        eprintln!("legsim run: {line}");
    }
    if let Some(ended) = &summary.ended {
        eprintln!("legsim run: {ended}, before the stop time; the rows up to it are kept");
    }
    if let Some(path) = &args.out {
        eprintln!(
            "legsim run: {} rows ({} columns) from t = {} to {} s, step {} s ({}) -> {}",
            summary.rows,
            summary.columns.len(),
            summary.start_time,
            summary.stop_time,
            summary.step,
            summary.step_from,
            path.display()
        );
    }
    if let (Some(dir), Some(out)) = (&args.opensim, &args.out) {
        let params = &args.run.params.params;
        let w = legsim_demo::opensim::export_run(out, params, dir, &opensim_stem(out))?;
        eprintln!(
            "legsim run: OpenSim model {}, motion {}, ground reaction {} ({})",
            w.model.display(),
            w.motion.display(),
            w.loads.display(),
            w.loads_description.display()
        );
    }
    if options.rollback.is_some() {
        eprintln!(
            "legsim run: {} rejected steps, {} substeps",
            summary.rejected_steps, summary.substeps
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn record_columns_split_at_commas_outside_brackets() {
        let given = ["a.x,s.A[1,2],s.y".to_owned(), "b.z".to_owned()];
        assert_eq!(
            super::record_columns(&given),
            ["a.x", "s.A[1,2]", "s.y", "b.z"]
        );
    }
}
