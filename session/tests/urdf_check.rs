//! The NAO's URDF (`nao::urdf`) checked by an independent URDF reader, Python's `yourdfpy`
//! (`tests/python/check_urdf.py`), against figures this test computes from the project's own model: the
//! logs' joint names, the joint limits (`protocol::limits`), the total mass (`nao::mass`) and the soles'
//! positions from `control::gait::kinematics::forward` at several leg poses (1e-6 m). A 2 s lockstep walk
//! is recorded and its `/robot/joint_states` names and `/robot/transforms` soles are checked too.
//!
//! The shipped copy `docs/foxglove/nao.urdf` must equal the generated text; regenerate it with
//! `WRITE_URDF=1 cargo test -p session --test urdf_check`.

// The helpers are test code too; clippy only exempts `#[test]` functions themselves.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use control::gait::kinematics::{self, NAO_LEG};
use protocol::joints::JOINT_NAMES;
use protocol::limits::limit;
use protocol::{JointId, Leg, Side};
use serde_json::json;
use session::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use session::lockstep::{LockstepConfig, LockstepRecorder};

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn shipped_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/foxglove/nao.urdf")
}

/// The leg poses whose soles the URDF reader must find where the gait kinematics put them.
fn leg_poses() -> Vec<(&'static str, Leg<f64>)> {
    let crouch = nao::poses::WALK_SIT_LEG;
    vec![
        ("straight", Leg::splat(0.0)),
        ("initial", nao::poses::INITIAL.legs.left.map(f64::from)),
        ("crouch", crouch),
        (
            "swing",
            Leg {
                hip_roll: 0.15,
                hip_pitch: -0.7,
                knee_pitch: 1.2,
                ankle_pitch: -0.4,
                ankle_roll: -0.1,
            },
        ),
        (
            "lean",
            Leg {
                hip_roll: -0.2,
                hip_pitch: 0.3,
                knee_pitch: 0.1,
                ankle_pitch: -0.35,
                ankle_roll: 0.2,
            },
        ),
    ]
}

fn expectations() -> serde_json::Value {
    let mut limits = serde_json::Map::new();
    for joint in JointId::ALL {
        let range = limit(joint);
        limits.insert(
            joint.name().to_owned(),
            json!([f64::from(range.min), f64::from(range.max)]),
        );
    }
    let hip = limit(JointId::LHipYawPitch);
    limits.insert(
        "RHipYawPitch".to_owned(),
        json!([f64::from(hip.min), f64::from(hip.max)]),
    );
    let mut poses = Vec::new();
    for (name, leg) in leg_poses() {
        for (side, prefix, sole) in [(Side::Left, "L", "l_sole"), (Side::Right, "R", "r_sole")] {
            let position = kinematics::forward(&NAO_LEG, side, &leg).position;
            let names = ["HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll"];
            let mut joints: serde_json::Map<String, serde_json::Value> = names
                .iter()
                .zip(leg.to_array())
                .map(|(joint, angle)| (format!("{prefix}{joint}"), json!(angle)))
                .collect();
            joints.insert("LHipYawPitch".to_owned(), json!(0.0));
            poses.push(json!({
                "name": name,
                "link": sole,
                "joints": joints,
                "position": [position.x, position.y, position.z],
            }));
        }
    }
    json!({
        "root_link": nao::urdf::ROOT_LINK,
        "joint_names": JOINT_NAMES,
        "limits": limits,
        "total_mass_kg": nao::mass::total_mass(),
        "poses": poses,
    })
}

fn record_walk(path: &Path) {
    let station = session::setup::station_config(&session::setup::WalkChoice::Gait).unwrap();
    let config = LockstepConfig {
        sim: sim::SimConfig {
            seed: 3,
            ..sim::SimConfig::default()
        },
        executor: Default::default(),
        station,
    };
    let info = logs::SessionInfo::new("lockstep", "sim").with_seed(3);
    let recorder = LockstepRecorder::create(path, &info, &config.station).unwrap();
    run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs(2)),
        Some(recorder),
        &mut NoCorrection,
    )
    .unwrap();
}

fn run_checker(urdf: &Path, expected: &Path, log: Option<&Path>) -> (bool, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/check_urdf.py");
    let mut command = Command::new("python3");
    command.arg(&script).arg(urdf).arg(expected);
    if let Some(log) = log {
        command.arg(log);
    }
    match command.output() {
        Ok(output) => (
            output.status.success(),
            format!(
                "{}{}",
                String::from_utf8_lossy(&output.stdout),
                String::from_utf8_lossy(&output.stderr)
            ),
        ),
        Err(error) => (
            false,
            format!("python3 must be installed (./x test installs ci/requirements.txt): {error}"),
        ),
    }
}

#[test]
fn the_shipped_urdf_is_the_generated_one() {
    let generated = nao::urdf::urdf();
    if std::env::var_os("WRITE_URDF").is_some() {
        std::fs::write(shipped_urdf(), &generated).unwrap();
    }
    let shipped = std::fs::read_to_string(shipped_urdf()).unwrap_or_default();
    assert!(
        shipped == generated,
        "docs/foxglove/nao.urdf is out of date: WRITE_URDF=1 cargo test -p session --test urdf_check"
    );
}

