//! `station run --realtime` as a library call: 4 s on the wall clock through the real loopback link, the
//! live control loop and the recorder, with a scripted operator. The robot must walk forward without
//! falling, the agent must keep its cycle, and the recording must be finished and hold the walk.

use std::time::Duration;

use station::runtime::headless::{RealtimeRun, run_realtime};

#[test]
fn a_realtime_loopback_walk_moves_forward_and_is_recorded() {
    let directory = std::env::temp_dir().join(format!("station-realtime-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("scratch directory");
    let path = directory.join("realtime.mcap");
    let report = run_realtime(&RealtimeRun {
        course: sim::Course::flat(),
        seed: 3,
        duration: Duration::from_secs(4),
        record_path: Some(path.clone()),
        record: true,
        timing: station::setup::GaitTiming::Ordinary,
        // Softer pushes than the default, so the session metadata must say so.
        disturbances: sim::DisturbanceConfig {
            push_impulse: 0.5,
            ..sim::DisturbanceConfig::default()
        },
    })
    .expect("realtime run");
    eprintln!("{report:?}");
    assert!(report.realtime);
    assert!(report.duration_s >= 4.0, "{report:?}");
    assert!(!report.fell, "{report:?}");
    assert!(report.distance_m > 0.05, "the robot did not walk: {report:?}");
    // The ordinary walk has its own model (tdsm_model_ordinary.json): its 50 ms slots are classified.
    assert!(report.terrain_estimate.is_some(), "{report:?}");
    // 4.7 s of agent life at 83 Hz; a starved loop would miss a large share.
    assert!(report.agent_cycles > 300, "{report:?}");
    assert!(report.missed_cycles * 10 < report.agent_cycles, "{report:?}");
    assert_eq!(report.log.as_deref(), Some(path.as_path()));
    assert!(logs::is_finished(&path));
    let info = logs::info(&path).expect("info");
    let sensors = info
        .topics
        .iter()
        .find(|topic| topic.topic == "/robot/sensors")
        .map_or(0, |topic| topic.messages);
    assert!(sensors > 250, "{sensors} sensor frames recorded: {info:?}");
    // What the core decided with is attached whole, and named by its hash in the metadata.
    let attachment = info
        .attachments
        .iter()
        .find(|attachment| attachment.name == "station_config/station_config.json")
        .expect("the station configuration is attached");
    let loaded = info
        .metadata
        .iter()
        .find(|entry| entry.name == "loaded_file")
        .expect("loaded_file metadata");
    assert_eq!(loaded.values.get("bytes"), Some(&attachment.bytes.to_string()));
    assert_eq!(loaded.values.get("sha256").map(String::len), Some(64));
    // The loopback simulator's seed and disturbances are in the session record.
    let session = info
        .metadata
        .iter()
        .find(|entry| entry.name == "session")
        .expect("session metadata");
    assert_eq!(session.values.get("seed").map(String::as_str), Some("3"));
    let disturbances = session.values.get("disturbances").expect("disturbances recorded");
    assert!(disturbances.contains("of 0.500 N·s"), "{disturbances}");
    let _ = std::fs::remove_dir_all(&directory);
}

/// At the paper's timing the live loop classifies the terrain with the paper model.
#[test]
fn at_the_papers_timing_the_live_loop_classifies_the_terrain() {
    let report = run_realtime(&RealtimeRun {
        course: sim::Course::flat(),
        seed: 3,
        duration: Duration::from_secs(3),
        record_path: None,
        record: false,
        timing: station::setup::GaitTiming::Paper,
        disturbances: sim::DisturbanceConfig::default(),
    })
    .expect("realtime run");
    eprintln!("{report:?}");
    assert_eq!(report.terrain_estimate.as_deref(), Some("flat"), "{report:?}");
    assert_eq!(report.gait_switches, 0, "{report:?}");
}
