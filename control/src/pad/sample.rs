//! The latest-value pad sample every pad source produces, and the count of values it refused.

use std::time::Duration;

use crate::demonstrator::HandleTilts;
use serde::{Deserialize, Serialize};

/// What the pad looks like right now.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PadSample {
    /// When this sample was last brought up to date, on the station's clock.
    pub time: Duration,
    /// Handle tilts after calibration, −1..1 (roll positive right, pitch positive forward).
    pub handles: HandleTilts,
    /// The same axes as the driver reported them, before calibration (what the calibration wizard
    /// measures, and what the log keeps beside the calibrated values). Only finite values are kept.
    pub raw: HandleTilts,
    /// The deadman button is held.
    pub deadman_held: bool,
    /// The drive button is held: the sticks drive the walk instead of correcting it (the station's
    /// `runtime::drive`). Never together with the deadman in effect: the deadman wins.
    #[serde(default)]
    pub drive_held: bool,
    /// The emergency stop button has been pressed (latched until the operator resets it).
    pub emergency_stop: bool,
    /// A pad is connected.
    pub connected: bool,
    /// The connected pad has a calibration; without one nothing is sent.
    pub calibrated: bool,
}

/// Values the pad sent that were not used, so the operator can be told.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PadProblems {
    /// NaN or infinite axis values.
    pub not_finite: u64,
    /// Axis values far outside the calibrated range.
    pub out_of_range: u64,
    /// Axis values ignored while a freshly connected pad settles.
    pub settling: u64,
    /// The most recent problem, in words.
    pub last: Option<String>,
}

impl PadProblems {
    /// Whether any value has been refused.
    pub fn any(&self) -> bool {
        self.not_finite + self.out_of_range + self.settling > 0
    }
}
