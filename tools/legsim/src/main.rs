//! `legsim`: the command-line tool of the project (see ../shared/CONTRACT.md for the contract).
#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};

mod cross_build;
mod demo;
mod device;
mod estimate;
mod info;
mod package;
mod plant_server;
mod protocol;
mod run;
mod run_args;
mod subject;
mod sweep;
mod tune;

#[derive(Parser)]
#[command(
    name = "legsim",
    version,
    about = "Prosthesis impedance control in FMI co-simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build (release) and package ImpedanceController.fmu and ProsthesisPlant.fmu into DIR
    /// (FMI 2.0; FMI 3.0 with --fmi3).
    Fmu(package::Args),
    /// Build (or test) workspace packages for Windows, macOS or ARM64 Linux with the cross
    /// toolchain of `legsim fmu --platforms` (e.g. legsim itself for the prosthesis's computer).
    CrossBuild(cross_build::Args),
    /// Run an SSP system with the built-in co-simulation master.
    Run(run::Args),
    /// The paper's treadmill experiment in co-simulation: all four sets, plots, findings.
    Demo(demo::Args),
    /// Least-squares impedance estimation from gait data.
    Estimate(estimate::Args),
    /// The device runtime: the controller FMU in a hard-deadline control loop.
    Device(device::Args),
    /// Serve the plant FMU over UDP for the device runtime (controller and plant in two processes).
    PlantServer(plant_server::Args),
    /// What an FMU or an SSP system declares (variables, capabilities, platforms, parameter sets).
    Info(info::Args),
    /// Parallel parameter sweeps over a grid; `sweep merge` joins shards, `sweep plot` draws.
    Sweep(sweep::Args),
    /// Tune parameters within bounds (Nelder-Mead) to Winter's gait or the paper's criterion.
    Tune(tune::Args),
    /// The neuromuscular subject: optimise its reflex gains (CMA-ES) or measure one walk.
    Subject(subject::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // The commands that run co-simulations stop cleanly on SIGINT, SIGTERM and SIGHUP
    // (temporary directories removed, rows so far kept); the device runtime has its own.
    if matches!(
        cli.command,
        Command::Run(_) | Command::Demo(_) | Command::Sweep(_) | Command::Tune(_)
    ) && let Err(e) = legsim_cosim::interrupt::install()
    {
        eprintln!("legsim: warning: {e:#}");
    }
    let result = match cli.command {
        Command::Fmu(a) => package::run(a),
        Command::CrossBuild(a) => cross_build::run(a),
        Command::Run(a) => run::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Estimate(a) => estimate::run(a),
        Command::Device(a) => device::run(a),
        Command::PlantServer(a) => plant_server::run(a),
        Command::Info(a) => info::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Tune(a) => tune::run(a),
        Command::Subject(a) => subject::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("legsim: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
