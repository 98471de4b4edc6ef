//! Step rejection and rollback (opt-in, `RunOptions::rollback`): every macro step `[t, t+H]`
//! of the fixed grid starts from saved FMU states (`fmi2GetFMUstate` into states allocated
//! once), and a step that an FMU discards (`fmi2Discard`) or whose coupling-error estimate
//! exceeds the tolerance is undone (`fmi2SetFMUstate`) and redone with half the step. The
//! macro step is then completed by substeps, each a full co-simulation step (coupling stages
//! at its end too) but without a CSV row, so the rows stay on `t0 + n*H`.
//!
//! Positions inside a macro step are integer counts of `H / 2^L` (`L` from the minimum step),
//! so substeps land exactly on `t + H` and a substep's start time is computed like a point of
//! a fixed-step run at `H / 2^k`, never accumulated.

use legsim_import::Component;
use std::io::Write;

use anyhow::{Context, Result, bail};
use legsim_import::{ModelDescription, SavedState};
use legsim_model::Status;

use super::buffers::Kind;
use super::members::Member;
use super::progress::Progress;
use super::stages::{Link, Stage, couple, link_name};
use super::{Ended, Plan, ended_by, record_end};
use crate::recorder::Recorder;
use legsim_import::component::Instance;

/// Options of step rejection and rollback.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rollback {
    /// Also reject a step whose coupling-error estimate exceeds 1 with `rtol = atol` = this
    /// value (see [`coupling_error`]); `None`: reject only on `fmi2Discard`.
    pub coupling_tolerance: Option<f64>,
    /// The smallest substep tried; `None`: `H / 1024`. Rounded down to `H / 2^k`.
    pub min_step: Option<f64>,
}

/// Substeps finer than `H / 2^MAX_LEVELS` are not supported (positions are u64 counts and
/// the substep times must stay exact in f64).
const MAX_LEVELS: u32 = 40;

/// The default minimum step is `H / 2^DEFAULT_LEVELS`.
const DEFAULT_LEVELS: u32 = 10;

/// Why component `name` (FMI `major`.0, described by `description`) cannot take part in
/// step rejection, if it cannot.
pub(super) fn capability_problem(
    name: &str,
    major: u32,
    description: &ModelDescription,
) -> Option<String> {
    if major != 2 {
        return Some(format!(
            "component {name} is FMI {major}.0: step rejection needs FMU state, which the FMI \
             3.0 importer does not support"
        ));
    }
    let Some(cs) = &description.co_simulation else {
        return Some(format!("component {name} has no CoSimulation interface"));
    };
    if !cs.can_get_and_set_fmu_state {
        return Some(format!(
            "component {name} does not declare canGetAndSetFMUstate=\"true\": its steps \
             cannot be undone"
        ));
    }
    if !cs.can_handle_variable_communication_step_size {
        return Some(format!(
            "component {name} does not declare canHandleVariableCommunicationStepSize=\"true\": \
             it cannot take the shorter substeps of a rejected step"
        ));
    }
    None
}

/// Checks every component's capabilities (before anything is instantiated).
pub(super) fn check_components(members: &[Member]) -> Result<()> {
    for m in members {
        let major = m.fmu.fmi_major_version();
        if let Some(problem) = capability_problem(&m.name, major, m.description()) {
            bail!("step rejection (--rollback / --coupling-tolerance): {problem}");
        }
    }
    Ok(())
}

/// `L`: the finest substep is `step / 2^L`, the largest power-of-two fraction of the step
/// that is not below `min_step`.
pub(super) fn substep_levels(step: f64, min_step: Option<f64>) -> Result<u32> {
    let Some(min) = min_step else {
        return Ok(DEFAULT_LEVELS);
    };
    if !(min > 0.0 && min <= step) {
        bail!("minimum step (--min-step) {min:e} must be positive and at most the step {step}");
    }
    let fits = |levels: u32| step * 0.5f64.powi(levels as i32) >= min * (1.0 - 1e-12);
    let mut levels = 0;
    while levels < MAX_LEVELS && fits(levels + 1) {
        levels += 1;
    }
    if levels == MAX_LEVELS && fits(MAX_LEVELS + 1) {
        bail!(
            "minimum step (--min-step) {min:e} is below step / 2^{MAX_LEVELS}, the finest \
             substep supported"
        );
    }
    Ok(levels)
}

/// A Real connection whose held value the coupling-error estimate watches: stage, copy.
#[derive(Debug, Clone, Copy)]
struct Watched {
    stage: usize,
    copy: usize,
}

