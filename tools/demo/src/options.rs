//! What one demo runs and where it writes: its options, their checks, and the paths it
//! reads and writes under the output rule.

use super::*;

/// What one demo runs and where it writes (plain data; `legsim demo`'s options).
#[derive(Debug, Clone, PartialEq)]
pub struct DemoOptions {
    /// Directory of the results CSVs and every output.
    pub out: PathBuf,
    /// Tuned parameter sets to run (`A`..`D`), in order.
    pub sets: Vec<String>,
    /// Strides simulated per run (1..=[`MAX_STRIDES`]).
    pub strides: usize,
    /// Complete strides, counted from the end, that the averages use (1..=[`MAX_STRIDES`]).
    pub average_last: usize,
    /// Where the results CSVs come from.
    pub results: Results,
    /// Only the paper's sets, not the variants with the features beyond the paper.
    pub paper_only: bool,
    /// Every run's `INSTANCE.NAME=VALUE` overrides, after the protocol's own.
    pub params: Vec<legsim_cosim::params::ParamOverride>,
    /// Another lab's controller FMU in the treadmill's `controller`, under its name mapping
    /// (`--controller`, `legsim_cosim::Substitute`); `None`: the package's own.
    pub controller: Option<legsim_cosim::Substitute>,
}

/// Where the `results_<run>.csv` files come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Results {
    /// Co-simulated from the packed treadmill system `ssp` (an SSP with the `<set>_tuned`
    /// parameter sets).
    Simulate {
        /// The SSP package.
        ssp: PathBuf,
        /// Whether the demo packs `ssp` itself (one of its outputs) or was given it (an input,
        /// `legsim demo --ssp`).
        packed: bool,
    },
    /// Already in `out` (a variant's file may be missing: it is then skipped).
    Existing,
}

impl DemoOptions {
    /// The paper's experiment into `out`: sets A-D, 20 strides, the last 15 averaged, the
    /// variants included, simulated from `out/treadmill.ssp`.
    pub fn paper(out: PathBuf) -> DemoOptions {
        DemoOptions {
            results: Results::Simulate {
                ssp: out.join("treadmill.ssp"),
                packed: true,
            },
            out,
            sets: ["A", "B", "C", "D"].map(str::to_owned).to_vec(),
            strides: 20,
            average_last: 15,
            paper_only: false,
            params: vec![],
            controller: None,
        }
    }

    /// Refuses an empty set list and stride counts outside 1..=[`MAX_STRIDES`] (named as the
    /// CLI's options).
    pub fn validate(&self) -> Result<()> {
        if self.sets.is_empty() {
            bail!("--set names no parameter set");
        }
        subject::subject_code(&self.params)?;
        for (option, value) in [
            ("--strides", self.strides),
            ("--average-last", self.average_last),
        ] {
            if !(1..=MAX_STRIDES).contains(&value) {
                bail!("{option} {value} is outside 1..={MAX_STRIDES}");
            }
        }
        Ok(())
    }

    pub(crate) fn simulated(&self) -> bool {
        matches!(self.results, Results::Simulate { .. })
    }
}

/// The demo's files under the output rule (`legsim_cosim::output::Paths`): `--out` is a
/// directory; the results CSVs are read back after the runs wrote them (inputs with
/// `--from-csv`), so a device or FIFO in their place is refused; the other files (summary,
/// gait cycle, figures, the packed system) are written once.
pub fn paths(options: &DemoOptions) -> legsim_cosim::output::Paths {
    let out = &options.out;
    let mut paths = legsim_cosim::output::Paths::new();
    paths.output_dir("--out", out);
    // A bad --param plant.subject is reported by `validate`; here it counts as the default.
    let runs = simulate::runs(options).unwrap_or_default();
    for run in &runs {
        let results = results_path(out, &run.name);
        if options.simulated() {
            paths.output_read_back("a results file in --out,", results);
        } else {
            paths.input("--from-csv", results);
        }
    }
    let mut files = vec![
        "summary.json".to_string(),
        "gait_cycle.csv".into(),
        "gait_cycle.png".into(),
        "gait_cycle_adapted.png".into(),
        "stride_phases.png".into(),
    ];
    files.extend(options.sets.iter().map(|s| format!("stride_{s}.gif")));
    files.extend(
        options
            .sets
            .iter()
            .map(|s| format!("stride_{s}_adapted.gif")),
    );
    match &options.results {
        Results::Simulate { ssp, packed: true } => {
            paths.output("the packed system in --out,", ssp);
        }
        Results::Simulate { ssp, packed: false } => {
            paths.input("--ssp", ssp);
        }
        Results::Existing => {}
    }
    for name in files {
        paths.output(format!("{name} in --out"), out.join(name));
    }
    let opensim = out.join("opensim");
    paths.output_dir("the OpenSim directory in --out,", &opensim);
    for set in &options.sets {
        for name in [set.clone(), subject::adapted_name(set)] {
            for (what, file) in opensim::Written::in_dir(&opensim, &name).files() {
                paths.output(format!("{what} in --out"), file);
            }
        }
    }
    paths
}

/// Validates `options`, applies the output rule ([`paths`]) and creates the output
/// directory: before anything is packed into it.
pub fn prepare(options: &DemoOptions) -> Result<()> {
    options.validate()?;
    paths(options).check()?;
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))
}

/// The results CSV of the run `name` in `out`.
pub fn results_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!("results_{name}.csv"))
}
