//! The heading assist, an experiment only and off by default: a yaw-only torque on the torso computed from
//! the simulator's true world yaw, a force no real robot has.
//!
//! It stood in for a heading controller while the model's HipYawPitch was rigid and nothing could turn the
//! robot back when small foot slips rotated it (docs/experiments/rapier3d-prototype.md). The robot now holds
//! its own heading from its gyroscope through HipYawPitch (`robot::heading`, docs/gait.md), so
//! [`HeadingAssist::default`] is [`HeadingAssist::none`]. [`HeadingAssist::experiment`] keeps the old gains
//! for comparisons; any run with it active must say so ([`HeadingAssist::describe`]), and the lockstep
//! walk summary reports it.

use serde::{Deserialize, Serialize};

/// Gains of the yaw-only torque τz = clamp(−K·(yaw − heading) − D·yaw rate, ±τmax) on the torso.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingAssist {
    /// K, N·m/rad.
    pub stiffness: f64,
    /// D, N·m·s/rad.
    pub damping: f64,
    /// τmax, N·m.
    pub torque_limit: f64,
    /// The heading held, rad (0 = along the course, +x).
    pub heading: f64,
}

impl HeadingAssist {
    /// No assist: what a real robot has.
    pub fn none() -> Self {
        HeadingAssist {
            stiffness: 0.0,
            damping: 0.0,
            torque_limit: 0.0,
            heading: 0.0,
        }
    }

    /// The torque about the world vertical for a torso at `yaw` (rad) turning at `yaw_rate` (rad/s),
    /// N·m. Non-finite inputs give no torque.
    pub fn torque(&self, yaw: f64, yaw_rate: f64) -> f64 {
        if !yaw.is_finite() || !yaw_rate.is_finite() {
            return 0.0;
        }
        let error = wrap_angle(yaw - self.heading);
        let torque = -self.stiffness * error - self.damping * yaw_rate;
        torque.clamp(-self.torque_limit, self.torque_limit)
    }
}

impl HeadingAssist {
    /// The experiment: the gains that were the default before the robot held its own heading (docs/sim.md,
    /// "Heading"): the weakest of the gains tried that held the pushed walk within about 15° over a
    /// minute; stiffer ones (2 N·m/rad, 1 N·m) held it tighter but fell more often under the default
    /// pushes (6–7 of 8 runs against 4–5 of 8).
    pub fn experiment() -> Self {
        HeadingAssist {
            stiffness: 0.5,
            damping: 0.05,
            torque_limit: 0.3,
            heading: 0.0,
        }
    }

    /// Whether it can apply any torque.
    pub fn is_active(&self) -> bool {
        self.torque_limit > 0.0 && (self.stiffness > 0.0 || self.damping > 0.0)
    }

    /// One line for a report or a log's metadata; `None` when it is off.
    pub fn describe(&self) -> Option<String> {
        self.is_active().then(|| {
            format!(
                "EXPERIMENT: simulator heading assist on (a yaw torque from the true world yaw that no real \
                 robot has: K {} N·m/rad, D {} N·m·s/rad, limit {} N·m, heading {} rad)",
                self.stiffness, self.damping, self.torque_limit, self.heading
            )
        })
    }
}

impl Default for HeadingAssist {
    /// Off: the robot holds its own heading.
    fn default() -> Self {
        HeadingAssist::none()
    }
}

/// The same angle in (−π, π].
fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_torque_turns_back_towards_the_heading_and_is_bounded() {
        let assist = HeadingAssist::experiment();
        assert!(assist.torque(0.1, 0.0) < 0.0);
        assert!(assist.torque(-0.1, 0.0) > 0.0);
        assert!(assist.torque(0.0, 1.0) < 0.0);
        assert_eq!(assist.torque(3.0, 0.0), -assist.torque_limit);
        // Just past +π is just short of −π: the short way round.
        assert!(assist.torque(std::f64::consts::PI + 0.1, 0.0) > 0.0);
        assert_eq!(assist.torque(f64::NAN, 0.0), 0.0);
        assert_eq!(HeadingAssist::none().torque(1.0, 1.0), 0.0);
        assert_eq!(HeadingAssist::default(), HeadingAssist::none());
        assert!(!HeadingAssist::default().is_active() && HeadingAssist::default().describe().is_none());
        let line = assist.describe().unwrap_or_default();
        assert!(line.starts_with("EXPERIMENT") && line.contains("K 0.5"), "{line}");
    }
}
