//! `stride_<set>.gif` and `stride_phases.png`: the gait you can watch. For every paper set run,
//! the last complete stride of `results_<set>.csv` as a stick figure of the prosthesis side
//! (body, socket, thigh, shank, foot on the belt) and, with the neuromuscular amputee
//! (`subject = 2`), of the whole body (the trunk and the intact leg and foot too, in lighter
//! grey behind); the ankle torque as the prosthetic foot's colour and an arc at its ankle; and
//! one grid of all sets at the same phases of the stride.
//!
//! The segment positions come from the plant's own kinematics ([`prosthesis_plant::pose`]) with
//! the geometry of the demo's plant (the subject's mass and height, any user
//! `--param plant.NAME=VALUE`), so the figure shows the points the contact law saw.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use legsim_figure::png::Area;
use legsim_gait::{Columns as _, Table};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use prosthesis_plant::Plant;
use prosthesis_plant::dynamics::ChainGeometry;
use prosthesis_plant::pose::{BodyPose, Configuration, Pose, Posture};

use super::plot::colour;
use super::results_path;

/// The family plot.rs registers the demo's font under.
const FONT: &str = legsim_figure::font::FAMILY;
/// The plant outputs a pose needs, then the torque and the phase.
const POSE_COLUMNS: [&str; 6] = [
    "plant.hip_x",
    "plant.hip_height",
    "plant.socket_compression",
    "plant.thigh_angle",
    "plant.knee_angle",
    "plant.ankle_angle",
];
const TORQUE: &str = "plant.applied_torque";
const PHASE: &str = "plant.gait_phase";
/// Optional: the vertical ground reaction force, to label stance and swing.
const GRF_Y: &str = "plant.grf_y";
/// Above this vertical force (N) the foot counts as loaded (stance) in the label.
const STANCE_FORCE: f64 = 20.0;
/// GIF frame delay (ms): 25 frames per second, what every viewer shows as given (browsers slow
/// down delays under 20 ms).
const FRAME_DELAY_MS: f64 = 40.0;
/// Frames per stride: about 25-50 are smooth enough and keep the file small.
const MIN_FRAMES: usize = 25;
const MAX_FRAMES: usize = 50;
const GIF_SIZE: (u32, u32) = (560, 640);
/// The rows of `stride_phases.png`: % of the stride and the event of a typical gait there
/// (heel strike, loading response, mid-stance, push-off, toe-off, mid-swing); each cell says
/// whether the simulated foot is on the belt then (its own events need not be the typical
/// ones: the prescribed limb's foot leaves the belt at 56-57 %).
pub const GRID_PHASES: [(f64, &str); 6] = [
    (0.0, "heel strike"),
    (15.0, "loading"),
    (30.0, "mid-stance"),
    (50.0, "push-off"),
    (60.0, "typical toe-off"),
    (75.0, "mid-swing"),
];
const CELL: (u32, u32) = (300, 300);
const GRID_HEADER: u32 = 40;
const GRID_LABELS: u32 = 120;
const GRID_FOOTER: u32 = 36;
/// Radius (m) of the torque arc at the ankle and its greatest sweep (at the largest torque).
const ARC_RADIUS: f64 = 0.07;
const ARC_SWEEP: f64 = PI;
/// Spacing (m) of the belt's marks, which move at the belt speed.
const BELT_MARKS: f64 = 0.1;

/// One recorded instant of a stride, as drawn.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Seconds since the stride's heel strike.
    pub time: f64,
    /// `plant.gait_phase` (0..1).
    pub phase: f64,
    /// The prosthetic side's positions at this instant.
    pub pose: Pose,
    /// The whole body's, with the neuromuscular amputee.
    pub body: Option<BodyPose>,
    /// `plant.applied_torque` (N.m, + plantarflexor on the foot).
    pub torque: f64,
    /// `plant.grf_y` (N) when recorded.
    pub grf_y: Option<f64>,
}

