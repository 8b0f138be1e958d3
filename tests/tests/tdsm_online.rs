//! TDSM online on the synthetic walker: the gait-switch trap and its fix, slope transitions, NaN skips,
//! a mismatched model, and a count of heap allocations on the inference path.
//!
//! The synthetic walker hides the slope from the IMU by exactly the active gait's compensation, as the
//! rapier3d prototype did, so an IMU-only model trained on flat-gait data must flap once the station has
//! switched to the slope gait; the model that also reads the active gait must switch once and hold.

// Helpers shared by the tests fail loudly, like the tests themselves.
#![allow(clippy::unwrap_used, clippy::panic)]

use control::tdsm::synthetic::{SyntheticSettings, SyntheticWalker};
use control::tdsm::{Dataset, FeatureSpec, Sampling, Signal, TdsmModel, Terrain, TrainingConfig, train};
use control::terrain::{
    DeciderConfig, OnlinePhase, OnlineScore, RecognitionError, RecognitionEvent, TerrainRecognizer,
};
use protocol::GaitTag;

const SLOPE: f64 = 0.069_813_170_079_773_18; // 4°, rad

fn slope_of(terrain: Terrain) -> f64 {
    match terrain {
        Terrain::Uphill => SLOPE,
        Terrain::Flat => 0.0,
        Terrain::Downhill => -SLOPE,
    }
}

fn gait_for(terrain: Terrain) -> GaitTag {
    match terrain {
        Terrain::Uphill => GaitTag::Uphill,
        Terrain::Flat => GaitTag::Flat,
        Terrain::Downhill => GaitTag::Downhill,
    }
}

fn gait_aware_spec() -> FeatureSpec {
    let mut spec = FeatureSpec::default();
    spec.signals.extend([
        Signal::ActiveGait(GaitTag::Uphill),
        Signal::ActiveGait(GaitTag::Downhill),
    ]);
    spec
}

/// Train on `sets` recordings of 5 periods for every terrain and every gait in `gaits`.
fn trained(spec: FeatureSpec, gaits: &[GaitTag], sets: u32, seed: u64) -> TdsmModel {
    trained_at(SyntheticSettings::default(), spec, gaits, sets, 5, seed)
}

/// The same at any walker timing, with `periods` per recording.
fn trained_at(
    settings: SyntheticSettings,
    spec: FeatureSpec,
    gaits: &[GaitTag],
    sets: u32,
    periods: u32,
    seed: u64,
) -> TdsmModel {
    let mut dataset = Dataset::new(spec).unwrap();
    let mut set = 0;
    for terrain in Terrain::ALL {
        for gait in gaits {
            for _ in 0..sets {
                let mut walker = SyntheticWalker::new(settings, seed + u64::from(set));
                let frames = walker.record(periods, slope_of(terrain), *gait);
                dataset
                    .add_recording(set, frames.iter().map(|frame| (frame, terrain)))
                    .unwrap();
                set += 1;
            }
        }
    }
    let config = TrainingConfig {
        hidden_count: 6,
        max_iterations: 15,
        ..TrainingConfig::default()
    };
    train(&dataset, &config).unwrap().0
}

/// Walk a course of (terrain, periods) closed loop: the decision picks the gait, which changes at the
/// next period boundary, as the agent does. Returns the scored phases.
fn walk_course(model: &TdsmModel, course: &[(Terrain, u64)], seed: u64) -> Vec<OnlinePhase> {
    walk_course_at(
        SyntheticSettings::default(),
        DeciderConfig::default(),
        model,
        course,
        seed,
    )
}

/// The same at any walker timing and decider.
fn walk_course_at(
    settings: SyntheticSettings,
    decider: DeciderConfig,
    model: &TdsmModel,
    course: &[(Terrain, u64)],
    seed: u64,
) -> Vec<OnlinePhase> {
    let mut recognizer = TerrainRecognizer::new(model.clone(), decider).unwrap();
    let mut walker = SyntheticWalker::new(settings, seed);
    let settings = *walker.settings();
    let frames_per_period = settings.period_ns / settings.frame_interval_ns;
    let mut gait = GaitTag::Flat;
    let mut pending = None;
    let mut phases = Vec::new();
    let mut previous_terrain = course[0].0;
    let mut previous_cycle = 0;
    for (terrain, periods) in course {
        for _ in 0..periods * frames_per_period {
            let frame = walker.next_frame(slope_of(*terrain), gait);
            let cycle = frame.phase.map_or(0, |phase| phase.cycle);
            if cycle != previous_cycle {
                previous_cycle = cycle;
                if let Some(next) = pending.take() {
                    gait = next;
                }
            }
            if let Some(RecognitionEvent::Classified {
                result,
                decision,
                switched,
            }) = recognizer.observe(&frame)
            {
                phases.push(OnlinePhase {
                    actual: previous_terrain,
                    estimate: result.terrain,
                    decision,
                });
                if switched {
                    pending = Some(gait_for(decision));
                }
            }
            previous_terrain = *terrain;
        }
    }
    phases
}