#[test]
fn yourdfpy_reads_the_urdf_as_the_project_models_the_nao() {
    let directory = TempDir(std::env::temp_dir().join(format!("urdf-check-{}", std::process::id())));
    std::fs::create_dir_all(&directory.0).unwrap();
    let urdf = directory.0.join("nao.urdf");
    std::fs::write(&urdf, nao::urdf::urdf()).unwrap();
    let expected = directory.0.join("expected.json");
    std::fs::write(&expected, serde_json::to_vec_pretty(&expectations()).unwrap()).unwrap();
    let log = directory.0.join("walk.mcap");
    record_walk(&log);

    let (ok, text) = run_checker(&urdf, &expected, Some(&log));
    println!("{text}");
    assert!(ok, "{text}");
    assert!(text.contains("ok model: 25 actuated joints"), "{text}");
    assert!(text.contains("ok log: "), "{text}");
    // Every message of the new topics is valid against its schema (the logs' independent MCAP check).
    let mcap_check = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/check_mcap.py");
    let output = Command::new("python3")
        .arg(mcap_check)
        .arg(&log)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{report}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    println!("{report}");

    // The checker bites: a model that disagrees by a millimetre in one pose fails it.
    let mut wrong = expectations();
    let z = wrong["poses"][6]["position"][2].as_f64().unwrap();
    wrong["poses"][6]["position"][2] = json!(z + 0.001);
    wrong["total_mass_kg"] = json!(5.4);
    std::fs::write(&expected, serde_json::to_vec(&wrong).unwrap()).unwrap();
    let (ok, text) = run_checker(&urdf, &expected, None);
    assert!(!ok, "a wrong model must fail: {text}");
    assert!(
        text.contains("FAIL l_sole at swing") && text.contains("FAIL links weigh"),
        "{text}"
    );
}

#[test]
fn recording_the_body_allocates_nothing_per_frame() {
    let mut body = session::transforms::BodyFrames::every(1);
    let mut frame = protocol::SensorFrame {
        position: nao::poses::INITIAL,
        ..protocol::SensorFrame::default()
    };
    let mut buffer = Vec::with_capacity(64 * 1024);
    let mut record = |body: &mut session::transforms::BodyFrames, frame: &protocol::SensorFrame| {
        let recorded = body.update(frame, None, logs::FIXED_EPOCH_UNIX_NS + frame.robot_time_ns);
        buffer.clear();
        serde_json::to_writer(&mut buffer, body.transforms()).unwrap();
        serde_json::to_writer(&mut buffer, body.joint_states()).unwrap();
        recorded
    };
    assert!(record(&mut body, &frame));
    let info = allocation_counter::measure(|| {
        for sequence in 1..200u64 {
            frame.sequence = sequence;
            frame.robot_time_ns = sequence * 12_000_000;
            frame.position.legs.left.knee_pitch = 0.8 + (sequence as f32 * 0.1).sin() * 0.2;
            frame.imu.gyroscope.z = 0.1;
            assert!(record(&mut body, &frame));
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
}

#[test]
fn the_layout_plots_joints_by_their_names_and_reads_recorded_topics() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/foxglove/nao-layout.json");
    let layout: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let topics = session::topics::Topics::default();
    let recorded = [
        topics.sensors.name(),
        topics.ground_truth.name(),
        topics.outputs.name(),
        topics.agent_events.name(),
        topics.transforms.name(),
        topics.true_transforms.name(),
        topics.joint_states.name(),
        topics.robot_description.name(),
        logs::EVENTS_TOPIC,
    ];
    let mut joint_series = 0;
    let mut referenced = Vec::new();
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let paths = panel["paths"].as_array().cloned().unwrap_or_default();
        for path in paths {
            let value = path["value"].as_str().unwrap();
            referenced.push(value.split('.').next().unwrap().to_owned());
            if let Some(index) = value
                .strip_prefix("/robot/joint_states.position[")
                .and_then(|rest| rest.strip_suffix(']'))
            {
                let index: usize = index.parse().unwrap();
                assert_eq!(path["label"], JOINT_NAMES[index], "{id}: {value}");
                joint_series += 1;
            }
        }
        for key in ["topicPath", "topicToRender"] {
            if let Some(topic) = panel[key].as_str() {
                referenced.push(topic.to_owned());
            }
        }
        if let Some(three_d) = panel["topics"].as_object() {
            referenced.extend(three_d.keys().cloned());
        }
    }
    assert_eq!(joint_series, 11, "every leg joint is plotted once");
    for topic in &referenced {
        assert!(
            recorded.contains(&topic.as_str()),
            "the layout reads {topic}, which no session records"
        );
    }
    let three_d = &layout["configById"]["3D!robot"];
    assert_eq!(three_d["followTf"], session::transforms::ODOM_FRAME);
    assert_eq!(three_d["topics"]["/robot_description"]["visible"], true);
}
