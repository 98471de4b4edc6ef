//! Constrained least-squares estimation of continuously varying joint impedance.
//!
//! Minimises `|tau_data - tau|_2` over the equilibria `theta_eq` (one per gait section) and the
//! stance polynomials K, D of `tau = K(t) (theta - theta_eq(t)) + D(t) theta_dot` subject to
//! `K >= 0`, `D >= 0` on a dense grid over the whole cycle, an optional Lipschitz bound on the
//! model torque and bounds on `theta_eq` (the paper's section II, see `README.md`).
//!
//! For fixed equilibria the problem is a convex QP in the coefficients ([`qp`], Clarabel); the
//! few equilibria are found by a bounded deterministic global search ([`search`]).
#![forbid(unsafe_code)]

pub mod data;
pub mod model;
pub mod opensim;
pub mod output;
pub mod plot;
pub mod qp;
pub mod scientific;
pub mod search;
pub mod storage;
pub mod stride;

use std::time::Instant;

pub use data::{AngleUnit, DataError, GaitData, Joint, ReadOptions, ResultsTorque};
pub use model::{Impedance, Sections};

/// Highest polynomial order the controller's parameters (`k[0]..k[8]`) can carry.
pub const MAX_ORDER: usize = 8;

/// Interior section boundaries of the paper's equilibrium sets A-D.
pub fn paper_set_boundaries(set: &str) -> Option<Vec<f64>> {
    match set.to_ascii_uppercase().as_str() {
        "A" => Some(vec![0.13, 0.40, 0.63]),
        "B" => Some(vec![0.40, 0.63]),
        "C" => Some(vec![0.63]),
        "D" => Some(vec![]),
        _ => None,
    }
}

/// Estimation settings.
#[derive(Clone, Debug)]
pub struct Options {
    /// Interior section boundaries (strictly increasing in (0, 1)).
    pub boundaries: Vec<f64>,
    pub order_k: usize,
    pub order_d: usize,
    pub stance_end: f64,
    /// Bound on `|delta tau / delta t|` between consecutive samples, N.m per unit gait fraction.
    pub lipschitz: Option<f64>,
    pub theta_eq_bounds: (f64, f64),
    /// Fixed equilibria: solve only the QP.
    pub theta_eq: Option<Vec<f64>>,
    /// Fit only samples with `t < stance_end`; boundaries at or after it are dropped.
    pub stance_only: bool,
    /// Spacing of the K >= 0, D >= 0 grid over stance.
    pub grid_step: f64,
    /// Outer grid points per dimension (default from the number of sections).
    pub grid_points: Option<usize>,
    /// Grid points refined by the local search.
    pub starts: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            boundaries: vec![0.40, 0.63],
            order_k: 4,
            order_d: 4,
            stance_end: 0.63,
            lipschitz: None,
            theta_eq_bounds: DEFAULT_THETA_EQ_BOUNDS,
            theta_eq: None,
            stance_only: false,
            grid_step: 1e-3,
            grid_points: None,
            starts: 3,
        }
    }
}

/// Default equilibrium bounds, rad (+-30 degrees: covers the ankle's range in walking).
pub const DEFAULT_THETA_EQ_BOUNDS: (f64, f64) =
    (-std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_6);

/// Estimation failure.
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    #[error(transparent)]
    Data(#[from] DataError),
    #[error("invalid options: {0}")]
    Options(String),
    #[error("too few samples: {samples} fitted, need more than {needed} (the unknowns)")]
    TooFewSamples { samples: usize, needed: usize },
    #[error(
        "section {section} ({from}..{to}) contains no fitted sample: its equilibrium is undetermined"
    )]
    EmptySection { section: usize, from: f64, to: f64 },
    #[error("the QP solver did not converge: {0}")]
    Solver(String),
}

/// Goodness of fit of a parameter set on data.
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    /// `|tau_data - tau|_2`, N.m.
    pub cost: f64,
    /// `cost / sqrt(N)`, N.m.
    pub rmse: f64,
    /// `1 - SS_res / SS_tot`.
    pub r2: f64,
}

/// Fit statistics of `imp` on `data`.
pub fn evaluate(imp: &Impedance, data: &GaitData) -> Fit {
    let model: Vec<f64> = (0..data.len())
        .map(|i| imp.torque(data.t[i], data.theta[i], data.theta_dot[i]))
        .collect();
    fit_statistics(&model, &data.tau)
}

