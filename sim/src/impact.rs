//! Ground truth about falls: when the head, the torso and the arms first touch the ground and how fast
//! they were moving just before, for measuring fall protection (docs/experiments/fall-protection.md).
//!
//! Checked after every physics step: a part "touches" when one of its colliders has an active contact
//! with the ground; its speed is that of a reference point (the head ball's centre, the torso frame's
//! origin, the hand's centre) in the step before, so the contact has not yet slowed it. Not a sensor.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::body::{self, RobotHandles};
use crate::model;

/// The first touch of one part.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impact {
    /// Simulated time of the physics step with the first contact, s.
    pub time: f64,
    /// Speed of the part's reference point just before, m/s.
    pub speed: f64,
}

/// First touches of the parts a fall lands on (feet excluded), since the start or the last reset.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Impacts {
    /// The head ball.
    pub head: Option<Impact>,
    /// The torso box.
    pub torso: Option<Impact>,
    /// Either arm (upper arm or forearm capsule); the speed is the hand's. Never with rigid arms.
    pub arms: Option<Impact>,
}

impl Impacts {
    /// The earliest first touch of any part, s.
    pub fn first(&self) -> Option<f64> {
        [self.head, self.torso, self.arms]
            .into_iter()
            .flatten()
            .map(|impact| impact.time)
            .reduce(f64::min)
    }
}

/// Speeds of the reference points, m/s: head, torso, fastest hand.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartSpeeds {
    head: f32,
    torso: f32,
    hands: f32,
}

/// Where the hand's centre sits in the forearm frame, m.
const HAND_CENTRE: Vector = Vector::new(model::LOWER_ARM_LENGTH + model::HAND_OFFSET_X, 0.0, 0.0);

/// The reference points' speeds now.
pub fn part_speeds(world: &PhysicsWorld, robot: &RobotHandles) -> PartSpeeds {
    let speed_at = |handle: RigidBodyHandle, point: Vector| {
        world.bodies.get(handle).map_or(0.0, |body| {
            body.velocity_at_point(body.position().transform_point(point))
                .length()
        })
    };
    let hands = robot
        .arms
        .iter()
        .flatten()
        .map(|arm| speed_at(arm.bodies[body::ARM_JOINT_COUNT - 1], HAND_CENTRE))
        .fold(0.0, f32::max);
    PartSpeeds {
        head: speed_at(robot.torso, body::HEAD_CENTRE),
        torso: speed_at(robot.torso, Vector::ZERO),
        hands,
    }
}

fn touches(world: &PhysicsWorld, collider: ColliderHandle) -> bool {
    world
        .narrow_phase
        .contact_pairs_with(collider)
        .any(|pair| pair.has_any_active_contact())
}

/// Record the first touches after a physics step at `time` (s), with the speeds from before it.
pub fn record(
    world: &PhysicsWorld,
    robot: &RobotHandles,
    before: PartSpeeds,
    time: f64,
    impacts: &mut Impacts,
) {
    let [torso, head] = robot.torso_colliders;
    let note = |slot: &mut Option<Impact>, touching: bool, speed: f32| {
        if slot.is_none() && touching {
            *slot = Some(Impact {
                time,
                speed: f64::from(speed),
            });
        }
    };
    note(&mut impacts.head, touches(world, head), before.head);
    note(&mut impacts.torso, touches(world, torso), before.torso);
    let arms = robot
        .arms
        .iter()
        .flatten()
        .any(|arm| arm.colliders.iter().any(|collider| touches(world, *collider)));
    note(&mut impacts.arms, arms, before.hands);
}
