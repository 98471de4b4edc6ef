//! The figures' common parts, shared by the demo's (`gait_cycle.png`, the stride animations and
//! phase grid), the sweep's and the estimator's:
//!
//! - [`font`]: the font every figure's text is drawn in, DejaVu Sans, embedded (plotters'
//!   ab_glyph backend has no system fonts), or the TrueType file `LEGSIM_FONT` names;
//! - [`png`]: a figure drawn in memory, encoded and written through the output rule, so that a
//!   failed write leaves an existing file as it was.

pub mod font;
pub mod png;