fn fit_statistics(model: &[f64], tau: &[f64]) -> Fit {
    let n = tau.len() as f64;
    let ss_res: f64 = model.iter().zip(tau).map(|(m, t)| (m - t).powi(2)).sum();
    let mean = tau.iter().sum::<f64>() / n;
    let ss_tot: f64 = tau.iter().map(|t| (t - mean).powi(2)).sum();
    Fit {
        cost: ss_res.sqrt(),
        rmse: (ss_res / n).sqrt(),
        r2: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            f64::NAN
        },
    }
}

/// Smallest K and D on a grid of the given spacing over the whole cycle.
pub fn impedance_minima(imp: &Impedance, step: f64) -> (f64, f64) {
    let n = (1.0 / step).round() as usize;
    (0..=n)
        .map(|i| i as f64 * step)
        .chain([imp.stance_end])
        .fold((f64::INFINITY, f64::INFINITY), |(k, d), t| {
            (k.min(imp.stiffness(t)), d.min(imp.damping(t)))
        })
}

/// The estimate and how it was obtained.
#[derive(Clone, Debug)]
pub struct Estimate {
    pub impedance: Impedance,
    pub fit: Fit,
    /// Clarabel status of the final QP.
    pub status: String,
    /// Interior-point iterations of the final QP.
    pub iterations: u32,
    /// QPs solved in total (outer search included).
    pub qp_solves: usize,
    /// Smallest K and D on a 1e-3 grid over the cycle.
    pub k_min: f64,
    pub d_min: f64,
    /// The samples fitted and the model torque there.
    pub data: GaitData,
    pub tau_fit: Vec<f64>,
    pub elapsed_s: f64,
    pub options: Options,
    /// What the answer's constraints hold, not the data: each `theta_eq[i]` searched and found
    /// on its bound (`--theta-eq-bounds`), and K or D reaching 0 where positivity holds it (as
    /// scipy's `active_mask` and MATLAB's `lambda` say of theirs). Empty: nothing on a bound.
    pub at_bounds: Vec<String>,
    /// The stance means of K (N.m/rad) and D (N.m.s/rad) and their standard errors
    /// ([`qp::QpProblem::stance_mean_errors`]); `None` with too few samples.
    pub stance_means: Option<StanceMeans>,
}

/// The stance means of the estimated K and D with their standard errors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StanceMeans {
    pub stiffness: f64,
    pub stiffness_se: f64,
    pub damping: f64,
    pub damping_se: f64,
}

impl StanceMeans {
    /// What the data leave unidentified: a mean whose standard error is as large as itself.
    pub fn unidentified(&self) -> Vec<String> {
        [
            ("K", self.stiffness, self.stiffness_se, "N.m/rad"),
            ("D", self.damping, self.damping_se, "N.m.s/rad"),
        ]
        .iter()
        .filter(|(_, v, se, _)| !(se.is_finite() && *se < v.abs()))
        .map(|(name, v, se, unit)| {
            format!(
                "{name}'s stance mean {v:.4} +- {se:.4} {unit} (1 SE, a lower bound): the data \
                 do not identify {name}"
            )
        })
        .collect()
    }
}

/// Distance from a bound (rad, or N.m/rad and N.m.s/rad for K and D's minima) at which a value
/// counts as on it: well below what the data resolve, well above the solver's tolerance.
pub const ON_BOUND: f64 = 1e-6;

/// The answer's values that are on their bounds ([`Estimate::at_bounds`]).
fn at_bounds(opts: &Options, theta_eq: &[f64], k_min: f64, d_min: f64) -> Vec<String> {
    let (lo, hi) = opts.theta_eq_bounds;
    let mut on = Vec::new();
    if opts.theta_eq.is_none() {
        for (i, &t) in theta_eq.iter().enumerate() {
            if (t - lo).abs() <= ON_BOUND || (t - hi).abs() <= ON_BOUND {
                let bound = if (t - lo).abs() <= ON_BOUND { lo } else { hi };
                on.push(format!(
                    "theta_eq[{i}] = {t:.4} rad, on its bound {bound:.4}"
                ));
            }
        }
    }
    for (name, min) in [("K", k_min), ("D", d_min)] {
        if min.abs() <= ON_BOUND {
            on.push(format!(
                "{name} reaches 0 (its positivity bound) within the cycle"
            ));
        }
    }
    on
}

/// The finest positivity grid step (`--grid-step`): the data are sampled at most every 1e-3
/// of the cycle, so finer grids only add constraints (and memory).
pub const MIN_GRID_STEP: f64 = 1e-4;

/// The largest `--lipschitz`, N.m per unit gait fraction: 100 N.m within 1e-4 of the cycle.
pub const MAX_LIPSCHITZ: f64 = 1e6;

