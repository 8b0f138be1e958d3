//! The LoLA socket server: 896-byte frames at 12 ms, partial actuator messages applied, garbage survived.

use std::io::{Read, Write};
use std::os::unix::net::UnixStream;
use std::time::{Duration, Instant};

use protocol::lola::{self, ActuatorMessage};
use sim::{DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

#[test]
fn serves_frames_and_applies_partial_actuator_messages() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::temp_dir().join(format!("sim-lola-test-{}.socket", std::process::id()));
    let server_path = path.clone();
    let server = std::thread::spawn(move || {
        let config = SimConfig {
            noise: NoiseConfig::none(),
            disturbances: DisturbanceConfig::none(),
            ..SimConfig::default()
        };
        let mut simulation = Simulation::new(config).map_err(|e| e.to_string())?;
        sim::lola_server::serve(&mut simulation, &server_path, Some(Duration::from_millis(1500)))
            .map_err(|e| e.to_string())
    });
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut stream = loop {
        match UnixStream::connect(&path) {
            Ok(stream) => break stream,
            Err(error) if Instant::now() > deadline => return Err(error.into()),
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    };
    stream.set_read_timeout(Some(Duration::from_secs(2)))?;
    let mut frame = [0u8; 896];
    stream.read_exact(&mut frame)?;
    let (first, config) = lola::decode_sensor_message(&frame)?;
    assert_eq!(config, sim::robot_config());
    let start = Instant::now();
    for _ in 0..10 {
        stream.read_exact(&mut frame)?;
    }
    let per_frame = start.elapsed().as_secs_f64() / 10.0;
    assert!((0.006..0.03).contains(&per_frame), "{per_frame} s per frame");

    // Garbage first (counted, skipped), then a message with only Position: bend the left knee more.
    stream.write_all(&[0xc1, 0xc1])?;
    let mut target = sim::stand_actuation().position;
    target.legs.left.knee_pitch = 1.2;
    let mut bytes = Vec::new();
    lola::encode_actuator_message(
        &ActuatorMessage {
            position: Some(target),
            ..ActuatorMessage::default()
        },
        &mut bytes,
    );
    stream.write_all(&bytes)?;
    let mut knee = first.position.legs.left.knee_pitch;
    for _ in 0..60 {
        stream.read_exact(&mut frame)?;
        knee = lola::decode_sensor_message(&frame)?
            .0
            .position
            .legs
            .left
            .knee_pitch;
    }
    assert!(
        knee > 1.0,
        "the Position-only message should move the knee toward 1.2 rad, it is at {knee}"
    );
    drop(stream);
    let statistics = server.join().map_err(|_| "server thread panicked")??;
    assert!(statistics.messages_received >= 1, "{statistics:?}");
    assert!(statistics.messages_malformed >= 1, "{statistics:?}");
    assert_eq!(statistics.clients, 1);
    Ok(())
}
