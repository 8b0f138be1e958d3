//! Foot placement on the walk's own legs: the next swing foot's landing point moved by a
//! [`FootPlacement`] through the leg's inverse kinematics, the hip and ankle corrections added after.
//!
//! The walk (a played-back cycle or the gait) gives both legs' joints each body cycle. [`FootPlacer`]
//! keeps one displacement per foot and changes a foot's displacement only while that foot is in the air:
//! a foot counts as lifted by how much higher its sole is than the other one's in the waist frame
//! ([`PlacementConfig::lift_dead_band`], [`PlacementConfig::full_lift`]), so a foot on the ground keeps where it landed and is never dragged,
//! and a swing foot moves towards the asked-for point as it rises and lands there. A foot's displacement
//! is then applied by forward kinematics of the walk's leg, the offset added to the sole's position and
//! inverse kinematics back to joints. The torso moves over a displaced stance foot by itself, which is
//! the point of a capture step. No displacement asked and none held: the walk's joints pass unchanged,
//! bit for bit. A pose out of reach or beyond a joint limit keeps the walk's joints for that leg and is
//! counted. Fixed-size state, no allocation: it runs on the agent every 12 ms.

use nalgebra::Vector3;
use protocol::placement::{MAXIMUM_INWARD_PLACEMENT, MAXIMUM_SIDEWAYS_PLACEMENT};
use protocol::{FootPlacement, LegJoints, Side};

use crate::gait::kinematics::{self, NAO_LEG};

/// How fast and when a foot's displacement may change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementConfig {
    /// How much higher than the other sole a sole must be before it counts as lifted at all, m. The
    /// recorded walk's soles differ by about 2 mm in double support, when both carry the robot.
    pub lift_dead_band: f64,
    /// How much higher than that a sole must be to count as fully in the air, m.
    pub full_lift: f64,
    /// Time constant with which a fully lifted foot approaches the asked-for displacement, s.
    pub time_constant: f64,
    /// The fastest a displacement changes, m/s: a swing foot must not be flung.
    pub maximum_speed: f64,
}

impl Default for PlacementConfig {
    fn default() -> Self {
        PlacementConfig {
            lift_dead_band: 0.004,
            full_lift: 0.004,
            time_constant: 0.04,
            maximum_speed: 0.5,
        }
    }
}

/// Applies foot placements to the walk's legs. See the module documentation.
#[derive(Debug, Clone, Copy, Default)]
pub struct FootPlacer {
    config: PlacementConfig,
    /// Held displacement per foot: left, right.
    offsets: [FootPlacement; 2],
    unreachable: u64,
}

fn index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// The displacement `placement` asks of one foot: bounded, and inwards at most
/// [`MAXIMUM_INWARD_PLACEMENT`] so the feet never meet.
pub fn bounded_for(side: Side, placement: FootPlacement) -> FootPlacement {
    let mut bounded = placement.bounded();
    bounded.left = match side {
        Side::Left => bounded
            .left
            .clamp(-MAXIMUM_INWARD_PLACEMENT, MAXIMUM_SIDEWAYS_PLACEMENT),
        Side::Right => bounded
            .left
            .clamp(-MAXIMUM_SIDEWAYS_PLACEMENT, MAXIMUM_INWARD_PLACEMENT),
    };
    bounded
}

impl FootPlacer {
    /// A placer with `config`, no displacement held.
    pub fn new(config: PlacementConfig) -> Self {
        FootPlacer {
            config,
            ..FootPlacer::default()
        }
    }

    /// Forget the held displacements (a new walk starts from the recorded track).
    pub fn reset(&mut self) {
        self.offsets = [FootPlacement::ZERO; 2];
    }

    /// The displacement each foot holds now: left, right.
    pub fn offsets(&self) -> [FootPlacement; 2] {
        self.offsets
    }

    /// Cycles on which a leg's displaced pose was out of reach and the walk's joints were kept.
    pub fn unreachable(&self) -> u64 {
        self.unreachable
    }

