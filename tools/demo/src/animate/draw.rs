//! One frame of a stride: the caption lines, the stick figure (the prosthesis side, and the
//! whole body with the neuromuscular subject), the belt and the torque arc.

use super::*;

/// The family plot.rs registers the demo's font under.
pub(super) const FONT: &str = legsim_figure::font::FAMILY;

/// Above this vertical force (N) the foot counts as loaded (stance) in the label.
pub(super) const STANCE_FORCE: f64 = 20.0;

/// Radius (m) of the torque arc at the ankle and its greatest sweep (at the largest torque).
pub(super) const ARC_RADIUS: f64 = 0.07;

pub(super) const ARC_SWEEP: f64 = PI;

/// Spacing (m) of the belt's marks, which move at the belt speed.
pub(super) const BELT_MARKS: f64 = 0.1;

/// One GIF frame: the caption lines above, the figure below.
pub(super) fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    stride: &Stride,
    sample: &Sample,
    view: &View,
) -> Result<()> {
    root.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
    let (caption, figure) = root.split_vertically(84);
    let contact = match sample.grf_y {
        Some(f) if f > STANCE_FORCE => "  stance",
        Some(_) => "  swing",
        None => "",
    };
    let first = format!(
        "Set {}   gait phase {:.0} %{contact}",
        stride.set,
        sample.phase * 100.0
    );
    let second = format!(
        "ankle torque {} N.m (foot colour, arc; red = plantarflexor)",
        signed_newton_metres(sample.torque)
    );
    text(&caption, &first, (12, 8), 22)?;
    let third = format!(
        "full colour at {:.0} N.m; thin line: the toe's path over the stride{}",
        view.torque_scale,
        if sample.body.is_some() {
            "; light grey: trunk, intact leg"
        } else {
            ""
        }
    );
    text(&caption, &second, (12, 38), 15)?;
    text(&caption, &third, (12, 60), 13)?;
    draw_pose(&figure, stride, sample, view, 14)
}

/// A torque to the newton metre with its sign; a small negative torque is 0, not -0.
pub(super) fn signed_newton_metres(torque: f64) -> String {
    let rounded = torque.round();
    if rounded == 0.0 {
        "0".to_owned()
    } else {
        format!("{rounded:+.0}")
    }
}

pub(super) fn text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    at: (i32, i32),
    size: u32,
) -> Result<()> {
    area.draw(&Text::new(s.to_owned(), at, (FONT, size)))
        .map_err(|e| anyhow!("{e:?}"))
}

/// The stick figure of `sample` on a chart with metre axes (label font `label_size`), over the
/// faint path of the stride's toe (its clearance in swing).
pub(super) fn draw_pose<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stride: &Stride,
    sample: &Sample,
    view: &View,
    label_size: u32,
) -> Result<()> {
    let chart = metre_chart(area, view, label_size)?;
    let toe_path: Vec<_> = stride.samples.iter().map(|s| tuple(s.pose.toe)).collect();
    chart
        .plotting_area()
        .draw(&PathElement::new(
            toe_path,
            RGBColor(90, 90, 90).mix(0.45).stroke_width(1),
        ))
        .map_err(|e| anyhow!("{e:?}"))?;
    draw_figure(&chart, sample, view)
}

