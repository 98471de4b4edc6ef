//! A stride as an animated GIF: the frames picked from its rows, drawn, mapped to a fixed
//! palette and LZW-encoded.

use super::*;

/// GIF frame delay (ms): 25 frames per second, what every viewer shows as given (browsers slow
/// down delays under 20 ms).
pub(super) const FRAME_DELAY_MS: f64 = 40.0;

/// Frames per stride: about 25-50 are smooth enough and keep the file small.
pub(super) const MIN_FRAMES: usize = 25;

pub(super) const MAX_FRAMES: usize = 50;

pub(super) const GIF_SIZE: (u32, u32) = (560, 640);

/// Frames of the stride's GIF: one per 40 ms (`FRAME_DELAY_MS`) of the stride, within 25-50.
/// Rounded up, so that the frames are at most that far apart and the delay below rounds to it.
pub fn frame_count(duration: f64) -> usize {
    let frames = (duration * 1000.0 / FRAME_DELAY_MS).ceil();
    (frames as usize).clamp(MIN_FRAMES, MAX_FRAMES)
}

/// The frame delay (ms) that plays `frames` frames in the stride's duration, rounded up to the
/// GIF's 10 ms: real time or a little slower.
pub(super) fn frame_delay_ms(duration: f64, frames: usize) -> u32 {
    let ms = duration * 1000.0 / frames as f64;
    ((ms / 10.0).ceil() * 10.0).max(20.0) as u32
}

/// Evenly spaced rows of the stride, `frames` of them, the heel strike first.
pub(super) fn frame_samples(stride: &Stride, frames: usize) -> Vec<&Sample> {
    let n = stride.samples.len();
    (0..frames)
        .filter_map(|k| stride.samples.get(k * n / frames))
        .collect()
}

/// The sample nearest to `percent` of the stride's gait phase.
pub(super) fn sample_at(stride: &Stride, percent: f64) -> Option<&Sample> {
    let target = percent / 100.0;
    stride.samples.iter().min_by(|a, b| {
        (a.phase - target)
            .abs()
            .total_cmp(&(b.phase - target).abs())
    })
}

pub(super) fn write_gif(path: &Path, stride: &Stride, view: &View) -> Result<()> {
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
pub(super) const LEVELS: [u32; 3] = [6, 7, 6];

/// The palette as GIF wants it: RGB triples, index `(r * 7 + g) * 6 + b`.
pub(super) fn palette() -> Vec<u8> {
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
pub(super) fn palette_index(rgb: &[u8]) -> u8 {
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
pub(super) struct ChannelLevels([[u8; 256]; 3]);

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