/// The last complete stride of one set's results.
#[derive(Debug, Clone)]
pub struct Stride {
    /// The set (or run) the stride belongs to.
    pub set: String,
    /// Every row of the stride, from its heel strike to the row before the next one.
    pub samples: Vec<Sample>,
    /// Heel strike to heel strike (s).
    pub duration: f64,
}

/// The lab window every frame shares (m), and what scales the torque display.
#[derive(Debug, Clone, Copy)]
struct View {
    x: (f64, f64),
    y: (f64, f64),
    /// The largest |torque| of all strides drawn (N.m): full colour and the full arc.
    torque_scale: f64,
    belt_speed: f64,
}

/// Writes `stride_<set>.gif` for every set in `sets` and `stride_phases.png` into `out`. A
/// results file without the plant's pose columns (an older or foreign CSV with `--from-csv`)
/// skips the figures with a warning (and returns `None`): they are extras of the demo, not its
/// results. Returns the files written.
pub fn write_stride_figures(
    out: &Path,
    runs: &[(&str, &Table)],
    params: &[String],
) -> Result<Option<Vec<PathBuf>>> {
    if runs.is_empty() {
        eprintln!("legsim demo: no stride animations: no run completed a stride");
        return Ok(None);
    }
    let plant = configured_plant(params)?;
    let figure = Figure::of(&plant);
    let mut strides = Vec::with_capacity(runs.len());
    for (run, table) in runs {
        let loaded = stride_of(table, run, &figure)
            .with_context(|| format!("stride animation of {}", results_path(out, run).display()));
        match loaded {
            Ok(stride) => strides.push(stride),
            Err(e) if is_missing_column(&e) => {
                eprintln!("legsim demo: warning: no stride animations: {e:#}");
                return Ok(None);
            }
            Err(e) => return Err(e),
        }
    }
    let belt_speed =
        crate::plant_params::value_of(&plant, "belt_speed").unwrap_or(super::BELT_SPEED);
    draw_stride_figures(out, &strides, belt_speed).map(Some)
}

/// Draws the GIFs and the phase grid of `strides`; returns the files written.
pub fn draw_stride_figures(
    out: &Path,
    strides: &[Stride],
    belt_speed: f64,
) -> Result<Vec<PathBuf>> {
    use rayon::prelude::*;
    legsim_figure::font::register()?;
    let view = view_of(strides, belt_speed);
    // Each animation encoded on its own thread (their LZW compression is most of the time).
    let mut written = strides
        .par_iter()
        .map(|stride| {
            let path = out.join(format!("stride_{}.gif", stride.set));
            write_gif(&path, stride, &view)?;
            Ok(path)
        })
        .collect::<Result<Vec<_>>>()?;
    let png = out.join("stride_phases.png");
    write_phase_grid(&png, strides, &view)?;
    written.push(png);
    Ok(written)
}

/// The error of a results file that lacks a column (see [`stride_of`]).
#[derive(Debug)]
struct MissingColumn(String);

impl std::fmt::Display for MissingColumn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "results table has no column `{}`", self.0)
    }
}

impl std::error::Error for MissingColumn {}

fn is_missing_column(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<MissingColumn>())
}

/// The demo's plant: its protocol's body and subject, then every user `--param
/// plant.NAME=VALUE` that is a plant parameter ([`crate::simulate::plant_config`]).
pub fn configured_plant(params: &[String]) -> Result<Plant> {
    crate::plant_params::configured_plant("plant", &crate::simulate::plant_config(params))
}

/// What a stride's figure is posed with: the plant's prosthetic chain, or the neuromuscular
/// amputee's whole body.
#[derive(Debug, Clone)]
pub enum Figure {
    /// The prosthetic limb (`subject` 0 and 1).
    Limb(ChainGeometry),
    /// The whole body (`subject = 2`).
    WholeBody(neuromuscular_subject::body::Body),
}

impl Figure {
    /// The figure of the configured `plant`.
    pub fn of(plant: &Plant) -> Figure {
        match plant.amputee() {
            Some(a) => Figure::WholeBody(a.walker().subject.body),
            None => Figure::Limb(plant.physics().chain()),
        }
    }