#[test]
fn the_gait_aware_model_switches_once_onto_a_slope_and_holds_ten_minutes_where_imu_only_flaps() {
    // 10 minutes is 47 periods of 12.8 s.
    let course = [(Terrain::Flat, 2), (Terrain::Uphill, 48)];
    let gait_aware = trained(
        gait_aware_spec(),
        &[GaitTag::Flat, GaitTag::Uphill, GaitTag::Downhill],
        2,
        10,
    );
    let phases = walk_course(&gait_aware, &course, 77);
    let score = OnlineScore::of(&phases);
    let after_switch = phases
        .iter()
        .skip_while(|phase| phase.decision != Terrain::Uphill)
        .count();
    eprintln!(
        "gait-aware: {} switches, {} false, estimate rate {:.4}, delays {:?}",
        score.switches,
        score.false_switches,
        score.estimate_rate(),
        score.detection_delays
    );
    assert_eq!(score.switches, 1, "{score:?}");
    assert_eq!(score.false_switches, 0);
    assert!(after_switch >= 47 * 32, "held for {after_switch} phases");

    let imu_only = trained(FeatureSpec::default(), &[GaitTag::Flat], 2, 10);
    let score = OnlineScore::of(&walk_course(&imu_only, &course, 77));
    eprintln!("IMU only, flat-gait data: {} switches", score.switches);
    assert!(score.switches >= 3, "the trap should show: {score:?}");
}

#[test]
fn ten_minutes_on_flat_ground_switch_nothing() {
    let model = trained(
        gait_aware_spec(),
        &[GaitTag::Flat, GaitTag::Uphill, GaitTag::Downhill],
        2,
        10,
    );
    let score = OnlineScore::of(&walk_course(&model, &[(Terrain::Flat, 48)], 91));
    eprintln!(
        "flat: estimate rate {:.4}, {} switches",
        score.estimate_rate(),
        score.switches
    );
    assert_eq!(score.switches, 0, "{score:?}");
    assert!(score.phases >= 47 * 32);
}

#[test]
fn slope_transitions_are_followed_within_a_few_phases_without_false_switches() {
    let model = trained(
        gait_aware_spec(),
        &[GaitTag::Flat, GaitTag::Uphill, GaitTag::Downhill],
        2,
        30,
    );
    let course = [
        (Terrain::Flat, 2),
        (Terrain::Uphill, 3),
        (Terrain::Flat, 3),
        (Terrain::Downhill, 3),
        (Terrain::Flat, 3),
    ];
    let score = OnlineScore::of(&walk_course(&model, &course, 5));
    eprintln!("transitions: {score:?}");
    assert_eq!(score.detection_delays.len(), 4, "{score:?}");
    assert_eq!(score.missed, 0);
    assert_eq!(score.false_switches, 0, "{score:?}");
    assert!(score.median_delay().is_some_and(|delay| delay <= 4), "{score:?}");
}