/// Why an attempted step was rejected.
#[derive(Debug, Clone, Copy)]
enum Rejection {
    /// This instance returned `fmi2Discard`.
    Discard(usize),
    /// The coupling-error estimate of this watched connection exceeded 1.
    Coupling { watched: usize, error: f64 },
}

/// Step control state: saved FMU states, the held input values, counters.
pub(super) struct StepControl {
    tolerance: Option<f64>,
    levels: u32,
    /// The controller's level `k`: the next attempt is `H / 2^k` (clipped to what is left).
    level: u32,
    states: Vec<SavedState>,
    watched: Vec<Watched>,
    /// Per watched connection: the value its input was held at over the attempted step.
    held: Vec<f64>,
    /// Per watched connection: `from.output -> to.input`, for error messages.
    names: Vec<String>,
    /// Instances stepped in the last attempt (a discard stops the attempt early).
    stepped: usize,
    /// The coupling-error estimate of the last attempt (0 without a tolerance).
    accepted_error: f64,
    pub(super) rejected_steps: u64,
    pub(super) substeps: u64,
}

impl StepControl {
    /// Resolves what the estimate watches; `stages` are those of `links` and `stages_of`.
    pub(super) fn new(
        options: &Rollback,
        levels: u32,
        links: &[Link],
        stages_of: &[usize],
        stages: &[Stage],
        members: &[Member],
    ) -> Result<StepControl> {
        if let Some(tol) = options.coupling_tolerance
            && !(tol > 0.0 && tol.is_finite())
        {
            bail!("coupling tolerance (--coupling-tolerance) {tol} must be positive");
        }
        let mut watched = Vec::new();
        let mut names = Vec::new();
        let mut next_copy = vec![0usize; stages.len()];
        // build_stages pushes each stage's copies in link order: the same walk finds them.
        for (link, &s) in links.iter().zip(stages_of) {
            let copy = next_copy[s];
            next_copy[s] += 1;
            if stages[s].copies[copy].to_slot.kind == Kind::Real {
                watched.push(Watched { stage: s, copy });
                names.push(link_name(link, members));
            }
        }
        Ok(StepControl {
            tolerance: options.coupling_tolerance,
            levels,
            level: 0,
            states: Vec::new(),
            held: vec![0.0; watched.len()],
            watched,
            names,
            stepped: 0,
            accepted_error: 0.0,
            rejected_steps: 0,
            substeps: 0,
        })
    }

    /// Allocates one FMU state per instance (after initialization).
    pub(super) fn allocate_states(&mut self, instances: &mut [Instance]) -> Result<()> {
        for instance in instances.iter_mut() {
            let state = instance
                .get_state()
                .context("step rejection needs fmi2GetFMUstate")?;
            self.states.push(state);
        }
        Ok(())
    }

    /// Frees the states (each instance frees what is left on drop, too).
    pub(super) fn free_states(&mut self, instances: &mut [Instance]) -> Result<()> {
        let mut result = Ok(());
        for (state, instance) in self.states.drain(..).zip(instances.iter_mut()) {
            let freed = instance.free_state(state);
            if result.is_ok() {
                result = freed;
            }
        }
        Ok(result?)
    }

    /// The loop with rollback: coupling at `t0`, then per communication point the row and
    /// the macro step, which ends with the coupling at the next point.
    pub(super) fn run<W: Write>(
        &mut self,
        plan: &mut Plan,
        instances: &mut [Instance],
        recorder: &mut Recorder<W>,
        progress: &mut Progress,
    ) -> Result<Option<Ended>> {
        couple(&mut plan.stages, instances)?;
        for n in 0..=plan.steps {
            let t = plan.start + n as f64 * plan.step;
            plan.recording.read(instances)?;
            recorder.row_cells(t, plan.recording.values(&plan.stages))?;
            if n == plan.steps {
                break;
            }
            crate::interrupt::check()?;
            self.macro_step(plan, instances, n)?;
            if let Some(ended) = ended_by(instances) {
                record_end(plan, instances, recorder, &ended)?;
                return Ok(Some(ended));
            }
            progress.update(n);
        }
        Ok(None)
    }

