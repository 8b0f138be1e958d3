//! Every shipped calibration file is free of the paths of the machine it was made on: a file that names
//! `/home/…` or `/tmp/…` tells the next reader nothing and leaks who made it where.

use std::path::{Path, PathBuf};

/// Path prefixes that only mean something on one machine.
const LOCAL_PREFIXES: [&str; 4] = ["/home/", "/work/", "/tmp/", "/Users/"];

fn files_under(directory: &Path, found: &mut Vec<PathBuf>) -> Result<(), String> {
    let entries =
        std::fs::read_dir(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    for entry in entries {
        let path = entry
            .map_err(|error| format!("{}: {error}", directory.display()))?
            .path();
        if path.is_dir() {
            files_under(&path, found)?;
        } else {
            found.push(path);
        }
    }
    Ok(())
}

/// The local paths in `text`, each up to the next quote, comma or space.
fn local_paths(text: &str) -> Vec<&str> {
    LOCAL_PREFIXES
        .iter()
        .flat_map(|prefix| text.match_indices(prefix))
        .map(|(at, _)| {
            let end = text[at..]
                .find(['"', ',', ' '])
                .map_or(text.len(), |length| at + length);
            &text[at..end]
        })
        .collect()
}

#[test]
fn the_scan_finds_a_local_path_and_passes_a_file_name() {
    assert_eq!(
        local_paths(r#"{"source": "10 logs: /tmp/s6/demos/a.mcap, b.mcap"}"#),
        vec!["/tmp/s6/demos/a.mcap"]
    );
    assert!(local_paths(r#"{"source": "10 demonstration logs: a.mcap"}"#).is_empty());
}

#[test]
fn shipped_calibration_files_name_no_local_paths() -> Result<(), String> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let mut files = Vec::new();
    files_under(&data, &mut files)?;
    assert!(
        files.len() >= 5,
        "only {} files under {}",
        files.len(),
        data.display()
    );
    let mut offenders = Vec::new();
    for path in &files {
        let bytes = std::fs::read(path).map_err(|error| format!("{}: {error}", path.display()))?;
        let text = String::from_utf8_lossy(&bytes);
        for found in local_paths(&text) {
            offenders.push(format!("{}: `{found}`", path.display()));
        }
    }
    assert!(
        offenders.is_empty(),
        "local paths in shipped files:\n{}",
        offenders.join("\n")
    );
    Ok(())
}
