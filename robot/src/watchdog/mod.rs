//! The agent's watchdog: a pure state machine on a virtual clock that decides when a silent station means
//! "stop walking" and when it means "sit down and let go".
//!
//! Convention: while a walk program runs, the station sends a `Correction` datagram (zero when nobody is
//! correcting) at least every 100 ms. That datagram is the *valid setpoint*. Heartbeats are separate, 10 Hz.
//!
//! - No valid setpoint for [`WatchdogConfig::setpoint_timeout`] while walking → `HoldingStand`.
//! - No heartbeat for [`WatchdogConfig::heartbeat_timeout`] while the joints are stiff → `SittingDown`,
//!   which after [`WatchdogConfig::sit_duration`] becomes `Seated` (stiffness 0). Timeout plus sit fit in
//!   the 3 s budget of docs/nao.md ("Conventions from comparable systems"), measured from the last heartbeat.
//! - Nothing leaves a fallback except [`Watchdog::arm`]: motion never resumes by itself.

use std::time::Duration;

use protocol::WatchdogState;

/// The watchdog's timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WatchdogConfig {
    /// Walking stops this long after the last valid setpoint.
    pub setpoint_timeout: Duration,
    /// Sitting down starts this long after the last heartbeat.
    pub heartbeat_timeout: Duration,
    /// How long the sit interpolation takes before stiffness is removed.
    pub sit_duration: Duration,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        WatchdogConfig {
            // 0.45 s rather than 0.5 s: the check runs once per 12 ms cycle and the station's last setpoint
            // is up to a cycle old when it arrives, so the walk still stops within 0.5 s of it.
            setpoint_timeout: Duration::from_millis(450),
            heartbeat_timeout: Duration::from_millis(1500),
            sit_duration: Duration::from_millis(1200),
        }
    }
}

/// What the executor is doing, as far as the watchdog cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Activity {
    /// A gait or playback program is running.
    pub walking: bool,
    /// Any joint has stiffness (a relaxed robot has nothing left to make safe).
    pub stiff: bool,
}

/// The state machine.
#[derive(Debug, Clone)]
pub struct Watchdog {
    config: WatchdogConfig,
    state: WatchdogState,
    last_heartbeat: Duration,
    last_setpoint: Duration,
    sitting_since: Duration,
}

impl Watchdog {
    /// A watchdog whose clock starts at `now`, as if a heartbeat and a setpoint had just arrived.
    pub fn new(config: WatchdogConfig, now: Duration) -> Self {
        Watchdog {
            config,
            state: WatchdogState::Nominal,
            last_heartbeat: now,
            last_setpoint: now,
            sitting_since: now,
        }
    }

    /// The current state.
    pub fn state(&self) -> WatchdogState {
        self.state
    }

    /// The configuration.
    pub fn config(&self) -> WatchdogConfig {
        self.config
    }

    /// When the newest heartbeat arrived (the robot's clock).
    pub fn last_heartbeat(&self) -> Duration {
        self.last_heartbeat
    }

    /// A heartbeat arrived at `now`.
    pub fn heartbeat(&mut self, now: Duration) {
        self.last_heartbeat = self.last_heartbeat.max(now);
    }

    /// A valid setpoint (correction datagram) arrived at `now`.
    pub fn setpoint(&mut self, now: Duration) {
        self.last_setpoint = self.last_setpoint.max(now);
    }

    /// The operator armed at `now`: the only way back to `Nominal`. Counts as a heartbeat and a setpoint.
    pub fn arm(&mut self, now: Duration) {
        self.state = WatchdogState::Nominal;
        self.heartbeat(now);
        self.setpoint(now);
    }

    /// Whether the watchdog has taken over (any state but `Nominal`).
    pub fn in_fallback(&self) -> bool {
        self.state != WatchdogState::Nominal
    }

    /// How far the sit interpolation has come, 0..1, while `SittingDown` or `Seated`.
    pub fn sit_progress(&self, now: Duration) -> f32 {
        match self.state {
            WatchdogState::SittingDown => {
                let elapsed = now.saturating_sub(self.sitting_since).as_secs_f32();
                (elapsed / self.config.sit_duration.as_secs_f32().max(f32::EPSILON)).clamp(0.0, 1.0)
            }
            WatchdogState::Seated => 1.0,
            WatchdogState::Nominal | WatchdogState::HoldingStand => 0.0,
        }
    }

    /// Advance to `now`. Returns the new state when it changed.
    pub fn update(&mut self, now: Duration, activity: Activity) -> Option<WatchdogState> {
        let before = self.state;
        let heartbeat_silence = now.saturating_sub(self.last_heartbeat);
        let setpoint_silence = now.saturating_sub(self.last_setpoint);
        match self.state {
            WatchdogState::Nominal | WatchdogState::HoldingStand => {
                if activity.stiff && heartbeat_silence >= self.config.heartbeat_timeout {
                    self.state = WatchdogState::SittingDown;
                    self.sitting_since = now;
                } else if self.state == WatchdogState::Nominal
                    && activity.walking
                    && setpoint_silence >= self.config.setpoint_timeout
                {
                    self.state = WatchdogState::HoldingStand;
                }
            }
            WatchdogState::SittingDown => {
                if now.saturating_sub(self.sitting_since) >= self.config.sit_duration {
                    self.state = WatchdogState::Seated;
                }
            }
            WatchdogState::Seated => {}
        }
        (self.state != before).then_some(self.state)
    }
}

#[cfg(test)]
mod tests;
