//! Foot pressure: where the ground pushes under each foot, from the solver's contact impulses over the
//! cycle's physics steps, shared out to the four FSR positions by bilinear weights and scaled so that the
//! eight sensors sum to the feet's share of the ground's true normal force (from the robot's momentum
//! balance): the feet's contact impulses over those of every robot part that touches the ground, so that a
//! robot lying or kneeling reads on its FSRs only what its soles carry.
//!
//! Values are reported in kilograms-force (N / 9.81): docs/nao.md notes that sources disagree between N
//! and kg, and kg keeps a standing NAO's total near its 5.3 kg mass, which is what most team code expects.

use protocol::sensors::{FootPressure, Fsr};
use rapier3d::prelude::*;

use crate::body::RobotHandles;
use crate::config::NoiseConfig;
use crate::model;
use crate::random::Random;

/// Standard gravity, for converting newtons to kilograms-force.
pub const STANDARD_GRAVITY: f32 = 9.81;

/// Sums of the force at each FSR over the physics steps of one cycle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FsrAccumulator {
    sums: [[f32; 4]; 2],
    /// Every robot–ground contact's force summed the same way (feet, knees, hands, torso).
    all: f32,
    steps: u32,
}

/// How a force at (x, y) in the sole plane shares out to the four sensors (front-left, front-right,
/// rear-left, rear-right), with the point clamped into the sensors' rectangle.
pub fn bilinear_weights(x: f32, y: f32, side_sign: f32) -> [f32; 4] {
    let front = model::FSR_POSITIONS[0][0];
    let rear = model::FSR_POSITIONS[2][0];
    let (left, right) = if side_sign > 0.0 {
        (model::FSR_POSITIONS[0][1], model::FSR_POSITIONS[1][1])
    } else {
        (-model::FSR_POSITIONS[1][1], -model::FSR_POSITIONS[0][1])
    };
    let u = ((x - rear) / (front - rear)).clamp(0.0, 1.0);
    let v = ((y - right) / (left - right)).clamp(0.0, 1.0);
    [u * v, u * (1.0 - v), (1.0 - u) * v, (1.0 - u) * (1.0 - v)]
}

impl FsrAccumulator {
    /// Add the contact forces of the physics step just taken (`dt` seconds long); only their
    /// distribution is used, see [`FsrAccumulator::take`].
    pub fn accumulate(&mut self, world: &PhysicsWorld, robot: &RobotHandles, dt: f32) {
        for (side, leg) in robot.legs.iter().enumerate() {
            let side_sign = if side == 0 { 1.0 } else { -1.0 };
            let centre = Vector::new(
                model::FOOT_BOX_CENTRE.x,
                model::FOOT_BOX_CENTRE.y * side_sign,
                model::FOOT_BOX_CENTRE.z,
            );
            for pair in world.narrow_phase.contact_pairs_with(leg.foot_collider) {
                let foot_is_first = pair.collider1 == leg.foot_collider;
                for manifold in pair.solver_manifolds() {
                    for point in &manifold.points {
                        let force = point.data.impulse.max(0.0) / dt;
                        if force <= 0.0 {
                            continue;
                        }
                        let local = if foot_is_first {
                            point.local_p1
                        } else {
                            point.local_p2
                        } + centre;
                        let weights = bilinear_weights(local.x, local.y, side_sign);
                        for (sum, weight) in self.sums[side].iter_mut().zip(weights) {
                            *sum += force * weight;
                        }
                    }
                }
            }
        }
        for pair in world.narrow_phase.contact_pairs() {
            for manifold in pair.solver_manifolds() {
                for point in &manifold.points {
                    self.all += point.data.impulse.max(0.0) / dt;
                }
            }
        }
        self.steps += 1;
    }

    /// The cycle's readings in kg with noise, scaled so that all the robot's ground contacts together
    /// carry `normal_force` newtons, and a fresh start for the next cycle.
    pub fn take(&mut self, normal_force: f32, noise: &NoiseConfig, random: &mut Random) -> Fsr {
        let feet: f32 = self.sums.iter().flatten().sum();
        // Only robot–ground pairs collide, so `all` includes the feet's own contacts.
        let total = self.all.max(feet);
        let scale = if total > 0.0 { normal_force / total } else { 0.0 };
        let mut feet = [[0.0_f32; 4]; 2];
        for (foot, sums) in feet.iter_mut().zip(self.sums) {
            for (value, sum) in foot.iter_mut().zip(sums) {
                let noisy = f64::from(sum * scale / STANDARD_GRAVITY) + noise.fsr_noise * random.gaussian();
                *value = noisy.max(0.0) as f32;
            }
        }
        *self = FsrAccumulator::default();
        let pressure = |v: [f32; 4]| FootPressure {
            front_left: v[0],
            front_right: v[1],
            rear_left: v[2],
            rear_right: v[3],
        };
        Fsr {
            left: pressure(feet[0]),
            right: pressure(feet[1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_favour_the_nearest_sensor() {
        let weights = bilinear_weights(0.07, 0.0299, 1.0);
        assert!((weights.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(weights[0] > 0.95);
        let right_foot = bilinear_weights(-0.03, -0.0299, -1.0);
        assert!(right_foot[3] > 0.95, "{right_foot:?}");
        let outside = bilinear_weights(1.0, 1.0, 1.0);
        assert_eq!(outside, [1.0, 0.0, 0.0, 0.0]);
    }
}
