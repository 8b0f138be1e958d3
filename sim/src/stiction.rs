//! Static friction that remembers where a sole stands: a loaded foot that is not sliding stays where it
//! touched down. rapier's friction is a velocity constraint with no memory of position, so the small
//! velocity it leaves each step under the servos' vibration integrates into a drift: the standing robot's
//! feet turned by 0.2–0.3° in 9.5 s while its joints did not move, and still did with a friction
//! coefficient of 10, where Coulomb's law allows no slip at all (`cargo run -p sim --release --example creep`, docs/sim.md,
//! "Contact"). A real sole is held by its rubber's elastic grip until the static limit is reached.
//!
//! The grip is given to rapier's own friction rather than added beside it: per foot, an anchor (the
//! foot's pose when its contact began) and, at every solver contact of the foot, a target sliding
//! velocity that carries the contact point back to where the anchored foot would have it within
//! [`GRIP_TIME`]. The friction impulse stays inside rapier's Coulomb cone, so the ground applies no force a
//! real contact could not. A foot that has moved more than [`PRESLIDE`] (or turned more than
//! [`PRESLIDE_TURN`]) from its anchor is sliding: the anchor follows it, so a real slip stays a slip and
//! is not pulled back.

use rapier3d::prelude::*;

use crate::body::{LEG_JOINT_COUNT, RobotHandles};
use crate::model;

/// How fast the grip takes a stuck contact point back to its place, s.
pub const GRIP_TIME: f32 = 0.02;
/// How far a sole centre may be from its anchor before it counts as sliding, m (a rubber sole's
/// pre-sliding displacement is of the order of a millimetre).
pub const PRESLIDE: f32 = 0.001;
/// How far a foot may be turned from its anchor before it counts as sliding, rad: [`PRESLIDE`] at the
/// toe, about 50 mm from the sole's centre.
pub const PRESLIDE_TURN: f32 = 0.02;

/// Where one foot stands while its grip holds: the foot body's pose when its contact began.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Anchor {
    pose: Pose,
}

/// Both soles' grips.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stiction {
    anchors: [Option<Anchor>; 2],
}

/// The sole centre of foot `side` (0 left, 1 right) in its body frame.
fn sole_centre(side: usize) -> Vector {
    let side_sign = if side == 0 { 1.0 } else { -1.0 };
    let (half, centre) = (model::FOOT_HALF_EXTENTS, model::FOOT_BOX_CENTRE);
    Vector::new(centre.x, centre.y * side_sign, centre.z - half.z)
}

/// The pose `from` moved towards `to` by the share `t` of the way (0 = `from`, 1 = `to`).
fn towards(from: &Pose, to: &Pose, t: f32) -> Pose {
    Pose::from_parts(
        from.translation.lerp(to.translation, t),
        from.rotation.slerp(to.rotation, t),
    )
}

/// What the contact hook needs for one step: each foot collider and, for a gripped foot, the transform
/// taking a point on the foot where it is now to where it would be at its anchor.
pub struct GripHooks {
    feet: [(ColliderHandle, Option<Pose>); 2],
}

impl Stiction {
    /// Enable the contact hook on both feet's colliders.
    pub fn enable(world: &mut PhysicsWorld, robot: &RobotHandles) {
        for leg in &robot.legs {
            if let Some(collider) = world.colliders.get_mut(leg.foot_collider) {
                collider.set_active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
            }
        }
    }

    /// Before a physics step: forget the anchor of a foot without ground contact, anchor a foot that has
    /// just touched down, let the anchor of a sliding foot follow it, and return the hook for the step.
    pub fn prepare(&mut self, world: &PhysicsWorld, robot: &RobotHandles) -> GripHooks {
        let mut feet = [(ColliderHandle::invalid(), None); 2];
        for (side, leg) in robot.legs.iter().enumerate() {
            feet[side].0 = leg.foot_collider;
            let touching = world
                .narrow_phase
                .contact_pairs_with(leg.foot_collider)
                .any(|pair| {
                    pair.solver_manifolds()
                        .iter()
                        .any(|manifold| manifold.points.iter().any(|point| point.data.impulse > 0.0))
                });
            let Some(foot) = world.bodies.get(leg.bodies[LEG_JOINT_COUNT - 1]) else {
                continue;
            };
            let pose = *foot.position();
            if !touching {
                self.anchors[side] = None;
                continue;
            }
            let anchor = self.anchors[side].get_or_insert(Anchor { pose });
            let sole = sole_centre(side);
            let moved = (pose.transform_point(sole) - anchor.pose.transform_point(sole)).length();
            let turned = (pose.rotation * anchor.pose.rotation.inverse())
                .to_scaled_axis()
                .length();
            let excess = (moved / PRESLIDE).max(turned / PRESLIDE_TURN);
            if excess > 1.0 {
                // Sliding: the anchor follows, staying at the edge of the pre-sliding range.
                anchor.pose = towards(&anchor.pose, &pose, 1.0 - 1.0 / excess);
            }
            feet[side].1 = Some(anchor.pose * pose.inverse());
        }
        GripHooks { feet }
    }
}

impl PhysicsHooks for GripHooks {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (collider1, collider2) = (context.collider1, context.collider2);
        let Some((foot_first, back)) = self.feet.iter().find_map(|(handle, back)| {
            let back = (*back)?;
            if *handle == collider1 {
                Some((true, back))
            } else if *handle == collider2 {
                Some((false, back))
            } else {
                None
            }
        }) else {
            return;
        };
        let Some(manifold) = context.rigid_mut() else {
            return;
        };
        let normal = *manifold.normal;
        for contact in manifold.solver_contacts.iter_mut() {
            // Inside the hook the anchors are world-space points on each body.
            let point = if foot_first {
                contact.anchor1
            } else {
                contact.anchor2
            };
            let offset = point - back.transform_point(point);
            let along = offset - normal * offset.dot(normal);
            // The solver drives (v₁ − v₂)·t to −tangent_velocity·t; the ground does not move.
            let foot_velocity = -along / GRIP_TIME;
            contact.tangent_velocity = if foot_first { -foot_velocity } else { foot_velocity };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_anchor_moved_towards_a_pose_goes_the_share_of_the_way() {
        let from = Pose::from_parts(Vector::ZERO, Rotation::IDENTITY);
        let to = Pose::from_parts(Vector::new(0.004, 0.0, 0.0), Rotation::from_rotation_z(0.04));
        let half = towards(&from, &to, 0.5);
        assert!((half.translation.x - 0.002).abs() < 1e-7);
        assert!((half.rotation.to_scaled_axis().z - 0.02).abs() < 1e-6);
    }
}