    /// The walk's `legs` with the landing points moved towards `target`, after `dt` seconds.
    pub fn apply(&mut self, legs: &LegJoints<f64>, target: FootPlacement, dt: f64) -> LegJoints<f64> {
        let no_target = target.forward == 0.0 && target.left == 0.0;
        if no_target && self.offsets == [FootPlacement::ZERO; 2] {
            return *legs;
        }
        let poses =
            [Side::Left, Side::Right].map(|side| kinematics::forward(&NAO_LEG, side, legs.side(side)));
        let mut result = *legs;
        for side in [Side::Left, Side::Right] {
            let (own, other) = (poses[index(side)], poses[1 - index(side)]);
            let height = own.position.z - other.position.z - self.config.lift_dead_band;
            let lift = (height / self.config.full_lift).clamp(0.0, 1.0);
            let offset = &mut self.offsets[index(side)];
            if lift > 0.0 && dt > 0.0 {
                let wanted = bounded_for(side, target);
                let rate = (lift * dt / self.config.time_constant).min(1.0);
                let largest = (self.config.maximum_speed * dt) as f32;
                let approach = |current: f32, goal: f32| {
                    current + ((goal - current) * rate as f32).clamp(-largest, largest)
                };
                offset.forward = approach(offset.forward, wanted.forward);
                offset.left = approach(offset.left, wanted.left);
            }
            if *offset == FootPlacement::ZERO {
                continue;
            }
            let mut pose = own;
            pose.position += Vector3::new(f64::from(offset.forward), f64::from(offset.left), 0.0);
            match kinematics::inverse(&NAO_LEG, side, &pose) {
                Ok(leg) => *result.side_mut(side) = leg,
                Err(_) => self.unreachable += 1,
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walk::WalkEngine;

    /// The stand pose with the right foot lifted by bending its knee and hip.
    fn right_foot_lifted() -> LegJoints<f64> {
        let mut legs = WalkEngine::stand_pose();
        legs.right.hip_pitch -= 0.4;
        legs.right.knee_pitch += 0.8;
        legs.right.ankle_pitch -= 0.4;
        legs
    }

    fn sole(legs: &LegJoints<f64>, side: Side) -> Vector3<f64> {
        kinematics::forward(&NAO_LEG, side, legs.side(side)).position
    }

    #[test]
    fn nothing_asked_passes_the_walk_unchanged() {
        let mut placer = FootPlacer::default();
        let legs = right_foot_lifted();
        assert_eq!(placer.apply(&legs, FootPlacement::ZERO, 0.012), legs);
    }

    #[test]
    fn the_swing_foot_lands_displaced_and_the_stance_foot_stays() {
        let mut placer = FootPlacer::default();
        let legs = right_foot_lifted();
        let target = FootPlacement {
            forward: 0.03,
            left: -0.02,
        };
        let mut moved = legs;
        for _ in 0..100 {
            moved = placer.apply(&legs, target, 0.012);
        }
        let shift = sole(&moved, Side::Right) - sole(&legs, Side::Right);
        assert!((shift.x - 0.03).abs() < 1e-4, "forward shift {}", shift.x);
        assert!((shift.y + 0.02).abs() < 1e-4, "sideways shift {}", shift.y);
        assert!(shift.z.abs() < 1e-6, "height changed by {}", shift.z);
        // The loaded left foot keeps its joints.
        assert_eq!(moved.left, legs.left);
        // Back on the ground (both soles level), the right foot keeps the displacement it landed with.
        let standing = WalkEngine::stand_pose();
        let landed = placer.apply(&standing, FootPlacement::ZERO, 0.012);
        let held = sole(&landed, Side::Right) - sole(&standing, Side::Right);
        assert!((held.x - 0.03).abs() < 1e-4, "held {}", held.x);
    }

    #[test]
    fn bounds_keep_the_feet_apart_and_within_reach() {
        let far = FootPlacement {
            forward: 1.0,
            left: 1.0,
        };
        let right = bounded_for(Side::Right, far);
        assert_eq!(right.forward, protocol::placement::MAXIMUM_FORWARD_PLACEMENT);
        assert_eq!(right.left, MAXIMUM_INWARD_PLACEMENT);
        let nan = FootPlacement {
            forward: f32::NAN,
            left: f32::INFINITY,
        };
        assert_eq!(bounded_for(Side::Left, nan), FootPlacement::ZERO);
        // A speed limit: one 12 ms cycle moves a lifted foot at most 6 mm.
        let mut placer = FootPlacer::default();
        placer.apply(&right_foot_lifted(), far, 0.012);
        assert!(placer.offsets()[1].forward <= 0.006 + 1e-6);
        assert_eq!(placer.offsets()[0], FootPlacement::ZERO);
    }
}

#[cfg(test)]
mod shipped_cycle {
    use super::*;

    /// The shipped walk cycle, read from the calibration file's `content.cycle`.
    fn shipped() -> protocol::WalkCycle {
        let text = include_str!("../../../calibration/data/walk_cycles/flat.json");
        let file: serde_json::Value = serde_json::from_str(text).unwrap();
        serde_json::from_value(file["content"]["cycle"].clone()).unwrap()
    }

    #[test]
    fn the_shipped_cycle_round_trips_through_the_kinematics() {
        let cycle = shipped();
        for (index, sample) in cycle.mean.iter().enumerate() {
            let legs = sample.map(f64::from);
            for side in [Side::Left, Side::Right] {
                let pose = kinematics::forward(&NAO_LEG, side, legs.side(side));
                let back = kinematics::inverse(&NAO_LEG, side, &pose).unwrap();
                for (a, b) in back.to_array().iter().zip(legs.side(side).to_array()) {
                    assert!(
                        (a - b).abs() < 1e-6,
                        "sample {index} {side:?}: {back:?} vs {:?}",
                        legs.side(side)
                    );
                }
            }
        }
    }
}
