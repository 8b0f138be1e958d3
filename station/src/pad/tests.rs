//! The pad path without a device: state machine, mapping, deadman, emergency stop, bad values.

use std::time::Duration;

use calibration::pad::{AxisCalibration, PadAxes, PadCalibration, PadCalibrations};
use protocol::HipCorrection;

use super::*;

const UUID: &str = "030000004c050000e60c000011810000";

fn calibrations() -> PadCalibrations {
    let axis = AxisCalibration::identity();
    let mut store = PadCalibrations::default();
    store.insert(
        UUID,
        PadCalibration {
            name: "test pad".into(),
            axes: PadAxes {
                left_roll: axis,
                left_pitch: axis,
                right_roll: axis,
                right_pitch: axis,
            },
        },
    );
    store
}

fn ms(milliseconds: u64) -> Duration {
    Duration::from_millis(milliseconds)
}

fn connect(state: &mut PadState, at: Duration, uuid: &str) {
    state.handle(
        at,
        PadEvent::Connected {
            pad: 0,
            uuid: uuid.into(),
            name: "test pad".into(),
        },
    );
}

fn axis(state: &mut PadState, at: Duration, axis: StickAxis, value: f32) {
    state.handle(at, PadEvent::Axis { pad: 0, axis, value });
}

fn button(state: &mut PadState, at: Duration, button: PadButton, pressed: bool) {
    state.handle(
        at,
        PadEvent::Button {
            pad: 0,
            button,
            pressed,
        },
    );
}

fn correction(output: PadOutput) -> HipCorrection {
    match output {
        PadOutput::Correction(correction) => correction,
        other => panic!("expected a correction, got {other:?}"),
    }
}

/// A calibrated pad, settled, deadman held since 1 s, left stick forward and right stick to the right.
fn engaged() -> (PadState, PadCorrector) {
    let mut state = PadState::new(PadButtons::default(), calibrations());
    connect(&mut state, ms(0), UUID);
    axis(&mut state, ms(500), StickAxis::LeftPitch, 0.8);
    axis(&mut state, ms(500), StickAxis::RightRoll, 0.5);
    button(&mut state, ms(1000), PadButton::LeftTrigger, true);
    let mut corrector = PadCorrector::new(PadMapping::default());
    corrector.step(ms(1000), &state.sample());
    (state, corrector)
}

#[test]
fn sticks_map_to_their_half_scaled_by_gamma_after_the_ramp() {
    let (mut state, mut corrector) = engaged();
    state.touch(ms(1100));
    let halfway = correction(corrector.step(ms(1100), &state.sample()));
    assert!((halfway.left_pitch + 0.5 * 0.08).abs() < 1e-6, "{halfway:?}");
    state.touch(ms(1300));
    let full = correction(corrector.step(ms(1300), &state.sample()));
    // Left stick forward bends the left half forward; right stick right rolls the right half.
    assert!((full.left_pitch + 0.08).abs() < 1e-6, "{full:?}");
    assert!((full.right_roll + 0.05).abs() < 1e-6, "{full:?}");
    assert_eq!((full.left_roll, full.right_pitch), (0.0, 0.0));
}

#[test]
fn releasing_the_deadman_or_unplugging_gives_zeros_at_once_and_keeps_giving_them() {
    let (mut state, mut corrector) = engaged();
    state.touch(ms(1300));
    assert_ne!(
        correction(corrector.step(ms(1300), &state.sample())),
        HipCorrection::default()
    );
    button(&mut state, ms(1310), PadButton::LeftTrigger, false);
    assert_eq!(
        correction(corrector.step(ms(1310), &state.sample())),
        HipCorrection::default()
    );
    button(&mut state, ms(1320), PadButton::LeftTrigger, true);
    state.handle(ms(1330), PadEvent::Disconnected { pad: 0 });
    for step in 0..10 {
        let now = ms(1330 + step * 10);
        state.touch(now);
        let sample = state.sample();
        assert!(!sample.connected && !sample.deadman_held);
        assert_eq!(correction(corrector.step(now, &sample)), HipCorrection::default());
    }
}

