//! `station trial` names the pushes before each fall: a hand-tuned walk on seed 103 falls after a double
//! push backwards (two pushes 0.2 s apart, both against the walking direction), and the report says so.
//! With the pushes turned off (`--push-rate 0`) the same walk gets past that moment.

use std::path::PathBuf;

use lab::trial::{FALL_CAUSE_WINDOW, TrialArgs, trials};

fn workspace_file(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

fn seed_103(limit: f64) -> TrialArgs {
    TrialArgs {
        method: Some("hand-tuned".to_owned()),
        compare: Vec::new(),
        runs: 1,
        seed: 103,
        limit,
        walk_cycle: Some(workspace_file("calibration/data/walk_cycles/flat.json")),
        json: true,
        plot: None,
        force: false,
        record_dir: None,
        disturbances: Default::default(),
        calibration: Default::default(),
        shard: Default::default(),
    }
}

#[test]
fn a_fall_is_set_beside_the_pushes_just_before_it() {
    let args = seed_103(20.0);
    let report = trials("hand-tuned", &args).unwrap();
    assert!(report.disturbances.frozen_benchmark);
    let run = &report.details[0];
    let fall = run
        .fall_time_s
        .expect("seed 103 fell at 14.4 s under the hand-tuned policy when this test was written");
    assert!(run.pushes >= 2, "{run:?}");
    assert!(!run.pushes_before_fall.is_empty(), "{run:?}");
    for push in &run.pushes_before_fall {
        assert!(push.start_s <= fall && push.start_s >= fall - FALL_CAUSE_WINDOW.as_secs_f64());
        assert!(
            (push.impulse_ns - 1.25).abs() < 1e-9,
            "the frozen profile's impulse: {push:?}"
        );
    }
    // The two backward pushes (166° and 207°; 0° pushes along the course) at 13.7 and 13.9 s.
    let numbers: Vec<u32> = run.pushes_before_fall.iter().map(|push| push.number).collect();
    assert_eq!(numbers, [3, 4], "{run:?}");
    assert!(
        run.pushes_before_fall
            .iter()
            .all(|push| (push.direction_deg.rem_euclid(360.0) - 180.0).abs() < 45.0),
        "both pushed it backwards: {run:?}"
    );
    assert_eq!(report.fall_causes.falls, 1);
    assert_eq!(report.fall_causes.after_several_pushes, 1);
    assert_eq!(run.first_double_push_s, Some(run.pushes_before_fall[0].start_s));
    assert_eq!(report.fall_causes.at_first_double_push, 1);
    assert!(report.fall_causes.chance_of_a_push_in_the_window > 0.0);
}

#[test]
fn without_pushes_the_walk_gets_past_the_fatal_double_push() {
    let mut args = seed_103(16.0);
    args.disturbances.push_rate = 0.0;
    let report = trials("hand-tuned", &args).unwrap();
    let run = &report.details[0];
    assert_eq!(run.pushes, 0, "{run:?}");
    assert_eq!(run.fall_time_s, None, "{run:?}");
    assert_eq!(report.falls, 0);
    assert!(!report.disturbances.frozen_benchmark);
    assert_eq!(report.disturbances.push_rate_hz, 0.0);
}
