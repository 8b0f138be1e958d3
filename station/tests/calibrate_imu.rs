//! `station calibrate-imu`, through the binary as an operator runs it: a log of the simulated robot
//! standing still gives the offsets `station run` measured for the same robot, written as a file that
//! sessions load; bad files and logs without a stand are refused with the file and the reason named.
#![allow(clippy::unwrap_used)] // Test helpers fail the test loudly, like the tests themselves.

use std::path::Path;
use std::process::{Command, Output};

fn station(arguments: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_station"))
        .args(arguments)
        .output()
        .unwrap()
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The offsets `station run` recorded in the log's station configuration.
fn recorded_offsets(log: &Path) -> [f64; 3] {
    let mut index = logs::reader::LogIndex::open(log).unwrap();
    let topic = session::topics::Topics::default().config;
    let message = index
        .replay()
        .map(Result::unwrap)
        .find(|message| *message.topic == *topic.name())
        .unwrap();
    let config: control::station::StationConfig = message.decode().unwrap();
    let offset = config.imu_calibration.unwrap().accelerometer_offset;
    [offset.x, offset.y, offset.z].map(f64::from)
}

#[test]
fn a_recorded_stand_calibrates_the_robot_and_bad_input_is_named() {
    let directory = std::env::temp_dir().join(format!("station-calibrate-imu-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let stand = directory.join("stand.mcap");
    let stand_text = stand.to_str().unwrap();
    // 4.5 s: the scripted operator asks to walk only after 5 s, so the robot stands throughout.
    let run = station(&[
        "run",
        "--course",
        "flat",
        "--duration",
        "4.5",
        "--seed",
        "3",
        "--push-rate",
        "0",
        "--record",
        stand_text,
    ]);
    assert!(run.status.success(), "{}", text(&run));

    let out = directory.join("imu_calibration.json");
    let calibrate = station(&[
        "calibrate-imu",
        "--log",
        stand_text,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(calibrate.status.success(), "{}", text(&calibrate));
    assert!(
        text(&calibrate).contains("standing frames"),
        "{}",
        text(&calibrate)
    );
    let file: calibration::imu::ImuCalibrationFile = calibration::file::load(&out).unwrap();
    let measured = file.calibration.accelerometer_offset;
    for (from_log, in_run) in [measured.x, measured.y, measured.z]
        .map(f64::from)
        .into_iter()
        .zip(recorded_offsets(&stand))
    {
        assert!(
            (from_log - in_run).abs() < 0.01,
            "{measured:?} against {:?}",
            recorded_offsets(&stand)
        );
    }

    // A session with a real robot loads the file; an out-of-range offset is refused with the field
    // named (the UI needs a terminal, so the loader it calls is checked directly).
    let mut value: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    value["content"]["calibration"]["accelerometer_offset"]["x"] = 7.0.into();
    let bad = directory.join("bad.json");
    std::fs::write(&bad, value.to_string()).unwrap();
    let message = station::setup::load_imu_calibration(Some(&bad))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("bad.json") && message.contains("accelerometer_offset.x"),
        "{message}"
    );
    let loaded = station::setup::load_imu_calibration(Some(&out)).unwrap().unwrap();
    assert_eq!(loaded, file.calibration);
    // The loopback simulator measures its own robot: the flag is refused without --robot.
    let refused = station(&["--imu-calibration", out.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    assert!(
        text(&refused).contains("--imu-calibration does nothing without --robot"),
        "{}",
        text(&refused)
    );

    // A missing log is refused with the file named.
    let missing = directory.join("none.mcap");
    let refused = station(&[
        "calibrate-imu",
        "--log",
        missing.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    assert!(text(&refused).contains("none.mcap"), "{}", text(&refused));
    std::fs::remove_dir_all(&directory).unwrap();
}
