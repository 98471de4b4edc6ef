//! A figure of a sweep's `runs.csv`: a heat map of one metric over two swept parameters (the
//! first on x, the second on y; failed runs grey, with a colour bar), or the metric against
//! the parameter for a one-parameter sweep (parameters held at one value do not count). PNG,
//! plotters; text in the figures' font (`legsim_figure::font`: the embedded DejaVu Sans, or the
//! TrueType file `LEGSIM_FONT` names).
//! The title names the metric with its unit; without a chosen metric the figure draws
//! [`Metric::DEFAULT_PLOT`] (peak push-off power, W), a gait metric one tunes for.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use plotters::prelude::*;

use crate::metrics::Metric;
use crate::runs::{OK, RUN, STATUS};
use legsim_figure::png::Area;

const FONT: &str = legsim_figure::font::FAMILY;
const SIZE: (u32, u32) = (1000, 800);

/// The swept parameters, the chosen metric and its values of a `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    pub params: Vec<String>,
    pub metric: String,
    /// `(parameter values, metric value or None for a failed run)` per row.
    pub rows: Vec<(Vec<f64>, Option<f64>)>,
}

impl SweepTable {
    /// Reads `runs.csv`; `metric` defaults to [`Metric::DEFAULT_PLOT`] when the file has its
    /// column, else to the first metric column.
    pub fn read(path: &Path, metric: Option<&str>) -> Result<SweepTable> {
        let mut reader = csv::Reader::from_path(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        let header: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
        if header.first().map(String::as_str) != Some(RUN) {
            bail!("{}: not a runs.csv (no `run` column first)", path.display());
        }
        let known: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let first_metric = header
            .iter()
            .position(|h| known.contains(&h.as_str()))
            .with_context(|| format!("{}: no metric column", path.display()))?;
        let params = header[1..first_metric].to_vec();
        let status = header
            .iter()
            .position(|h| h == STATUS)
            .with_context(|| format!("{}: no status column", path.display()))?;
        let default = Metric::DEFAULT_PLOT.name();
        let metric = metric
            .or(header.iter().any(|h| h == default).then_some(default))
            .unwrap_or(&header[first_metric])
            .to_string();
        let column = header[first_metric..status]
            .iter()
            .position(|h| *h == metric)
            .map(|i| i + first_metric)
            .with_context(|| {
                format!(
                    "{}: no metric column {metric:?}; it has {}",
                    path.display(),
                    header[first_metric..status].join(", ")
                )
            })?;
        let mut rows = Vec::new();
        for record in reader.records() {
            let r = record.with_context(|| format!("reading {}", path.display()))?;
            let values = (1..first_metric)
                .map(|i| r[i].parse::<f64>())
                .collect::<std::result::Result<Vec<f64>, _>>()
                .with_context(|| format!("{}: a parameter is not a number", path.display()))?;
            let value = if &r[status] == OK {
                r[column].parse::<f64>().ok().filter(|v| v.is_finite())
            } else {
                None
            };
            rows.push((values, value));
        }
        if rows.is_empty() {
            bail!("{}: no runs", path.display());
        }
        Ok(SweepTable {
            params,
            metric,
            rows,
        })
    }
}

/// Distinct values of a column, ascending.
fn levels(rows: &[(Vec<f64>, Option<f64>)], k: usize) -> Vec<f64> {
    let mut v: Vec<f64> = rows.iter().map(|(p, _)| p[k]).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Viridis-like colour of `t` in 0..1.
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Draws the figure of `table` to `out` (PNG).
pub fn plot(table: &SweepTable, out: &Path) -> Result<()> {
    // Parameters held at one value (`NAME=V` axes) are not dimensions of the figure.
    let varied: Vec<usize> = (0..table.params.len())
        .filter(|&k| levels(&table.rows, k).len() > 1)
        .collect();
    let varied = if varied.is_empty() { vec![0] } else { varied };
    let table = &SweepTable {
        params: varied.iter().map(|&k| table.params[k].clone()).collect(),
        metric: table.metric.clone(),
        rows: table
            .rows
            .iter()
            .map(|(p, v)| (varied.iter().map(|&k| p[k]).collect(), *v))
            .collect(),
    };
    if table.params.len() > 2 {
        bail!(
            "a figure needs one or two swept parameters; this sweep has {} ({})",
            table.params.len(),
            table.params.join(", ")
        );
    }
    legsim_figure::font::register()?;
    legsim_figure::png::write_atomic(out, SIZE, |root| {
        let drawn = match table.params.len() {
            1 => line(table, root),
            _ => heat_map(table, root),
        };
        drawn.map_err(|e| anyhow!("{e}"))
    })
}

/// The metric as a reader wants it: what it is and its unit, then its column name.
fn metric_label(metric: &str) -> String {
    match metric.parse::<Metric>() {
        Ok(m) => format!("{} ({}), {metric}", m.description(), m.unit()),
        Err(_) => metric.to_string(),
    }
}

/// The figure's title: the metric with its unit, and the number of runs.
pub fn title(table: &SweepTable) -> String {
    format!(
        "{} over {} runs",
        metric_label(&table.metric),
        table.rows.len()
    )
}

type Drawn = std::result::Result<(), Box<dyn std::error::Error>>;

fn value_range(table: &SweepTable) -> (f64, f64) {
    let ok = table.rows.iter().filter_map(|(_, v)| *v);
    let lo = ok.clone().fold(f64::INFINITY, f64::min);
    let hi = ok.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-300 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// Cell edges around sorted levels: midpoints, the outer ones mirrored.
fn edges(levels: &[f64]) -> Vec<f64> {
    if levels.len() == 1 {
        return vec![levels[0] - 0.5, levels[0] + 0.5];
    }
    let mut e = vec![levels[0] - (levels[1] - levels[0]) / 2.0];
    e.extend(levels.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    let n = levels.len();
    e.push(levels[n - 1] + (levels[n - 1] - levels[n - 2]) / 2.0);
    e
}

fn heat_map(table: &SweepTable, root: &Area<'_>) -> Drawn {
    let (xs, ys) = (levels(&table.rows, 0), levels(&table.rows, 1));
    let (ex, ey) = (edges(&xs), edges(&ys));
    let (lo, hi) = value_range(table);
    let mut cells: BTreeMap<(usize, usize), Option<f64>> = BTreeMap::new();
    for (p, v) in &table.rows {
        let i = xs.partition_point(|&x| x < p[0]);
        let j = ys.partition_point(|&y| y < p[1]);
        cells.insert((i, j), *v);
    }
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 150);
    let mut chart = ChartBuilder::on(&main)
        .caption(title(table), (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(table.params[0].as_str())
        .y_desc(table.params[1].as_str())
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 18))
        .draw()?;
    chart.draw_series(cells.iter().map(|(&(i, j), v)| {
        let fill = match v {
            Some(v) => colour((v - lo) / (hi - lo)).filled(),
            None => RGBColor(190, 190, 190).filled(),
        };
        Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], fill)
    }))?;
    if xs.len() * ys.len() <= 200 {
        chart.draw_series(cells.iter().map(|(&(i, j), v)| {
            let text = v.map_or("failed".to_string(), |v| format!("{v:.3}"));
            let dark = v.is_none_or(|v| (v - lo) / (hi - lo) > 0.6);
            let style = TextStyle::from((FONT, 13).into_font())
                .color(if dark { &BLACK } else { &WHITE })
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ));
            Text::new(text, (xs[i], ys[j]), style)
        }))?;
    }
    // Colour bar.
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(70)
        .margin_right(70)
        .y_label_area_size(0)
        .right_y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FONT, 13))
        .draw()?;
    let steps = 100;
    scale.draw_series((0..steps).map(|k| {
        let a = lo + (hi - lo) * k as f64 / steps as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colour(k as f64 / (steps - 1) as f64).filled(),
        )
    }))?;
    Ok(())
}

