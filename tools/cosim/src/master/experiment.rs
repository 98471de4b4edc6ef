//! Start, stop and step of a run, and the bounds that keep a run finite and its time stamps
//! distinct.

use anyhow::{Result, anyhow, bail};

use super::RunOptions;
use super::members::Member;
use crate::ssp::SystemStructure;

/// At most this many communication steps per run: a longer run is refused before anything
/// is instantiated (`--stop-time inf`, `1e308`, `--step 1e-300` would never end).
pub const MAX_STEPS: u64 = 100_000_000;

/// The smallest communication step, s: the CSV prints times with at most 15 decimals
/// (six more than the step's own), so a finer step would print equal time stamps.
pub const MIN_STEP: f64 = 1e-9;

/// The step must be at least this fraction of the largest |time| of the run, so that
/// `t0 + n*h` stays distinct (and exact to far better than a step) in f64.
pub const MIN_RELATIVE_STEP: f64 = 1e-12;

/// Where a value of the experiment came from, for the messages.
fn origin(from_options: bool, option: &str) -> String {
    if from_options {
        option.to_string()
    } else {
        format!("{option} (from the SSD's or the FMUs' DefaultExperiment)")
    }
}

/// Start, stop and step: the command line, else the SSD's DefaultExperiment (and OSP
/// baseStepSize), else the FMUs' DefaultExperiments. Refuses what cannot be run in bounded
/// time: non-finite times, a stop time not after the start, a step that is not positive,
/// below [`MIN_STEP`] or [`MIN_RELATIVE_STEP`] of the times, or more than [`MAX_STEPS`] steps.
pub(super) fn experiment(
    system: &SystemStructure,
    members: &[Member],
    options: &RunOptions,
) -> Result<(f64, f64, f64, &'static str)> {
    let fmu_experiments = || {
        members
            .iter()
            .filter_map(|m| m.description().default_experiment)
    };
    // A system of one component (one FMU run alone) starts where that FMU's experiment does;
    // the components of a larger system may disagree, so it starts at 0.
    let start = system
        .experiment
        .start_time
        .unwrap_or_else(|| match members {
            [only] => only
                .description()
                .default_experiment
                .and_then(|d| d.start_time)
                .unwrap_or(0.0),
            _ => 0.0,
        });
    let stop = options
        .stop_time
        .or(system.experiment.stop_time)
        .or_else(|| {
            fmu_experiments()
                .filter_map(|d| d.stop_time)
                .reduce(f64::max)
        })
        .ok_or_else(|| anyhow!("no stop time: pass --stop-time"))?;
    let fmu_step = || {
        fmu_experiments()
            .filter_map(|d| d.step_size)
            .reduce(f64::min)
    };
    let (step, step_from) = if let Some(step) = options.step {
        (step, STEP_FROM_OPTION)
    } else if let Some(step) = system.experiment.base_step_size {
        (step, "the SSD's baseStepSize")
    } else if let Some(step) = fmu_step() {
        (step, "the FMUs' DefaultExperiment stepSize")
    } else {
        (default_step(stop - start), STEP_FROM_RULE)
    };
    check_experiment(
        start,
        stop,
        step,
        &origin(options.stop_time.is_some(), "--stop-time"),
        &origin(options.step.is_some(), "--step"),
    )?;
    Ok((start, stop, step, step_from))
}

/// Where the step came from ([`RunSummary::step_from`](super::RunSummary::step_from)): the
/// command line.
pub const STEP_FROM_OPTION: &str = "--step";
/// ... or fmpy's rule (`default_step`), when neither the command, the SSD nor an FMU gives one.
pub const STEP_FROM_RULE: &str =
    "fmpy's rule: no step from --step, the SSD or the FMUs, so a round one of 500 to 1000 steps";

/// The communication step when neither the command, the SSD nor any FMU gives one: fmpy's
/// rule (`fmpy.util.auto_interval`), a power of ten times 1, 2, 4 or 5 (or their fifths to
/// halves) that cuts `duration` into 500 to 1000 steps: a round step that prints short time
/// stamps, and the same rows fmpy records for the same FMU.
pub fn default_step(duration: f64) -> f64 {
    let h = 10f64.powf(duration.log10().round_ties_even() - 3.0);
    let samples = duration / h;
    if samples >= 2500.0 {
        h * 5.0
    } else if samples >= 2000.0 {
        h * 4.0
    } else if samples >= 1000.0 {
        h * 2.0
    } else if samples <= 200.0 {
        h / 5.0
    } else if samples <= 250.0 {
        h / 4.0
    } else if samples <= 500.0 {
        h / 2.0
    } else {
        h
    }
}

