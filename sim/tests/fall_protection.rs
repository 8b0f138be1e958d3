//! Fall protection in the simulator with the robot core in the loop (harness in `falls/harness.rs`):
//! a few seeded pushed falls are detected before the first impact and land the head slower than the old
//! handling; an undisturbed walk raises no fall. The 50-fall figures are in
//! docs/experiments/fall-protection.md (`cargo run -p sim --release --example falls`).

mod falls;

use falls::harness::{self, Handling, push_for, run};
use sim::DisturbanceConfig;

const SEEDS: [u64; 4] = [1, 2, 3, 4];

#[test]
fn pushed_falls_are_detected_early_and_land_the_head_slower() {
    let (mut protected_head, mut legacy_head) = (0.0, 0.0);
    for seed in SEEDS {
        let push = Some(push_for(seed, harness::FALL_IMPULSE));
        let protected =
            run(seed, Handling::Protected, push, 0.0, DisturbanceConfig::none()).expect("simulator");
        let legacy = run(seed, Handling::Legacy, push, 0.0, DisturbanceConfig::none()).expect("simulator");
        assert!(
            protected.fell && legacy.fell,
            "seed {seed}: the push must fell the robot: {protected:?}"
        );
        let (detected, impact) = (
            protected.detected.expect("detected"),
            protected.impact.expect("impact"),
        );
        assert!(
            impact - detected >= 0.1,
            "seed {seed}: detected {detected:.3} s, first impact {impact:.3} s"
        );
        protected_head += protected.head_speed;
        legacy_head += legacy.head_speed;
    }
    assert!(
        protected_head < 0.8 * legacy_head,
        "head speed at touch summed over {} falls: protected {protected_head:.2} m/s, legacy {legacy_head:.2} m/s",
        SEEDS.len()
    );
}

#[test]
fn an_undisturbed_walk_raises_no_fall() {
    let outcome = run(1, Handling::Protected, None, 10.0, DisturbanceConfig::none()).expect("simulator");
    assert!(!outcome.fell, "{outcome:?}");
    assert_eq!(outcome.fall_events, 0, "{outcome:?}");
}
