//! `gait_cycle.png`: ankle angle, torque and power over the gait cycle, mean ± SD per set, the
//! layout of the paper's results figure; behind them the normative band (Schwartz et al. 2008,
//! mean ± SD of the speed group the report compares with, the kinetics times the body mass),
//! each set's measured foot-off (a short solid tick in its colour at the bottom of each panel)
//! and, dotted, the controller's own section ends and `stance_end` (the paper's phases, not
//! the simulated gait's events).

use std::path::Path;

use anyhow::{Result, anyhow};
use legsim_figure::png::Area;
use plotters::prelude::*;

use legsim_gait::normative::{AnkleQuantity, NormativeCurve, SpeedGroup, schwartz2008};
use legsim_gait::{Curve, GaitCycle, POINTS};

const FONT_FAMILY: &str = legsim_figure::font::FAMILY;
const SIZE: (u32, u32) = (1800, 600);
/// The controller's section ends (13 %, 40 %) and `stance_end` (63 %), in % of its phase.
const MARKERS: [f64; 3] = [13.0, 40.0, 63.0];

/// One set's curves as the figure draws them.
pub struct Series<'a> {
    /// The set's name, in the legend.
    pub set: &'a str,
    /// Its analysed gait cycle.
    pub cycle: &'a GaitCycle,
    /// Its measured foot-off (% of the gait cycle), if known.
    pub foot_off: Option<f64>,
}

/// The normative gait drawn behind the sets: its speed group and the body mass its kinetics
/// (per kg) are scaled by.
#[derive(Debug, Clone, Copy)]
pub struct Normative {
    /// The speed group (the report's: matched to the belt speed, or the plant's pattern).
    pub group: SpeedGroup,
    /// kg.
    pub body_mass: f64,
}

struct Panel {
    title: &'static str,
    y_label: &'static str,
    curve: fn(&GaitCycle) -> &Curve,
    scale: f64,
    quantity: AnkleQuantity,
    /// The normative quantity's factor to the panel's unit: 1 for the angle (deg), the body
    /// mass for the kinetics.
    per_kg: bool,
}

const PANELS: [Panel; 3] = [
    Panel {
        title: "Ankle angle",
        y_label: "angle (deg), + dorsiflexion",
        curve: |c| &c.angle,
        scale: 180.0 / std::f64::consts::PI,
        quantity: AnkleQuantity::Angle,
        per_kg: false,
    },
    Panel {
        title: "Ankle torque",
        y_label: "torque (N.m), + plantarflexor",
        curve: |c| &c.torque,
        scale: 1.0,
        quantity: AnkleQuantity::Moment,
        per_kg: true,
    },
    Panel {
        title: "Ankle power",
        y_label: "power (W), + generation",
        curve: |c| &c.power,
        scale: 1.0,
        quantity: AnkleQuantity::Power,
        per_kg: true,
    },
];

/// A normative band on the figure's grid, in the panel's units.
struct Band {
    label: String,
    mean: Vec<(f64, f64)>,
    outline: Vec<(f64, f64)>,
    range: (f64, f64),
}

fn normative_band(panel: &Panel, n: &Normative) -> Result<Band> {
    let curve: NormativeCurve = schwartz2008(n.group, panel.quantity)?;
    let factor = if panel.per_kg { n.body_mass } else { 1.0 };
    let at = |k: usize| {
        (
            curve.gait_fraction[k] * 100.0,
            curve.mean[k] * factor,
            curve.sd[k] * factor,
        )
    };
    let points: Vec<(f64, f64, f64)> = (0..curve.mean.len()).map(at).collect();
    let upper = points.iter().map(|&(x, m, s)| (x, m + s));
    let lower = points.iter().rev().map(|&(x, m, s)| (x, m - s));
    let lo = points
        .iter()
        .map(|&(_, m, s)| m - s)
        .fold(f64::INFINITY, f64::min);
    let hi = points
        .iter()
        .map(|&(_, m, s)| m + s)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(Band {
        label: format!("Schwartz 2008 {} (mean ± SD)", n.group.name()),
        mean: points.iter().map(|&(x, m, _)| (x, m)).collect(),
        outline: upper.chain(lower).collect(),
        range: (lo, hi),
    })
}

/// The colour of the `index`-th set, the same in every figure.
pub fn colour(index: usize) -> RGBColor {
    const PALETTE: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    PALETTE[index % PALETTE.len()]
}

/// Write the three-panel figure to `path` (PNG, replaced whole or left as it was), the
/// normative band behind the sets when `normative` is given; `exposure` names the subject's
/// (`first exposure`, `adapted`) at the title's start.
pub fn gait_cycle_png(
    path: &Path,
    exposure: Option<&str>,
    series: &[Series],
    normative: Option<Normative>,
) -> Result<()> {
    legsim_figure::font::register()?;
    let bands = match normative {
        Some(n) => Some(
            PANELS
                .iter()
                .map(|p| normative_band(p, &n))
                .collect::<Result<Vec<Band>>>()?,
        ),
        None => None,
    };
    let title = title(exposure, series.is_empty());
    legsim_figure::png::write_atomic(path, SIZE, |root| {
        draw(root, &title, series, bands.as_deref())
    })
}

