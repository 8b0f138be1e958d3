//! The files of one session: a session too long for one file is split into parts named so that they sort
//! (`2026-12-12T11-05-40_sim_live-part0001.mcap`, `…-part0002.mcap`, …), and readers open them as one.
//!
//! A session starts in the file it was asked for (`X.mcap`). Only when it first rotates is that file
//! renamed `X-part0001.mcap` and the session continued in `X-part0002.mcap`; so a short session is one
//! plain file, as before, and `X.mcap` still names the split session: [`session_parts`] finds its parts.

use std::path::{Path, PathBuf};

use crate::error::LogsError;

/// The suffix between a session's name and a part's number.
const PART_MARK: &str = "-part";

/// The path of part `index` (from 1) of the session recorded as `session`: `X.mcap` → `X-part0001.mcap`.
pub fn part_path(session: &Path, index: u32) -> PathBuf {
    let stem = session
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_default();
    session.with_file_name(format!("{stem}{PART_MARK}{index:04}.mcap"))
}

/// The session name and part number of a part's file name (`X-part0002.mcap` → (`X`, 2)).
pub(crate) fn parse_part(file_name: &str) -> Option<(&str, u32)> {
    let base = file_name.strip_suffix(".mcap")?;
    let at = base.rfind(PART_MARK)?;
    let digits = &base[at + PART_MARK.len()..];
    if digits.len() < 4 || !digits.bytes().all(|byte| byte.is_ascii_digit()) {
        return None;
    }
    Some((&base[..at], digits.parse().ok()?))
}

/// The files of the session at `path`, in order:
///
/// - a directory: the parts of the one session it holds (or its one plain `.mcap` file);
/// - a part (`X-part0003.mcap`): every part of `X` still on disk;
/// - `X.mcap` that no longer exists but has parts: those parts;
/// - any other file: itself.
///
/// Parts deleted by retention leave a session that starts at a later part; that is not an error.
pub fn session_parts(path: &Path) -> Result<Vec<PathBuf>, LogsError> {
    if path.is_dir() {
        return directory_parts(path);
    }
    let file_name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if let Some((session, _)) = parse_part(&file_name) {
        let parts = parts_of(&directory, session)?;
        return Ok(if parts.is_empty() {
            vec![path.to_path_buf()]
        } else {
            parts
        });
    }
    if !path.exists()
        && let Some(session) = file_name.strip_suffix(".mcap")
    {
        let parts = parts_of(&directory, session)?;
        if !parts.is_empty() {
            return Ok(parts);
        }
    }
    Ok(vec![path.to_path_buf()])
}

/// `(number, path)` of every part of `session` in `directory`, sorted by number.
fn parts_of(directory: &Path, session: &str) -> Result<Vec<PathBuf>, LogsError> {
    let mut parts: Vec<(u32, PathBuf)> = list(directory)?
        .into_iter()
        .filter_map(|(name, path)| {
            let (of, number) = parse_part(&name)?;
            (of == session).then_some((number, path))
        })
        .collect();
    parts.sort();
    Ok(parts.into_iter().map(|(_, path)| path).collect())
}

fn directory_parts(directory: &Path) -> Result<Vec<PathBuf>, LogsError> {
    let files = list(directory)?;
    let mut sessions: Vec<String> = Vec::new();
    let mut plain: Vec<PathBuf> = Vec::new();
    for (name, path) in &files {
        match parse_part(name) {
            Some((session, _)) if !sessions.iter().any(|known| known == session) => {
                sessions.push(session.to_string());
            }
            Some(_) => {}
            None => plain.push(path.clone()),
        }
    }
    match (sessions.as_slice(), plain.as_slice()) {
        ([session], []) => parts_of(directory, session),
        ([], [file]) => Ok(vec![file.clone()]),
        ([], []) => Err(LogsError::NotOneSession {
            path: directory.to_path_buf(),
            reason: "holds no .mcap file".into(),
        }),
        _ => {
            let mut names: Vec<String> = sessions;
            names.extend(
                plain
                    .iter()
                    .filter_map(|path| path.file_name().map(|name| name.to_string_lossy().into_owned())),
            );
            names.sort();
            Err(LogsError::NotOneSession {
                path: directory.to_path_buf(),
                reason: format!(
                    "holds more than one session ({}); name one of its files",
                    names.join(", ")
                ),
            })
        }
    }
}

/// `(file name, path)` of the visible `.mcap` files in `directory` (temporary `.X.partial` files and
/// `X.mcap.unfinished` originals are not logs).
fn list(directory: &Path) -> Result<Vec<(String, PathBuf)>, LogsError> {
    let entries = std::fs::read_dir(directory)
        .map_err(|source| LogsError::io("list log directory", directory, source))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| LogsError::io("list log directory", directory, source))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || !name.ends_with(".mcap") {
            continue;
        }
        files.push((name, entry.path()));
    }
    files.sort();
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_named_so_they_sort_and_parse_back() {
        let session = Path::new("/logs/2026-12-12T11-05-40_sim_live.mcap");
        let part = part_path(session, 2);
        assert_eq!(
            part,
            Path::new("/logs/2026-12-12T11-05-40_sim_live-part0002.mcap")
        );
        assert_eq!(
            parse_part("2026-12-12T11-05-40_sim_live-part0002.mcap"),
            Some(("2026-12-12T11-05-40_sim_live", 2))
        );
        assert_eq!(parse_part("x-part12.mcap"), None);
        assert_eq!(parse_part("x-part0012.mcap.unfinished"), None);
        assert!(part_path(session, 9) < part_path(session, 10));
    }

    #[test]
    fn a_session_is_found_from_its_name_a_part_or_its_directory() {
        let directory = std::env::temp_dir().join(format!("logs-parts-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        std::fs::create_dir_all(&directory).unwrap();
        let session = directory.join("run.mcap");
        for index in [2, 3, 1] {
            std::fs::write(part_path(&session, index), b"x").unwrap();
        }
        std::fs::write(directory.join("other-x.txt"), b"x").unwrap();
        let expected: Vec<PathBuf> = (1..=3).map(|index| part_path(&session, index)).collect();
        assert_eq!(session_parts(&session).unwrap(), expected);
        assert_eq!(session_parts(&part_path(&session, 2)).unwrap(), expected);
        assert_eq!(session_parts(&directory).unwrap(), expected);
        std::fs::write(directory.join("another.mcap"), b"x").unwrap();
        let refused = session_parts(&directory).unwrap_err().to_string();
        assert!(
            refused.contains("more than one session (another.mcap, run)"),
            "{refused}"
        );
        let plain = directory.join("another.mcap");
        assert_eq!(session_parts(&plain).unwrap(), vec![plain.clone()]);
        let _ = std::fs::remove_dir_all(&directory);
    }
}
