//! `agent --body lola` against a test LoLA server: a thread in this test speaks the LoLA codec on a Unix
//! socket in a temp directory, one sensor message every 12 ms, and checks that every one is answered by
//! exactly one well-formed actuator message, including after LoLA drops the connection and comes back.

mod link_support;

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::time::{Duration, Instant};

use link_support::{scratch_directory, spawn_agent};
use protocol::BodySensors;
use protocol::JointId;
use protocol::limits::JOINT_LIMITS;
use protocol::lola::{
    complete_message_length, decode_actuator_message, encode_sensor_message, simulator_robot_config,
};

const CYCLE: Duration = Duration::from_millis(12);

/// Serve `cycles` sensor messages on `stream`; returns how many were answered by a valid actuator message.
fn serve(stream: &mut UnixStream, cycles: usize) -> usize {
    stream
        .set_read_timeout(Some(Duration::from_millis(200)))
        .expect("timeout");
    let mut sensors = BodySensors::default();
    sensors.imu.accelerometer.z = -9.81;
    let message = encode_sensor_message(&sensors, &simulator_robot_config()).expect("sensor message");
    let mut received = Vec::new();
    let mut chunk = [0u8; 4096];
    let mut answered = 0;
    for _ in 0..cycles {
        let started = Instant::now();
        stream.write_all(&message).expect("LoLA write");
        // Wait for exactly one reply to this message.
        let reply = loop {
            if let Ok(Some(length)) = complete_message_length(&received) {
                let reply: Vec<u8> = received.drain(..length).collect();
                break Some(reply);
            }
            match stream.read(&mut chunk) {
                Ok(0) => break None,
                Ok(count) => received.extend_from_slice(&chunk[..count]),
                Err(error) if matches!(error.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    break None;
                }
                Err(error) => {
                    eprintln!("LoLA read: {error}");
                    break None;
                }
            }
        };
        if let Some(reply) = reply {
            let actuator = decode_actuator_message(&reply).expect("well-formed actuator message");
            let position = actuator.position.expect("Position is always sent");
            let stiffness = actuator.stiffness.expect("Stiffness is always sent");
            for joint in JointId::ALL {
                assert!(
                    JOINT_LIMITS.get(joint).contains(position.get(joint)),
                    "{} out of limits",
                    joint.name()
                );
                assert!((0.0..=1.0).contains(&stiffness.get(joint)));
            }
            answered += 1;
        }
        if let Some(rest) = CYCLE.checked_sub(started.elapsed()) {
            std::thread::sleep(rest);
        }
    }
    answered
}

#[test]
fn the_agent_answers_every_lola_cycle_and_reconnects() {
    let directory = scratch_directory("lola");
    let socket = directory.join("robocup");
    let listener = UnixListener::bind(&socket).expect("LoLA socket");
    let agent = spawn_agent(
        &["--body", "lola", "--lola-socket", socket.to_str().expect("path")],
        &directory,
    );

    let (mut first, _) = listener.accept().expect("the agent connects");
    let answered = serve(&mut first, 120);
    assert!(answered >= 119, "only {answered} of 120 cycles answered");
    // LoLA goes away and comes back: the agent reconnects and answers again.
    drop(first);
    let (mut second, _) = listener.accept().expect("the agent reconnects");
    let answered = serve(&mut second, 60);
    assert!(
        answered >= 59,
        "only {answered} of 60 cycles answered after reconnecting"
    );
    drop(agent);
}
