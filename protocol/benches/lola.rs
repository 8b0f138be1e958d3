//! Criterion benchmarks of the LoLA codec, per frame: sensor decode (the agent does one every 12 ms),
//! sensor encode (the simulator's LoLA server), and actuator encode and decode.
//!
//! Run with `cargo bench -p protocol --bench lola`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use protocol::lola::{
    ActuatorMessage, Leds, decode_actuator_message, decode_sensor_message, encode_actuator_message,
    encode_sensor_message, simulator_robot_config,
};
use protocol::{Actuation, BodySensors, Joints};

fn sample_sensors() -> BodySensors {
    let mut sensors = BodySensors::default();
    sensors.imu.accelerometer.z = -9.81;
    sensors.position = Joints::from_lola_array(std::array::from_fn(|i| -1.0 + i as f32 * 0.08));
    sensors.stiffness = Joints::splat(0.8);
    sensors.temperature = Joints::from_lola_array(std::array::from_fn(|i| 30.0 + i as f32));
    sensors
}

fn benchmarks(criterion: &mut Criterion) {
    let sensors = sample_sensors();
    let config = simulator_robot_config();
    let Ok(frame) = encode_sensor_message(&sensors, &config) else {
        return;
    };
    criterion.bench_function("lola/sensor_decode", |bencher| {
        bencher.iter(|| decode_sensor_message(black_box(&frame)))
    });
    criterion.bench_function("lola/sensor_encode", |bencher| {
        bencher.iter(|| encode_sensor_message(black_box(&sensors), black_box(&config)))
    });

    let actuation = ActuatorMessage::from(Actuation {
        position: sensors.position,
        stiffness: sensors.stiffness,
    });
    let full = ActuatorMessage {
        leds: Some(Leds::default()),
        sonar: Some([true, true]),
        ..actuation
    };
    let mut buffer = Vec::with_capacity(1024);
    criterion.bench_function("lola/actuator_encode_position_stiffness", |bencher| {
        bencher.iter(|| encode_actuator_message(black_box(&actuation), &mut buffer))
    });
    criterion.bench_function("lola/actuator_encode_full", |bencher| {
        bencher.iter(|| encode_actuator_message(black_box(&full), &mut buffer))
    });
    encode_actuator_message(&full, &mut buffer);
    let full_bytes = buffer.clone();
    criterion.bench_function("lola/actuator_decode_full", |bencher| {
        bencher.iter(|| decode_actuator_message(black_box(&full_bytes)))
    });
}

criterion_group!(lola, benchmarks);
criterion_main!(lola);
