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
//!
//! By job: `stride.rs` cuts the stride out of the results, `draw.rs` draws a frame, `encode.rs`
//! makes the GIF, `grid.rs` the phase grid; this file chooses the frames' common view and
//! writes the figures.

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

mod draw;
mod encode;
mod grid;
mod stride;

use draw::*;
use encode::*;
use grid::*;
use stride::*;

pub use encode::frame_count;
pub use grid::GRID_PHASES;
pub use stride::{Figure, Sample, Stride, configured_plant, load_last_stride, stride_of};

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
    params: &[legsim_cosim::params::ParamOverride],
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
        write_stride_figures(dir.path(), &runs, &["plant.subject=0".parse().unwrap()]).unwrap();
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
        let params = vec!["plant.subject=2".parse().unwrap()];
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
        let params = legsim_cosim::params::parse_all(
            [
                "plant.limb_length_offset=0.05",
                "controller.stride_period=1.2",
                "plant.not_a_variable=1",
            ],
            "--param",
        )
        .unwrap();
        let longer = configured_plant(&params).unwrap().physics().chain();
        assert!((longer.shank_length - nominal.shank_length - 0.05).abs() < 1e-9);
        let bad = configured_plant(&["plant.body_mass=heavy".parse().unwrap()]).unwrap_err();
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
