//! The resolver's precedence (flag, user config, embedded), its refusal of missing and broken overrides,
//! and a parse of every embedded calibration.

use std::path::{Path, PathBuf};

use super::*;
use crate::gait_database::GaitDatabase;
use crate::policy::{HandTunedPolicy, LearnedPolicyFile};
use crate::tdsm_model::TdsmModelFile;
use crate::walk_cycle::WalkCycleFile;

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("calibration-source-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

#[test]
fn every_embedded_calibration_parses() {
    embedded::<GaitDatabase>(&GAIT_DATABASE).unwrap();
    embedded::<WalkCycleFile>(&WALK_CYCLE).unwrap();
    embedded::<TdsmModelFile>(&TDSM_MODEL).unwrap();
    embedded::<HandTunedPolicy>(&HAND_TUNED_POLICY).unwrap();
    embedded::<LearnedPolicyFile>(&LEARNED_POLICY).unwrap();
    let names: Vec<&str> = ALL.iter().map(|shipped| shipped.file_name).collect();
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(
        unique.len(),
        names.len(),
        "two calibrations share a user-config name: {names:?}"
    );
}

/// The embedded copy is the file in the source tree, byte for byte (a stale build would differ).
#[test]
fn the_embedded_copies_are_the_source_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for shipped in ALL {
        let on_disk = std::fs::read(root.join(shipped.source_file)).unwrap();
        assert!(
            on_disk == shipped.bytes,
            "{} differs from its embedded copy",
            shipped.source_file
        );
    }
}

#[test]
fn without_overrides_the_embedded_default_is_used_and_said() {
    let empty = scratch("empty");
    let resolved = resolve::<GaitDatabase>(&GAIT_DATABASE, None, Some(&empty)).unwrap();
    assert_eq!(resolved.source, Source::Embedded);
    assert_eq!(resolved.value, embedded::<GaitDatabase>(&GAIT_DATABASE).unwrap());
    assert_eq!(
        resolved.description(),
        "gait database: embedded default (built into this binary from calibration/data/gaits.json)"
    );
    let no_home = resolve::<GaitDatabase>(&GAIT_DATABASE, None, None).unwrap();
    assert_eq!(no_home.source, Source::Embedded);
    std::fs::remove_dir_all(empty).unwrap();
}

#[test]
fn a_flag_beats_the_user_config_which_beats_the_embedded_default() {
    let directory = scratch("precedence");
    let mut database = embedded::<GaitDatabase>(&GAIT_DATABASE).unwrap();
    database.entries[0].note = "user config copy".into();
    let user = user_file(&GAIT_DATABASE, &directory);
    file::save(&user, &database).unwrap();
    database.entries[0].note = "flag copy".into();
    let flag = directory.join("elsewhere.json");
    file::save(&flag, &database).unwrap();

    let from_user = resolve::<GaitDatabase>(&GAIT_DATABASE, None, Some(&directory)).unwrap();
    assert_eq!(from_user.source, Source::UserConfig(user.clone()));
    assert_eq!(from_user.value.entries[0].note, "user config copy");
    assert_eq!(
        from_user.description(),
        format!("gait database: {} (user config)", user.display())
    );

    let from_flag = resolve::<GaitDatabase>(&GAIT_DATABASE, Some(&flag), Some(&directory)).unwrap();
    assert_eq!(from_flag.source, Source::Flag(flag.clone()));
    assert_eq!(from_flag.value.entries[0].note, "flag copy");
    assert!(from_flag.description().ends_with("(given on the command line)"));
    std::fs::remove_dir_all(directory).unwrap();
}

#[test]
fn a_missing_flag_file_is_an_error_naming_it() {
    let missing = Path::new("/nonexistent/nao-station/gaits.json");
    let error = resolve::<GaitDatabase>(&GAIT_DATABASE, Some(missing), None).unwrap_err();
    assert_eq!(error.origin, Source::Flag(missing.to_owned()));
    let message = error.to_string();
    assert!(
        message.contains("gait database file given on the command line")
            && message.contains("/nonexistent/nao-station/gaits.json"),
        "{message}"
    );
}

#[test]
fn a_broken_user_config_file_is_an_error_not_a_fall_back() {
    let directory = scratch("broken");
    let user = user_file(&TDSM_MODEL, &directory);
    std::fs::write(&user, b"{ not json").unwrap();
    let error = resolve::<TdsmModelFile>(&TDSM_MODEL, None, Some(&directory)).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("terrain model override in the user config directory")
            && message.contains(&user.display().to_string())
            && message.contains("line 1"),
        "{message}"
    );
    // Valid JSON of another kind is refused with the field named.
    std::fs::write(&user, GAIT_DATABASE.bytes).unwrap();
    let message = resolve::<TdsmModelFile>(&TDSM_MODEL, None, Some(&directory))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("`kind`") && message.contains("gait_database"),
        "{message}"
    );
    std::fs::remove_dir_all(directory).unwrap();
}

#[cfg(unix)]
#[test]
fn a_dangling_link_in_the_user_config_is_reported() {
    let directory = scratch("dangling");
    let user = user_file(&WALK_CYCLE, &directory);
    std::os::unix::fs::symlink(directory.join("moved-away.json"), &user).unwrap();
    let message = resolve::<WalkCycleFile>(&WALK_CYCLE, None, Some(&directory))
        .unwrap_err()
        .to_string();
    assert!(message.contains("walk_cycle.json"), "{message}");
    std::fs::remove_dir_all(directory).unwrap();
}
