//! The inner problem: for fixed equilibria, the stiffness and damping coefficients minimising
//! the torque residual under K >= 0, D >= 0 on a dense grid (and the optional Lipschitz bound)
//! are the solution of a convex QP, solved with Clarabel.
//!
//! Variables y: the Chebyshev coefficients x of K and D times their column scale (the norm of
//! their column of the model matrix M) over the torque scale beta, so that `M~ = M diag(1/c)`
//! has unit columns. QP form: `min 1/2 y'(M~'M~)y - (M~'b~)'y` s.t. K, D >= 0 on the grid and
//! the Lipschitz rows; the Chebyshev basis and the column scaling keep `M~'M~` well conditioned.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};

use crate::model::{Sections, basis_row};
use crate::stride::GaitData;

/// Everything of the fixed-equilibrium QP that does not depend on the equilibria.
pub struct QpProblem {
    t: Vec<f64>,
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    tau: Vec<f64>,
    section_of: Vec<usize>,
    n_sections: usize,
    nk: usize,
    nd: usize,
    /// Basis rows at the samples (row-major, `nk` / `nd` per sample).
    sample_k: Vec<f64>,
    sample_d: Vec<f64>,
    /// Basis rows at the positivity grid (row-major).
    grid_k: Vec<f64>,
    grid_d: Vec<f64>,
    lipschitz: Option<f64>,
    tau_scale: f64,
    stance_end: f64,
}

/// The optimum of one fixed-equilibrium QP.
#[derive(Clone, Debug)]
pub struct QpSolution {
    /// Chebyshev coefficients of K and D (see [`crate::model::basis_row`]).
    pub k_cheb: Vec<f64>,
    pub d_cheb: Vec<f64>,
    /// Model minus data torque at each sample (N.m).
    pub residual: Vec<f64>,
    /// `1/2 |residual|^2`.
    pub value: f64,
    /// Derivative of `value` with respect to each equilibrium (envelope theorem).
    pub gradient: Vec<f64>,
    pub status: SolverStatus,
    pub iterations: u32,
}

impl QpSolution {
    pub fn converged(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
    }
}

/// Positivity grid: `0, step, 2 step, ...` below `stance_end`, plus `stance_end` itself (the
/// stance polynomial's limit at toe-off). Swing uses K(0), D(0), already on the grid.
pub fn positivity_grid(stance_end: f64, step: f64) -> Vec<f64> {
    let mut grid: Vec<f64> = (0..)
        .map(|i| i as f64 * step)
        .take_while(|&t| t < stance_end - 1e-12)
        .collect();
    grid.push(stance_end);
    grid
}

