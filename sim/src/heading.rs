//! The heading assist: a yaw-only stabilising torque on the torso that stands in for the heading
//! controller a real walking robot has and this model lacks.
//!
//! The gait holds HipYawPitch at 0 and the simulator keeps it rigid, so nothing in the model can turn the
//! robot back when small foot slips rotate it (docs/experiments/rapier3d-prototype.md: 1–24° per minute on
//! flat ground, and on a slope the robot turns round and walks back down). A real NAO corrects heading
//! through hip yaw and step placement; here a bounded PD torque about the world vertical does the same job.
//! It touches no other axis, so pitch and roll (what the IMU terrain signature is made of) stay free, and it
//! is bounded well below what the feet's friction can carry, so a push can still turn the robot for a moment.
//! [`HeadingAssist::none`] turns it off.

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
    /// No assist: the open-loop walk drifts as docs/experiments/rapier3d-prototype.md describes.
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

impl Default for HeadingAssist {
    fn default() -> Self {
        // Chosen in the simulator (docs/sim.md, "Heading"): the weakest of the gains tried that holds
        // the pushed walk within about 15° over a minute; stiffer ones (2 N·m/rad, 1 N·m) held it
        // tighter but fell more often under the default pushes (6–7 of 8 runs against 4–5 of 8).
        HeadingAssist {
            stiffness: 0.5,
            damping: 0.05,
            torque_limit: 0.3,
            heading: 0.0,
        }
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
        let assist = HeadingAssist::default();
        assert!(assist.torque(0.1, 0.0) < 0.0);
        assert!(assist.torque(-0.1, 0.0) > 0.0);
        assert!(assist.torque(0.0, 1.0) < 0.0);
        assert_eq!(assist.torque(3.0, 0.0), -assist.torque_limit);
        // Just past +π is just short of −π: the short way round.
        assert!(assist.torque(std::f64::consts::PI + 0.1, 0.0) > 0.0);
        assert_eq!(assist.torque(f64::NAN, 0.0), 0.0);
        assert_eq!(HeadingAssist::none().torque(1.0, 1.0), 0.0);
    }
}