/// A chart of `area` showing `view` in metres with equal aspect, its axes drawn.
pub(super) fn metre_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    view: &View,
    label_size: u32,
) -> Result<Chart<'a, DB>> {
    let (margin, x_labels, y_labels) = (8, label_size * 2 + 6, label_size * 3 + 6);
    let builder = || {
        let mut b = ChartBuilder::on(area);
        b.margin(margin)
            .x_label_area_size(x_labels)
            .y_label_area_size(y_labels);
        b
    };
    // A first chart only to learn the plotting area's size in pixels, for equal aspect.
    let pixels = builder()
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(|e| anyhow!("{e:?}"))?
        .plotting_area()
        .dim_in_pixel();
    let (x, y) = equal_aspect(view, pixels);
    let mut chart = builder()
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| anyhow!("{e:?}"))?;
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style((FONT, label_size))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(|e| anyhow!("{e:?}"))?;
    Ok(chart)
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Belt, segments, joints and the torque display, in lab metres.
pub(super) fn draw_figure<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    sample: &Sample,
    view: &View,
) -> Result<()> {
    let area = chart.plotting_area();
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    draw_belt(chart, sample, view)?;
    if let Some(body) = &sample.body {
        draw_intact_side(chart, body)?;
    }
    let p = &sample.pose;
    let t = (p.hip, p.knee, p.ankle);
    let grey = RGBColor(90, 90, 90);
    // The socket (body to the chain's top) is a few millimetres: drawn thick, it shows the
    // limb's attachment; the segments of the prosthesis side below it.
    area.draw(&PathElement::new(
        vec![tuple(p.body), tuple(p.hip)],
        grey.stroke_width(8),
    ))
    .map_err(e)?;
    area.draw(&PathElement::new(
        vec![tuple(t.0), tuple(t.1), tuple(t.2)],
        RGBColor(40, 40, 40).stroke_width(6),
    ))
    .map_err(e)?;
    let foot = torque_colour(sample.torque / view.torque_scale);
    let outline = vec![tuple(p.ankle), tuple(p.heel), tuple(p.toe)];
    area.draw(&Polygon::new(outline.clone(), foot.filled()))
        .map_err(e)?;
    let mut closed = outline;
    closed.push(tuple(p.ankle));
    area.draw(&PathElement::new(closed, BLACK.stroke_width(2)))
        .map_err(e)?;
    draw_torque_arc(chart, sample, view)?;
    for (point, radius) in [(p.body, 9), (p.hip, 5), (p.knee, 6), (p.ankle, 6)] {
        area.draw(&Circle::new(tuple(point), radius, WHITE.filled()))
            .map_err(e)?;
        area.draw(&Circle::new(tuple(point), radius, BLACK.stroke_width(2)))
            .map_err(e)?;
    }
    for point in [p.heel, p.toe] {
        area.draw(&Circle::new(tuple(point), 3, BLACK.filled()))
            .map_err(e)?;
    }
    Ok(())
}

/// The trunk and the intact leg and foot, lighter than the prosthetic side and behind it.
pub(super) fn draw_intact_side<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    body: &BodyPose,
) -> Result<()> {
    let area = chart.plotting_area();
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    let light = RGBColor(150, 150, 150);
    let leg = &body.legs[1];
    area.draw(&PathElement::new(
        vec![tuple(body.hip), tuple(leg.knee), tuple(leg.ankle)],
        light.stroke_width(6),
    ))
    .map_err(e)?;
    // The intact ankle sits on its sole line (GH2010), so the foot is its sole: a polygon of
    // three points on a line is degenerate, and plotters fills it with stray lines.
    area.draw(&PathElement::new(
        vec![tuple(leg.heel), tuple(leg.toe)],
        light.stroke_width(5),
    ))
    .map_err(e)?;
    area.draw(&PathElement::new(
        vec![tuple(body.hip), tuple(body.trunk_top)],
        RGBColor(90, 90, 90).stroke_width(10),
    ))
    .map_err(e)?;
    for (point, radius) in [(leg.knee, 5), (leg.ankle, 5)] {
        area.draw(&Circle::new(tuple(point), radius, WHITE.filled()))
            .map_err(e)?;
        area.draw(&Circle::new(tuple(point), radius, light.stroke_width(2)))
            .map_err(e)?;
    }
    let head = 0.1;
    area.draw(&Circle::new(
        tuple(body.trunk_top),
        // A head of 0.1 m radius in pixels of this chart.
        pixels_of(chart, head),
        RGBColor(90, 90, 90).stroke_width(3),
    ))
    .map_err(e)?;
    Ok(())
}

/// `metres` in pixels along x on `chart` (equal aspect: the same along y).
pub(super) fn pixels_of<DB: DrawingBackend>(chart: &Chart<'_, DB>, metres: f64) -> i32 {
    let range = chart.plotting_area().get_x_range();
    let width = f64::from(chart.plotting_area().dim_in_pixel().0.max(1));
    (metres / (range.end - range.start) * width)
        .round()
        .max(1.0) as i32
}

pub(super) fn tuple(p: [f64; 2]) -> (f64, f64) {
    (p[0], p[1])
}