impl QpProblem {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        data: &GaitData,
        sections: &Sections,
        order_k: usize,
        order_d: usize,
        stance_end: f64,
        grid_step: f64,
        lipschitz: Option<f64>,
    ) -> Self {
        let (nk, nd) = (order_k + 1, order_d + 1);
        let basis_rows = |ts: &[f64], n: usize| {
            let mut out = vec![0.0; ts.len() * n];
            for (row, &t) in out.chunks_mut(n).zip(ts) {
                basis_row(t, stance_end, n - 1, row);
            }
            out
        };
        let grid = positivity_grid(stance_end, grid_step);
        let rms = (data.tau.iter().map(|v| v * v).sum::<f64>() / data.len() as f64).sqrt();
        Self {
            section_of: data.t.iter().map(|&t| sections.index_of(t)).collect(),
            n_sections: sections.count(),
            nk,
            nd,
            sample_k: basis_rows(&data.t, nk),
            sample_d: basis_rows(&data.t, nd),
            grid_k: basis_rows(&grid, nk),
            grid_d: basis_rows(&grid, nd),
            lipschitz,
            stance_end,
            tau_scale: if rms > 0.0 { rms } else { 1.0 },
            t: data.t.clone(),
            theta: data.theta.clone(),
            theta_dot: data.theta_dot.clone(),
            tau: data.tau.clone(),
        }
    }

    pub fn n_samples(&self) -> usize {
        self.t.len()
    }

    pub fn n_unknowns(&self) -> usize {
        self.nk + self.nd
    }

    /// The standard errors (N.m/rad, N.m.s/rad) of the stance means of K and D at the
    /// equilibria `theta_eq` with the fit's `residual`: the linear least squares' covariance
    /// `s^2 (M^T M)^+` (`s^2` the residual variance over `n - p` degrees of freedom, the
    /// pseudo-inverse for a rank-deficient design) on the mean of the basis rows over the stance
    /// samples. The positivity constraints and the equilibria are taken as fixed (an active
    /// constraint only narrows the answer), and the samples as independent (they are a mean
    /// cycle's, neighbours correlated), so these are lower bounds of the uncertainty: an error
    /// as large as the value itself says the data do not identify it.
    pub fn stance_mean_errors(&self, theta_eq: &[f64], residual: &[f64]) -> Option<(f64, f64)> {
        use nalgebra::{DMatrix, DVector};
        let (n, p) = (self.n_samples(), self.nk + self.nd);
        if n <= p {
            return None;
        }
        let m = DMatrix::from_row_slice(n, p, &self.model_matrix(theta_eq));
        let variance = residual.iter().map(|r| r * r).sum::<f64>() / (n - p) as f64;
        let normal = m.transpose() * &m;
        let tolerance = 1e-12 * normal.norm();
        let inverse = normal.pseudo_inverse(tolerance).ok()?;
        let stance: Vec<usize> = (0..n).filter(|&i| self.t[i] < self.stance_end).collect();
        if stance.is_empty() {
            return None;
        }
        let mean_row = |rows: &[f64], width: usize, offset: usize| {
            let mut c = DVector::zeros(p);
            for &i in &stance {
                for j in 0..width {
                    c[offset + j] += rows[i * width + j] / stance.len() as f64;
                }
            }
            c
        };
        let se = |c: DVector<f64>| (variance * (c.transpose() * &inverse * &c)[(0, 0)]).sqrt();
        Some((
            se(mean_row(&self.sample_k, self.nk, 0)),
            se(mean_row(&self.sample_d, self.nd, self.nk)),
        ))
    }

    /// Dense model matrix (row-major, `nk + nd` columns): tau = M x for Chebyshev coefficients x.
    fn model_matrix(&self, theta_eq: &[f64]) -> Vec<f64> {
        let n = self.nk + self.nd;
        let mut m = vec![0.0; self.n_samples() * n];
        for (i, row) in m.chunks_mut(n).enumerate() {
            let offset = self.theta[i] - theta_eq[self.section_of[i]];
            let bk = &self.sample_k[i * self.nk..(i + 1) * self.nk];
            let bd = &self.sample_d[i * self.nd..(i + 1) * self.nd];
            for (r, b) in row[..self.nk].iter_mut().zip(bk) {
                *r = b * offset;
            }
            for (r, b) in row[self.nk..].iter_mut().zip(bd) {
                *r = b * self.theta_dot[i];
            }
        }
        m
    }

    /// Solve the QP for the given equilibria (one per section) to tight tolerances.
    pub fn solve(&self, theta_eq: &[f64]) -> QpSolution {
        self.solve_to(theta_eq, Accuracy::Tight)
    }

    /// Solve the QP for the given equilibria (one per section).
    ///
    /// The positivity grid has ~10^3 rows but only a handful are ever active, and Clarabel's
    /// cost grows with the rows: the QP starts from a coarse subset of the grid and adds the
    /// grid points the optimum violates (local minima of K or D below zero) until it satisfies
    /// the whole grid. The result is the optimum of the full-grid QP: it is feasible for it and
    /// optimal for a relaxation of it.
    pub fn solve_to(&self, theta_eq: &[f64], accuracy: Accuracy) -> QpSolution {
        assert_eq!(theta_eq.len(), self.n_sections, "one theta_eq per section");
        let m = self.model_matrix(theta_eq);
        let mut working = WorkingSet {
            k: initial_subset(self.grid_k.len() / self.nk),
            d: initial_subset(self.grid_d.len() / self.nd),
        };
        let mut total_iterations = 0;
        loop {
            let mut sol = self.solve_subset(theta_eq, &m, &working, accuracy);
            total_iterations += sol.iterations;
            sol.iterations = total_iterations;
            let added_k = add_violations(&self.grid_k, self.nk, &sol.k_cheb, &mut working.k);
            let added_d = add_violations(&self.grid_d, self.nd, &sol.d_cheb, &mut working.d);
            if !sol.converged() || !(added_k || added_d) {
                return sol;
            }
        }
    }

    fn solve_subset(
        &self,
        theta_eq: &[f64],
        m: &[f64],
        working: &WorkingSet,
        accuracy: Accuracy,
    ) -> QpSolution {
        let n = self.nk + self.nd;
        let col_scale = column_norms(m, n);
        let beta = self.tau_scale;
        let lip = self.lipschitz_rows(m, n, &col_scale, beta);
        let (a, b, cones) = self.constraints(&col_scale, working, &lip);
        let (p, q) = normal_equations(m, n, &col_scale, &self.tau, beta);
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, accuracy.settings())
            .expect("well-formed QP data");
        solver.solve();
        let sol = &solver.solution;
        let x: Vec<f64> = (0..n).map(|j| beta * sol.x[j] / col_scale[j]).collect();
        let lip_duals = &sol.z[sol.z.len() - lip.rows.len()..];
        self.finish(
            theta_eq,
            m,
            x,
            &lip,
            lip_duals,
            beta,
            sol.status,
            sol.iterations,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        theta_eq: &[f64],
        m: &[f64],
        x: Vec<f64>,
        lip: &LipschitzRows,
        lip_duals: &[f64],
        beta: f64,
        status: SolverStatus,
        iterations: u32,
    ) -> QpSolution {
        let n = x.len();
        let residual: Vec<f64> = m
            .chunks(n)
            .zip(&self.tau)
            .map(|(row, tau)| dot(row, &x) - tau)
            .collect();
        let value = 0.5 * residual.iter().map(|r| r * r).sum::<f64>();
        let stiffness: Vec<f64> = (0..self.n_samples())
            .map(|i| {
                dot(
                    &self.sample_k[i * self.nk..(i + 1) * self.nk],
                    &x[..self.nk],
                )
            })
            .collect();
        let gradient = self.equilibrium_gradient(&residual, &stiffness, lip, lip_duals, beta);
        debug_assert_eq!(gradient.len(), theta_eq.len());
        QpSolution {
            k_cheb: x[..self.nk].to_vec(),
            d_cheb: x[self.nk..].to_vec(),
            residual,
            value,
            gradient,
            status,
            iterations,
        }
    }

    /// d value / d theta_eq_j at fixed coefficients and multipliers: the constraints on the
    /// coefficients do not depend on theta_eq except the Lipschitz rows, whose multipliers enter.
    fn equilibrium_gradient(
        &self,
        residual: &[f64],
        stiffness: &[f64],
        lip: &LipschitzRows,
        lip_duals: &[f64],
        beta: f64,
    ) -> Vec<f64> {
        let mut g = vec![0.0; self.n_sections];
        for i in 0..self.n_samples() {
            g[self.section_of[i]] -= residual[i] * stiffness[i];
        }
        for (row, &z) in lip.rows.iter().zip(lip_duals) {
            if z == 0.0 {
                continue;
            }
            let w = beta * z * row.scale * row.sign;
            let (l, next) = (row.sample, row.sample + 1);
            g[self.section_of[next]] -= w * stiffness[next];
            g[self.section_of[l]] += w * stiffness[l];
        }
        g
    }

    /// Lipschitz rows `sign * (M~_{l+1} - M~_l) y <= c dt_l / beta`, row-normalised.
    fn lipschitz_rows(&self, m: &[f64], n: usize, col_scale: &[f64], beta: f64) -> LipschitzRows {
        let mut rows = Vec::new();
        let Some(c) = self.lipschitz else {
            return LipschitzRows { rows };
        };
        for l in 0..self.n_samples().saturating_sub(1) {
            let delta: Vec<f64> = (0..n)
                .map(|j| (m[(l + 1) * n + j] - m[l * n + j]) / col_scale[j])
                .collect();
            let norm = dot(&delta, &delta).sqrt();
            let scale = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            let rhs = c * (self.t[l + 1] - self.t[l]) / beta * scale;
            for sign in [1.0, -1.0] {
                let coeffs = delta.iter().map(|d| sign * d * scale).collect();
                rows.push(LipschitzRow {
                    sample: l,
                    sign,
                    scale,
                    coeffs,
                    rhs,
                });
            }
        }
        LipschitzRows { rows }
    }

    /// Clarabel's `A y + s = b`, `s >= 0`: K >= 0 and D >= 0 at the working grid points, then
    /// the Lipschitz rows.
    fn constraints(
        &self,
        col_scale: &[f64],
        working: &WorkingSet,
        lip: &LipschitzRows,
    ) -> (CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
        let n = self.nk + self.nd;
        let (gk, gd) = (working.k.len(), working.d.len());
        let rows_k = scaled_grid_rows(&self.grid_k, self.nk, &working.k, &col_scale[..self.nk]);
        let rows_d = scaled_grid_rows(&self.grid_d, self.nd, &working.d, &col_scale[self.nk..]);
        let n_rows = gk + gd + lip.rows.len();
        let mut csc = CscBuilder::new(n_rows);
        for j in 0..n {
            if j < self.nk {
                for g in 0..gk {
                    csc.push(g, rows_k[g * self.nk + j]);
                }
            } else {
                let jd = j - self.nk;
                for g in 0..gd {
                    csc.push(gk + g, rows_d[g * self.nd + jd]);
                }
            }
            for (r, row) in lip.rows.iter().enumerate() {
                csc.push(gk + gd + r, row.coeffs[j]);
            }
            csc.end_column();
        }
        let mut b = vec![0.0; gk + gd];
        b.extend(lip.rows.iter().map(|r| r.rhs));
        let cones = vec![NonnegativeConeT(n_rows)];
        (csc.finish(), b, cones)
    }
}

