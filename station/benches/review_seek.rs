//! Review mode's cost (target: a seek ≤ 100 ms): opening a 30 s lockstep log (one pass over its decision
//! topics), a seek to a far position (a fresh 3.5 s window of sensor frames), and one 33 ms playback step
//! at 16× (the frames since the previous position).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::runtime::review::ReviewPlayer;
use station::setup::{WalkChoice, station_config};
use station::ui::OperatorAction;

fn record(path: &std::path::Path) {
    let station = station_config(&WalkChoice::Gait).unwrap();
    let config = LockstepConfig {
        sim: sim::SimConfig::default(),
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim");
    let recorder = LockstepRecorder::create(path, &session, &config.station).unwrap();
    run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs(30)),
        Some(recorder),
        &mut NoCorrection,
    )
    .unwrap();
}

fn review(criterion: &mut Criterion) {
    let directory = std::env::temp_dir().join(format!("station-review-bench-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("walk.mcap");
    record(&path);
    criterion.bench_function("review_open_30s_log", |bencher| {
        bencher.iter(|| {
            let mut player = ReviewPlayer::open(&path).unwrap();
            player.wait_for_timeline(Duration::from_secs(60)).unwrap();
            player
        });
    });
    let mut player = ReviewPlayer::open(&path).unwrap();
    let duration = player.duration();
    let mut far = false;
    criterion.bench_function("review_seek", |bencher| {
        bencher.iter(|| {
            // Alternate between two far positions so every seek reads a fresh window.
            far = !far;
            let target = if far {
                duration.mul_f64(0.8)
            } else {
                duration.mul_f64(0.3)
            };
            player.seek_to(target).unwrap();
        });
    });
    player.handle(&OperatorAction::Speed(16.0)).unwrap();
    player.seek_to(Duration::from_secs(5)).unwrap();
    player.handle(&OperatorAction::PlayPause).unwrap();
    criterion.bench_function("review_play_step_16x", |bencher| {
        bencher.iter(|| {
            if player.position() >= duration.saturating_sub(Duration::from_secs(1)) {
                // Still playing: the reset comes before the end, where playback would pause.
                player.seek_to(Duration::from_secs(5)).unwrap();
            }
            player.advance(Duration::from_millis(33)).unwrap();
        });
    });
    let _ = std::fs::remove_dir_all(directory);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(Duration::from_secs(3));
    targets = review
}
criterion_main!(benches);
