//! DejaVu Sans, embedded in the binary and registered once per process with plotters as "sans-serif".
//!
//! The font is compiled in (station/assets/fonts, with its Bitstream Vera licence) rather than read from a
//! system path, so charts draw the same on any machine an installed station runs on, with no font package.

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::FontStyle;

use super::PlotError;

/// The embedded font file, DejaVu Sans 2.37 (licence: station/assets/fonts/LICENSE-DejaVu.txt).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// What the embedded font is, for error messages.
pub const FONT_NAME: &str = "DejaVu Sans (embedded, station/assets/fonts/DejaVuSans.ttf)";

/// The family name charts ask for.
pub(crate) const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

fn register() -> Result<(), String> {
    plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
        .map_err(|_| "not a valid TrueType font".to_owned())
}

/// Make sure the font is registered before drawing `chart`.
pub(crate) fn ensure_font(chart: &Path) -> Result<(), PlotError> {
    REGISTERED
        .get_or_init(register)
        .clone()
        .map_err(|reason| PlotError::Font {
            path: chart.to_owned(),
            font: FONT_NAME,
            reason,
        })
}