/// The figure's title: what it shows, or, when no set completed a stride, that it shows none.
fn title(exposure: Option<&str>, empty: bool) -> String {
    let what = if empty {
        "no set completed a stride (summary.json's walks say how each run ended); the normative \
         band alone"
            .to_owned()
    } else {
        "mean ± SD over the last strides (ticks: each set's measured foot-off; dotted: the \
         controller's section ends 13 %, 40 % and stance_end 63 %)"
            .to_owned()
    };
    match exposure {
        Some(exposure) => format!("Treadmill experiment, {exposure}: {what}"),
        None => format!("Treadmill experiment in co-simulation: {what}"),
    }
}

fn draw(root: &Area, title: &str, series: &[Series], bands: Option<&[Band]>) -> Result<()> {
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let root = root
        .titled(title, (FONT_FAMILY, 22))
        .map_err(|e| anyhow!("{e}"))?;
    for (k, (area, panel)) in root.split_evenly((1, 3)).iter().zip(&PANELS).enumerate() {
        let band = bands.map(|b| &b[k]);
        draw_panel(area, panel, series, band).map_err(|e| anyhow!("{e}"))?;
    }
    Ok(())
}

fn draw_panel(
    area: &Area,
    panel: &Panel,
    series: &[Series],
    normative: Option<&Band>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (mut lo, mut hi) = y_range(panel, series);
    if let Some(b) = normative {
        let span = (hi - lo).max(1e-6);
        lo = lo.min(b.range.0 - 0.04 * span);
        hi = hi.max(b.range.1 + 0.04 * span);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, (FONT_FAMILY, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(0.0..100.0, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("gait cycle (%)")
        .y_desc(panel.y_label)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| {
            format!(
                "{y:.decimals$}",
                decimals = if hi - lo > 20.0 { 0 } else { 1 }
            )
        })
        .label_style((FONT_FAMILY, 15))
        .axis_desc_style((FONT_FAMILY, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for x in MARKERS {
        let line =
            DashedLineSeries::new(vec![(x, lo), (x, hi)], 4, 5, BLACK.mix(0.5).stroke_width(1));
        chart.draw_series(line)?;
    }
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (100.0, 0.0)],
        BLACK.mix(0.3),
    )))?;
    if let Some(b) = normative {
        let grey = RGBColor(120, 120, 120);
        chart.draw_series(std::iter::once(Polygon::new(
            b.outline.clone(),
            grey.mix(0.16).filled(),
        )))?;
        chart
            .draw_series(DashedLineSeries::new(
                b.mean.clone(),
                8,
                4,
                grey.stroke_width(2),
            ))?
            .label(b.label.clone())
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 24, y + 5)], grey.mix(0.3).filled())
            });
    }
    // Each set's measured foot-off: a tick from the panel's floor, an eighth of its height.
    let tick = (hi - lo) / 8.0;
    for (i, s) in series.iter().enumerate() {
        if let Some(x) = s.foot_off {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, lo), (x, lo + tick)],
                colour(i).stroke_width(3),
            )))?;
        }
    }
    for (i, s) in series.iter().enumerate() {
        let curve = (panel.curve)(s.cycle);
        let colour = colour(i);
        chart.draw_series(std::iter::once(Polygon::new(
            band(curve, panel.scale),
            colour.mix(0.18).filled(),
        )))?;
        chart
            .draw_series(LineSeries::new(
                mean_line(curve, panel.scale),
                colour.stroke_width(3),
            ))?
            .label(format!("Set {}", s.set))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT_FAMILY, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()?;
    Ok(())
}

fn percent(k: usize) -> f64 {
    k as f64 * 100.0 / (POINTS - 1) as f64
}

fn mean_line(curve: &Curve, scale: f64) -> Vec<(f64, f64)> {
    curve
        .mean
        .iter()
        .enumerate()
        .map(|(k, m)| (percent(k), m * scale))
        .collect()
}

/// Mean + SD forwards, then mean - SD backwards: the outline of the SD band.
fn band(curve: &Curve, scale: f64) -> Vec<(f64, f64)> {
    let upper = (0..POINTS).map(|k| (percent(k), (curve.mean[k] + curve.sd[k]) * scale));
    let lower = (0..POINTS)
        .rev()
        .map(|k| (percent(k), (curve.mean[k] - curve.sd[k]) * scale));
    upper.chain(lower).collect()
}

/// Range of all bands with a margin; the legend sits in the top margin.
fn y_range(panel: &Panel, series: &[Series]) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for s in series {
        let curve = (panel.curve)(s.cycle);
        for k in 0..POINTS {
            lo = lo.min((curve.mean[k] - curve.sd[k]) * panel.scale);
            hi = hi.max((curve.mean[k] + curve.sd[k]) * panel.scale);
        }
    }
    let span = (hi - lo).max(1e-6);
    (
        lo - 0.08 * span,
        hi + 0.08 * span + 0.06 * span * series.len() as f64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::synthetic_table;
    use legsim_gait::analyse;

    #[test]
    fn writes_a_png() {
        let a = analyse(&synthetic_table(5, 0.0), 15).unwrap();
        let b = analyse(&synthetic_table(5, 5.0), 15).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gait_cycle.png");
        gait_cycle_png(
            &path,
            None,
            &[
                Series {
                    set: "A",
                    cycle: &a,
                    foot_off: Some(60.0),
                },
                Series {
                    set: "B",
                    cycle: &b,
                    foot_off: None,
                },
            ],
            Some(Normative {
                group: SpeedGroup::Slow,
                body_mass: 68.0,
            }),
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 10_000);
    }
}