    /// The results columns a pose reads: the limb's, or the whole body's posture outputs
    /// ([`Posture::OUTPUTS`], in its order) of the plant instance.
    fn columns(&self) -> Vec<String> {
        match self {
            Figure::Limb(_) => POSE_COLUMNS.map(str::to_owned).to_vec(),
            Figure::WholeBody(_) => Posture::OUTPUTS.map(|o| format!("plant.{o}")).to_vec(),
        }
    }

    /// The prosthetic side's and (whole body) the body's pose from the row's [`Self::columns`]
    /// values.
    fn pose(&self, v: &[f64]) -> (Pose, Option<BodyPose>) {
        match self {
            Figure::Limb(chain) => (Pose::of(chain, &configuration(v)), None),
            Figure::WholeBody(body) => {
                let whole = BodyPose::of(body, &Posture::from_outputs(v));
                (whole.prosthetic(), Some(whole))
            }
        }
    }
}

/// The last complete stride of the results file at `path`.
pub fn load_last_stride(path: &Path, set: &str, figure: &Figure) -> Result<Stride> {
    let table = Table::read_csv(path)?;
    stride_of(&table, set, figure)
        .with_context(|| format!("stride animation of {}", path.display()))
}

fn column<'a>(table: &'a Table, name: &str) -> Result<&'a [f64]> {
    table
        .column(name)
        .ok_or_else(|| MissingColumn(name.to_owned()).into())
}

/// The last complete stride of `table` (strides delimited by the wraps of the gait phase, as
/// the gait-cycle analysis segments them), posed as `figure`.
pub fn stride_of(table: &Table, set: &str, figure: &Figure) -> Result<Stride> {
    let time = column(table, "time")?;
    let phase = column(table, PHASE)?;
    let torque = column(table, TORQUE)?;
    let names = figure.columns();
    let pose_columns = names
        .iter()
        .map(|name| column(table, name))
        .collect::<Result<Vec<_>>>()?;
    let grf_y = table.column(GRF_Y);
    let Some(last) = legsim_gait::complete_strides(phase).pop() else {
        bail!("no complete stride (no wrap of {PHASE} from ~1 back to ~0)");
    };
    let start_time = time[last.start];
    let duration = time[last.end] - start_time;
    let samples = (last.start..last.end)
        .map(|row| {
            let values: Vec<f64> = pose_columns.iter().map(|c| c[row]).collect();
            let (pose, body) = figure.pose(&values);
            Sample {
                time: time[row] - start_time,
                phase: phase[row],
                pose,
                body,
                torque: torque[row],
                grf_y: grf_y.map(|g| g[row]),
            }
        })
        .collect::<Vec<_>>();
    check_finite(&samples, duration)?;
    Ok(Stride {
        set: set.to_owned(),
        samples,
        duration,
    })
}

/// The row's configuration from the [`POSE_COLUMNS`] values, in that order.
fn configuration(v: &[f64]) -> Configuration {
    Configuration {
        hip_x: v[0],
        hip_height: v[1],
        socket_compression: v[2],
        thigh_angle: v[3],
        knee_angle: v[4],
        ankle_angle: v[5],
    }
}

/// A NaN or infinity would make the axes meaningless; better an error naming the time.
fn check_finite(samples: &[Sample], duration: f64) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        bail!("the stride's duration {duration} s is not positive");
    }
    for s in samples {
        if !(points(s).iter().flatten().all(|v| v.is_finite()) && s.torque.is_finite()) {
            bail!(
                "a pose or the torque is not finite {:.3} s into the stride",
                s.time
            );
        }
    }
    Ok(())
}

/// Every point a sample draws.
fn points(s: &Sample) -> Vec<[f64; 2]> {
    let p = &s.pose;
    let mut all = vec![p.body, p.hip, p.knee, p.ankle, p.heel, p.toe];
    if let Some(b) = &s.body {
        let intact = &b.legs[1];
        all.extend([
            b.trunk_top,
            intact.knee,
            intact.ankle,
            intact.heel,
            intact.toe,
        ]);
    }
    all
}