/// Checks the numeric options that need no system: `--stop-time` finite, `--step` finite,
/// positive and at least [`MIN_STEP`], `--coupling-tolerance` and `--min-step` finite and
/// positive. The commands call it before opening anything; [`run`](super::run) checks the rest (against
/// the start time and the step limit) once the experiment is known.
pub fn check_options(options: &RunOptions) -> Result<()> {
    if let Some(stop) = options.stop_time
        && !stop.is_finite()
    {
        bail!("--stop-time {stop} must be a finite time in s");
    }
    if let Some(step) = options.step {
        if !(step.is_finite() && step > 0.0) {
            bail!("--step {step} must be a positive, finite time in s");
        }
        if step < MIN_STEP {
            bail!(
                "--step {} is below {MIN_STEP:e} s, the finest step whose time stamps the CSV \
                 tells apart",
                num(step)
            );
        }
    }
    if let Some(r) = &options.rollback {
        if let Some(tol) = r.coupling_tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            bail!("--coupling-tolerance {tol} must be positive and finite");
        }
        if let Some(min) = r.min_step
            && !(min.is_finite() && min > 0.0)
        {
            bail!("--min-step {min} must be a positive, finite time in s");
        }
    }
    Ok(())
}

/// The bounds of `experiment`, a step no longer than the run among them (one would record the
/// start alone); `stop_name` and `step_name` say where the values came from.
pub fn check_experiment(
    start: f64,
    stop: f64,
    step: f64,
    stop_name: &str,
    step_name: &str,
) -> Result<()> {
    if !start.is_finite() {
        bail!("start time {start} (the SSD's DefaultExperiment startTime) must be finite");
    }
    if !stop.is_finite() {
        bail!("{stop_name} {} must be a finite time in s", num(stop));
    }
    if stop <= start {
        bail!(
            "{stop_name} {} must be after the start time {}",
            num(stop),
            num(start)
        );
    }
    if !(step.is_finite() && step > 0.0) {
        bail!("{step_name} {step} must be a positive, finite time in s");
    }
    if step < MIN_STEP {
        bail!(
            "{step_name} {} is below {MIN_STEP:e} s, the finest step whose time stamps the CSV \
             tells apart",
            num(step)
        );
    }
    if step_count(start, stop, step) == 0 {
        bail!(
            "{step_name} {} is longer than the run ({stop_name} {} after the start time {}: \
             {} s): not one step would be taken; use a step of at most the run's length",
            num(step),
            num(stop),
            num(start),
            num(stop - start)
        );
    }
    let steps = (stop - start) / step;
    if steps > MAX_STEPS as f64 {
        bail!(
            "{stop_name} {} with {step_name} {} is {steps:.3e} steps, more than the limit of \
             {MAX_STEPS} steps per run: use a larger step or a shorter run",
            num(stop),
            num(step)
        );
    }
    let largest = start.abs().max(stop.abs());
    if step < largest * MIN_RELATIVE_STEP {
        bail!(
            "{step_name} {} is too small for times up to {} s ({stop_name} {}): t0 + n*step is \
             not representable (the step must be at least {MIN_RELATIVE_STEP:e} of the times)",
            num(step),
            num(largest),
            num(stop)
        );
    }
    Ok(())
}

/// `v` for a message: in exponent form when very large or small.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Number of steps: the last communication point is the largest `t0 + n*h <= stop` (within
/// a relative 1e-9 of a step, so 26/0.001 gives exactly 26000).
pub(super) fn step_count(start: f64, stop: f64, step: f64) -> u64 {
    ((stop - start) / step + 1e-9).floor() as u64
}

#[cfg(test)]
mod tests {
    use super::{check_experiment, default_step};

    #[test]
    fn a_step_longer_than_the_run_is_refused_naming_where_it_came_from() {
        let from_fmu = "--step (from the SSD's or the FMUs' DefaultExperiment)";
        let e = check_experiment(0.0, 10.0, 100.0, "--stop-time", from_fmu).unwrap_err();
        let text = format!("{e}");
        assert!(
            text.contains(from_fmu) && text.contains("longer than the run"),
            "{text}"
        );
        // One step exactly, or within the step count's tolerance, runs.
        assert!(check_experiment(0.0, 1.0, 1.0, "--stop-time", "--step").is_ok());
        assert!(check_experiment(0.0, 0.3, 0.1 + 0.2, "--stop-time", "--step").is_ok());
        assert!(check_experiment(1.0, 1.5, 0.6, "--stop-time", "--step").is_err());
    }

    #[test]
    fn the_default_step_is_fmpys() {
        // fmpy.util.auto_interval of the same durations.
        for (duration, step) in [
            (1.0, 0.002),
            (2.0, 0.004),
            (3.0, 0.005),
            (10.0, 0.02),
            (0.5, 0.0005),
        ] {
            let h = default_step(duration);
            assert!((h - step).abs() < 1e-15 * step.max(1.0), "{duration}: {h}");
        }
    }
}