    /// `[t_n, t_n + H]` in substeps of `H / 2^k`, each saved, tried, and undone if rejected.
    fn macro_step(&mut self, plan: &mut Plan, instances: &mut [Instance], n: u64) -> Result<()> {
        let full = 1u64 << self.levels;
        let unit = plan.step / full as f64;
        let mut done = 0u64;
        while done < full {
            self.save(&plan.stages, instances)?;
            loop {
                let units = (full >> self.level).min(full - done);
                // Like the point (n*full + done) of a fixed-step run at `unit`: exactly
                // `t0 + n*H` at done = 0, and bit for bit the fine grid's times otherwise.
                let t = plan.start + (n as f64 * full as f64 + done as f64) * unit;
                let h = units as f64 * unit;
                let Some(rejection) = self.attempt(plan, instances, t, h, units, full)? else {
                    if ended_by(instances).is_some() {
                        return Ok(());
                    }
                    done += units;
                    self.substeps += u64::from(units < full);
                    if self.may_grow() {
                        self.level = self.level.saturating_sub(1);
                    }
                    break;
                };
                self.rejected_steps += 1;
                self.restore(instances)?;
                if units == 1 {
                    return Err(self.below_min_step(rejection, instances, t, h, unit));
                }
                while (full >> self.level) > units / 2 {
                    self.level += 1;
                }
            }
        }
        Ok(())
    }

    /// Whether the next substep may be twice as long: always when only discards reject (they
    /// say nothing about the next step); with a tolerance only when the accepted estimate is
    /// at most 1/4, since for a smooth signal it grows like h^2 (|dy| ~ h, weight ~ h), so the
    /// doubled step is expected to pass instead of being rejected right away.
    fn may_grow(&self) -> bool {
        self.tolerance.is_none() || self.accepted_error <= 0.25
    }

    /// Saves every instance's state and the inputs' held values at a substep start.
    fn save(&mut self, stages: &[Stage], instances: &mut [Instance]) -> Result<()> {
        for (state, instance) in self.states.iter_mut().zip(instances.iter_mut()) {
            instance.update_state(state)?;
        }
        if self.tolerance.is_some() {
            for (held, w) in self.held.iter_mut().zip(&self.watched) {
                *held = written_value(&stages[w.stage], w.copy);
            }
        }
        Ok(())
    }

    /// Restores the instances the last attempt stepped.
    fn restore(&mut self, instances: &mut [Instance]) -> Result<()> {
        for (state, instance) in self
            .states
            .iter()
            .zip(instances.iter_mut())
            .take(self.stepped)
        {
            instance.set_state(state)?;
        }
        Ok(())
    }

    /// Steps every instance from `t` by `h`, then couples at `t + h`; the rejection, if any.
    fn attempt(
        &mut self,
        plan: &mut Plan,
        instances: &mut [Instance],
        t: f64,
        h: f64,
        units: u64,
        full: u64,
    ) -> Result<Option<Rejection>> {
        for (i, instance) in instances.iter_mut().enumerate() {
            // A discard that ends the run is no rejection: the run stops after this step.
            if instance.try_do_step(t, h)? == Status::Discard && instance.ended().is_none() {
                self.stepped = i + 1;
                return Ok(Some(Rejection::Discard(i)));
            }
        }
        self.stepped = instances.len();
        if ended_by(instances).is_some() {
            // No coupling: an instance that ended takes no more sets (the run's last row reads
            // the outputs, `record_end`).
            return Ok(None);
        }
        // The coupling the next step needs anyway; its reads are the outputs at t + h.
        couple(&mut plan.stages, instances)?;
        let Some(tol) = self.tolerance else {
            return Ok(None);
        };
        let fraction = units as f64 / full as f64;
        let (error, watched) = self.largest_coupling_error(&plan.stages, fraction, tol);
        self.accepted_error = error;
        Ok((error > 1.0).then_some(Rejection::Coupling { watched, error }))
    }

    /// The largest [`coupling_error`] over the watched connections and its index (a NaN
    /// counts as infinite, so that it is rejected).
    fn largest_coupling_error(&self, stages: &[Stage], fraction: f64, tol: f64) -> (f64, usize) {
        let mut largest = (0.0, 0);
        for (j, (w, &held)) in self.watched.iter().zip(&self.held).enumerate() {
            let now = written_value(&stages[w.stage], w.copy);
            let e = coupling_error(held, now, fraction, tol);
            let e = if e.is_nan() { f64::INFINITY } else { e };
            if e > largest.0 {
                largest = (e, j);
            }
        }
        largest
    }