/// One window for every frame of every set: all points, the belt, a margin for the arc.
fn view_of(strides: &[Stride], belt_speed: f64) -> View {
    let (mut x, mut y) = ((f64::INFINITY, f64::NEG_INFINITY), (0.0f64, 0.0f64));
    let mut torque_scale = 1.0f64;
    for s in strides.iter().flat_map(|s| &s.samples) {
        for [px, py] in points(s) {
            x = (x.0.min(px), x.1.max(px));
            y = (y.0.min(py), y.1.max(py));
        }
        torque_scale = torque_scale.max(s.torque.abs());
    }
    if !x.0.is_finite() {
        x = (-0.5, 0.5);
    }
    let margin = ARC_RADIUS + 0.05;
    View {
        x: (x.0 - margin, x.1 + margin),
        y: (y.0 - margin, y.1 + margin),
        torque_scale,
        belt_speed,
    }
}

/// `view` widened about its centre so that a metre is as long in x as in y on a plotting area
/// of `pixels` (width, height).
fn equal_aspect(view: &View, pixels: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let metres_per_pixel = ((view.x.1 - view.x.0) / w).max((view.y.1 - view.y.0) / h);
    let around = |(lo, hi): (f64, f64), pixels: f64| {
        let (mid, half) = ((lo + hi) / 2.0, metres_per_pixel * pixels / 2.0);
        (mid - half, mid + half)
    };
    (around(view.x, w), around(view.y, h))
}

/// Frames of the stride's GIF: one per 40 ms (`FRAME_DELAY_MS`) of the stride, within 25-50.
/// Rounded up, so that the frames are at most that far apart and the delay below rounds to it.
pub fn frame_count(duration: f64) -> usize {
    let frames = (duration * 1000.0 / FRAME_DELAY_MS).ceil();
    (frames as usize).clamp(MIN_FRAMES, MAX_FRAMES)
}

/// The frame delay (ms) that plays `frames` frames in the stride's duration, rounded up to the
/// GIF's 10 ms: real time or a little slower.
fn frame_delay_ms(duration: f64, frames: usize) -> u32 {
    let ms = duration * 1000.0 / frames as f64;
    ((ms / 10.0).ceil() * 10.0).max(20.0) as u32
}

/// Evenly spaced rows of the stride, `frames` of them, the heel strike first.
fn frame_samples(stride: &Stride, frames: usize) -> Vec<&Sample> {
    let n = stride.samples.len();
    (0..frames)
        .filter_map(|k| stride.samples.get(k * n / frames))
        .collect()
}

/// The sample nearest to `percent` of the stride's gait phase.
fn sample_at(stride: &Stride, percent: f64) -> Option<&Sample> {
    let target = percent / 100.0;
    stride.samples.iter().min_by(|a, b| {
        (a.phase - target)
            .abs()
            .total_cmp(&(b.phase - target).abs())
    })
}

fn write_gif(path: &Path, stride: &Stride, view: &View) -> Result<()> {
    let frames = frame_count(stride.duration);
    let samples = frame_samples(stride, frames);
    if samples.is_empty() {
        bail!("{}: the stride has no rows to draw", path.display());
    }
    let delay = frame_delay_ms(stride.duration, samples.len());
    let (w, h) = GIF_SIZE;
    let mut bytes = Vec::new();
    {
        let palette = palette();
        let mut encoder = gif::Encoder::new(&mut bytes, w as u16, h as u16, &palette)
            .with_context(|| format!("cannot start {}", path.display()))?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        let mut indexed = vec![0u8; (w * h) as usize];
        let levels = ChannelLevels::new();
        for sample in samples {
            {
                let root = BitMapBackend::with_buffer(&mut rgb, GIF_SIZE).into_drawing_area();
                draw_frame(&root, stride, sample, view)
                    .with_context(|| format!("cannot draw {}", path.display()))?;
                root.present().map_err(|e| anyhow!("{e}"))?;
            }
            for (pixel, index) in rgb.chunks_exact(3).zip(indexed.iter_mut()) {
                *index = levels.index(pixel);
            }
            let mut frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, &indexed, None);
            // GIF delays are in hundredths of a second.
            frame.delay = ((delay as f64) / 10.0).round() as u16;
            encoder
                .write_frame(&frame)
                .with_context(|| format!("cannot write a frame of {}", path.display()))?;
        }
    }
    legsim_cosim::output::write_atomic(path, &bytes)
}