struct LipschitzRow {
    sample: usize,
    sign: f64,
    scale: f64,
    coeffs: Vec<f64>,
    rhs: f64,
}

struct LipschitzRows {
    rows: Vec<LipschitzRow>,
}

/// Column-wise CSC assembly (rows pushed in increasing order within a column).
struct CscBuilder {
    n_rows: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    nzval: Vec<f64>,
}

impl CscBuilder {
    fn new(n_rows: usize) -> Self {
        Self {
            n_rows,
            colptr: vec![0],
            rowval: Vec::new(),
            nzval: Vec::new(),
        }
    }

    fn push(&mut self, row: usize, value: f64) {
        if value != 0.0 {
            self.rowval.push(row);
            self.nzval.push(value);
        }
    }

    fn end_column(&mut self) {
        self.colptr.push(self.rowval.len());
    }

    fn finish(self) -> CscMatrix<f64> {
        let n_cols = self.colptr.len() - 1;
        CscMatrix::new(self.n_rows, n_cols, self.colptr, self.rowval, self.nzval)
    }
}

/// The least-squares objective `1/2 |M~ y - b~|^2 = 1/2 y'Py + q'y + const` in the scaled
/// variables: `P = M~'M~` (dense upper triangle in CSC, n <= 18) and `q = -M~'b~`.
fn normal_equations(
    m: &[f64],
    n: usize,
    col_scale: &[f64],
    tau: &[f64],
    beta: f64,
) -> (CscMatrix<f64>, Vec<f64>) {
    let mut gram = vec![0.0; n * n];
    let mut q = vec![0.0; n];
    for (row, t) in m.chunks(n).zip(tau) {
        for j in 0..n {
            let mj = row[j] / col_scale[j];
            q[j] -= mj * t / beta;
            for i in 0..=j {
                gram[j * n + i] += row[i] / col_scale[i] * mj;
            }
        }
    }
    let mut csc = CscBuilder::new(n);
    for j in 0..n {
        for i in 0..=j {
            csc.push(i, gram[j * n + i]);
        }
        csc.end_column();
    }
    (csc.finish(), q)
}

