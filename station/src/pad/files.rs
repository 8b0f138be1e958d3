//! Where the station keeps pad calibrations, and loading them without ever failing the session.

use std::path::{Path, PathBuf};

use calibration::file;
use calibration::pad::PadCalibrations;

/// File name of the pad calibration store.
pub const CALIBRATION_FILE: &str = "pad_calibration.json";

/// The default pad calibration file in the station's configuration directory, if the system has one.
pub fn default_calibration_path() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|directories| directories.config_dir().join(CALIBRATION_FILE))
}

/// Load pad calibrations. A missing file means no pad is calibrated yet; a broken one is reported in the
/// returned message and also treated as empty, so the station works on (and sends nothing from the pad).
pub fn load_calibrations(path: &Path) -> (PadCalibrations, Option<String>) {
    match file::load::<PadCalibrations>(path) {
        Ok(store) => (store, None),
        Err(file::FileError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            (PadCalibrations::default(), None)
        }
        Err(error) => (PadCalibrations::default(), Some(error.to_string())),
    }
}
