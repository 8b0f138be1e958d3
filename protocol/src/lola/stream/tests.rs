use super::*;
use crate::lola::{encode_sensor_message, simulator_robot_config};

fn standing() -> BodySensors {
    let mut sensors = BodySensors::default();
    sensors.imu.accelerometer.z = -9.81;
    sensors.position.legs.left.knee_pitch = 0.5;
    sensors.status.legs.left.knee_pitch = 2;
    sensors
}

fn frame() -> Vec<u8> {
    encode_sensor_message(&standing(), &simulator_robot_config())
        .expect("frame")
        .to_vec()
}

/// Every message the splitter yields, decoded on top of the previous one; garbage and failed decodes
/// counted.
fn drain(splitter: &mut FrameSplitter) -> (Vec<BodySensors>, usize) {
    let mut decoded = Vec::new();
    let mut dropped = 0;
    let mut sensors = BodySensors::default();
    let mut config = RobotConfig::default();
    while let Some(piece) = splitter.next_piece() {
        match piece {
            Piece::Message { length } => {
                match merge_sensor_message(&splitter.pending()[..length], &mut sensors, &mut config) {
                    Ok(_) => {
                        decoded.push(sensors);
                        splitter.consume(length);
                    }
                    Err(_) => dropped += splitter.resync(),
                }
            }
            Piece::Garbage { length } => {
                dropped += length;
                splitter.consume(length);
            }
        }
    }
    (decoded, dropped)
}

#[test]
fn whole_frames_in_one_push_are_split_by_their_own_length() {
    let mut splitter = FrameSplitter::new();
    let mut bytes = frame();
    bytes.extend(frame());
    splitter.push(&bytes);
    let (decoded, dropped) = drain(&mut splitter);
    assert_eq!(decoded, vec![standing(), standing()]);
    assert_eq!(dropped, 0);
}

#[test]
fn a_frame_split_in_two_writes_waits_for_its_second_half() {
    let mut splitter = FrameSplitter::new();
    let bytes = frame();
    splitter.push(&bytes[..400]);
    assert_eq!(splitter.next_piece(), None);
    splitter.push(&bytes[400..]);
    assert_eq!(splitter.next_piece(), Some(Piece::Message { length: 896 }));
}

#[test]
fn a_truncated_frame_costs_only_itself() {
    let mut splitter = FrameSplitter::new();
    let bytes = frame();
    for cut in [1, 2, 13, 100, 500, 895] {
        splitter.clear();
        splitter.push(&bytes[..cut]);
        splitter.push(&bytes);
        splitter.push(&bytes);
        let (decoded, dropped) = drain(&mut splitter);
        assert_eq!(decoded.len(), 2, "cut at {cut}");
        assert_eq!(dropped, cut, "cut at {cut}");
    }
}

#[test]
fn garbage_between_frames_is_skipped() {
    let mut splitter = FrameSplitter::new();
    splitter.push(&[0xc1, 0x00, 0xff, 0x8d, 0x01, 0xa3, b'a', b'b', b'c']);
    splitter.push(&frame());
    let (decoded, dropped) = drain(&mut splitter);
    assert_eq!(decoded.len(), 1);
    assert_eq!(dropped, 9);
}

#[test]
fn extra_and_missing_keys_are_counted_and_missing_values_kept() {
    // {"Gyroscope": [1, 2.5, -3] as mixed ints and float64, "Extra": [true], "Status": [0.0; 25] floats}
    let mut bytes = vec![0x83, 0xa9];
    bytes.extend_from_slice(b"Gyroscope");
    bytes.extend_from_slice(&[0x93, 0x01, 0xcb]);
    bytes.extend_from_slice(&2.5f64.to_be_bytes());
    bytes.push(0xfd);
    bytes.push(0xa5);
    bytes.extend_from_slice(b"Extra");
    bytes.extend_from_slice(&[0x91, 0xc3, 0xa6]);
    bytes.extend_from_slice(b"Status");
    bytes.push(0xdc);
    bytes.extend_from_slice(&25u16.to_be_bytes());
    for _ in 0..25 {
        bytes.push(0xca);
        bytes.extend_from_slice(&3.0f32.to_be_bytes());
    }
    let mut sensors = standing();
    let mut config = simulator_robot_config();
    let update = merge_sensor_message(&bytes, &mut sensors, &mut config).expect("tolerant decode");
    assert_eq!(update.unknown_keys, 1);
    assert_eq!(update.missing_keys, 11);
    assert!(!update.config_changed);
    assert_eq!(sensors.imu.gyroscope, Vector3::new(1.0, 2.5, -3.0));
    assert_eq!(sensors.imu.accelerometer.z, -9.81, "missing key keeps its value");
    assert_eq!(sensors.status.legs.right.ankle_roll, 3);
    assert_eq!(config, simulator_robot_config());
}

#[test]
fn a_bad_value_changes_nothing() {
    let mut bytes = frame();
    // The first float of "Stiffness" becomes NaN.
    let at = bytes.windows(1).position(|byte| byte == [0xca]).expect("a float");
    bytes[at + 1..at + 5].copy_from_slice(&f32::NAN.to_be_bytes());
    let mut sensors = BodySensors::default();
    let mut config = RobotConfig::default();
    assert!(merge_sensor_message(&bytes, &mut sensors, &mut config).is_err());
    assert_eq!(sensors, BodySensors::default());
    assert_eq!(config, RobotConfig::default());
}

#[test]
fn the_buffer_never_grows_past_its_capacity() {
    let mut splitter = FrameSplitter::new();
    let dropped = splitter.push(&vec![0x91; 3 * SPLITTER_CAPACITY]);
    assert_eq!(dropped, 2 * SPLITTER_CAPACITY);
    splitter.push(&[0x91; 10]);
    assert_eq!(splitter.pending().len(), SPLITTER_CAPACITY);
}

#[test]
fn decoding_a_stable_stream_allocates_nothing() {
    let bytes = frame();
    let mut splitter = FrameSplitter::new();
    let mut sensors = BodySensors::default();
    let mut config = RobotConfig::default();
    splitter.push(&bytes);
    let _ = merge_sensor_message(&bytes, &mut sensors, &mut config);
    splitter.consume(bytes.len());
    let allocations = allocation_counter::measure(|| {
        for _ in 0..100 {
            splitter.push(&bytes);
            while let Some(Piece::Message { length }) = splitter.next_piece() {
                let _ = merge_sensor_message(&splitter.pending()[..length], &mut sensors, &mut config);
                splitter.consume(length);
            }
        }
    });
    assert_eq!(allocations.count_total, 0);
}

proptest::proptest! {
    /// Whatever garbage comes first, the splitter never panics and finds the valid frames that follow.
    #[test]
    fn any_prefix_then_two_frames_yields_a_frame(prefix in proptest::collection::vec(proptest::num::u8::ANY, 0..1200)) {
        let mut splitter = FrameSplitter::new();
        splitter.push(&prefix);
        splitter.push(&frame());
        splitter.push(&frame());
        let (decoded, _) = drain(&mut splitter);
        proptest::prop_assert!(!decoded.is_empty());
        proptest::prop_assert_eq!(decoded.last().copied(), Some(standing()));
    }
}
