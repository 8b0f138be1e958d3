//! End-to-end tests that span processes and crates: loopback, determinism, watchdog, lossy link, LoLA golden
//! bytes, crash and recovery. Unit tests live next to their code; this package only holds what needs more
//! than one crate or a real process.
