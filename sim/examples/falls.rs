//! Fall protection measured over pushed falls: 50 seeded runs, each walking the default gait with the
//! robot core (`robot::executor`) in the loop and pushed hard once in a random direction, with fall
//! protection and with the old handling; then the false detections on undisturbed and default-pushed
//! walks. Prints the table in docs/experiments/fall-protection.md.
//! `cargo run -p sim --release --example falls [runs] [impulse N·s]`.

#[path = "../tests/falls/harness.rs"]
mod harness;

use harness::{FallOutcome, Handling, push_for, run};
use sim::DisturbanceConfig;

fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn max(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NAN, f64::max)
}

fn summary(name: &str, outcomes: &[FallOutcome]) {
    let fallen: Vec<&FallOutcome> = outcomes.iter().filter(|o| o.fell).collect();
    let lead: Vec<f64> = fallen
        .iter()
        .filter_map(|o| Some(1e3 * (o.impact? - o.detected?)))
        .collect();
    let detected = fallen.iter().filter(|o| o.detected.is_some()).count();
    let pick = |f: fn(&FallOutcome) -> f64| fallen.iter().map(|o| f(o)).collect::<Vec<f64>>();
    let head = pick(|o| o.head_speed);
    let head_touches = fallen.iter().filter(|o| o.head_speed > 0.0).count();
    let hand = pick(|o| o.hand_speed);
    let torso = pick(|o| o.torso_speed);
    let torque = pick(|o| o.peak_arm_torque);
    println!(
        "| {name} | {}/{} | {detected} | {:.0} ({:.0}..{:.0}) | {head_touches} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} |",
        fallen.len(),
        outcomes.len(),
        median(lead.clone()),
        lead.iter().copied().fold(f64::NAN, f64::min),
        max(&lead),
        median(head.clone()),
        max(&head),
        median(hand.clone()),
        max(&hand),
        median(torso.clone()),
        max(&torso),
        median(torque.clone()),
        max(&torque),
    );
}

/// `FALL_CONFIGS="0.8:0.15:1.05;0.4:0.3:0.9;legacy"`: fall protection with these protective stiffness,
/// impact stiffness and impact tilt (rad), or the old handling, each against the same pushes, instead of the default-against-legacy
/// table. `FALL_FIRST_SEED` (default 1) moves the seeds, so that a sweep tunes on other seeds than the ones
/// it reports (docs/experiments/fall-protection.md).
/// One pushed fall per seed, with `handling`, calm otherwise (the falls of the tables).
fn pushed_falls(seeds: impl IntoIterator<Item = u64>, handling: Handling, strength: f64) -> Vec<FallOutcome> {
    seeds
        .into_iter()
        .filter_map(|seed| {
            run(
                seed,
                handling,
                Some(push_for(seed, strength)),
                0.0,
                DisturbanceConfig::none(),
            )
        })
        .collect()
}

fn sweep(configs: &str, first: u64, runs: u64, strength: f64) {
    println!(
        "{runs} pushed falls, {strength} N·s, seeds {first}..={}",
        first + runs - 1
    );
    println!(
        "| protective stiffness : impact stiffness : impact tilt | fell | detected | detection before first impact, ms: median (min..max) | head touched | head speed at touch, m/s: median / max | hand speed | torso speed | peak arm torque, N·m |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for entry in configs.split(';').filter(|entry| !entry.trim().is_empty()) {
        let (name, handling) = if entry.trim() == "legacy" {
            ("legacy".to_owned(), Handling::Legacy)
        } else {
            let values: Vec<f32> = entry.split(':').filter_map(|v| v.trim().parse().ok()).collect();
            let [protective, impact, tilt] = values[..] else {
                eprintln!(
                    "falls: FALL_CONFIGS entry {entry:?} is not protective:impact:tilt or legacy; skipped"
                );
                continue;
            };
            let config = robot::executor::fall::FallConfig {
                protective_stiffness: protective,
                impact_stiffness: impact,
                impact_tilt: tilt,
                ..robot::executor::fall::FallConfig::default()
            };
            (
                format!("{protective} : {impact} : {tilt}"),
                Handling::Custom(config),
            )
        };
        summary(&name, &pushed_falls(first..first + runs, handling, strength));
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let strength: f64 = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(harness::FALL_IMPULSE);
    if let Ok(configs) = std::env::var("FALL_CONFIGS") {
        let first = std::env::var("FALL_FIRST_SEED")
            .ok()
            .and_then(|value| value.parse().ok())
            .unwrap_or(1);
        sweep(&configs, first, runs, strength);
        return;
    }
    println!("{runs} pushed falls, {strength} N·s at the torso, seeds 1..={runs}");
    println!(
        "| handling | fell | detected | detection before first impact, ms: median (min..max) | head touched | head speed at touch, m/s: median / max | hand speed | torso speed | peak arm torque, N·m |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, handling) in [("protected", Handling::Protected), ("legacy", Handling::Legacy)] {
        summary(name, &pushed_falls(1..=runs, handling, strength));
    }
    // False detections: walks that do not fall, undisturbed and under the default random pushes.
    for (name, disturbances) in [
        ("no pushes", DisturbanceConfig::none()),
        ("default pushes", DisturbanceConfig::default()),
    ] {
        let (mut walks, mut false_detections, mut falls) = (0, 0, 0);
        for seed in 1..=10 {
            let Some(outcome) = run(seed, Handling::Protected, None, 20.0, disturbances) else {
                continue;
            };
            walks += 1;
            if outcome.fell {
                falls += 1;
            } else if outcome.fall_events > 0 {
                false_detections += 1;
            }
        }
        println!("false detections, 20 s walks, {name}: {false_detections} of {walks} walks ({falls} fell)");
    }
}
