//! The font of every figure's text: DejaVu Sans 2.37 (Bitstream Vera licence with the DejaVu
//! changes in the public domain, `assets/DejaVuSans-LICENSE.txt`; the same file as Debian's
//! fonts-dejavu-core `DejaVuSans.ttf`), embedded so that a figure draws its text on any machine:
//! plotters' ab_glyph backend has no system fonts. `LEGSIM_FONT` names a TrueType file to use
//! instead.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::style::{FontStyle, register_font};

/// The family name the figures' text styles use (`(FAMILY, 22)`).
pub const FAMILY: &str = "legsim-sans";

/// The embedded font.
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers [`FAMILY`] with plotters, once per process: the embedded font, or the file
/// `LEGSIM_FONT` names (an error that says so when it cannot be read or parsed).
pub fn register() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let (bytes, source): (&'static [u8], String) = match std::env::var_os("LEGSIM_FONT") {
                Some(path) => {
                    let path = Path::new(&path);
                    let bytes = read(path).map_err(|e| format!("{e:#}"))?;
                    (
                        Box::leak(bytes.into_boxed_slice()),
                        path.display().to_string(),
                    )
                }
                None => (DEJAVU_SANS, "the embedded DejaVu Sans".to_owned()),
            };
            register_font(FAMILY, FontStyle::Normal, bytes)
                .map_err(|_| format!("{source} is not a usable TrueType font"))
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

/// A font file's bytes, or an error that says what `LEGSIM_FONT` must be.
pub fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| {
        anyhow!(
            "cannot read the plot font {} (LEGSIM_FONT): {e}; set it to a TrueType font file, \
             or unset it for the embedded DejaVu Sans",
            path.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_font_file_is_a_clear_error() {
        let err = read(Path::new("/nonexistent/font.ttf")).unwrap_err();
        let text = format!("{err:#}");
        assert!(
            text.contains("LEGSIM_FONT") && text.contains("/nonexistent/font.ttf"),
            "{text}"
        );
    }

    #[test]
    fn the_embedded_font_is_a_truetype_font() {
        // The TrueType version tag (0x00010000) opens the file.
        assert_eq!(&DEJAVU_SANS[..4], &[0, 1, 0, 0]);
        assert!(register().is_ok());
    }
}