#[test]
fn nan_frames_skip_their_phase_and_a_mismatched_stream_disables_recognition() {
    let model = trained(FeatureSpec::default(), &[GaitTag::Flat], 1, 3);
    let mut recognizer = TerrainRecognizer::new(model.clone(), DeciderConfig::default()).unwrap();
    let mut walker = SyntheticWalker::new(SyntheticSettings::default(), 1);
    for _ in 0..3000 {
        let mut frame = walker.next_frame(0.0, GaitTag::Flat);
        // Every sample of phase 10 is NaN: that phase and only that one has no usable window.
        if frame
            .phase
            .is_some_and(|phase| phase.cycle == 0 && phase.index == 10)
        {
            frame.imu.accelerometer.x = f32::NAN;
        }
        recognizer.observe(&frame);
    }
    let counts = recognizer.counts();
    assert_eq!(counts.skipped_not_finite, 1, "{counts:?}");
    assert!(counts.classified > 50);

    let mut recognizer = TerrainRecognizer::new(model, DeciderConfig::default()).unwrap();
    // Half the model's period: the model's slots would fall on other parts of the step.
    let settings = SyntheticSettings {
        period_ns: 6_400_000_000,
        ..SyntheticSettings::default()
    };
    let mut walker = SyntheticWalker::new(settings, 2);
    let mut events = Vec::new();
    for _ in 0..3000 {
        if let Some(event) = recognizer.observe(&walker.next_frame(SLOPE, GaitTag::Flat)) {
            events.push(event);
        }
    }
    let disabled: Vec<&RecognitionEvent> = events
        .iter()
        .filter(|event| matches!(event, RecognitionEvent::Disabled(_)))
        .collect();
    assert_eq!(disabled.len(), 1, "{events:?}");
    let Some(RecognitionError::PeriodMismatch { stream_ns, model_ns }) = recognizer.disabled().cloned()
    else {
        panic!("{events:?}");
    };
    assert_eq!(model_ns, 12_800_000_000);
    assert!(stream_ns.abs_diff(6_400_000_000) <= 12_000_000, "{stream_ns}");
    let message = recognizer.disabled().unwrap().to_string();
    assert!(
        message.contains("6.4") && message.contains("12.800 s") && message.contains("current gait is kept"),
        "{message}"
    );
    // The first period is classified before it can be timed; once disabled, the decision (and so the
    // gait) stays where it was.
    let kept = recognizer.decision();
    for _ in 0..2000 {
        assert_eq!(
            recognizer.observe(&walker.next_frame(-SLOPE, GaitTag::Flat)),
            None
        );
    }
    assert_eq!(recognizer.decision(), kept);
}

/// The operator's 0.8 s walk (32 phases of 25 ms) with a 16-slot model of four 50 ms samples: every
/// slot is classified (none skipped as too short, the window reaching back into the previous slots), and
/// the closed loop switches once onto a slope and holds, with the dwell given in seconds.
#[test]
fn the_ordinary_walk_is_recognised_with_slots_of_its_own() {
    let settings = SyntheticSettings {
        period_ns: 800_000_000,
        ..SyntheticSettings::default()
    };
    let spec = FeatureSpec {
        delays: 4,
        sample_period: std::time::Duration::from_millis(50),
        slot_count: 16,
        gait_period: Some(std::time::Duration::from_millis(800)),
        sampling: Sampling::BinMean,
        ..gait_aware_spec()
    };
    let model = trained_at(
        settings,
        spec,
        &[GaitTag::Flat, GaitTag::Uphill, GaitTag::Downhill],
        2,
        20,
        10,
    );
    let decider = DeciderConfig {
        dwell_seconds: Some(0.8),
        ..DeciderConfig::default()
    };
    // 2 periods on flat, then 60 s uphill.
    let phases = walk_course_at(
        settings,
        decider,
        &model,
        &[(Terrain::Flat, 2), (Terrain::Uphill, 75)],
        77,
    );
    let score = OnlineScore::of(&phases);
    eprintln!(
        "ordinary: {} slots, rate {:.4}, {} switches ({} false), delays {:?}",
        score.phases,
        score.estimate_rate(),
        score.switches,
        score.false_switches,
        score.detection_delays
    );
    // 77 periods of 16 slots, less the first slots the window fills in.
    assert!(score.phases >= 76 * 16, "{score:?}");
    assert_eq!(score.switches, 1, "{score:?}");
    assert_eq!(score.false_switches, 0, "{score:?}");
    assert!(score.estimate_rate() > 0.95, "{score:?}");
}

#[test]
fn inference_allocates_nothing() {
    // Both sampling modes: the bin means accumulate in buffers allocated with the delay line.
    for sampling in [Sampling::Instant, Sampling::BinMean] {
        let spec = FeatureSpec {
            sampling,
            ..FeatureSpec::default()
        };
        let model = trained(spec, &[GaitTag::Flat], 1, 4);
        let mut recognizer = TerrainRecognizer::new(model.clone(), DeciderConfig::default()).unwrap();
        let mut walker = SyntheticWalker::new(SyntheticSettings::default(), 8);
        let frames = walker.record(3, SLOPE, GaitTag::Flat);
        let (warm_up, measured) = frames.split_at(frames.len() / 3);
        for frame in warm_up {
            recognizer.observe(frame);
        }
        let before = recognizer.counts().classified;
        let window = vec![0.1; model.spec.input_count()];
        let info = allocation_counter::measure(|| {
            for frame in measured {
                std::hint::black_box(recognizer.observe(frame));
            }
            for phase in 0..32 {
                std::hint::black_box(model.classify(phase, &window).ok());
            }
        });
        assert!(recognizer.counts().classified - before >= 60, "{sampling:?}");
        assert_eq!(info.count_total, 0, "{sampling:?}: {info:?}");
    }
}