/// Most outer-search grid points per equilibrium (`--grid-points`).
pub const MAX_GRID_POINTS: usize = 1000;

/// Most outer-search grid points in all (`grid_points ^ sections`), each one QP.
pub const MAX_SCAN_POINTS: usize = 100_000;

/// Estimate the impedance from one stride of data.
pub fn estimate(data: &GaitData, opts: &Options) -> Result<Estimate, EstimateError> {
    let started = Instant::now();
    let (fitted, sections) = prepare(data, opts)?;
    let problem = qp::QpProblem::new(
        &fitted,
        &sections,
        opts.order_k,
        opts.order_d,
        opts.stance_end,
        opts.grid_step,
        opts.lipschitz,
    );
    check_identifiable(&problem, &sections, &fitted)?;
    let (theta_eq, qp_solves) = match &opts.theta_eq {
        Some(fixed) => (fixed.clone(), 0),
        None => search_equilibria(&problem, sections.count(), opts)?,
    };
    let solution = problem.solve(&theta_eq);
    if !solution.converged() {
        return Err(EstimateError::Solver(format!("{:?}", solution.status)));
    }
    let impedance = Impedance {
        k: model::chebyshev_to_power(&solution.k_cheb, opts.stance_end),
        d: model::chebyshev_to_power(&solution.d_cheb, opts.stance_end),
        theta_eq,
        sections,
        stance_end: opts.stance_end,
    };
    let tau_fit: Vec<f64> = solution
        .residual
        .iter()
        .zip(&fitted.tau)
        .map(|(r, t)| r + t)
        .collect();
    let (k_min, d_min) = impedance_minima(&impedance, 1e-3);
    let at_bounds = at_bounds(opts, &impedance.theta_eq, k_min, d_min);
    let stance: Vec<f64> = fitted
        .t
        .iter()
        .copied()
        .filter(|&t| t < opts.stance_end)
        .collect();
    let mean = |f: &dyn Fn(f64) -> f64| {
        stance.iter().map(|&t| f(t)).sum::<f64>() / stance.len().max(1) as f64
    };
    let stance_means = problem
        .stance_mean_errors(&impedance.theta_eq, &solution.residual)
        .map(|(k_se, d_se)| StanceMeans {
            stiffness: mean(&|t| impedance.stiffness(t)),
            stiffness_se: k_se,
            damping: mean(&|t| impedance.damping(t)),
            damping_se: d_se,
        });
    Ok(Estimate {
        at_bounds,
        stance_means,
        fit: fit_statistics(&tau_fit, &fitted.tau),
        status: format!("{:?}", solution.status),
        iterations: solution.iterations,
        qp_solves: qp_solves + 1,
        k_min,
        d_min,
        impedance,
        data: fitted,
        tau_fit,
        elapsed_s: started.elapsed().as_secs_f64(),
        options: opts.clone(),
    })
}

/// Cost of orders `1..=max_order` (same order for K and D), other options as given.
pub fn order_sweep(
    data: &GaitData,
    opts: &Options,
    max_order: usize,
) -> Result<Vec<(usize, Estimate)>, EstimateError> {
    (1..=max_order)
        .map(|order| {
            let o = Options {
                order_k: order,
                order_d: order,
                ..opts.clone()
            };
            estimate(data, &o).map(|e| (order, e))
        })
        .collect()
}

