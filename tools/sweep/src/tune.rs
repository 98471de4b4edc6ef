//! `legsim tune`: derivative-free optimisation (Nelder-Mead, argmin) of chosen parameters of
//! an SSP system, within bounds, against a target gait.
//!
//! Every evaluation is one co-simulation analysed by the shared gait analysis
//! (`legsim_gait`); the target turns its mean gait cycle into a dimensionless objective:
//!
//! - [`Reference`]: the ensemble-mean ankle angle and applied torque against a reference gait
//!   (Winter's adult trial by default, its torque scaled by body mass to the subject):
//!   `J = w_a (RMSE_angle / range_angle)^2 + w_t (RMSE_torque / range_torque)^2`, the errors
//!   taken at the reference's own samples of the gait cycle, the ranges the reference's.
//! - [`Criterion`]: the paper's tuning criterion: enough dorsiflexion in mid stance and a foot
//!   that clears the belt in swing:
//!   `J = ((peak stance dorsiflexion - target) / 0.05 rad)^2 + (max(0, c_min - min swing
//!   clearance) / 0.01 m)^2`.
//!
//! Bounds: the simplex moves in coordinates scaled to the bounds (0..1 per parameter); a
//! vertex outside them is evaluated at the nearest point inside, plus a penalty growing with
//! the square of the distance, so the search comes back in and every reported point is inside
//! the bounds. A run that fails (an FMU error, no complete stride) costs [`FAILED_COST`], so
//! the simplex moves away from it. Evaluations are cached by parameter values.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use argmin::core::{CostFunction, Executor, State, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use legsim_cosim::RunOptions;
use legsim_cosim::params::ParamOverride;
use legsim_gait::GaitCycle;

use crate::stage::Staged;
use crate::sweep::{one_line, simulate};

/// The objective of a failed run: far above any reachable value.
pub const FAILED_COST: f64 = 1e6;
/// Weight of the squared distance outside the bounds (in bound-scaled units).
const OUT_OF_BOUNDS_WEIGHT: f64 = 1e3;
/// Size of the initial simplex's edges, as a fraction of each parameter's range.
const INITIAL_EDGE: f64 = 0.2;

/// Body mass of Winter's subject, kg (data/README.md).
pub const WINTER_BODY_MASS: f64 = 56.7;
/// Winter's stride, every third frame (data/winter2009_reference_every3.csv).
pub const WINTER_CSV: &str = include_str!("../../../data/winter2009_reference_every3.csv");

/// One tuned parameter: `NAME=LO:HI` or `NAME=LO:HI:START`.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// `INSTANCE.NAME` (or a system-level parameter), as `--param` takes it.
    pub name: String,
    pub lo: f64,
    pub hi: f64,
    /// Where the search starts (default: the middle of the bounds).
    pub start: Option<f64>,
}

/// Which bound a tuned value sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Lower,
    Upper,
}

impl Side {
    /// `lower` or `upper`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Lower => "lower",
            Side::Upper => "upper",
        }
    }
}

impl Bound {
    /// The bound `value` is on, within a millionth of the range: there the bound, not the
    /// objective, stopped the search (no interior optimum, whatever the solver says).
    pub fn active(&self, value: f64) -> Option<(Side, f64)> {
        let near = 1e-6 * (self.hi - self.lo);
        if (value - self.lo).abs() <= near {
            Some((Side::Lower, self.lo))
        } else if (value - self.hi).abs() <= near {
            Some((Side::Upper, self.hi))
        } else {
            None
        }
    }
}

impl FromStr for Bound {
    type Err = anyhow::Error;

