//! The simulate half of `legsim demo`: package the FMUs, pack them with the treadmill system
//! into one SSP, then run it once per tuned parameter set into `results_<set>.csv`.
//!
//! The source tree's system (examples/treadmill) ships without the parameter-set files; they
//! are generated from the paper's tables (the controller crate's `paper_sets`) as the package
//! is packed, exactly as `legsim fmu` does.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_cosim::{Coupling, RunOptions};

use super::beyond::variants_of;
use super::{Args, BELT_SPEED, BODY_HEIGHT, BODY_MASS, STEP, STRIDE_PERIOD, results_path};

/// Extra simulated time past the last stride, so that its closing heel strike (the wrap of
/// `plant.gait_phase` that completes the stride) is recorded even with rounding of the phase.
const CLOSING_MARGIN: f64 = 0.05 * STRIDE_PERIOD;

/// The treadmill system of the source tree (`SystemStructure.ssd`, `resources/<set>_tuned.ssv`).
pub fn default_system_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/treadmill")
}

pub fn run_sets(args: &Args) -> Result<()> {
    let system_dir = args.system.clone().unwrap_or_else(default_system_dir);
    if !system_dir.join("SystemStructure.ssd").is_file() {
        bail!(
            "no treadmill system at {} (SystemStructure.ssd); pass --system DIR or use \
             --from-csv to analyse existing results",
            system_dir.display()
        );
    }
    let fmus = crate::package::package_all(&args.out.join("fmus"), !args.no_build)
        .context("packaging the FMUs for the demo")?;
    let ssp = args.out.join("treadmill.ssp");
    crate::package::pack_with_paper_sets(&system_dir, &fmus, &ssp)?;
    // The runs are independent co-simulations (each its own FMU instances), run on a thread
    // each; the first failing run in the order given is reported.
    let mut runs: Vec<(&str, &str, Option<&str>)> = args
        .set
        .iter()
        .map(|s| (s.as_str(), s.as_str(), None))
        .collect();
    if !args.paper_only {
        runs.extend(variants_of(&args.set).map(|v| (v.name, v.set, Some(v.param))));
    }
    std::thread::scope(|scope| {
        let runs: Vec<_> = runs
            .iter()
            .map(|&(name, set, param)| {
                let ssp = &ssp;
                scope.spawn(move || simulate_set(ssp, name, set, param, args))
            })
            .collect();
        runs.into_iter()
            .map(|run| {
                run.join()
                    .unwrap_or_else(|_| bail!("a simulation thread panicked"))
            })
            .collect::<Result<Vec<()>>>()
    })?;
    Ok(())
}

/// The protocol is passed explicitly so that the demo is the paper's experiment whatever the
/// SSD's own defaults are; `extra` is a variant's `INSTANCE.NAME=VALUE` (demo/beyond.rs).
fn run_options(set: &str, strides: usize, extra: Option<&str>, user: &[String]) -> RunOptions {
    let mut params = vec![
        format!("controller.stride_period={STRIDE_PERIOD}"),
        format!("plant.stride_period={STRIDE_PERIOD}"),
        format!("plant.belt_speed={BELT_SPEED}"),
        format!("plant.body_mass={BODY_MASS}"),
        format!("plant.body_height={BODY_HEIGHT}"),
        // Stride-to-stride variability (seeded: the same run every time), so that the mean +-
        // SD bands over the analysed strides mean what the paper's do.
        "plant.variability=1".to_owned(),
    ];
    params.extend(extra.map(str::to_owned));
    params.extend(user.iter().cloned());
    RunOptions {
        stop_time: Some(strides as f64 * STRIDE_PERIOD + CLOSING_MARGIN),
        step: Some(STEP),
        params,
        parameter_set: Some(parameter_set_name(set)),
        record: None,
        coupling: Coupling::Jacobi,
        // The sets run at once, each well under a second: no progress bars.
        progress: false,
        echo_log: false,
        rollback: None,
    }
}

/// The `.ssv` parameter set of a tuned set in the treadmill system.
pub fn parameter_set_name(set: &str) -> String {
    format!("{set}_tuned")
}

/// One run `name` of the tuned set `set` (plus a variant's parameter) into its results CSV.
fn simulate_set(ssp: &Path, name: &str, set: &str, extra: Option<&str>, args: &Args) -> Result<()> {
    let (strides, out) = (args.strides, &args.out);
    let csv = results_path(out, name);
    let with = extra.map_or_else(String::new, |p| format!(" with {p}"));
    eprintln!(
        "legsim demo: {name}: set {set}{with}, {strides} strides -> {}",
        csv.display()
    );
    let options = run_options(set, strides, extra, &args.params);
    // Through a temporary file: a failed run leaves an earlier results CSV as it was (the
    // error says where the rows so far are).
    let summary = legsim_cosim::run_to_file(ssp, &options, &csv)
        .with_context(|| format!("co-simulation of {name}"))?;
    eprintln!(
        "legsim demo: {name}: {} rows, t = {} .. {} s",
        summary.rows, summary.start_time, summary.stop_time
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_follow_the_paper_protocol() {
        let user = vec!["plant.residual_limb=0".to_owned()];
        let options = run_options("B", 20, Some("controller.eq_blend=0.04"), &user);
        assert_eq!(options.params.last(), Some(&user[0]));
        assert_eq!(options.parameter_set.as_deref(), Some("B_tuned"));
        let stop = options.stop_time.unwrap();
        assert!(stop > 26.0 && stop < 26.0 + STRIDE_PERIOD);
        assert_eq!(options.step, Some(0.001));
        assert!(options.params.contains(&"plant.belt_speed=0.7".to_string()));
        assert!(options.params.contains(&"plant.body_mass=68".to_string()));
        assert!(
            options
                .params
                .contains(&"plant.body_height=1.7".to_string())
        );
        assert_eq!(options.coupling, Coupling::Jacobi);
        assert!(
            options
                .params
                .contains(&"controller.eq_blend=0.04".to_string())
        );
    }
}
