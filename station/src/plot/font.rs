//! Loading DejaVu Sans once per process and registering it with plotters as "sans-serif".

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::style::FontStyle;

use super::PlotError;

/// Where Debian's `fonts-dejavu-core` puts the font.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// The family name charts ask for.
pub(crate) const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

fn register() -> Result<(), String> {
    let bytes = std::fs::read(FONT_PATH).map_err(|error| error.to_string())?;
    // plotters keeps fonts for the process's lifetime; leaking the one copy is what 'static asks for.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
        .map_err(|_| "not a valid TrueType font".to_owned())
}

/// Make sure the font is registered before drawing `chart`.
pub(crate) fn ensure_font(chart: &Path) -> Result<(), PlotError> {
    REGISTERED
        .get_or_init(register)
        .clone()
        .map_err(|reason| PlotError::Font {
            path: chart.to_owned(),
            font: PathBuf::from(FONT_PATH),
            reason,
        })
}
