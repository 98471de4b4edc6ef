//! `stride_phases.png`: every set at the same phases of its stride, a cell each.

use super::*;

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

pub(super) const CELL: (u32, u32) = (300, 300);

pub(super) const GRID_HEADER: u32 = 40;

pub(super) const GRID_LABELS: u32 = 120;

pub(super) const GRID_FOOTER: u32 = 36;

/// `stride_phases.png`: one column per set, one row per phase of [`GRID_PHASES`].
pub(super) fn write_phase_grid(path: &Path, strides: &[Stride], view: &View) -> Result<()> {
    let columns = strides.len().max(1) as u32;
    let size = (
        GRID_LABELS + columns * CELL.0,
        GRID_HEADER + GRID_PHASES.len() as u32 * CELL.1 + GRID_FOOTER,
    );
    legsim_figure::png::write_atomic(path, size, |root| draw_phase_grid(root, strides, view))
}

pub(super) fn draw_phase_grid(root: &Area, strides: &[Stride], view: &View) -> Result<()> {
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
pub(super) fn draw_cell(cell: &Area, stride: &Stride, sample: &Sample, view: &View) -> Result<()> {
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
