//! The executor's fixed poses (stand and sit, from the one NAO model in the `nao` crate) and stiffness
//! profiles, plus the smooth interpolation between poses used for standing up and sitting down.
//!
//! The stand pose is a slightly crouched stance with arms down; the sit pose is the NAO's crouched rest
//! position. Both lie inside the joint limits (tested). The stand pose is the walk engine's own, so walking
//! starts and ends without a jump.

use std::time::Duration;

use protocol::{Joints, LegJoints};

/// The stand pose: the walk engine's crouched stance (the default gait's posture), arms hanging
/// (`nao::poses::stand`).
pub fn stand_pose() -> Joints<f32> {
    // The walk engine's stand, so walking starts without a jump.
    nao::poses::stand(control::walk::WalkEngine::stand_pose().map(|value| value as f32))
}

/// The sit (crouch) pose from which stiffness can safely be removed (`nao::poses::SIT`).
pub fn sit_pose() -> Joints<f32> {
    nao::poses::SIT
}

/// Stiffness while the joints are driven: legs fully stiff, head and arms softer.
pub fn active_stiffness() -> Joints<f32> {
    let mut stiffness = Joints::splat(0.5);
    stiffness.hip_yaw_pitch = 1.0;
    stiffness.legs = LegJoints::splat(1.0);
    stiffness
}

/// A smooth move from one pose to another over a fixed time (smoothstep, so it starts and ends at rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseTransition {
    /// Where the move starts.
    pub from: Joints<f32>,
    /// Where it ends.
    pub to: Joints<f32>,
    /// When it started.
    pub started: Duration,
    /// How long it takes.
    pub duration: Duration,
}

impl PoseTransition {
    /// The fraction done at `now`, 0..1.
    pub fn progress(&self, now: Duration) -> f32 {
        let elapsed = now.saturating_sub(self.started).as_secs_f32();
        (elapsed / self.duration.as_secs_f32().max(f32::EPSILON)).clamp(0.0, 1.0)
    }

    /// The pose at progress `fraction` (0..1).
    pub fn at_fraction(&self, fraction: f32) -> Joints<f32> {
        let fraction = fraction.clamp(0.0, 1.0);
        let eased = fraction * fraction * (3.0 - 2.0 * fraction);
        self.from
            .zip_with(self.to, |_, from, to| from + (to - from) * eased)
    }

    /// The pose at `now`.
    pub fn at(&self, now: Duration) -> Joints<f32> {
        self.at_fraction(self.progress(now))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::JointId;
    use protocol::limits::JOINT_LIMITS;

    #[test]
    fn poses_lie_within_the_joint_limits() {
        for pose in [stand_pose(), sit_pose()] {
            for joint in JointId::ALL {
                assert!(
                    JOINT_LIMITS.get(joint).contains(pose.get(joint)),
                    "{}",
                    joint.name()
                );
            }
        }
    }

    #[test]
    fn a_transition_starts_and_ends_at_its_poses() {
        let transition = PoseTransition {
            from: stand_pose(),
            to: sit_pose(),
            started: Duration::from_secs(1),
            duration: Duration::from_secs(1),
        };
        assert_eq!(transition.at(Duration::ZERO), stand_pose());
        assert_eq!(transition.at(Duration::from_secs(3)), sit_pose());
        let middle = transition.at(Duration::from_millis(1500)).legs.left.knee_pitch;
        let halfway = (stand_pose().legs.left.knee_pitch + sit_pose().legs.left.knee_pitch) / 2.0;
        assert!((middle - halfway).abs() < 1e-5, "{middle} vs {halfway}");
    }
}
