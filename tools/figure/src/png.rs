//! PNG figures written like every other result file (SECURITY.md, "Results are replaced, not
//! truncated"): drawn into memory, encoded, then written through
//! [`legsim_cosim::output::write_atomic`] (`NAME.XXXXXX.partial` in the target's directory,
//! renamed on success). plotters' own file backend creates the file and writes it in place, so
//! a failed or interrupted write left a truncated PNG in place of an existing one.

use std::path::Path;

use anyhow::{Context, Result, anyhow};
use image::ImageEncoder;
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea};

/// The drawing area of a figure being drawn into memory.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws a `size` (width, height) figure with `draw` and writes it to `path` as a PNG: `path`
/// is either replaced whole or left as it was.
pub fn write_atomic(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<()>,
) -> Result<()> {
    let rgb = render(size, draw).with_context(|| format!("cannot draw {}", path.display()))?;
    let png = encode(&rgb, size).with_context(|| format!("cannot encode {}", path.display()))?;
    legsim_cosim::output::write_atomic(path, &png)
}

/// The figure's pixels, RGB, row by row.
fn render(size: (u32, u32), draw: impl FnOnce(&Area<'_>) -> Result<()>) -> Result<Vec<u8>> {
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(rgb)
}

fn encode(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png).write_image(
        rgb,
        width,
        height,
        image::ColorType::Rgb8,
    )?;
    Ok(png)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::{RED, WHITE};

    #[test]
    fn writes_a_decodable_png_of_the_drawing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        write_atomic(&path, (4, 3), |root| {
            root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
            root.draw_pixel((1, 2), &RED).map_err(|e| anyhow!("{e}"))
        })
        .unwrap();
        let image = image::open(&path).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (4, 3));
        assert_eq!(image.get_pixel(1, 2).0, [255, 0, 0]);
        assert_eq!(image.get_pixel(0, 0).0, [255, 255, 255]);
    }

    #[test]
    fn a_failed_drawing_leaves_the_existing_file_and_no_partial() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        std::fs::write(&path, "old").unwrap();
        let err = write_atomic(&path, (4, 3), |_| Err(anyhow!("no font"))).unwrap_err();
        assert!(format!("{err:#}").contains("no font"), "{err:#}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