    /// The error of a step rejected at the minimum step.
    #[cold]
    fn below_min_step(
        &self,
        rejection: Rejection,
        instances: &[Instance],
        t: f64,
        h: f64,
        min: f64,
    ) -> anyhow::Error {
        let cause = match rejection {
            Rejection::Discard(i) => {
                let log: Vec<String> = instances[i]
                    .recent_log()
                    .iter()
                    .map(|l| format!("\n  {l}"))
                    .collect();
                format!(
                    "instance '{}' returned fmi2Discard for fmi2DoStep; FMU log (most recent \
                     last):{}",
                    instances[i].name(),
                    log.concat()
                )
            }
            Rejection::Coupling { watched, error } => format!(
                "the coupling error estimate of {} is {error:.3} (> 1 at tolerance {})",
                self.names[watched],
                self.tolerance.unwrap_or_default()
            ),
        };
        anyhow::anyhow!(
            "step from t = {t} s with step {h} s rejected at the minimum step ({min} s): {cause}"
        )
    }
}

/// The value the stage last set on the input of its copy `copy` (a Real connection).
fn written_value(stage: &Stage, copy: usize) -> f64 {
    let c = &stage.copies[copy];
    stage.writes[c.to].real[c.to_slot.index]
}

/// The coupling-error estimate of one connection over a substep that is `fraction` of the
/// macro step: its input was held at `held` (the source's output at the substep start) while
/// the output moved to `now` at the substep end. The zero-order hold's error is then
/// `|now - held|` (Schierz, Arnold & Clauss 2012: the difference between the extrapolated
/// input and the output it stood for), weighted by the fraction of the macro step it acts on
/// and measured against `atol + rtol * max(|held|, |now|)` with `atol = rtol = tol`. Over a
/// full macro step (`fraction` 1) this is the plain criterion; the weight lets a jump (which
/// no step size makes smaller) pass once it acts only over a short substep.
pub fn coupling_error(held: f64, now: f64, fraction: f64, tol: f64) -> f64 {
    fraction * (now - held).abs() / (tol + tol * held.abs().max(now.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_round_the_minimum_step_down_to_a_power_of_two_fraction() {
        assert_eq!(substep_levels(0.1, None).unwrap(), 10);
        assert_eq!(substep_levels(0.1, Some(0.1)).unwrap(), 0);
        assert_eq!(substep_levels(0.1, Some(0.025)).unwrap(), 2);
        assert_eq!(substep_levels(0.1, Some(0.03)).unwrap(), 1);
        assert_eq!(substep_levels(1e-3, Some(1e-3 / 1024.0)).unwrap(), 10);
        assert!(substep_levels(0.1, Some(0.2)).is_err());
        assert!(substep_levels(0.1, Some(0.0)).is_err());
        assert!(substep_levels(0.1, Some(f64::NAN)).is_err());
        assert!(substep_levels(1.0, Some(1e-15)).is_err());
        assert_eq!(substep_levels(1.0, Some(0.5f64.powi(40))).unwrap(), 40);
    }

    fn gain_description(patch: Option<(&str, &str)>) -> ModelDescription {
        let mut xml = legsim_fmi2::description::model_description_xml::<legsim_test_models::Gain>();
        if let Some((from, to)) = patch {
            assert!(xml.contains(from), "{from} not in the description");
            xml = xml.replace(from, to);
        }
        ModelDescription::parse(&xml).unwrap()
    }

    #[test]
    fn components_without_fmu_state_or_variable_steps_are_refused() {
        assert_eq!(capability_problem("g", 2, &gain_description(None)), None);
        let fmi3 = capability_problem("g", 3, &gain_description(None)).unwrap();
        assert!(fmi3.contains("FMI 3.0"), "{fmi3}");
        let state = (
            "canGetAndSetFMUstate=\"true\"",
            "canGetAndSetFMUstate=\"false\"",
        );
        let e = capability_problem("g", 2, &gain_description(Some(state))).unwrap();
        assert!(
            e.contains("component g") && e.contains("canGetAndSetFMUstate"),
            "{e}"
        );
        let variable = (
            "canHandleVariableCommunicationStepSize=\"true\"",
            "canHandleVariableCommunicationStepSize=\"false\"",
        );
        let e = capability_problem("g", 2, &gain_description(Some(variable))).unwrap();
        assert!(e.contains("canHandleVariableCommunicationStepSize"), "{e}");
    }

    #[test]
    fn the_coupling_error_is_relative_and_weighted_by_the_substep() {
        assert_eq!(coupling_error(1.0, 1.0, 1.0, 1e-3), 0.0);
        // |dy| = 0.01 against 1e-3 * (1 + 2) = 3e-3.
        assert!((coupling_error(1.99, 2.0, 1.0, 1e-3) - 0.01 / 3e-3).abs() < 1e-9);
        assert!((coupling_error(1.99, 2.0, 0.25, 1e-3) - 0.25 * 0.01 / 3e-3).abs() < 1e-9);
        assert!(coupling_error(0.0, 0.0005, 1.0, 1e-3) < 1.0);
    }
}
