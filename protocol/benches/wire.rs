//! Criterion benchmarks of the station↔agent wire encoding, per message: the sensor-frame datagram the
//! agent sends every 12 ms (encode on the robot, decode on the station), a correction datagram, and a
//! framed command on the reliable stream.
//!
//! Run with `cargo bench -p protocol --bench wire`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use protocol::wire::{FrameDecoder, decode, encode, encode_frame};
use protocol::{
    AgentDatagram, Command, CommandEnvelope, HipCorrection, Joints, SensorFrame, StationDatagram,
    StationMessage, WalkPhase,
};

fn sample_frame() -> SensorFrame {
    let mut frame = SensorFrame {
        sequence: 123_456,
        robot_time_ns: 987_654_321_000,
        phase: Some(WalkPhase {
            cycle: 42,
            index: 7,
            phase_count: 32,
            fraction: 0.25,
        }),
        ..SensorFrame::default()
    };
    frame.imu.accelerometer.z = -9.81;
    frame.position = Joints::from_lola_array(std::array::from_fn(|i| -1.0 + i as f32 * 0.08));
    frame.stiffness = Joints::splat(0.8);
    frame.temperature = Joints::from_lola_array(std::array::from_fn(|i| 30.0 + i as f32));
    frame
}

fn benchmarks(criterion: &mut Criterion) {
    let datagram = AgentDatagram::Sensors(sample_frame());
    let mut buffer = Vec::with_capacity(2048);
    criterion.bench_function("wire/sensor_frame_encode", |bencher| {
        bencher.iter(|| encode(black_box(&datagram), &mut buffer))
    });
    let mut encoded = Vec::new();
    if encode(&datagram, &mut encoded).is_err() {
        return;
    }
    eprintln!("wire: a sensor-frame datagram is {} bytes", encoded.len());
    criterion.bench_function("wire/sensor_frame_decode", |bencher| {
        bencher.iter(|| decode::<AgentDatagram>(black_box(&encoded)))
    });
    let correction = StationDatagram::Correction {
        sequence: 99,
        correction: HipCorrection {
            left_roll: 0.01,
            left_pitch: -0.02,
            right_roll: 0.03,
            right_pitch: 0.0,
        },
        valid_for_ms: 150,
    };
    criterion.bench_function("wire/correction_round_trip", |bencher| {
        bencher.iter(|| {
            let _ = encode(black_box(&correction), &mut buffer);
            decode::<StationDatagram>(&buffer)
        })
    });
    let command = StationMessage::Command(CommandEnvelope {
        id: 17,
        command: Command::Arm,
        expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
    });
    criterion.bench_function("wire/command_frame_round_trip", |bencher| {
        let mut decoder = FrameDecoder::<StationMessage>::new();
        bencher.iter(|| {
            buffer.clear();
            let _ = encode_frame(black_box(&command), &mut buffer);
            decoder.push(&buffer);
            decoder.next_message()
        })
    });
}

criterion_group!(wire, benchmarks);
criterion_main!(wire);
