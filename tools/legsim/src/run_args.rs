//! The options of a co-simulation that `legsim run`, `sweep` and `tune` share ([`RunArgs`],
//! flattened into each), and `--param`, which `legsim demo` shares too ([`ParamArgs`]): one
//! declaration, so that each option has one name, one meaning and one help text everywhere.

use legsim_cosim::params::ParamOverride;
use legsim_cosim::{Coupling, RunOptions};

use crate::run::PartnerArgs;

/// The system's experiment and parameters, as every command that co-simulates it takes them.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// Stop time in s (default: the SSD's DefaultExperiment).
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Communication step in s (default: the SSD's OSP baseStepSize, else the FMUs'
    /// DefaultExperiment stepSize, else fmpy's rule: a round step that cuts the run into 500 to
    /// 1000 steps, e.g. 0.002 s for 1 s).
    #[arg(long)]
    pub step: Option<f64>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Apply the parameter bindings whose ssv:ParameterSet has this name.
    #[arg(long, value_name = "NAME")]
    pub parameter_set: Option<String>,
    #[command(flatten)]
    pub partner: PartnerArgs,
}

/// `--param`, parsed once into typed overrides (`legsim_cosim::params::ParamOverride`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// Override a parameter (repeatable): INSTANCE.NAME=VALUE, or a system-level parameter
    /// NAME=VALUE; for one FMU run alone NAME=VALUE is its variable NAME. The value is typed by
    /// the variable's declared type (tools/cosim/README.md, "Parameter sets"). It is set after
    /// the parameter set's bindings (and after the protocol's parameters with `--protocol`, or
    /// in `legsim demo`), before a sweep's --grid or a tuning's --tune values. E.g.
    /// `--param plant.belt_speed=1.0`; in `legsim demo`, `--param plant.subject=0` for the
    /// prescribed limb, 1 for the held walker.
    #[arg(long = "param", value_name = "INSTANCE.NAME=VALUE")]
    pub params: Vec<ParamOverride>,
}

impl RunArgs {
    /// The run options of these arguments for the many runs of a sweep or a tuning: no
    /// recording choice, Jacobi coupling, no progress bars or FMU log (the command shows its
    /// own progress), no rollback.
    pub fn batch_options(&self) -> anyhow::Result<RunOptions> {
        Ok(RunOptions {
            stop_time: self.stop_time,
            step: self.step,
            params: self.params.params.clone(),
            parameter_set: self.parameter_set.clone(),
            record: None,
            coupling: Coupling::Jacobi,
            progress: false,
            echo_log: false,
            rollback: None,
            keep_units: false,
            substitute: self.partner.substitute()?,
        })
    }
}
