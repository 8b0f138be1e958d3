//! A team of robots from one station: the robot inventory (`robots.toml`) that `station deploy`,
//! `station logs fetch`, `station discover` and the fleet board share, and the system `ssh`/`scp`
//! commands they run against a robot.

pub mod board;
pub mod board_view;
pub mod discovery;
pub mod fetch;
pub mod inventory;
pub mod monitor;
pub mod operate;
pub mod recording;
pub mod ssh;

pub use inventory::{Inventory, InventoryError, RobotEntry};
pub use ssh::{RemoteError, SshOptions};