fn line(table: &SweepTable, root: &Area<'_>) -> Drawn {
    let mut points: Vec<(f64, Option<f64>)> = table.rows.iter().map(|(p, v)| (p[0], *v)).collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let xs = levels(&table.rows, 0);
    let ex = edges(&xs);
    let (lo, hi) = value_range(table);
    let pad = 0.08 * (hi - lo);
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title(table), (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc(table.params[0].as_str())
        .y_desc(metric_label(&table.metric))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 18))
        .draw()?;
    let blue = RGBColor(31, 119, 180);
    chart.draw_series(LineSeries::new(
        points.iter().filter_map(|&(x, v)| v.map(|v| (x, v))),
        blue.stroke_width(2),
    ))?;
    chart.draw_series(
        points
            .iter()
            .filter_map(|&(x, v)| v.map(|v| Circle::new((x, v), 4, blue.filled()))),
    )?;
    chart.draw_series(
        points
            .iter()
            .filter(|(_, v)| v.is_none())
            .map(|&(x, _)| Cross::new((x, lo - pad / 2.0), 6, RED.stroke_width(2))),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn edges_surround_the_levels() {
        assert_eq!(edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[3.0]), vec![2.5, 3.5]);
    }

    /// A runs.csv with every metric column, as a sweep without --metric writes it.
    fn all_metrics_csv(dir: &Path) -> PathBuf {
        let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let mut text = format!("run,controller.alpha,{},status,error\n", names.join(","));
        // Columns in Metric::ALL order; strides_used alike in every run, push-off power not.
        text += "0,0.9,10,0.2,-0.3,90,150.5,0.02,0.5,ok,\n";
        text += "1,1.1,10,0.2,-0.3,95,180.5,0.02,0.5,ok,\n";
        let path = dir.join("runs.csv");
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn without_a_metric_the_figure_draws_push_off_power_and_says_so_with_its_unit() {
        let dir = tempfile::tempdir().unwrap();
        let table = SweepTable::read(&all_metrics_csv(dir.path()), None).unwrap();
        assert_eq!(table.metric, "peak_push_off_power_w");
        let values: Vec<f64> = table.rows.iter().filter_map(|r| r.1).collect();
        assert_eq!(values, [150.5, 180.5]);
        assert_eq!(
            title(&table),
            "peak push-off power (W), peak_push_off_power_w over 2 runs"
        );
        // A chosen metric is drawn, with its own unit.
        let torque = SweepTable::read(&all_metrics_csv(dir.path()), Some("peak_torque_nm"));
        assert!(title(&torque.unwrap()).starts_with("peak plantarflexor torque (N.m)"));
    }

    #[test]
    fn colours_run_from_dark_to_bright() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(7.0), colour(1.0));
    }
}
