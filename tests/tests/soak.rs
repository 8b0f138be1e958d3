//! The CI version of the soak: 15 s of the real-time loopback session (see `soak_support`). The one-hour
//! run is `cargo run -p tests --release --example soak -- --seconds 3600`; docs/reliability.md has its
//! figures. On 2 shared cores a few missed cycles can be the machine, not the agent, so the bound here is
//! loose (0.5 %) while panics, failed commands and link drops must be zero.

mod soak_support;

use std::time::Duration;

#[test]
fn a_short_soak_has_no_panics_no_leak_and_keeps_the_cycle() {
    let report = soak_support::run(Duration::from_secs(15)).expect("soak session");
    eprintln!("{report}");
    assert_eq!(report.panics, 0, "{report}");
    assert_eq!(report.failed_commands, 0, "{report}");
    assert_eq!(report.connections, 1, "the link dropped: {report}");
    assert!(report.commands >= 10, "{report}");
    assert!(report.rss_growth_percent() < 10.0, "{report}");
    assert!(report.missed_percent() < 0.5, "{report}");
    // 15 s at 83 Hz, allowing for the shared machine.
    assert!(report.frames_received > 15 * 70, "{report}");
    assert!(report.round_trip_p99 < Duration::from_millis(50), "{report}");
}
