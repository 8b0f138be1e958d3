//! The operator station for the NAO: the command line, the terminal UI, the gamepad, the link client, the
//! orchestration of live, lockstep and replay sessions, and the batch tools.
//!
//! It is the adapter layer around the pure core in `control`: threads, sockets, terminals and files live
//! here, decisions do not.

pub mod cli;
pub mod commands;
pub mod deploy;
pub mod fleet;
pub mod link_client;
pub mod pad;
pub mod replay;
pub mod runtime;
pub mod ui;

// Lockstep sessions and the log's topics live in the `session` crate, shared with the lab's tools.
pub use session::{lockstep, setup, topics};
