//! The LoLA path allocates nothing per cycle: reading a frame from the socket, one executor cycle and
//! writing the full 11-key answer, counted by a counting allocator over 200 cycles after a warm-up. Events
//! (at most a few a second) are the one thing on the path that allocates, for their `Vec`.

use std::io::{Read, Write};
use std::os::unix::net::UnixListener;
use std::time::Duration;

use agent::body::Body;
use agent::body::lola::LolaBody;
use protocol::BodySensors;
use protocol::lola::{encode_sensor_message, simulator_robot_config};
use robot::executor::{Executor, ExecutorConfig};

#[test]
fn reading_cycling_and_answering_allocates_nothing() {
    let directory = std::env::temp_dir().join(format!("nao-lola-allocation-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("directory");
    let socket = directory.join("robocup");
    let listener = UnixListener::bind(&socket).expect("socket");
    let mut sensors = BodySensors::default();
    sensors.imu.accelerometer.z = -9.81;
    // A pose inside the joint limits: a relaxed robot's targets follow the measured pose, and clamping an
    // out-of-range one would raise a (once a second, allocating) clamp event, which is not the cycle's cost.
    sensors.position = robot::executor::poses::stand_pose();
    let frame = encode_sensor_message(&sensors, &simulator_robot_config()).expect("frame");
    // The LoLA side: one frame, then wait for the answer, 300 times.
    let server = std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().expect("agent connects");
        let mut answer = [0u8; 4096];
        for _ in 0..300 {
            if stream.write_all(&frame).is_err() {
                return;
            }
            if stream.read(&mut answer).unwrap_or(0) == 0 {
                return;
            }
        }
    });
    let mut body = LolaBody::new(&socket);
    let mut executor = Executor::new(ExecutorConfig::default());
    let mut now = Duration::ZERO;
    let mut cycle = |body: &mut LolaBody, executor: &mut Executor| {
        let sensors = body.read().expect("a frame");
        now += Duration::from_millis(12);
        let output = executor.cycle(now, &sensors);
        body.write(&output.actuation, &output.leds).expect("answer");
    };
    for _ in 0..20 {
        cycle(&mut body, &mut executor);
    }
    let counted = allocation_counter::measure(|| {
        for _ in 0..200 {
            cycle(&mut body, &mut executor);
        }
    });
    drop(body);
    let _ = server.join();
    let _ = std::fs::remove_dir_all(&directory);
    assert_eq!(
        counted.count_total, 0,
        "allocations on the LoLA path: {counted:?}"
    );
}