/// Euclidean norm of each column, 1 for an all-zero column (its variable only meets constraints).
fn column_norms(m: &[f64], n: usize) -> Vec<f64> {
    let mut norms = vec![0.0; n];
    for row in m.chunks(n) {
        for (s, v) in norms.iter_mut().zip(row) {
            *s += v * v;
        }
    }
    norms
        .into_iter()
        .map(|s| if s > 0.0 { s.sqrt() } else { 1.0 })
        .collect()
}

/// Rows `-phi(t_g) / col_scale` of the working grid points, each scaled to unit norm (which does
/// not change the feasible set), row-major.
fn scaled_grid_rows(grid: &[f64], n: usize, working: &[usize], col_scale: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(working.len() * n);
    for &g in working {
        let row = &grid[g * n..(g + 1) * n];
        let norm = row
            .iter()
            .zip(col_scale)
            .map(|(b, c)| (b / c).powi(2))
            .sum::<f64>()
            .sqrt();
        out.extend(row.iter().zip(col_scale).map(|(b, c)| -b / c / norm));
    }
    out
}

/// Grid points (indices, sorted) whose positivity rows are in the QP.
struct WorkingSet {
    k: Vec<usize>,
    d: Vec<usize>,
}

/// About 25 evenly spread grid points, always including both ends of stance.
fn initial_subset(n_grid: usize) -> Vec<usize> {
    let stride = n_grid.div_ceil(24).max(1);
    let mut subset: Vec<usize> = (0..n_grid).step_by(stride).collect();
    if subset.last() != Some(&(n_grid - 1)) {
        subset.push(n_grid - 1);
    }
    subset
}

