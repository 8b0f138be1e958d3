//! The operator's terminal UI: pure view and update over snapshots the runtime publishes.
//!
//! - [`snapshot::UiSnapshot`] is everything the screen shows, as plain data the runtime fills.
//! - [`update::update`] turns one [`state::UiInput`] (a key, or a new snapshot's deciding parts) into
//!   [`action::OperatorAction`]s; it is pure, so it is tested without a terminal.
//! - [`view::view`] draws a [`state::UiState`] and a snapshot into a ratatui frame; also pure, and
//!   snapshot-tested with `TestBackend`.
//! - [`terminal::run`] is the thin crossterm loop around both: raw mode, 30 fps cap, panic hook.
//!
//! The UI is a viewer: it is never in the control path, and it never waits on the network.

pub mod action;
pub mod alerts;
pub mod config;
pub mod drive;
pub mod driver;
pub mod events;
pub mod fixtures;
pub mod human_text;
pub mod imu;
pub mod joints;
pub mod keys;
pub mod kinematics;
pub mod motion;
pub mod pad_status;
pub mod review;
pub mod ring;
pub mod snapshot;
pub mod state;
pub mod telemetry;
pub mod terminal;
pub mod update;
pub mod view;
pub mod wizard;

pub use action::{AxisCalibration, OperatorAction, PadCalibration, Seek};
pub use config::{LoadedBindings, default_config_path, load_bindings, load_bindings_or_default};
pub use keys::{Key, KeyBindings, KeyPress};
pub use snapshot::UiSnapshot;
pub use state::{Observation, UiInput, UiState};
pub use terminal::{SharedSnapshot, SnapshotSource, run};
pub use update::update;
pub use view::view;
