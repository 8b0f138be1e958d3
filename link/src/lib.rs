//! The authenticated QUIC link between the station and the robot-side agent (quinn with rustls/ring).
//!
//! Sensor frames, heartbeats and corrections travel as unreliable datagrams where the latest value wins;
//! commands travel on one reliable stream, each answered by an ack or a nack. Both sides pin each other's
//! keys. This crate is kept apart from `protocol` on purpose: the pure core depends on the vocabulary, and
//! must not pull in a network stack with it. It is *not* a place for decisions or for the watchdog, which
//! belongs to the agent.