/// Add the grid points where the polynomial `coef` is negative; true if any. Adding the whole
/// negative window (not only its minimum) keeps the number of re-solves at one or two.
fn add_violations(grid: &[f64], n: usize, coef: &[f64], working: &mut Vec<usize>) -> bool {
    let values: Vec<f64> = grid.chunks(n).map(|row| dot(row, coef)).collect();
    let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // Rounding of the basis sums, not a modelling tolerance.
    let threshold = -1e-12 * scale;
    let before = working.len();
    for (g, &v) in values.iter().enumerate() {
        if v < threshold && working.binary_search(&g).is_err() {
            working.push(g);
        }
    }
    working.sort_unstable();
    working.len() > before
}

/// Interior-point tolerances: tight for the answer and the local search, Clarabel's defaults
/// for scanning the outer grid, where only the ranking of costs matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Accuracy {
    Tight,
    Default,
}

impl Accuracy {
    fn settings(self) -> clarabel::solver::DefaultSettings<f64> {
        let mut b = DefaultSettingsBuilder::default();
        b.verbose(false).max_iter(200);
        if self == Accuracy::Tight {
            b.tol_gap_abs(1e-12)
                .tol_gap_rel(1e-12)
                .tol_feas(1e-12)
                .tol_ktratio(1e-10);
        }
        b.build().expect("valid Clarabel settings")
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
