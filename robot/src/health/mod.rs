//! Heat and battery: what the robot core does about hot motors and a flat battery.
//!
//! The motor boards report one status per joint (LoLA's `Status`): 0 normal, 1 hot, 2 very hot, 3 critical,
//! the NAO firmware's own levels (docs/nao.md, "Joint temperature status"). The firmware already reduces
//! stiffness from "hot" on and sets it to 0 at "critical"; the robot core adds what a team adds on top:
//!
//! - a level rises at once and falls only after the reported status has stayed lower for
//!   [`HealthConfig::cool_down`], so a joint on the edge does not flap between levels;
//! - hot: the operator is warned (an event);
//! - very hot: that joint's stiffness is capped at [`HealthConfig::very_hot_stiffness`] and new walks are
//!   refused;
//! - critical: the robot sits down and relaxes, and stays disarmed.
//!
//! The battery is judged from its charge with hysteresis (a level is left only [`HealthConfig::battery_margin`]
//! above its threshold) and never while charging: low warns, critical sits the robot down and relaxes it
//! and refuses walks. Charging is a positive battery current (LoLA's current is negative while
//! discharging).
//!
//! Pure and clock-free like the rest of the core: time and readings are arguments.

use std::time::Duration;

use protocol::{Battery, BatteryLevel, HeatLevel, JOINT_COUNT, JointId, Joints, NackReason};

/// Heat and battery tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HealthConfig {
    /// How long a joint's status must stay below its level before the level falls.
    pub cool_down: Duration,
    /// The stiffness a very hot joint is capped at. The firmware cuts more than 30 % itself; the cap makes
    /// the cut certain whatever the firmware version does.
    pub very_hot_stiffness: f32,
    /// Charge below which the battery is low, 0..1 (HULKs alarm below 0.20).
    pub battery_low: f32,
    /// Charge below which the battery is critical, 0..1 (B-Human warns below 0.05).
    pub battery_critical: f32,
    /// How far above a threshold the charge must climb before its level is left.
    pub battery_margin: f32,
    /// A battery current above this, A, means the robot is charging.
    pub charging_current: f32,
}

impl Default for HealthConfig {
    fn default() -> Self {
        HealthConfig {
            cool_down: Duration::from_secs(5),
            very_hot_stiffness: 0.6,
            battery_low: 0.20,
            battery_critical: 0.05,
            battery_margin: 0.03,
            charging_current: 0.05,
        }
    }
}

/// What changed in one update, for events and reactions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HealthChanges {
    /// The hottest joint's level changed: the joint and its new level.
    pub heat: Option<(JointId, HeatLevel)>,
    /// The battery level changed.
    pub battery: Option<BatteryLevel>,
}

impl HealthChanges {
    /// Whether the robot must sit down and relax now.
    pub fn critical(&self) -> bool {
        self.heat.is_some_and(|(_, level)| level == HeatLevel::Critical)
            || self.battery == Some(BatteryLevel::Critical)
    }
}

/// The heat level of every joint and the battery level, with hysteresis.
#[derive(Debug, Clone)]
pub struct Health {
    config: HealthConfig,
    /// Per joint, in LoLA order.
    heat: [HeatLevel; JOINT_COUNT],
    /// Per joint, in LoLA order: since when the reported status has been below the level.
    lower_since: [Option<Duration>; JOINT_COUNT],
    battery: BatteryLevel,
    charge: f32,
}

impl Health {
    /// All normal.
    pub fn new(config: HealthConfig) -> Health {
        Health {
            config,
            heat: [HeatLevel::Normal; JOINT_COUNT],
            lower_since: [None; JOINT_COUNT],
            battery: BatteryLevel::Normal,
            charge: 1.0,
        }
    }

    /// Take the joint statuses and the battery of the cycle at `now`.
    pub fn update(&mut self, now: Duration, status: &Joints<u8>, battery: &Battery) -> HealthChanges {
        let before = self.hottest();
        let cool_down = self.config.cool_down;
        let statuses = status.to_lola_array();
        for ((level, since), status) in self.heat.iter_mut().zip(&mut self.lower_since).zip(statuses) {
            let reported = HeatLevel::from_status(status);
            if reported >= *level {
                *level = reported;
                *since = None;
            } else {
                let started = *since.get_or_insert(now);
                if now.saturating_sub(started) >= cool_down {
                    *level = reported;
                    *since = None;
                }
            }
        }
        let after = self.hottest();
        let battery = self.judge_battery(battery);
        HealthChanges {
            heat: (after.1 != before.1).then_some(after),
            battery,
        }
    }

    fn judge_battery(&mut self, battery: &Battery) -> Option<BatteryLevel> {
        if !battery.charge.is_finite() {
            return None;
        }
        self.charge = battery.charge.clamp(0.0, 1.0);
        let charging = battery.current.is_finite() && battery.current > self.config.charging_current;
        let config = &self.config;
        let below = |threshold: f32, current: BatteryLevel, level: BatteryLevel| {
            // Entered below the threshold; left only `margin` above it.
            if current >= level {
                self.charge < threshold + config.battery_margin
            } else {
                self.charge < threshold
            }
        };
        let level = if charging {
            BatteryLevel::Normal
        } else if below(config.battery_critical, self.battery, BatteryLevel::Critical) {
            BatteryLevel::Critical
        } else if below(config.battery_low, self.battery, BatteryLevel::Low) {
            BatteryLevel::Low
        } else {
            BatteryLevel::Normal
        };
        let changed = level != self.battery;
        self.battery = level;
        changed.then_some(level)
    }

    /// The hottest joint and its level (the first in joint order among equals; any joint when all are
    /// normal).
    pub fn hottest(&self) -> (JointId, HeatLevel) {
        let mut hottest = (JointId::ALL[0], HeatLevel::Normal);
        for (joint, level) in JointId::ALL.into_iter().zip(self.heat) {
            if level > hottest.1 {
                hottest = (joint, level);
            }
        }
        hottest
    }

    /// The battery level.
    pub fn battery(&self) -> BatteryLevel {
        self.battery
    }

    /// The battery charge last read, 0..1.
    pub fn charge(&self) -> f32 {
        self.charge
    }

    /// Cap the stiffness of every very hot or critical joint.
    pub fn limit_stiffness(&self, stiffness: &mut Joints<f32>) {
        if self.heat.iter().all(|level| *level < HeatLevel::VeryHot) {
            return;
        }
        let mut values = stiffness.to_lola_array();
        for (value, level) in values.iter_mut().zip(self.heat) {
            if level >= HeatLevel::VeryHot {
                *value = value.min(self.config.very_hot_stiffness);
            }
        }
        *stiffness = Joints::from_lola_array(values);
    }

    /// Why a new walk must be refused, if it must.
    pub fn refuse_walk(&self) -> Option<NackReason> {
        let (joint, level) = self.hottest();
        if level >= HeatLevel::VeryHot {
            return Some(NackReason::Overheated { joint, level });
        }
        (self.battery == BatteryLevel::Critical).then_some(NackReason::BatteryCritical)
    }

    /// Whether arming must be refused: a critical joint or battery sat the robot down for a reason that
    /// has not gone away.
    pub fn refuse_arm(&self) -> Option<NackReason> {
        let (joint, level) = self.hottest();
        if level == HeatLevel::Critical {
            return Some(NackReason::Overheated { joint, level });
        }
        (self.battery == BatteryLevel::Critical).then_some(NackReason::BatteryCritical)
    }
}

#[cfg(test)]
mod tests;