/// Levels per channel of the fixed palette: 6 x 7 x 6 = 252 colours. Quantising every frame
/// (plotters' GIF backend) took 2.5 s per stride; the figure's flat colours and anti-aliased
/// edges look the same on a fixed cube.
const LEVELS: [u32; 3] = [6, 7, 6];

/// The palette as GIF wants it: RGB triples, index `(r * 7 + g) * 6 + b`.
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(256 * 3);
    for r in 0..LEVELS[0] {
        for g in 0..LEVELS[1] {
            for b in 0..LEVELS[2] {
                for (v, n) in [(r, LEVELS[0]), (g, LEVELS[1]), (b, LEVELS[2])] {
                    p.push((v * 255 / (n - 1)) as u8);
                }
            }
        }
    }
    p
}

/// The nearest colour of [`palette`] (channel by channel).
fn palette_index(rgb: &[u8]) -> u8 {
    let level = |c: u8, n: u32| (u32::from(c) * (n - 1) + 127) / 255;
    let (r, g, b) = (
        level(rgb[0], LEVELS[0]),
        level(rgb[1], LEVELS[1]),
        level(rgb[2], LEVELS[2]),
    );
    ((r * LEVELS[1] + g) * LEVELS[2] + b) as u8
}

/// [`palette_index`] by table: each channel's level looked up, not divided out, for the
/// 358 400 pixels of every frame (the division was a twentieth of the demo's time).
struct ChannelLevels([[u8; 256]; 3]);

impl ChannelLevels {
    fn new() -> ChannelLevels {
        let mut tables = [[0u8; 256]; 3];
        for (channel, table) in tables.iter_mut().enumerate() {
            for (c, level) in table.iter_mut().enumerate() {
                let mut rgb = [0u8; 3];
                rgb[channel] = c as u8;
                // The index of (c, 0, 0), (0, c, 0), (0, 0, c): each channel's term alone.
                *level = palette_index(&rgb);
            }
        }
        ChannelLevels(tables)
    }

    /// The palette index of `rgb`, equal to [`palette_index`]: its terms add up.
    fn index(&self, rgb: &[u8]) -> u8 {
        self.0[0][usize::from(rgb[0])]
            + self.0[1][usize::from(rgb[1])]
            + self.0[2][usize::from(rgb[2])]
    }
}

