//! The simulate half of the demo: the packed treadmill system run once per tuned parameter set
//! (and per variant beyond the paper) into `results_<run>.csv`, under the paper's protocol.
//!
//! The package must hold the `<set>_tuned` parameter sets; `legsim demo` packs them from the
//! paper's tables (the controller crate's `paper_sets`), exactly as `legsim fmu` does.

use std::path::Path;

use anyhow::{Context, Result, bail};
use legsim_cosim::{Coupling, RunOptions};

use super::beyond::variants_of;
use super::{BELT_SPEED, BODY_HEIGHT, BODY_MASS, DemoOptions, STEP, STRIDE_PERIOD, results_path};

/// Extra simulated time past the last stride, so that its closing heel strike (the wrap of
/// `plant.gait_phase` that completes the stride) is recorded even with rounding of the phase.
const CLOSING_MARGIN: f64 = 0.05 * STRIDE_PERIOD;

/// Runs every set of `options` (then its variants, unless `paper_only`) from the package
/// `ssp` into `options.out`.
pub fn run_sets(ssp: &Path, options: &DemoOptions) -> Result<()> {
    // The runs are independent co-simulations (each its own FMU instances), run on a thread
    // each; the first failing run in the order given is reported.
    let mut runs: Vec<(&str, &str, Option<&str>)> = options
        .sets
        .iter()
        .map(|s| (s.as_str(), s.as_str(), None))
        .collect();
    if !options.paper_only {
        runs.extend(variants_of(&options.sets).map(|v| (v.name, v.set, Some(v.param))));
    }
    std::thread::scope(|scope| {
        let runs: Vec<_> = runs
            .iter()
            .map(|&(name, set, param)| {
                scope.spawn(move || simulate_set(ssp, name, set, param, options))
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
/// SSD's own defaults are; `extra` is a variant's `INSTANCE.NAME=VALUE` ([`crate::beyond`]).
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
fn simulate_set(
    ssp: &Path,
    name: &str,
    set: &str,
    extra: Option<&str>,
    options: &DemoOptions,
) -> Result<()> {
    let (strides, out) = (options.strides, &options.out);
    let csv = results_path(out, name);
    let with = extra.map_or_else(String::new, |p| format!(" with {p}"));
    eprintln!(
        "legsim demo: {name}: set {set}{with}, {strides} strides -> {}",
        csv.display()
    );
    let run = run_options(set, strides, extra, &options.params);
    // Through a temporary file: a failed run leaves an earlier results CSV as it was (the
    // error says where the rows so far are).
    let summary = legsim_cosim::run_to_file(ssp, &run, &csv)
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
