//! PNG of an estimate: K(t), D(t) and the torque fit over the data.

use plotters::prelude::*;

use crate::Estimate;

/// The figures' font (`legsim_figure::font`).
const FONT_NAME: &str = legsim_figure::font::FAMILY;

/// Width and height of the figure, pixels.
pub const SIZE: (u32, u32) = (900, 1000);

/// A known impedance law to draw against the estimate (e.g. the controller's parameter set a
/// results CSV was run with): its K, D and theta_eq as functions of the gait fraction.
pub struct Reference<'a> {
    /// Legend label, e.g. `B_tuned`.
    pub label: &'a str,
    pub stiffness: &'a dyn Fn(f64) -> f64,
    pub damping: &'a dyn Fn(f64) -> f64,
    pub theta_eq: &'a dyn Fn(f64) -> f64,
}

/// Draws the three-panel figure on `root` (a [`SIZE`] bitmap; the caller writes the file,
/// so that it can replace it atomically).
pub fn draw(est: &Estimate, root: &Area, title: &str) -> Result<(), String> {
    draw_against(est, None, root, title)
}

/// [`draw`], with `reference`'s K and D beside the estimate's and its law's torque on the
/// data's angle and velocity beside the fit.
pub fn draw_against(
    est: &Estimate,
    reference: Option<&Reference>,
    root: &Area,
    title: &str,
) -> Result<(), String> {
    legsim_figure::font::register().map_err(|e| format!("{e:#}"))?;
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, (FONT_NAME, 22))
        .map_err(|e| e.to_string())?;
    let panels = root.split_evenly((3, 1));
    let imp = &est.impedance;
    let ts: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
    let k: Vec<(f64, f64)> = ts.iter().map(|&t| (t, imp.stiffness(t))).collect();
    let d: Vec<(f64, f64)> = ts.iter().map(|&t| (t, imp.damping(t))).collect();
    let Some(r) = reference else {
        line_panel(&panels[0], "stiffness K (N.m/rad)", &[(&k, BLUE, "K(t)")])?;
        line_panel(&panels[1], "damping D (N.m.s/rad)", &[(&d, RED, "D(t)")])?;
        return torque_panel(&panels[2], est, None);
    };
    let k_ref: Vec<(f64, f64)> = ts.iter().map(|&t| (t, (r.stiffness)(t))).collect();
    let d_ref: Vec<(f64, f64)> = ts.iter().map(|&t| (t, (r.damping)(t))).collect();
    let (k_label, d_label) = (format!("K, {}", r.label), format!("D, {}", r.label));
    line_panel(
        &panels[0],
        "stiffness K (N.m/rad)",
        &[(&k, BLUE, "K(t), estimated"), (&k_ref, BLACK, &k_label)],
    )?;
    line_panel(
        &panels[1],
        "damping D (N.m.s/rad)",
        &[(&d, RED, "D(t), estimated"), (&d_ref, BLACK, &d_label)],
    )?;
    let law: Vec<(f64, f64)> = (0..est.data.len())
        .map(|i| {
            let t = est.data.t[i];
            let theta = est.data.theta[i] - (r.theta_eq)(t);
            (
                t,
                (r.stiffness)(t) * theta + (r.damping)(t) * est.data.theta_dot[i],
            )
        })
        .collect();
    torque_panel(&panels[2], est, Some((&law, r.label)))
}

/// A named curve: points, colour, legend label.
type Curve<'a> = (&'a Vec<(f64, f64)>, RGBColor, &'a str);

/// A bitmap drawing area (in memory or a file).
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = 0.05 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

fn line_panel(area: &Area, y_label: &str, series: &[Curve]) -> Result<(), String> {
    let (lo, hi) = range_of(
        series
            .iter()
            .flat_map(|s| s.0.iter().map(|p| p.1))
            .chain([0.0]),
    );
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("gait fraction t")
        .y_desc(y_label)
        .label_style((FONT_NAME, 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (points, color, name) in series {
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], *color));
    }
    legend(&mut chart)
}

fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font((FONT_NAME, 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// The data, the fit and optionally a reference law's torque on the same samples.
fn torque_panel(
    area: &Area,
    est: &Estimate,
    reference: Option<(&Vec<(f64, f64)>, &str)>,
) -> Result<(), String> {
    let data: Vec<(f64, f64)> = est
        .data
        .t
        .iter()
        .copied()
        .zip(est.data.tau.iter().copied())
        .collect();
    let fit: Vec<(f64, f64)> = est
        .data
        .t
        .iter()
        .copied()
        .zip(est.tau_fit.iter().copied())
        .collect();
    let (lo, hi) = range_of(
        data.iter()
            .chain(&fit)
            .chain(reference.into_iter().flat_map(|r| r.0))
            .map(|p| p.1),
    );
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("gait fraction t")
        .y_desc("torque (N.m)")
        .label_style((FONT_NAME, 14))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(data.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))
        .map_err(|e| e.to_string())?
        .label("data")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
    let label = format!("fit (RMSE {:.2} N.m)", est.fit.rmse);
    chart
        .draw_series(LineSeries::new(fit.iter().copied(), GREEN.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(label)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN));
    if let Some((law, name)) = reference {
        chart
            .draw_series(LineSeries::new(law.iter().copied(), BLACK.stroke_width(1)))
            .map_err(|e| e.to_string())?
            .label(format!("{name}'s law on the data's angle and velocity"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    }
    legend(&mut chart)
}
