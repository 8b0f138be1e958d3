//! MCAP recording, review, export and the replay source for the NAO control station.
//!
//! A recorder that runs on its own thread behind a bounded queue and never blocks control, with a flush
//! policy that bounds what a crash can lose; readers, statistics, recovery of unfinished files and export.
//! It is *not* a decision maker: replay feeds recorded inputs back into `control`, which recomputes.

pub mod reader;
pub mod recorder;