/// The belt at y = 0 with marks that move backwards at the belt speed: a foot in stance moves
/// with them.
pub(super) fn draw_belt<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    sample: &Sample,
    view: &View,
) -> Result<()> {
    let area = chart.plotting_area();
    let range = area.get_x_range();
    let x = (range.start, range.end);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    let belt = RGBColor(120, 120, 120);
    area.draw(&Rectangle::new(
        [(x.0, -0.02), (x.1, 0.0)],
        belt.mix(0.25).filled(),
    ))
    .map_err(e)?;
    area.draw(&PathElement::new(
        vec![(x.0, 0.0), (x.1, 0.0)],
        belt.stroke_width(2),
    ))
    .map_err(e)?;
    let shift = (sample.time * view.belt_speed).rem_euclid(BELT_MARKS);
    let first = (x.0 / BELT_MARKS).floor() * BELT_MARKS - shift;
    let marks = ((x.1 - first) / BELT_MARKS).ceil().max(0.0) as usize + 1;
    for k in 0..marks {
        let m = first + k as f64 * BELT_MARKS;
        if (x.0..=x.1).contains(&m) {
            area.draw(&PathElement::new(
                vec![(m, -0.02), (m, 0.0)],
                belt.stroke_width(2),
            ))
            .map_err(e)?;
        }
    }
    Ok(())
}

/// Grey at zero torque, towards red for a plantarflexor and blue for a dorsiflexor moment;
/// `ratio` is the torque over the largest |torque| of all strides.
pub(super) fn torque_colour(ratio: f64) -> RGBColor {
    let r = ratio.clamp(-1.0, 1.0);
    let (base, end) = (
        (200.0, 200.0, 200.0),
        if r >= 0.0 {
            (214.0, 39.0, 40.0)
        } else {
            (31.0, 119.0, 180.0)
        },
    );
    let mix = |a: f64, b: f64| (a + (b - a) * r.abs()).round() as u8;
    RGBColor(mix(base.0, end.0), mix(base.1, end.1), mix(base.2, end.2))
}

/// An arc about the ankle whose sweep grows with |torque|, arrow at its end in the sense of the
/// moment on the foot: a plantarflexor turns the toe down, clockwise with the walking
/// direction to the right.
pub(super) fn draw_torque_arc<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    sample: &Sample,
    view: &View,
) -> Result<()> {
    let ratio = (sample.torque / view.torque_scale).clamp(-1.0, 1.0);
    let sweep = -ratio * ARC_SWEEP;
    if sweep.abs() < 0.05 {
        return Ok(());
    }
    let c = sample.pose.ankle;
    // Centred over the ankle, the arc stays clear of the foot; a full-scale plantarflexor ends
    // pointing down at the toe's side.
    let start = PI / 2.0 - sweep / 2.0;
    let at = |a: f64| (c[0] + ARC_RADIUS * a.cos(), c[1] + ARC_RADIUS * a.sin());
    let steps = 40;
    let arc: Vec<_> = (0..=steps)
        .map(|k| at(start + sweep * k as f64 / steps as f64))
        .collect();
    let colour = torque_colour(ratio);
    let area = chart.plotting_area();
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    area.draw(&PathElement::new(arc, colour.stroke_width(4)))
        .map_err(e)?;
    let head = arrow_head(c, start + sweep, sweep.signum(), ratio.abs());
    area.draw(&Polygon::new(head, colour.filled())).map_err(e)
}

/// The arrow head's triangle at angle `end` on the arc about `c`, pointing along the arc in the
/// sense `sense` (+1 counter-clockwise), larger with the torque's `ratio` to full scale.
pub(super) fn arrow_head(c: [f64; 2], end: f64, sense: f64, ratio: f64) -> Vec<(f64, f64)> {
    let size = 0.018 + 0.017 * ratio;
    let tip = (c[0] + ARC_RADIUS * end.cos(), c[1] + ARC_RADIUS * end.sin());
    // The tangent in the sense of travel, and the radial direction.
    let (tx, ty) = (-end.sin() * sense, end.cos() * sense);
    let (rx, ry) = (end.cos(), end.sin());
    let back = (tip.0 - tx * size, tip.1 - ty * size);
    let half = size * 0.5;
    vec![
        (tip.0 + tx * size * 0.3, tip.1 + ty * size * 0.3),
        (back.0 + rx * half, back.1 + ry * half),
        (back.0 - rx * half, back.1 - ry * half),
    ]
}