    fn from_str(spec: &str) -> Result<Bound> {
        let (name, range) = spec
            .split_once('=')
            .with_context(|| format!("--tune {spec:?}: expected INSTANCE.NAME=LO:HI[:START]"))?;
        let name = name.trim();
        if name.is_empty() {
            bail!("--tune {spec:?}: empty parameter name");
        }
        let numbers = range
            .split(':')
            .map(|t| {
                t.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .with_context(|| format!("--tune {spec:?}: {t:?} is not a finite number"))
            })
            .collect::<Result<Vec<f64>>>()?;
        let (lo, hi, start) = match numbers.as_slice() {
            [lo, hi] => (*lo, *hi, None),
            [lo, hi, start] => (*lo, *hi, Some(*start)),
            _ => bail!("--tune {spec:?}: expected LO:HI or LO:HI:START"),
        };
        if hi <= lo {
            bail!("--tune {spec:?}: HI must be above LO");
        }
        if let Some(s) = start
            && !(lo..=hi).contains(&s)
        {
            bail!("--tune {spec:?}: START {s} is outside {lo}..{hi}");
        }
        Ok(Bound {
            name: name.to_string(),
            lo,
            hi,
            start,
        })
    }
}

impl Bound {
    fn unit_of(&self, x: f64) -> f64 {
        (x - self.lo) / (self.hi - self.lo)
    }

    fn param_at(&self, u: f64) -> f64 {
        self.lo + u.clamp(0.0, 1.0) * (self.hi - self.lo)
    }
}

/// A reference gait: ankle angle (rad, dorsiflexion +) and torque (N.m, plantarflexor +) at
/// percents of the gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub percent: Vec<f64>,
    pub angle_rad: Vec<f64>,
    pub torque_nm: Vec<f64>,
    pub weight_angle: f64,
    pub weight_torque: f64,
}

impl Reference {
    /// Winter's trial (embedded), torque scaled from his 56.7 kg subject to `body_mass`.
    pub fn winter(body_mass: f64) -> Result<Reference> {
        Reference::from_winter_csv(WINTER_CSV.as_bytes(), WINTER_BODY_MASS, body_mass)
    }

    /// A CSV in the layout of data/winter2009_reference_every3.csv: `stride_percent`,
    /// `ankle_deg` (dorsiflexion +) and `ankle_moment_on_foot_Nm` (the moment on the foot,
    /// plantarflexor negative) of a subject of `source_mass` kg, scaled to `body_mass`.
    pub fn from_winter_csv(
        reader: impl std::io::Read,
        source_mass: f64,
        body_mass: f64,
    ) -> Result<Reference> {
        if !(source_mass > 0.0 && body_mass > 0.0) {
            bail!("body masses must be positive");
        }
        let table = legsim_gait::Table::from_csv(reader)?;
        use legsim_gait::Columns;
        let percent = table.require("stride_percent")?.to_vec();
        let angle_rad = table
            .require("ankle_deg")?
            .iter()
            .map(|d| d.to_radians())
            .collect();
        let scale = body_mass / source_mass;
        let torque_nm = table
            .require("ankle_moment_on_foot_Nm")?
            .iter()
            .map(|m| -m * scale)
            .collect();
        if percent.len() < 2 || percent.iter().any(|p| !(0.0..=100.0).contains(p)) {
            bail!("the reference needs at least two samples with stride_percent in 0..100");
        }
        Ok(Reference {
            percent,
            angle_rad,
            torque_nm,
            weight_angle: 1.0,
            weight_torque: 1.0,
        })
    }

    fn range(values: &[f64]) -> f64 {
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        (max - min).max(f64::MIN_POSITIVE)
    }

    fn rmse(&self, curve: &legsim_gait::Curve, reference: &[f64]) -> f64 {
        let sum: f64 = self
            .percent
            .iter()
            .zip(reference)
            .map(|(&p, &r)| (curve.at(p) - r).powi(2))
            .sum();
        (sum / self.percent.len() as f64).sqrt()
    }
}

/// The paper's criterion: peak stance dorsiflexion near a target, swing clearance at least a
/// minimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    pub dorsiflexion_rad: f64,
    pub clearance_m: f64,
}

/// What the objective compares a run's gait cycle with.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    Reference(Reference),
    Criterion(Criterion),
}

