//! Review mode on a recorded lockstep walk: snapshots at several positions reflect the log (IMU history,
//! gait phase, pose, events, timeline), seeks and playback move the position, and an unfinished log is
//! refused with a pointer to `station logs recover`.

// The recording helper is test code too; clippy only exempts `#[test]` functions themselves.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use control::station::OperatorEvent;
use protocol::GaitTag;
use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::runtime::review::{ReviewError, ReviewPlayer};
use station::setup::{WalkChoice, station_config};
use station::ui::imu::ImuSignal;
use station::ui::review::TimelineKind;
use station::ui::snapshot::LinkState;
use station::ui::telemetry::TerrainClass;
use station::ui::{OperatorAction, Seek, UiSnapshot};

fn record(path: &std::path::Path) {
    let station = station_config(&WalkChoice::Gait).unwrap();
    let config = LockstepConfig {
        sim: sim::SimConfig {
            seed: 5,
            ..sim::SimConfig::default()
        },
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim").with_seed(5);
    let recorder = LockstepRecorder::create(path, &session, &config.station).unwrap();
    run_walk(
        config,
        &WalkPlan {
            // A forced gait puts an operator gait switch on the timeline.
            setup: vec![OperatorEvent::ForceGait(GaitTag::Uphill)],
            ..WalkPlan::for_duration(Duration::from_secs(4))
        },
        Some(recorder),
        &mut NoCorrection,
    )
    .unwrap();
}

/// Every IMU signal in time order (the ring's storage offset depends on how it was filled).
fn imu_signals(snapshot: &UiSnapshot) -> Vec<Vec<f32>> {
    ImuSignal::ALL
        .iter()
        .map(|signal| snapshot.imu.signal(*signal).iter().collect())
        .collect()
}

fn imu_values(player: &ReviewPlayer) -> Vec<f32> {
    player.snapshot().imu.signal(ImuSignal::ALL[0]).iter().collect()
}

#[test]
fn review_snapshots_follow_the_log() {
    let directory = std::env::temp_dir().join(format!("station-review-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("walk.mcap");
    record(&path);

    let mut player = ReviewPlayer::open(&path).unwrap();
    player.wait_for_timeline(Duration::from_secs(30)).unwrap();
    let duration = player.duration();
    assert!(duration > Duration::from_secs(3), "{duration:?}");
    let review = player.snapshot().review.clone().unwrap();
    assert!(review.paused);
    assert_eq!(review.position, Duration::ZERO);
    assert_eq!(review.duration, duration);
    assert_eq!(review.file, path);

    // The forced gait is on the timeline, and the events log has the operator's orders.
    let timeline = player.timeline().to_vec();
    assert!(
        timeline
            .iter()
            .any(|event| event.kind == TimelineKind::GaitSwitch),
        "{timeline:?}"
    );
    println!("timeline: {timeline:?}");
    assert!(timeline.windows(2).all(|pair| pair[0].at <= pair[1].at));

    // Standing, before the walk order at 2 s: no phase yet, and no walk order in the events.
    let standing_at = Duration::from_millis(1_000);
    player.seek_to(standing_at).unwrap();
    let standing = player.snapshot().clone();
    let standing_imu = imu_values(&player);
    // 1 s of 12 ms frames: the whole log so far, about 83 samples.
    assert!((70..=95).contains(&standing_imu.len()), "{}", standing_imu.len());
    assert_eq!(standing.link.state, LinkState::Connected);
    assert!(standing.link.since_last_frame.unwrap() < Duration::from_millis(20));
    assert_eq!(standing.session_time, standing_at);
    assert_eq!(standing.gait.phase, None);
    assert!(!standing.events.iter().any(|entry| entry.text == "operator: walk"));
    assert!(standing.events.iter().all(|entry| entry.at <= standing_at));

    let walking_at = Duration::from_millis(2_800);
    player.seek_to(walking_at).unwrap();
    let walking = player.snapshot().clone();
    let walking_imu = imu_values(&player);
    assert!(walking.gait.phase.is_some(), "walking at 2.8 s");
    assert!(
        walking
            .events
            .iter()
            .filter(|entry| entry.text == "operator: walk")
            .count()
            == 1,
        "{:?}",
        walking.events
    );
    assert!(walking_imu.len() > standing_imu.len());

    let late_at = Duration::from_millis(3_800);
    player.seek_to(late_at).unwrap();
    let late = player.snapshot().clone();
    let late_imu = imu_values(&player);
    assert_eq!(late_imu.len(), 256, "the IMU history is full after 3 s");
    assert_ne!(walking_imu.last(), late_imu.last());
    assert_ne!(
        walking.gait.phase, late.gait.phase,
        "the gait phase moves with the position"
    );
    assert_ne!(walking.pose, late.pose);

    // Seeking back gives the same snapshot as the first visit: nothing depends on the path taken.
    player.seek_to(walking_at).unwrap();
    assert!(
        player.snapshot() == &walking,
        "a second seek to 2.8 s differs from the first"
    );

    // Playing forward incrementally ends where a seek lands, with the same snapshot.
    player.handle(&OperatorAction::Speed(2.0)).unwrap();
    player.handle(&OperatorAction::PlayPause).unwrap();
    for _ in 0..10 {
        player.advance(Duration::from_millis(50)).unwrap();
    }
    assert_eq!(player.position(), late_at);
    let played = player.snapshot().clone();
    assert!(!played.review.as_ref().unwrap().paused);
    assert_eq!(played.review.as_ref().unwrap().speed, 2.0);
    assert!(
        imu_signals(&played) == imu_signals(&late),
        "the IMU history differs after playing"
    );
    assert_eq!(played.gait, late.gait);
    assert_eq!(played.pose, late.pose);

    // Playing past the end stops there, paused.
    player.advance(Duration::from_secs(10)).unwrap();
    assert_eq!(player.position(), duration);
    assert!(player.snapshot().review.as_ref().unwrap().paused);

    // Seeks clamp to the log and step through the timeline.
    player
        .handle(&OperatorAction::Seek(Seek::Forward(Duration::from_secs(60))))
        .unwrap();
    assert_eq!(player.position(), duration);
    player
        .handle(&OperatorAction::Seek(Seek::Backward(Duration::from_secs(60))))
        .unwrap();
    assert_eq!(player.position(), Duration::ZERO);
    // From the start, the next mark after 0 (the forced gait is at 0) or else the end of the log.
    player.handle(&OperatorAction::Seek(Seek::NextEvent)).unwrap();
    let next = timeline.iter().map(|event| event.at).find(|at| !at.is_zero());
    assert_eq!(player.position(), next.unwrap_or(duration));
    // Back to the latest mark more than half a second before.
    player.handle(&OperatorAction::Seek(Seek::PreviousEvent)).unwrap();
    let previous = timeline
        .iter()
        .map(|event| event.at)
        .rev()
        .find(|at| *at + Duration::from_millis(500) < next.unwrap_or(duration));
    assert_eq!(player.position(), previous.unwrap_or(Duration::ZERO));
    std::fs::remove_dir_all(directory).unwrap();
}

#[test]
fn falls_and_ground_truth_from_the_simulator_reach_the_timeline() {
    let directory = std::env::temp_dir().join(format!("station-review-fall-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("uphill.mcap");
    let config = LockstepConfig {
        sim: sim::SimConfig {
            course: sim::Course::parse("flat:1.0,uphill:4:1.5,flat:1.0").unwrap(),
            seed: 1,
            ..sim::SimConfig::default()
        },
        executor: Default::default(),
        station: station_config(&WalkChoice::Gait).unwrap(),
    };
    let session = logs::SessionInfo::new("lockstep", "sim").with_seed(1);
    let recorder = LockstepRecorder::create(&path, &session, &config.station).unwrap();
    let plan = WalkPlan::for_duration(Duration::from_secs(20));
    let summary = run_walk(config, &plan, Some(recorder), &mut NoCorrection).unwrap();

    let mut player = ReviewPlayer::open(&path).unwrap();
    player.wait_for_timeline(Duration::from_secs(30)).unwrap();
    let falls: Vec<Duration> = player
        .timeline()
        .iter()
        .filter(|event| event.kind == TimelineKind::Fall)
        .map(|event| event.at)
        .collect();
    // Whatever the gait does on this course, the timeline shows exactly the walk's own fall, if any.
    match summary.fall_time_s {
        Some(fall) => {
            assert_eq!(falls.len(), 1, "{falls:?}");
            // The robot core detects a fall early (tilt and its rate, robot::executor::fall), about
            // 100-250 ms before the simulator's truth counts the robot as fallen.
            let lead = fall - falls[0].as_secs_f64();
            assert!(
                (-0.05..0.5).contains(&lead),
                "the timeline's fall {falls:?} should come at most 0.5 s before the simulator's {fall} s"
            );
            player.seek_to(falls[0]).unwrap();
            let events = &player.snapshot().events;
            assert!(
                events.iter().any(|entry| entry.text.contains("fell")),
                "{events:?}"
            );
        }
        None => assert!(falls.is_empty(), "{falls:?}"),
    }
    // The course starts flat; at the end the screen shows the terrain of the last recorded truth.
    player.seek_to(Duration::from_millis(500)).unwrap();
    assert_eq!(player.snapshot().terrain.ground_truth, Some(TerrainClass::Flat));
    let mut index = logs::LogIndex::open(&path).unwrap();
    let last: station::topics::GroundTruthRecord = index
        .latest_at("/sim/ground_truth", index.end_unix_ns())
        .unwrap()
        .unwrap()
        .decode()
        .unwrap();
    let expected = match last.terrain {
        station::topics::TerrainLabel::Uphill => TerrainClass::Uphill,
        station::topics::TerrainLabel::Flat => TerrainClass::Flat,
        station::topics::TerrainLabel::Downhill => TerrainClass::Downhill,
    };
    player.seek_to(player.duration()).unwrap();
    assert_eq!(player.snapshot().terrain.ground_truth, Some(expected));
    println!("fall {:?}, last truth {:?}", summary.fall_time_s, last.terrain);

    // True terrain changes and pushes are marked: one mark per change of the simulator's course under
    // the robot (the first at the 1.0 m flat's end) and one per push the truth counted.
    let marks = |kind| -> Vec<Duration> {
        player
            .timeline()
            .iter()
            .filter(|event| event.kind == kind)
            .map(|event| event.at)
            .collect()
    };
    let true_changes = marks(TimelineKind::TrueTerrain);
    let push_marks = marks(TimelineKind::Push).len();
    assert!(!true_changes.is_empty(), "the robot walked off the first flat");
    assert_eq!(push_marks, last.pushes as usize);
    player.seek_to(true_changes[0]).unwrap();
    assert_eq!(player.snapshot().terrain.ground_truth, Some(TerrainClass::Uphill));
    // On an 80-column strip every kind present keeps at least one visible mark.
    let cells = station::ui::review::place_marks(player.timeline(), player.duration(), 78);
    for event in player.timeline() {
        assert!(
            cells.iter().flatten().any(|mark| mark.kind == event.kind),
            "{:?} hidden",
            event.kind
        );
    }
    std::fs::remove_dir_all(directory).unwrap();
}

#[test]
fn an_unfinished_log_is_refused_with_a_pointer_to_recover() {
    let directory = std::env::temp_dir().join(format!("station-review-cut-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("walk.mcap");
    record(&path);
    let bytes = std::fs::read(&path).unwrap();
    let truncated = directory.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let error = ReviewPlayer::open(&truncated).err().unwrap();
    assert!(matches!(error, ReviewError::Unfinished { .. }), "{error:?}");
    assert!(error.to_string().contains("station logs recover"), "{error}");
    std::fs::remove_dir_all(directory).unwrap();
}

#[test]
fn home_end_frame_steps_and_digit_jumps_move_exactly() {
    let directory = std::env::temp_dir().join(format!("station-review-keys-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("walk.mcap");
    record(&path);
    let mut player = ReviewPlayer::open(&path).unwrap();
    player.wait_for_timeline(Duration::from_secs(30)).unwrap();
    let duration = player.duration();
    player.handle(&OperatorAction::Seek(Seek::End)).unwrap();
    assert_eq!(player.position(), duration);
    player.handle(&OperatorAction::Seek(Seek::Start)).unwrap();
    assert_eq!(player.position(), Duration::ZERO);
    player.handle(&OperatorAction::Seek(Seek::Tenths(5))).unwrap();
    assert_eq!(player.position(), duration / 2);
    // Frame steps land on sensor frames, one LoLA cycle (12 ms in lockstep) apart, and pause.
    player.handle(&OperatorAction::Seek(Seek::FrameForward)).unwrap();
    let first = player.position();
    player.handle(&OperatorAction::Seek(Seek::FrameForward)).unwrap();
    let second = player.position();
    assert_eq!(
        second - first,
        Duration::from_millis(12),
        "{first:?} → {second:?}"
    );
    player.handle(&OperatorAction::Seek(Seek::FrameBackward)).unwrap();
    assert_eq!(player.position(), first);
    assert!(player.snapshot().review.as_ref().unwrap().paused);
    player.handle(&OperatorAction::Seek(Seek::Start)).unwrap();
    player.handle(&OperatorAction::Seek(Seek::FrameBackward)).unwrap();
    assert_eq!(
        player.position(),
        Duration::ZERO,
        "nothing before the first frame"
    );
    std::fs::remove_dir_all(directory).unwrap();
}

/// Not a test: figures for docs/logs.md. Opens the one-hour log that `cargo bench -p logs --bench
/// review_hour` caches (`target/bench-cache/logs_live_hour.mcap`) in the review player and prints how long
/// opening, a far seek and the whole timeline pass take in this (unoptimised) build.
/// `cargo test -p station --test review_mode -- --ignored --nocapture review_player_on_the_hour_log`
#[test]
#[ignore = "a measurement; needs the log the logs review_hour bench makes"]
fn review_player_on_the_hour_log() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-cache/logs_live_hour.mcap");
    if !path.exists() {
        println!(
            "no {}: run `cargo bench -p logs --bench review_hour` first",
            path.display()
        );
        return;
    }
    let started = std::time::Instant::now();
    let mut player = ReviewPlayer::open(&path).unwrap();
    let opened = started.elapsed();
    let mut seeks = Vec::new();
    for tenths in [3_u32, 8, 5, 1, 9] {
        let started = std::time::Instant::now();
        player.seek_to(player.duration() * tenths / 10).unwrap();
        seeks.push(started.elapsed().as_secs_f64() * 1e3);
    }
    seeks.sort_by(f64::total_cmp);
    let started = std::time::Instant::now();
    player.wait_for_timeline(Duration::from_secs(600)).unwrap();
    println!(
        "review player, {:.0} s log: open {:.0} ms, far seek median {:.0} ms (max {:.0}), timeline ready {:.1} s after the seeks",
        player.duration().as_secs_f64(),
        opened.as_secs_f64() * 1e3,
        seeks[2],
        seeks[4],
        started.elapsed().as_secs_f64()
    );
}