/// One GIF frame: the caption lines above, the figure below.
fn draw_frame<DB: DrawingBackend>(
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
fn signed_newton_metres(torque: f64) -> String {
    let rounded = torque.round();
    if rounded == 0.0 {
        "0".to_owned()
    } else {
        format!("{rounded:+.0}")
    }
}

fn text<DB: DrawingBackend>(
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
fn draw_pose<DB: DrawingBackend>(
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
fn metre_chart<'a, DB: DrawingBackend>(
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

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Belt, segments, joints and the torque display, in lab metres.
fn draw_figure<DB: DrawingBackend>(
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
fn draw_intact_side<DB: DrawingBackend>(chart: &Chart<'_, DB>, body: &BodyPose) -> Result<()> {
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
fn pixels_of<DB: DrawingBackend>(chart: &Chart<'_, DB>, metres: f64) -> i32 {
    let range = chart.plotting_area().get_x_range();
    let width = f64::from(chart.plotting_area().dim_in_pixel().0.max(1));
    (metres / (range.end - range.start) * width)
        .round()
        .max(1.0) as i32
}

fn tuple(p: [f64; 2]) -> (f64, f64) {
    (p[0], p[1])
}

/// The belt at y = 0 with marks that move backwards at the belt speed: a foot in stance moves
/// with them.
fn draw_belt<DB: DrawingBackend>(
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
fn torque_colour(ratio: f64) -> RGBColor {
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
fn draw_torque_arc<DB: DrawingBackend>(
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
fn arrow_head(c: [f64; 2], end: f64, sense: f64, ratio: f64) -> Vec<(f64, f64)> {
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

/// `stride_phases.png`: one column per set, one row per phase of [`GRID_PHASES`].
fn write_phase_grid(path: &Path, strides: &[Stride], view: &View) -> Result<()> {
    let columns = strides.len().max(1) as u32;
    let size = (
        GRID_LABELS + columns * CELL.0,
        GRID_HEADER + GRID_PHASES.len() as u32 * CELL.1 + GRID_FOOTER,
    );
    legsim_figure::png::write_atomic(path, size, |root| draw_phase_grid(root, strides, view))
}

fn draw_phase_grid(root: &Area, strides: &[Stride], view: &View) -> Result<()> {
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let (rest, footer) = root.split_vertically(root.dim_in_pixel().1 - GRID_FOOTER);
    let intact = if strides
        .iter()
        .any(|s| s.samples.iter().any(|x| x.body.is_some()))
    {
        " Light grey: the trunk and the intact leg."
    } else {
        ""
    };
    let legend = format!(
        "Lab metres, belt at y = 0. Foot and arc: ankle torque, red plantarflexor, blue \
         dorsiflexor, full colour at {:.0} N.m. Thin line: the toe's path over the stride.{intact}",
        view.torque_scale
    );
    text(&footer, &legend, (12, 8), 16)?;
    let (header, body) = rest.split_vertically(GRID_HEADER);
    let (_, header) = header.split_horizontally(GRID_LABELS);
    let (labels, cells) = body.split_horizontally(GRID_LABELS);
    let rows = GRID_PHASES.len();
    for (i, stride) in strides.iter().enumerate() {
        let x = (i as u32 * CELL.0 + CELL.0 / 2 - 30) as i32;
        header
            .draw(&Text::new(
                format!("Set {}", stride.set),
                (x, 8),
                (FONT, 24).into_font().color(&colour(i)),
            ))
            .map_err(|e| anyhow!("{e}"))?;
    }
    for (r, (percent, event)) in GRID_PHASES.iter().enumerate() {
        let y = (r as u32 * CELL.1 + CELL.1 / 2 - 20) as i32;
        text(&labels, &format!("{percent:.0} %"), (12, y), 24)?;
        text(&labels, event, (12, y + 30), 15)?;
    }
    let grid = cells.split_evenly((rows, strides.len().max(1)));
    for (r, (percent, _)) in GRID_PHASES.iter().enumerate() {
        for (c, stride) in strides.iter().enumerate() {
            let cell = &grid[r * strides.len() + c];
            if let Some(sample) = sample_at(stride, *percent) {
                draw_cell(cell, stride, sample, view)?;
            }
        }
    }
    Ok(())
}

/// One cell of the grid: the figure, and the sample's torque in the corner.
fn draw_cell(cell: &Area, stride: &Stride, sample: &Sample, view: &View) -> Result<()> {
    draw_pose(cell, stride, sample, view, 11)?;
    let contact = match sample.grf_y {
        Some(f) if f > STANCE_FORCE => "   stance",
        Some(_) => "   swing",
        None => "",
    };
    let label = format!(
        "{:.0} %   {} N.m{contact}",
        sample.phase * 100.0,
        signed_newton_metres(sample.torque)
    );
    text(cell, &label, (48, 12), 14)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A made-up but plausible gait: stance to 62 %, the knee flexing to 60 deg in swing, the
    /// thigh swinging +-20 deg about vertical, a plantarflexor torque peaking at push-off.
    fn synthetic_csv(path: &Path, strides: usize, omit: Option<&str>) {
        let step = 0.01;
        let period = 1.0;
        let mut header = vec!["time", PHASE, TORQUE, GRF_Y];
        header.extend(POSE_COLUMNS);
        // The whole body's own columns (hip_x, hip_height, knee and ankle are shared).
        header.extend([
            "plant.trunk_pitch",
            "plant.hip_angle",
            "plant.intact_hip_angle",
        ]);
        header.extend(["plant.intact_knee_angle", "plant.intact_ankle_angle"]);
        let keep: Vec<bool> = header.iter().map(|h| Some(*h) != omit).collect();
        let mut csv = csv::Writer::from_path(path).unwrap();
        let kept = |row: Vec<String>| {
            row.into_iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(v, _)| v)
        };
        csv.write_record(kept(header.iter().map(|h| h.to_string()).collect()))
            .unwrap();
        let rows = (strides as f64 * period / step) as usize + 5;
        for i in 0..rows {
            let t = i as f64 * step;
            let phase = (t / period).fract();
            let stance = phase < 0.62;
            let swing = ((phase - 0.62) / 0.38).clamp(0.0, 1.0);
            let knee = 0.1 + 0.95 * (PI * swing).sin().powi(2);
            let thigh = PI / 2.0 + 0.35 * (2.0 * PI * phase).cos();
            let ankle = 0.15 * (2.0 * PI * phase).sin();
            let torque =
                100.0 * (-((phase - 0.5) / 0.08).powi(2)).exp() - 5.0 * (phase < 0.1) as u8 as f64;
            let values = [
                t,
                phase,
                torque,
                if stance { 600.0 } else { 0.0 },
                0.0,
                0.92,
                0.004,
                thigh,
                knee,
                ankle,
                0.1,
                thigh - PI / 2.0 + 0.1,
                -(thigh - PI / 2.0) + 0.1,
                0.1,
                0.0,
            ];
            csv.write_record(kept(values.iter().map(|v| v.to_string()).collect()))
                .unwrap();
        }
        csv.flush().unwrap();
    }

    #[test]
    fn the_channel_tables_give_every_colour_its_palette_index() {
        let levels = ChannelLevels::new();
        for r in 0..=255u8 {
            for g in 0..=255u8 {
                for b in 0..=255u8 {
                    assert_eq!(levels.index(&[r, g, b]), palette_index(&[r, g, b]));
                }
            }
        }
    }

    /// Frames in a GIF: its image descriptors, counted with the `gif` crate's decoder.
    fn gif_frames(path: &Path) -> usize {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = options
            .read_info(std::fs::File::open(path).unwrap())
            .unwrap();
        let mut frames = 0;
        while decoder.read_next_frame().unwrap().is_some() {
            frames += 1;
        }
        frames
    }

    #[test]
    fn draws_a_gif_per_set_and_the_phase_grid() {
        let dir = tempfile::tempdir().unwrap();
        let sets = vec!["A".to_owned(), "B".to_owned()];
        for set in &sets {
            synthetic_csv(&results_path(dir.path(), set), 3, None);
        }
        let tables: Vec<Table> = sets
            .iter()
            .map(|set| Table::read_csv(&results_path(dir.path(), set)).unwrap())
            .collect();
        let runs: Vec<(&str, &Table)> = sets.iter().map(String::as_str).zip(&tables).collect();
        // The prescribed limb's figures (the demo's default subject is drawn whole, below).
        write_stride_figures(dir.path(), &runs, &["plant.subject=0".to_owned()]).unwrap();
        for set in &sets {
            let gif = dir.path().join(format!("stride_{set}.gif"));
            let bytes = std::fs::read(&gif).unwrap();
            assert_eq!(&bytes[..6], b"GIF89a");
            assert_eq!(gif_frames(&gif), frame_count(1.0));
        }
        let png = std::fs::read(dir.path().join("stride_phases.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(png.len() > 10_000);
        // Nothing left over from the atomic writes.
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2 * sets.len() + 1
        );
    }

    #[test]
    fn the_amputee_is_drawn_whole() {
        // subject = 2: the prosthetic side posed by the body's own kinematics, with the trunk and
        // the intact leg; and the figures are drawn.
        let dir = tempfile::tempdir().unwrap();
        let path = results_path(dir.path(), "A");
        synthetic_csv(&path, 3, None);
        let params = vec!["plant.subject=2".to_owned()];
        let figure = Figure::of(&configured_plant(&params).unwrap());
        assert!(matches!(figure, Figure::WholeBody(_)));
        let stride = load_last_stride(&path, "A", &figure).unwrap();
        for s in &stride.samples {
            let body = s.body.expect("the whole body");
            assert_eq!(s.pose.hip, body.hip);
            assert!(body.trunk_top[1] > body.hip[1] + 0.4);
            assert!(body.legs[1].ankle[1] < body.legs[1].knee[1]);
        }
        let table = Table::read_csv(&path).unwrap();
        write_stride_figures(dir.path(), &[("A", &table)], &params).unwrap();
        assert!(dir.path().join("stride_A.gif").exists());
    }

    #[test]
    fn the_last_complete_stride_is_the_one_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let path = results_path(dir.path(), "A");
        synthetic_csv(&path, 3, None);
        let figure = Figure::of(&configured_plant(&[]).unwrap());
        let stride = load_last_stride(&path, "A", &figure).unwrap();
        assert_eq!(stride.samples.len(), 100);
        assert!((stride.duration - 1.0).abs() < 1e-9);
        assert!(stride.samples[0].phase < 0.02);
        assert!(stride.samples.last().unwrap().phase > 0.98);
        assert_eq!(frame_count(stride.duration), 25);
        assert_eq!(frame_delay_ms(stride.duration, 25), 40);
        assert_eq!(frame_count(1.3), 33);
        assert_eq!(frame_delay_ms(1.3, 33), 40);
    }

    #[test]
    fn a_missing_column_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = results_path(dir.path(), "A");
        synthetic_csv(&path, 2, Some("plant.knee_angle"));
        let figure = Figure::of(&configured_plant(&[]).unwrap());
        let err = load_last_stride(&path, "A", &figure).unwrap_err();
        let text = format!("{err:#}");
        assert!(text.contains("plant.knee_angle"), "{text}");
        assert!(text.contains("results_A.csv"), "{text}");
        assert!(is_missing_column(&err));
        // The demo skips the figures of such a file with a warning instead of failing.
        let table = Table::read_csv(&path).unwrap();
        write_stride_figures(dir.path(), &[("A", &table)], &[]).unwrap();
        assert!(!dir.path().join("stride_A.gif").exists());
    }

    #[test]
    fn user_plant_parameters_move_the_chain() {
        let nominal = configured_plant(&[]).unwrap().physics().chain();
        let params = vec![
            "plant.limb_length_offset=0.05".to_owned(),
            "controller.stride_period=1.2".to_owned(),
            "plant.not_a_variable=1".to_owned(),
        ];
        let longer = configured_plant(&params).unwrap().physics().chain();
        assert!((longer.shank_length - nominal.shank_length - 0.05).abs() < 1e-9);
        let bad = configured_plant(&["plant.body_mass=heavy".to_owned()]).unwrap_err();
        assert!(format!("{bad:#}").contains("body_mass"), "{bad:#}");
    }

    #[test]
    fn equal_aspect_keeps_a_metre_square() {
        let view = View {
            x: (-0.5, 0.5),
            y: (0.0, 2.0),
            torque_scale: 1.0,
            belt_speed: 0.7,
        };
        let ((x0, x1), (y0, y1)) = equal_aspect(&view, (400, 200));
        assert!(((x1 - x0) / 400.0 - (y1 - y0) / 200.0).abs() < 1e-12);
        assert!(x1 - x0 >= 1.0 && y1 - y0 >= 2.0 - 1e-12);
    }

    #[test]
    fn torque_colours_run_from_blue_through_grey_to_red() {
        assert_eq!(torque_colour(0.0), RGBColor(200, 200, 200));
        assert_eq!(torque_colour(1.0), RGBColor(214, 39, 40));
        assert_eq!(torque_colour(-2.0), RGBColor(31, 119, 180));
    }
}