impl Target {
    /// Names of the terms [`Target::evaluate`] reports besides the objective.
    pub fn term_names(&self) -> &'static [&'static str] {
        match self {
            Target::Reference(_) => &["rmse_angle_rad", "rmse_torque_nm"],
            Target::Criterion(_) => &["peak_stance_dorsiflexion_rad", "min_swing_foot_clearance_m"],
        }
    }

    /// `(objective, terms)` of an analysed run.
    pub fn evaluate(&self, cycle: &GaitCycle) -> Result<(f64, Vec<f64>)> {
        match self {
            Target::Reference(r) => {
                let ea = r.rmse(&cycle.angle, &r.angle_rad);
                let et = r.rmse(&cycle.torque, &r.torque_nm);
                let j = r.weight_angle * (ea / Reference::range(&r.angle_rad)).powi(2)
                    + r.weight_torque * (et / Reference::range(&r.torque_nm)).powi(2);
                Ok((j, vec![ea, et]))
            }
            Target::Criterion(c) => {
                let df = crate::Metric::PeakStanceDorsiflexion.value(cycle)?;
                let clearance = crate::Metric::MinSwingFootClearance.value(cycle)?;
                let j = ((df - c.dorsiflexion_rad) / 0.05).powi(2)
                    + ((c.clearance_m - clearance).max(0.0) / 0.01).powi(2);
                Ok((j, vec![df, clearance]))
            }
        }
    }
}

/// A tuning problem.
#[derive(Debug, Clone)]
pub struct Tune {
    /// An `.ssp` archive, an unpacked SSP directory or a `SystemStructure.ssd`.
    pub system: PathBuf,
    pub bounds: Vec<Bound>,
    pub target: Target,
    /// What every run shares (stop time, step, parameter set, fixed `params`).
    pub base: RunOptions,
    /// Complete strides, counted from the end, the analysis averages over.
    pub average_last: usize,
    /// Nelder-Mead iterations at most.
    pub max_iters: u64,
    /// Stop when the standard deviation of the simplex's objective values falls below this.
    pub tolerance: f64,
    /// Show a progress line (only when stderr is a terminal).
    pub progress: bool,
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// 0-based, in evaluation order.
    pub index: usize,
    /// The parameter values (inside the bounds), in `--tune` order.
    pub params: Vec<f64>,
    pub objective: f64,
    /// The target's terms (NaN for a failed run).
    pub terms: Vec<f64>,
    /// `None` for ok, the error on one line otherwise.
    pub error: Option<String>,
}

/// What [`Tune::run`] found.
#[derive(Debug, Clone)]
pub struct TuneReport {
    pub best: Evaluation,
    /// Every simulated evaluation, in order.
    pub history: Vec<Evaluation>,
    pub iterations: u64,
    /// Why the search stopped.
    pub termination: String,
    pub elapsed: Duration,
}

/// Sees every new evaluation as it finishes.
pub type Sink<'s> = &'s mut dyn FnMut(&Evaluation) -> Result<()>;

struct Problem<'a, 's> {
    tune: &'a Tune,
    staged: &'a Staged,
    cache: &'a Mutex<HashMap<Vec<u64>, f64>>,
    history: &'a Mutex<Vec<Evaluation>>,
    sink: &'a Mutex<Option<Sink<'s>>>,
    bar: &'a indicatif::ProgressBar,
}

