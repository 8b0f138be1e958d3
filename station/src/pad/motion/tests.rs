//! Motion tilt from the recorded-format fixtures in `tests/fixtures/evdev/`.

use std::path::PathBuf;
use std::time::Duration;

use super::*;

fn fixture(name: &str) -> EvtestRecording {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/evdev")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()));
    parse_evtest(&text).unwrap()
}

fn time_of(event: &MotionEvent) -> Duration {
    match event {
        MotionEvent::Absolute { time, .. } | MotionEvent::Report { time } => *time,
    }
}

/// Replay a recording, pressing the deadman at 0.3 s, and return the tilt at the given offsets.
fn tilts_at(recording: &EvtestRecording, offsets: &[f64]) -> Vec<control::demonstrator::HandleTilt> {
    let name = recording.name.as_deref().unwrap_or_default();
    let device = MotionDevice::recognise(name).unwrap_or_else(|| panic!("unrecognised device {name:?}"));
    let mut tracker = MotionTracker::new(device.axes(), MotionConfig::default());
    let start = time_of(&recording.events[0]);
    let mut pressed = false;
    let mut pending = offsets.iter().peekable();
    let mut tilts = Vec::new();
    for event in &recording.events {
        let elapsed = (time_of(event) - start).as_secs_f64();
        if !pressed && elapsed >= 0.3 {
            assert!(tracker.capture_reference());
            pressed = true;
        }
        while pending.peek().is_some_and(|&&offset| elapsed >= offset) {
            pending.next();
            tilts.push(tracker.tilt());
        }
        tracker.push(*event);
    }
    tilts
}

#[test]
fn dualsense_roll_and_pitch_come_out_relative_to_the_deadman_attitude() {
    let recording = fixture("dualsense_motion.txt");
    assert_eq!(
        MotionDevice::recognise(recording.name.as_deref().unwrap()),
        Some(MotionDevice::PlayStation)
    );
    let tilts = tilts_at(&recording, &[0.35, 0.42, 0.78, 1.18]);
    let full_scale = MotionConfig::default().full_scale;
    let roll = 20_f32.to_radians() / full_scale;
    let pitch = 15_f32.to_radians() / full_scale;
    assert!(
        tilts[0].roll.abs() < 0.03 && tilts[0].pitch.abs() < 0.03,
        "{:?}",
        tilts[0]
    );
    // Low-passed: 20 ms after the roll began it has not arrived yet.
    assert!(
        tilts[1].roll > 0.05 && tilts[1].roll < 0.6 * roll,
        "{:?}",
        tilts[1]
    );
    assert!(
        (tilts[2].roll - roll).abs() < 0.04 && tilts[2].pitch.abs() < 0.04,
        "{:?}",
        tilts[2]
    );
    assert!(
        (tilts[3].pitch - pitch).abs() < 0.04 && tilts[3].roll.abs() < 0.04,
        "{:?}",
        tilts[3]
    );
}

#[test]
fn wii_remote_follows_the_same_script() {
    let recording = fixture("wii_remote_accelerometer.txt");
    assert_eq!(
        MotionDevice::recognise(recording.name.as_deref().unwrap()),
        Some(MotionDevice::WiiRemote)
    );
    let tilts = tilts_at(&recording, &[0.78, 1.18]);
    let full_scale = MotionConfig::default().full_scale;
    assert!(
        (tilts[0].roll - 20_f32.to_radians() / full_scale).abs() < 0.05,
        "{:?}",
        tilts[0]
    );
    assert!(
        (tilts[1].pitch - 15_f32.to_radians() / full_scale).abs() < 0.05,
        "{:?}",
        tilts[1]
    );
}

#[test]
fn without_a_reference_the_tilt_is_zero() {
    let recording = fixture("dualsense_motion.txt");
    let mut tracker = MotionTracker::new(MotionDevice::PlayStation.axes(), MotionConfig::default());
    for event in &recording.events {
        tracker.push(*event);
    }
    assert!(tracker.attitude().is_some());
    assert_eq!(tracker.tilt(), Default::default());
    assert!(tracker.capture_reference());
    tracker.release();
    assert_eq!(tracker.tilt(), Default::default());
}
