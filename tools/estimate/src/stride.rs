//! One stride of joint data, what every gait data reader produces (the CSV formats' and
//! OpenSim's): [`GaitData`] of a [`Joint`], the readers' one error ([`DataError`]), and the
//! periodic derivative that gives a stride's angular velocity. It uses no reader, so the
//! readers share it without using each other.

/// Joint whose impedance is estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Joint {
    Ankle,
    Knee,
}

impl Joint {
    pub fn name(self) -> &'static str {
        match self {
            Joint::Ankle => "ankle",
            Joint::Knee => "knee",
        }
    }
}

/// One stride of joint data in SI units.
#[derive(Clone, Debug, Default)]
pub struct GaitData {
    pub t: Vec<f64>,
    pub theta: Vec<f64>,
    pub theta_dot: Vec<f64>,
    pub tau: Vec<f64>,
    /// Detected format: `generic`, `winter2009` or `schwartz2008`.
    pub format: String,
    /// Stride period used for differentiation (None if the velocity was given).
    pub stride_period: Option<f64>,
    /// Where the stride period came from.
    pub stride_period_source: String,
    /// What `tau` is and where it came from (the column or formula).
    pub torque_source: String,
}

impl GaitData {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Keep only the samples with `t < t_end` (stance-only fits).
    pub fn truncated(&self, t_end: f64) -> GaitData {
        let keep: Vec<usize> = (0..self.len()).filter(|&i| self.t[i] < t_end).collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        GaitData {
            t: pick(&self.t),
            theta: pick(&self.theta),
            theta_dot: pick(&self.theta_dot),
            tau: pick(&self.tau),
            format: self.format.clone(),
            stride_period: self.stride_period,
            stride_period_source: self.stride_period_source.clone(),
            torque_source: self.torque_source.clone(),
        }
    }
}

/// A data problem, located by CSV line and column where possible.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("CSV error: {0}")]
    Csv(#[from] csv::Error),
    #[error("missing column `{column}` (header has: {header})")]
    MissingColumn { column: String, header: String },
    #[error("line {line}, column `{column}`: cannot parse {value:?} as a number")]
    Parse {
        line: u64,
        column: String,
        value: String,
    },
    #[error("line {line}, column `{column}`: value is not finite ({value})")]
    NotFinite {
        line: u64,
        column: String,
        value: f64,
    },
    #[error("line {line}, column `{column}`: {message}")]
    Invalid {
        line: u64,
        column: String,
        message: String,
    },
    #[error("{0}")]
    Other(String),
}

/// Time derivative of a signal sampled over one stride: the second-order three-point formula
/// for uneven spacing, wrapping around the stride when the samples cover the whole cycle.
///
/// A final sample at `t = t_0 + 1` is the same instant of the next stride: it is excluded from
/// the stencils and gets the derivative of the first sample.
pub fn periodic_derivative(t: &[f64], y: &[f64], stride_period: f64) -> Vec<f64> {
    let n = t.len();
    if n < 3 {
        return vec![0.0; n];
    }
    let duplicate_end = (t[n - 1] - t[0] - 1.0).abs() < 1e-9;
    let m = if duplicate_end { n - 1 } else { n };
    let periodic = duplicate_end || covers_cycle(&t[..m]);
    let mut out = vec![0.0; n];
    for i in 0..m {
        let (prev, next) = neighbours(i, m, periodic);
        let (hm, hp) = match (prev, next) {
            (Some(p), Some(q)) => (wrapped(t[i] - t[p]), wrapped(t[q] - t[i])),
            (None, Some(q)) => {
                out[i] = (y[q] - y[i]) / (t[q] - t[i]) / stride_period;
                continue;
            }
            (Some(p), None) => {
                out[i] = (y[i] - y[p]) / (t[i] - t[p]) / stride_period;
                continue;
            }
            (None, None) => unreachable!("n >= 3"),
        };
        let (p, q) = (prev.unwrap(), next.unwrap());
        let d =
            (hm * hm * y[q] - hp * hp * y[p] + (hp * hp - hm * hm) * y[i]) / (hm * hp * (hm + hp));
        out[i] = d / stride_period;
    }
    if duplicate_end {
        out[n - 1] = out[0];
    }
    out
}

fn wrapped(dt: f64) -> f64 {
    if dt <= 0.0 { dt + 1.0 } else { dt }
}

fn neighbours(i: usize, m: usize, periodic: bool) -> (Option<usize>, Option<usize>) {
    if periodic {
        (Some((i + m - 1) % m), Some((i + 1) % m))
    } else {
        (i.checked_sub(1), (i + 1 < m).then_some(i + 1))
    }
}

/// Whether samples without a repeated end point still span the cycle: the wrap-around gap is no
/// wider than twice the typical spacing.
fn covers_cycle(t: &[f64]) -> bool {
    let m = t.len();
    let mut gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    let wrap_gap = 1.0 - t[m - 1] + t[0];
    wrap_gap <= 2.0 * median + 1e-12
}