impl Problem<'_, '_> {
    fn evaluate(&self, params: &[f64]) -> Result<f64> {
        let key: Vec<u64> = params.iter().map(|v| v.to_bits()).collect();
        if let Some(&j) = self
            .cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return Ok(j);
        }
        let mut options = self.tune.base.clone();
        let point: Vec<ParamOverride> = self
            .tune
            .bounds
            .iter()
            .zip(params)
            .map(|(b, &v)| ParamOverride::new(&b.name, crate::grid::value_text(v)))
            .collect();
        options.params.extend(point.iter().cloned());
        let point: Vec<&str> = point.iter().map(ParamOverride::as_str).collect();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            // The point in the error: its values come from the --tune bounds the user typed.
            let cycle = simulate(self.staged.package(0), &options, self.tune.average_last)
                .with_context(|| format!("--tune point {}", point.join(" ")))?;
            self.tune.target.evaluate(&cycle)
        }))
        .unwrap_or_else(|p| {
            Err(anyhow::anyhow!(
                "the run panicked: {}",
                crate::sweep::panic_text(&p)
            ))
        });
        let n = self.tune.target.term_names().len();
        let mut history = self.history.lock().unwrap_or_else(|e| e.into_inner());
        let evaluation = match outcome {
            Ok((objective, terms)) if objective.is_finite() => Evaluation {
                index: history.len(),
                params: params.to_vec(),
                objective,
                terms,
                error: None,
            },
            Ok((objective, _)) => Evaluation {
                index: history.len(),
                params: params.to_vec(),
                objective: FAILED_COST,
                terms: vec![f64::NAN; n],
                error: Some(format!("the objective is {objective}")),
            },
            Err(e) => Evaluation {
                index: history.len(),
                params: params.to_vec(),
                objective: FAILED_COST,
                terms: vec![f64::NAN; n],
                error: Some(one_line(&e)),
            },
        };
        if let Some(sink) = self.sink.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            sink(&evaluation)?;
        }
        let best = history
            .iter()
            .map(|e| e.objective)
            .fold(evaluation.objective, f64::min);
        self.bar.set_message(format!(
            "{} evaluations, best objective {best:.5}",
            history.len() + 1
        ));
        self.bar.tick();
        let j = evaluation.objective;
        history.push(evaluation);
        self.cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, j);
        Ok(j)
    }
}

impl CostFunction for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let outside: f64 = u.iter().map(|&v| (v - v.clamp(0.0, 1.0)).powi(2)).sum();
        let params: Vec<f64> = self
            .tune
            .bounds
            .iter()
            .zip(u)
            .map(|(b, &v)| b.param_at(v))
            .collect();
        Ok(self.evaluate(&params)? + OUT_OF_BOUNDS_WEIGHT * outside)
    }
}

impl Tune {
    fn check(&self) -> Result<()> {
        if self.bounds.is_empty() {
            bail!("no --tune parameter");
        }
        for (i, b) in self.bounds.iter().enumerate() {
            if self.bounds[..i].iter().any(|o| o.name == b.name) {
                bail!("--tune {}: the parameter is tuned twice", b.name);
            }
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            bail!(
                "--tolerance {}: must be finite and >= 0 (0: stop only at --max-iters)",
                self.tolerance
            );
        }
        Ok(())
    }

    /// The initial simplex in bound-scaled coordinates: the start and one vertex per
    /// parameter, moved by a fifth of its range (inwards).
    pub fn initial_simplex(&self) -> Vec<Vec<f64>> {
        let start: Vec<f64> = self
            .bounds
            .iter()
            .map(|b| b.start.map_or(0.5, |s| b.unit_of(s)))
            .collect();
        let mut simplex = vec![start.clone()];
        for i in 0..start.len() {
            let mut v = start.clone();
            v[i] = if v[i] + INITIAL_EDGE <= 1.0 {
                v[i] + INITIAL_EDGE
            } else {
                v[i] - INITIAL_EDGE
            };
            simplex.push(v);
        }
        simplex
    }

