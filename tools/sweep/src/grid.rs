//! Grid axes `INSTANCE.NAME=LO:HI:STEP` and their cartesian product.
//!
//! Values of an axis are `LO + k*STEP` for k = 0, 1, ... up to the largest one that does not
//! exceed `HI` by more than a millionth of a step (so `0:1:0.1` ends at exactly 1); a value
//! within that tolerance of `HI` is `HI` itself, and every value is rounded to 12 significant
//! digits so that `0.1 + 2*0.1` prints as `0.3`. `NAME=V` is a one-value axis and
//! `NAME=V1,V2,...` lists values explicitly.
//!
//! Run order: the first axis varies slowest, the last fastest (row-major, like nested loops
//! in command-line order); run indices count from 0.

use anyhow::{Context, Result, bail};
use legsim_cosim::params::ParamOverride;

/// Relative tolerance (in steps) for including `HI`.
const HI_TOLERANCE: f64 = 1e-6;
/// More values than this on one axis is almost certainly a typo in STEP.
const MAX_AXIS_VALUES: usize = 1_000_000;

/// One swept parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// `INSTANCE.NAME` (or a system-level parameter name), as `--param` takes it.
    pub name: String,
    pub values: Vec<f64>,
}

fn tidy(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0; // no -0
    }
    format!("{v:.11e}").parse().unwrap_or(v)
}

fn number(text: &str, spec: &str) -> Result<f64> {
    let v: f64 = text
        .trim()
        .parse()
        .with_context(|| format!("--grid {spec:?}: {text:?} is not a number"))?;
    if !v.is_finite() {
        bail!("--grid {spec:?}: {text:?} is not finite");
    }
    Ok(v)
}

impl Axis {
    /// Parses `NAME=LO:HI:STEP`, `NAME=V` or `NAME=V1,V2,...`.
    pub fn parse(spec: &str) -> Result<Axis> {
        let (name, range) = spec
            .split_once('=')
            .with_context(|| format!("--grid {spec:?}: expected INSTANCE.NAME=LO:HI:STEP"))?;
        let name = name.trim();
        if name.is_empty() {
            bail!("--grid {spec:?}: empty parameter name");
        }
        let parts: Vec<&str> = range.split(':').collect();
        let values = match parts.as_slice() {
            [lo, hi, step] => {
                let (lo, hi, step) = (number(lo, spec)?, number(hi, spec)?, number(step, spec)?);
                Axis::range(lo, hi, step).with_context(|| format!("--grid {spec:?}"))?
            }
            [list] => list
                .split(',')
                .map(|v| number(v, spec))
                .collect::<Result<Vec<_>>>()?,
            _ => bail!("--grid {spec:?}: expected LO:HI:STEP, a value or a comma-separated list"),
        };
        Ok(Axis {
            name: name.to_string(),
            values,
        })
    }

    /// `lo, lo + step, ...` up to `hi` (inclusive within the tolerance).
    pub fn range(lo: f64, hi: f64, step: f64) -> Result<Vec<f64>> {
        if hi < lo {
            bail!("HI {hi} is below LO {lo}");
        }
        if hi == lo {
            return Ok(vec![tidy(lo)]);
        }
        if step <= 0.0 || step.is_nan() {
            bail!("STEP {step} must be positive");
        }
        let steps = ((hi - lo) / step + HI_TOLERANCE).floor();
        if steps >= MAX_AXIS_VALUES as f64 {
            bail!("more than {MAX_AXIS_VALUES} values");
        }
        let steps = steps as usize;
        Ok((0..=steps)
            .map(|k| {
                let v = lo + k as f64 * step;
                if (v - hi).abs() <= HI_TOLERANCE * step {
                    hi
                } else {
                    tidy(v)
                }
            })
            .collect())
    }
}

/// The cartesian product of the axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub axes: Vec<Axis>,
}

impl Grid {
    /// Parses every `--grid` spec; a parameter may appear only once.
    pub fn parse<S: AsRef<str>>(specs: &[S]) -> Result<Grid> {
        let axes = specs
            .iter()
            .map(|s| Axis::parse(s.as_ref()))
            .collect::<Result<Vec<_>>>()?;
        Grid::new(axes)
    }

    pub fn new(axes: Vec<Axis>) -> Result<Grid> {
        if axes.is_empty() {
            bail!("no --grid axis");
        }
        for (i, a) in axes.iter().enumerate() {
            if a.values.is_empty() {
                bail!("--grid {}: no values", a.name);
            }
            if axes[..i].iter().any(|b| b.name == a.name) {
                bail!("--grid {}: the parameter is swept twice", a.name);
            }
        }
        let grid = Grid { axes };
        grid.axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .context("the grid has too many runs")?;
        Ok(grid)
    }

    /// Number of runs (the product of the axis lengths).
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn names(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.name.clone()).collect()
    }

    /// The parameter values of run `index` (first axis slowest), or `None` past the end.
    pub fn point(&self, index: usize) -> Option<Vec<f64>> {
        if index >= self.len() {
            return None;
        }
        let mut rest = index;
        let mut values = vec![0.0; self.axes.len()];
        for (slot, axis) in values.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len();
            *slot = axis.values[rest % n];
            rest /= n;
        }
        Some(values)
    }

    /// `--param` overrides of run `index`.
    pub fn assignments(&self, index: usize) -> Option<Vec<ParamOverride>> {
        let values = self.point(index)?;
        Some(
            self.axes
                .iter()
                .zip(values)
                .map(|(a, v)| ParamOverride::new(&a.name, value_text(v)))
                .collect(),
        )
    }
}

/// `v` as a parameter value: as written (integers without a fraction, which Integer
/// parameters need), but in exponent form where that would run to hundreds of digits.
pub(crate) fn value_text(v: f64) -> String {
    let plain = v.to_string();
    if plain.len() > 24 {
        format!("{v:e}")
    } else {
        plain
    }
}