/// The samples to fit and the sectioning, after validating the options.
fn prepare(data: &GaitData, opts: &Options) -> Result<(GaitData, Sections), EstimateError> {
    if !(opts.stance_end > 0.0 && opts.stance_end < 1.0) {
        return Err(EstimateError::Options(format!(
            "stance_end (--stance-end) {} must be in (0, 1)",
            opts.stance_end
        )));
    }
    if opts.order_k > MAX_ORDER || opts.order_d > MAX_ORDER {
        return Err(EstimateError::Options(format!(
            "polynomial orders (--order-k {}, --order-d {}) must be at most {MAX_ORDER} (the \
             controller's k[0..8])",
            opts.order_k, opts.order_d
        )));
    }
    if !(opts.grid_step >= MIN_GRID_STEP && opts.grid_step <= 0.05) {
        return Err(EstimateError::Options(format!(
            "positivity grid step (--grid-step) {:e} must be in [{MIN_GRID_STEP:e}, 0.05]: a \
             finer grid adds constraints, not accuracy, for data sampled at most every 1e-3",
            opts.grid_step
        )));
    }
    let (lo, hi) = opts.theta_eq_bounds;
    if !(lo < hi && lo.is_finite() && hi.is_finite()) {
        return Err(EstimateError::Options(format!(
            "theta_eq bounds (--theta-eq-bounds) {lo},{hi} must be finite with LO < HI"
        )));
    }
    if let Some(c) = opts.lipschitz
        && !(c > 0.0 && c <= MAX_LIPSCHITZ)
    {
        return Err(EstimateError::Options(format!(
            "Lipschitz constant (--lipschitz) {c} must be in (0, {MAX_LIPSCHITZ:e}] N.m per \
             unit gait fraction (a larger bound constrains nothing and stalls the solver)"
        )));
    }
    let (fitted, boundaries) = if opts.stance_only {
        let b: Vec<f64> = opts
            .boundaries
            .iter()
            .copied()
            .filter(|&b| b < opts.stance_end - 1e-12)
            .collect();
        (data.truncated(opts.stance_end), b)
    } else {
        (data.clone(), opts.boundaries.clone())
    };
    let sections = Sections::from_boundaries(&boundaries).map_err(EstimateError::Options)?;
    if let Some(points) = opts.grid_points {
        let scan = (points as f64).powi(sections.count() as i32);
        if points == 0 || points > MAX_GRID_POINTS || scan > MAX_SCAN_POINTS as f64 {
            return Err(EstimateError::Options(format!(
                "--grid-points {points} must be in 1..={MAX_GRID_POINTS} with at most \
                 {MAX_SCAN_POINTS} grid points in all ({points}^{} for {} sections)",
                sections.count(),
                sections.count()
            )));
        }
    }
    if let Some(fixed) = &opts.theta_eq
        && let Some((i, v)) = fixed
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && v.abs() <= std::f64::consts::PI))
    {
        return Err(EstimateError::Options(format!(
            "--theta-eq value {} of {} is {v}: every equilibrium angle must be a finite angle \
             in [-pi, pi] rad",
            i + 1,
            fixed.len()
        )));
    }
    if let Some(fixed) = &opts.theta_eq
        && fixed.len() != sections.count()
    {
        return Err(EstimateError::Options(format!(
            "--theta-eq has {} values for {} sections",
            fixed.len(),
            sections.count()
        )));
    }
    Ok((fitted, sections))
}

fn check_identifiable(
    problem: &qp::QpProblem,
    sections: &Sections,
    data: &GaitData,
) -> Result<(), EstimateError> {
    let needed = problem.n_unknowns() + sections.count();
    if data.len() <= needed {
        return Err(EstimateError::TooFewSamples {
            samples: data.len(),
            needed,
        });
    }
    let ends = sections.ends();
    for j in 0..sections.count() {
        if !data.t.iter().any(|&t| sections.index_of(t) == j) {
            return Err(EstimateError::EmptySection {
                section: j,
                from: if j == 0 { 0.0 } else { ends[j - 1] },
                to: ends[j],
            });
        }
    }
    Ok(())
}

fn search_equilibria(
    problem: &qp::QpProblem,
    dims: usize,
    opts: &Options,
) -> Result<(Vec<f64>, usize), EstimateError> {
    let settings = search::SearchOptions {
        lower: opts.theta_eq_bounds.0,
        upper: opts.theta_eq_bounds.1,
        grid_points: opts
            .grid_points
            .unwrap_or_else(|| search::default_grid_points(dims)),
        starts: opts.starts,
        max_iterations: 200,
    };
    let result = search::minimise(dims, &settings, |theta_eq, stage| {
        let accuracy = match stage {
            search::Stage::Scan => qp::Accuracy::Default,
            search::Stage::Refine => qp::Accuracy::Tight,
        };
        let s = problem.solve_to(theta_eq, accuracy);
        s.converged().then_some((s.value, s.gradient))
    })
    .ok_or_else(|| EstimateError::Solver("no grid point gave a converged QP".into()))?;
    Ok((result.x, result.evaluations))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_on_their_bounds_are_named() {
        let opts = Options::default();
        let (lo, hi) = opts.theta_eq_bounds;
        let on = at_bounds(&opts, &[lo, 0.1, hi - 0.5 * ON_BOUND], 0.3, 0.0);
        assert_eq!(on.len(), 3, "{on:?}");
        assert!(on[0].starts_with("theta_eq[0]") && on[1].starts_with("theta_eq[2]"));
        assert!(on[2].starts_with("D reaches 0"));
        assert!(at_bounds(&opts, &[0.0, 0.1], 0.3, 0.2).is_empty());
        // Given equilibria are not estimated: none of them is reported.
        let fixed = Options {
            theta_eq: Some(vec![lo]),
            ..Options::default()
        };
        assert!(at_bounds(&fixed, &[lo], 0.3, 0.2).is_empty());
    }
}
