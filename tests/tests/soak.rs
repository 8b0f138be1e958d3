//! The CI version of the soak: 1 minute of the real-time loopback session (see `soak_support`). The one-hour
//! run is `cargo run -p tests --release --example soak -- --seconds 3600`; docs/reliability.md has its
//! figures. On 2 shared cores under load the body thread is simply not scheduled on time (60 missed cycles in
//! 15 s with 0.4 ms of work per cycle, at load 8), so missed cycles are printed and only bounded loosely
//! here (25 %, which still catches a loop running at the wrong rate); panics, failed commands and link
//! drops must be zero. The zero-missed-cycles target is checked by the long run on a quiet machine.

mod soak_support;

use std::time::Duration;

/// Long enough for a leak of a few bytes per cycle to show against the heap's start-up growth (the one-hour
/// run is the real test); short, because CI runs it on every landing.
const SOAK: Duration = Duration::from_secs(60);

#[test]
fn a_short_soak_has_no_panics_no_leak_and_keeps_the_cycle() {
    let report = soak_support::run(SOAK).expect("soak session");
    eprintln!("{report}");
    assert_eq!(report.panics, 0, "{report}");
    assert_eq!(report.failed_commands, 0, "{report}");
    assert_eq!(report.connections, 1, "the link dropped: {report}");
    // One command a second; a shared machine may delay a few past the end.
    assert!(report.commands >= SOAK.as_secs() * 5 / 6, "{report}");
    assert!(report.rss_growth_percent() < 10.0, "{report}");
    assert!(report.missed_percent() < 25.0, "{report}");
    // 83 Hz, allowing for the shared machine.
    assert!(report.frames_received > SOAK.as_secs() * 60, "{report}");
    assert!(report.round_trip_p99 < Duration::from_millis(100), "{report}");
}