    /// Runs the search; `sink` sees every new evaluation as it finishes (to write the history
    /// as it goes). Errors for what stops the whole search (the system cannot be opened, the
    /// sink fails, bad bounds); failed runs are recorded and the search goes on.
    pub fn run(&self, sink: Option<Sink<'_>>) -> Result<TuneReport> {
        self.check()?;
        let started = Instant::now();
        let staged = Staged::new(&self.system, 1)
            .with_context(|| format!("cannot open the system {}", self.system.display()))?;
        let bar = if self.progress && std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new_spinner();
            bar.set_style(
                indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
            );
            bar
        } else {
            indicatif::ProgressBar::hidden()
        };
        let cache = Mutex::new(HashMap::new());
        let history = Mutex::new(Vec::new());
        let sink = Mutex::new(sink);
        let problem = Problem {
            tune: self,
            staged: &staged,
            cache: &cache,
            history: &history,
            sink: &sink,
            bar: &bar,
        };
        let (iterations, termination) = if self.max_iters == 0 {
            // As the help says: the start alone (Nelder-Mead's initialisation would evaluate
            // the whole starting simplex and could report a vertex as the result).
            problem
                .cost(&self.initial_simplex()[0])
                .map_err(|e| anyhow::anyhow!("{e:#}"))
                .context("the start's evaluation")?;
            (
                0,
                "--max-iters 0: the start evaluated, no search".to_string(),
            )
        } else {
            let solver = NelderMead::new(self.initial_simplex())
                .with_sd_tolerance(self.tolerance)
                .context("Nelder-Mead settings")?;
            let result = Executor::new(problem, solver)
                .configure(|state| state.max_iters(self.max_iters))
                .run()
                .map_err(|e| anyhow::anyhow!("{e:#}"))
                .context("the search stopped")?;
            let state = result.state();
            let termination = match state.get_termination_status() {
                TerminationStatus::Terminated(reason) => reason.text().to_string(),
                TerminationStatus::NotTerminated => "not terminated".to_string(),
            };
            (state.get_iter(), termination)
        };
        bar.finish_and_clear();
        let history = history.into_inner().unwrap_or_else(|e| e.into_inner());
        let best = history
            .iter()
            .filter(|e| e.error.is_none())
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
            .or_else(|| history.first())
            .cloned()
            .context("no evaluation was made")?;
        Ok(TuneReport {
            best,
            history,
            iterations,
            termination,
            elapsed: started.elapsed(),
        })
    }
}

/// The header of `history.csv`: `eval`, the tuned parameters, `objective`, the target's terms,
/// `best_objective` (best so far), `status`, `error`.
pub fn history_header(tune: &Tune) -> Vec<String> {
    std::iter::once("eval".to_string())
        .chain(tune.bounds.iter().map(|b| b.name.clone()))
        .chain(std::iter::once("objective".to_string()))
        .chain(tune.target.term_names().iter().map(|s| s.to_string()))
        .chain(
            ["best_objective", "status", "error"]
                .iter()
                .map(|s| s.to_string()),
        )
        .collect()
}

/// One `history.csv` record; `best` is the best objective so far.
pub fn history_record(e: &Evaluation, best: f64) -> Vec<String> {
    let number = |v: f64| {
        if v.is_nan() {
            String::new()
        } else {
            v.to_string()
        }
    };
    std::iter::once(e.index.to_string())
        .chain(e.params.iter().map(|v| v.to_string()))
        .chain(std::iter::once(e.objective.to_string()))
        .chain(e.terms.iter().map(|&v| number(v)))
        .chain(std::iter::once(best.to_string()))
        .chain([
            if e.error.is_none() { "ok" } else { "failed" }.to_string(),
            e.error.clone().unwrap_or_default(),
        ])
        .collect()
}