#[test]
fn an_uncalibrated_pad_sends_nothing_and_a_stale_sample_sends_zero() {
    let mut state = PadState::new(PadButtons::default(), calibrations());
    connect(&mut state, ms(0), "ffffffffffffffffffffffffffffffff");
    axis(&mut state, ms(500), StickAxis::LeftPitch, 0.9);
    button(&mut state, ms(500), PadButton::LeftTrigger, true);
    let mut corrector = PadCorrector::new(PadMapping::default());
    let sample = state.sample();
    assert!(sample.connected && !sample.calibrated);
    assert_eq!(corrector.step(ms(500), &sample), PadOutput::Silent);
    let (state, mut corrector) = engaged();
    // The pad thread stopped refreshing at 1 s; 150 ms later the sample is stale.
    assert_eq!(
        correction(corrector.step(ms(1150), &state.sample())),
        HipCorrection::default()
    );
}

#[test]
fn hot_plug_extremes_nan_and_out_of_range_values_are_ignored_and_counted() {
    let mut state = PadState::new(PadButtons::default(), calibrations());
    connect(&mut state, ms(0), UUID);
    axis(&mut state, ms(10), StickAxis::LeftRoll, -1.0);
    axis(&mut state, ms(400), StickAxis::LeftRoll, f32::NAN);
    axis(&mut state, ms(400), StickAxis::LeftPitch, 7.0);
    axis(&mut state, ms(400), StickAxis::RightPitch, 0.25);
    let sample = state.sample();
    assert_eq!(sample.handles.left.roll, 0.0);
    assert_eq!(sample.handles.left.pitch, 0.0);
    assert_eq!(sample.handles.right.pitch, 0.25);
    let problems = state.problems();
    assert_eq!(
        (problems.settling, problems.not_finite, problems.out_of_range),
        (1, 1, 1)
    );
    assert!(
        problems
            .last
            .as_deref()
            .is_some_and(|text| text.contains("left hip pitch"))
    );
}

#[test]
fn the_emergency_stop_latches_until_reset() {
    let (mut state, mut corrector) = engaged();
    button(&mut state, ms(1200), PadButton::East, true);
    button(&mut state, ms(1210), PadButton::East, false);
    state.touch(ms(1300));
    assert!(state.sample().emergency_stop);
    assert_eq!(
        corrector.step(ms(1300), &state.sample()),
        PadOutput::EmergencyStop
    );
    state.reset_emergency_stop();
    assert_eq!(
        corrector.step(ms(1310), &state.sample()),
        PadOutput::EmergencyStop
    );
    corrector.reset_emergency_stop();
    assert!(matches!(
        corrector.step(ms(1320), &state.sample()),
        PadOutput::Correction(_)
    ));
}

#[test]
fn corrections_beyond_the_bound_are_clamped_and_counted() {
    let mapping = PadMapping {
        gamma: 0.2,
        ..PadMapping::default()
    };
    let mut corrector = PadCorrector::new(mapping);
    let mut sample = PadSample {
        time: ms(0),
        deadman_held: true,
        connected: true,
        calibrated: true,
        ..PadSample::default()
    };
    sample.handles.left.roll = 1.0;
    corrector.step(ms(0), &sample);
    sample.time = ms(300);
    let out = correction(corrector.step(ms(300), &sample));
    assert_eq!(out.left_roll, -0.1);
    assert_eq!(corrector.clamp_counts(), (1, 0));
}

#[test]
fn the_scripted_pad_goes_down_the_same_path() {
    let config = control::demonstrator::DemonstratorConfig {
        noise: 0.0,
        hand_time_constant: Duration::ZERO,
        ..Default::default()
    };
    let mut pad = ScriptedPad::new(config).unwrap();
    let mut corrector = PadCorrector::new(PadMapping::default());
    let mut imu = protocol::Imu::default();
    imu.angles.pitch = 0.1;
    let mut last = HipCorrection::default();
    for step in 0..100 {
        let now = ms(step * 10);
        let sample = pad.sample(now, Some(&imu));
        last = correction(corrector.step(now, &sample));
    }
    // Torso leaning forward: the demonstrator tilts both handles back, which turns the torso back with a
    // positive hip pitch.
    assert!(last.left_pitch > 0.01 && last.right_pitch > 0.01, "{last:?}");
    assert!(!NoPad::default().sample(ms(5), None).connected);
}
