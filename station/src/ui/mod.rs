//! The operator's terminal UI: pure view and update over snapshots the runtime publishes.