/// Writes `history.csv` as the evaluations come: returns the sink for [`Tune::run`].
pub fn history_writer(
    tune: &Tune,
    path: &Path,
) -> Result<impl FnMut(&Evaluation) -> Result<()> + use<>> {
    let mut writer = csv::Writer::from_path(path)
        .with_context(|| format!("cannot create {}", path.display()))?;
    writer.write_record(history_header(tune))?;
    writer.flush()?;
    let mut best = f64::INFINITY;
    let path = path.to_path_buf();
    Ok(move |e: &Evaluation| {
        best = best.min(e.objective);
        writer.write_record(history_record(e, best))?;
        writer
            .flush()
            .with_context(|| format!("writing {}", path.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_parse_and_refuse() {
        let b: Bound = "controller.alpha=0.5:1.5".parse().unwrap();
        assert_eq!((b.lo, b.hi, b.start), (0.5, 1.5, None));
        let b: Bound = "controller.alpha=0.5:1.5:1".parse().unwrap();
        assert_eq!(b.start, Some(1.0));
        for bad in ["a", "a=1", "a=2:1", "a=0:1:2", "=0:1", "a=x:1", "a=0:inf"] {
            assert!(bad.parse::<Bound>().is_err(), "{bad}");
        }
        assert!((b.param_at(0.25) - 0.75).abs() < 1e-12);
        assert_eq!(b.param_at(-3.0), 0.5);
        assert_eq!(b.unit_of(1.5), 1.0);
    }

    #[test]
    fn winter_is_scaled_to_the_subject() {
        let r = Reference::winter(WINTER_BODY_MASS).unwrap();
        assert_eq!(r.percent[0], 0.0);
        assert!(r.percent.len() > 20);
        // Peak plantarflexor moment of Winter's trial: ~ 1.6 N.m/kg at ~ 50 %.
        let peak = r.torque_nm.iter().copied().fold(f64::MIN, f64::max);
        assert!((70.0..110.0).contains(&peak), "{peak}");
        let heavier = Reference::winter(2.0 * WINTER_BODY_MASS).unwrap();
        let peak2 = heavier.torque_nm.iter().copied().fold(f64::MIN, f64::max);
        assert!((peak2 - 2.0 * peak).abs() < 1e-9);
        assert_eq!(r.angle_rad, heavier.angle_rad);
    }

    fn cycle_of(reference: &Reference) -> GaitCycle {
        let curve = |values: &[f64]| {
            let mean: Vec<f64> = (0..legsim_gait::POINTS)
                .map(|k| legsim_gait::interpolate(&reference.percent, values, k as f64))
                .collect();
            legsim_gait::Curve {
                sd: vec![0.0; mean.len()],
                mean,
            }
        };
        GaitCycle {
            strides_complete: 1,
            strides_used: 1,
            stride_duration: 1.0,
            angle: curve(&reference.angle_rad),
            torque: curve(&reference.torque_nm),
            power: curve(&reference.torque_nm),
            commanded_torque: None,
            heel_force: None,
            controller_phase: None,
            foot_clearance: Some(curve(&vec![0.02; reference.percent.len()])),
        }
    }

    #[test]
    fn the_reference_itself_scores_zero_and_a_shift_does_not() {
        let r = Reference::winter(68.0).unwrap();
        let target = Target::Reference(r.clone());
        let (j, terms) = target.evaluate(&cycle_of(&r)).unwrap();
        assert!(
            j < 1e-20 && terms.iter().all(|t| t.abs() < 1e-9),
            "{j} {terms:?}"
        );
        let mut shifted = r.clone();
        shifted.angle_rad.iter_mut().for_each(|a| *a += 0.1);
        let (j, terms) = target.evaluate(&cycle_of(&shifted)).unwrap();
        assert!((terms[0] - 0.1).abs() < 1e-9, "{terms:?}");
        assert!(j > 0.01, "{j}");
    }

    #[test]
    fn the_criterion_wants_dorsiflexion_and_clearance() {
        let r = Reference::winter(68.0).unwrap();
        let cycle = cycle_of(&r);
        let df = cycle.angle.max_over(0, 63);
        let ok = Target::Criterion(Criterion {
            dorsiflexion_rad: df,
            clearance_m: 0.01,
        });
        assert!(ok.evaluate(&cycle).unwrap().0 < 1e-20);
        let high = Target::Criterion(Criterion {
            dorsiflexion_rad: df + 0.05,
            clearance_m: 0.03,
        });
        let (j, terms) = high.evaluate(&cycle).unwrap();
        assert!((j - 2.0).abs() < 1e-9, "{j} {terms:?}");
    }
}
