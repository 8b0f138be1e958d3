//! Session metadata and where session files go: one file per session, named by start time, robot and mode,
//! under the user's data directory (`~/.local/share/nao-station/logs/` on Linux).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::error::LogsError;

/// What a session is, written as the `session` metadata record of its file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SessionInfo {
    /// `live`, `loopback`, `lockstep`, `replay`, ... (goes into the file name).
    pub mode: String,
    /// Robot name or `sim` (goes into the file name).
    pub robot: String,
    /// The station's version.
    pub station_version: String,
    /// The seed of a simulated or lockstep run.
    pub seed: Option<u64>,
    /// Anything else worth keeping (terrain, operator, command line).
    pub extra: BTreeMap<String, String>,
}

impl SessionInfo {
    /// A session in `mode` with `robot`; the version is this crate's.
    pub fn new(mode: impl Into<String>, robot: impl Into<String>) -> Self {
        SessionInfo {
            mode: mode.into(),
            robot: robot.into(),
            station_version: env!("CARGO_PKG_VERSION").to_string(),
            seed: None,
            extra: BTreeMap::new(),
        }
    }

    /// The same, with a seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    /// The metadata record's key/value map.
    pub fn to_metadata(&self, started_unix_ns: u64) -> BTreeMap<String, String> {
        let mut map = self.extra.clone();
        map.insert("mode".into(), self.mode.clone());
        map.insert("robot".into(), self.robot.clone());
        map.insert("station_version".into(), self.station_version.clone());
        map.insert(
            "seed".into(),
            self.seed.map(|seed| seed.to_string()).unwrap_or_default(),
        );
        map.insert("started_unix_ns".into(), started_unix_ns.to_string());
        map
    }
}

/// A file the session loaded (parameters, a model, a policy): kept whole as an attachment, and by its
/// SHA-256 in a `loaded_file` metadata record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadedFile {
    /// `parameters`, `model`, `policy`, `calibration`, ...
    pub kind: String,
    /// File name or path as loaded.
    pub name: String,
    /// MIME type, e.g. `application/toml`.
    pub media_type: String,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

impl LoadedFile {
    /// Hex SHA-256 of the content.
    pub fn sha256(&self) -> String {
        use sha2::{Digest, Sha256};
        Sha256::digest(&self.bytes)
            .iter()
            .map(|byte| format!("{byte:02x}"))
            .collect()
    }
}

/// `~/.local/share/nao-station/logs` (or the platform's equivalent).
pub fn default_log_dir() -> Result<PathBuf, LogsError> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|dirs| dirs.data_dir().join("logs"))
        .ok_or(LogsError::NoDataDirectory)
}

/// `2026-12-12T11-05-40_sim_lockstep.mcap`: UTC start time, robot, mode. Characters that do not belong in
/// a file name are replaced by `-`.
pub fn session_file_name(session: &SessionInfo, started: SystemTime) -> String {
    let seconds = started
        .duration_since(UNIX_EPOCH)
        .map(|since| since.as_secs())
        .unwrap_or(0);
    let (year, month, day, hour, minute, second) = civil_time(seconds);
    format!(
        "{year:04}-{month:02}-{day:02}T{hour:02}-{minute:02}-{second:02}_{}_{}.mcap",
        file_name_part(&session.robot),
        file_name_part(&session.mode)
    )
}

/// A fresh path for a session in the default directory (created if missing); never an existing file.
pub fn default_log_path(session: &SessionInfo, started: SystemTime) -> Result<PathBuf, LogsError> {
    let directory = default_log_dir()?;
    std::fs::create_dir_all(&directory)
        .map_err(|source| LogsError::io("create log directory", &directory, source))?;
    Ok(unused_path(&directory, &session_file_name(session, started)))
}

/// `directory/name`, or `name` with `_2`, `_3`, ... before the extension if that exists.
pub fn unused_path(directory: &Path, name: &str) -> PathBuf {
    let first = directory.join(name);
    if !first.exists() {
        return first;
    }
    let stem = name.strip_suffix(".mcap").unwrap_or(name);
    (2..)
        .map(|number| directory.join(format!("{stem}_{number}.mcap")))
        .find(|candidate| !candidate.exists())
        .unwrap_or(first)
}

/// `2026-12-12T11:05:40.123Z` for Unix nanoseconds.
pub fn utc_string(unix_ns: u64) -> String {
    let (year, month, day, hour, minute, second) = civil_time(unix_ns / 1_000_000_000);
    let millis = unix_ns % 1_000_000_000 / 1_000_000;
    format!("{year:04}-{month:02}-{day:02}T{hour:02}:{minute:02}:{second:02}.{millis:03}Z")
}

fn file_name_part(text: &str) -> String {
    let cleaned: String = text
        .chars()
        .map(|character| {
            if character.is_ascii_alphanumeric() || character == '-' {
                character
            } else {
                '-'
            }
        })
        .collect();
    if cleaned.is_empty() {
        "unknown".into()
    } else {
        cleaned
    }
}

/// Split Unix seconds into a UTC calendar date and time (proleptic Gregorian, days-from-civil inverse).
fn civil_time(unix_seconds: u64) -> (i64, u32, u32, u64, u64, u64) {
    let days = i64::try_from(unix_seconds / 86_400).unwrap_or(0);
    let second_of_day = unix_seconds % 86_400;
    let shifted = days + 719_468;
    let era = shifted.div_euclid(146_097);
    let day_of_era = shifted.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1_460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = u32::try_from(day_of_year - (153 * month_index + 2) / 5 + 1).unwrap_or(1);
    let month = u32::try_from(if month_index < 10 {
        month_index + 3
    } else {
        month_index - 9
    })
    .unwrap_or(1);
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (
        year,
        month,
        day,
        second_of_day / 3_600,
        second_of_day % 3_600 / 60,
        second_of_day % 60,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn file_names_carry_utc_time_robot_and_mode() {
        // 2026-12-12T11:05:40Z
        let started = UNIX_EPOCH + Duration::from_secs(1_797_073_540);
        let session = SessionInfo::new("lockstep", "sim");
        assert_eq!(
            session_file_name(&session, started),
            "2026-12-12T11-05-40_sim_lockstep.mcap"
        );
        let odd = SessionInfo::new("live", "nao 7/blue");
        assert_eq!(
            session_file_name(&odd, UNIX_EPOCH),
            "1970-01-01T00-00-00_nao-7-blue_live.mcap"
        );
    }

    #[test]
    fn leap_days_are_dated_right() {
        // 2024-02-29T23:59:59Z
        assert_eq!(civil_time(1_709_251_199), (2024, 2, 29, 23, 59, 59));
        assert_eq!(civil_time(1_709_251_200), (2024, 3, 1, 0, 0, 0));
    }

    #[test]
    fn an_existing_name_gets_a_number() {
        let directory = std::env::temp_dir().join(format!("logs-session-{}", std::process::id()));
        std::fs::create_dir_all(&directory).expect("temp dir");
        std::fs::write(directory.join("a.mcap"), b"x").expect("write");
        assert_eq!(unused_path(&directory, "a.mcap"), directory.join("a_2.mcap"));
        assert_eq!(unused_path(&directory, "b.mcap"), directory.join("b.mcap"));
        std::fs::remove_dir_all(&directory).ok();
    }

    #[test]
    fn loaded_files_are_hashed_by_content() {
        let file = LoadedFile {
            kind: "parameters".into(),
            name: "gait.toml".into(),
            media_type: "application/toml".into(),
            bytes: b"abc".to_vec(),
        };
        assert_eq!(
            file.sha256(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
