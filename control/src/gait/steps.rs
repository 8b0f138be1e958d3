//! Steps of a steered walk: the cycloid gait with a step length in x and y and a turn per step.
//!
//! A walk period is two half cycles; in each one foot swings and the other stands. A [`HalfCycle`] is
//! planned at its start from where both feet are and the body [`Step`] asked for (how far the waist moves
//! forward and left and how much it turns over the half cycle): the stance foot moves under the waist by the
//! inverse of that motion, and the swing foot lands half a step ahead of the waist (x = step/2, yaw =
//! turn/2) and mirrored to the stance foot across the centre line (y), so that the next half cycle, if it
//! takes the same step, carries the new stance foot from +step/2 to −step/2: a walk whose step does not
//! change has its feet symmetric about the waist at every boundary (yaws ±turn/2, which one shared
//! HipYawPitch produces), and any asymmetry left by a change is gone one step later. Both feet
//! follow the paper's cycloid between their start and end (eq. 1, the advance `(2πu − sin 2πu)/2π` for x, y
//! and yaw), the swing foot lifts by the cycloid rise, and the waist sways towards the stance foot (eq. 2).
//!
//! The straight step of a parameter set, `2α₂` forward and nothing else, with the feet at ±α₂ reproduces
//! [`super::trajectory::foot_targets`] exactly; a test checks it.
//!
//! Sideways, the leading foot (the left one when moving left) steps out first and the trailing foot follows;
//! a trailing step never brings the feet closer than `2y` (`foot_lateral_offset`), so a sideways walk that
//! starts on the trailing foot waits one step. Footprints are in the *level frame*: the waist frame turned
//! back by the torso's forward lean, so the soles are flat in it.

use nalgebra::{Matrix3, Vector3};
use protocol::{GaitParameters, Side};

use super::kinematics::{FootPose, LegDimensions};
use super::trajectory::{FootTargets, cycloid_advance, cycloid_rise};

/// Where a sole stands relative to the waist, in the level frame: x forward, y left (m), and its yaw (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Footprint {
    /// Forward of the waist, m.
    pub x: f64,
    /// Left of the waist, m.
    pub y: f64,
    /// Turned left relative to the waist, rad.
    pub yaw: f64,
}

impl Footprint {
    fn lerp(self, to: Footprint, weight: f64) -> Footprint {
        Footprint {
            x: self.x + (to.x - self.x) * weight,
            y: self.y + (to.y - self.y) * weight,
            yaw: self.yaw + (to.yaw - self.yaw) * weight,
        }
    }

    /// The same sole seen from the waist after the waist moved by `step` (in its own frame at the start).
    pub fn after(self, step: &Step) -> Footprint {
        let (sin, cos) = step.turn.sin_cos();
        let (dx, dy) = (self.x - step.forward, self.y - step.left);
        Footprint {
            x: cos * dx + sin * dy,
            y: -sin * dx + cos * dy,
            yaw: self.yaw - step.turn,
        }
    }
}

/// The waist's motion over one half cycle, in its frame at the start of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    /// Forward, m.
    pub forward: f64,
    /// Left, m.
    pub left: f64,
    /// Turn, rad (positive to the left).
    pub turn: f64,
}

impl Step {
    /// The same step scaled by `factor`.
    pub fn scaled(self, factor: f64) -> Step {
        Step {
            forward: self.forward * factor,
            left: self.left * factor,
            turn: self.turn * factor,
        }
    }
}

/// One planned half cycle: which foot swings, and where both feet start and end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfCycle {
    /// The foot in the air.
    pub swing: Side,
    /// Swing foot at the start.
    pub swing_from: Footprint,
    /// Swing foot at landing.
    pub swing_to: Footprint,
    /// Stance foot at the start.
    pub stance_from: Footprint,
    /// Stance foot at the end.
    pub stance_to: Footprint,
}

/// The other foot.
pub fn other(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    }
}

fn side_sign(side: Side) -> f64 {
    match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    }
}

impl HalfCycle {
    /// The straight gait's half cycle: feet at ±α₂ and y = ±`foot_lateral_offset`, with `swing` in the air.
    pub fn straight(parameters: &GaitParameters, swing: Side) -> HalfCycle {
        let advance = parameters.waist_advance;
        let lateral = parameters.foot_lateral_offset;
        let footprint = |side: Side, x: f64| Footprint {
            x,
            y: side_sign(side) * lateral,
            yaw: 0.0,
        };
        HalfCycle::plan(
            parameters,
            swing,
            footprint(swing, -advance),
            footprint(other(swing), advance),
            &Step {
                forward: 2.0 * advance,
                ..Step::default()
            },
        )
    }

    /// Plan a half cycle from where the feet are. The stance foot ends where `step` takes the waist, but
    /// never nearer the centre line than `foot_lateral_offset` (a trailing sideways step waits for the
    /// leading one); the swing foot lands half the step ahead (x and yaw) and mirrored across (y).
    pub fn plan(
        parameters: &GaitParameters,
        swing: Side,
        swing_from: Footprint,
        stance_from: Footprint,
        step: &Step,
    ) -> HalfCycle {
        let mut stance_to = stance_from.after(step);
        let stance_sign = side_sign(other(swing));
        stance_to.y = stance_sign * (stance_sign * stance_to.y).max(parameters.foot_lateral_offset);
        HalfCycle {
            swing,
            swing_from,
            swing_to: Footprint {
                x: step.forward / 2.0,
                y: -stance_to.y,
                yaw: step.turn / 2.0,
            },
            stance_from,
            stance_to,
        }
    }

    /// The footprints at `u` (0..1) through the half cycle: (swing, stance).
    pub fn footprints_at(&self, u: f64) -> (Footprint, Footprint) {
        let weight = cycloid_advance(u.clamp(0.0, 1.0)) / 2.0;
        (
            self.swing_from.lerp(self.swing_to, weight),
            self.stance_from.lerp(self.stance_to, weight),
        )
    }

    /// Both soles' poses in the waist frame at `u` (0..1) through the half cycle.
    pub fn targets(&self, parameters: &GaitParameters, dimensions: &LegDimensions, u: f64) -> FootTargets {
        let u = u.clamp(0.0, 1.0);
        let (swing, stance) = self.footprints_at(u);
        let lift = parameters.step_height * cycloid_rise(u);
        // Sway towards the stance foot: left is +Y, so a right stance sways to −Y.
        let sway = side_sign(self.swing) * -parameters.waist_sway * cycloid_rise(u);
        let sole_height = -(dimensions.hip_offset_z + parameters.hip_height + dimensions.foot_height);
        // The torso leans forward by torso_pitch, so the level frame is seen rotated back from the waist.
        let (sin, cos) = parameters.torso_pitch.sin_cos();
        let waist_from_level = Matrix3::new(cos, 0.0, -sin, 0.0, 1.0, 0.0, sin, 0.0, cos);
        let pose = |footprint: Footprint, height: f64| FootPose {
            position: waist_from_level * Vector3::new(footprint.x, footprint.y - sway, height),
            pitch: -parameters.torso_pitch,
            roll: 0.0,
            yaw: footprint.yaw,
        };
        let swing_pose = pose(swing, sole_height + lift);
        let stance_pose = pose(stance, sole_height);
        match self.swing {
            Side::Left => FootTargets {
                left: swing_pose,
                right: stance_pose,
            },
            Side::Right => FootTargets {
                left: stance_pose,
                right: swing_pose,
            },
        }
    }
}

/// Where a reached sole pose (waist frame) stands in the level frame: the inverse of
/// [`HalfCycle::targets`]' mapping for a foot on the ground.
pub fn footprint_of(parameters: &GaitParameters, pose: &FootPose, sway: f64) -> Footprint {
    let (sin, cos) = parameters.torso_pitch.sin_cos();
    let level_from_waist = Matrix3::new(cos, 0.0, sin, 0.0, 1.0, 0.0, -sin, 0.0, cos);
    let level = level_from_waist * pose.position;
    Footprint {
        x: level.x,
        y: level.y + sway,
        yaw: pose.yaw,
    }
}

#[cfg(test)]
mod tests {
    use super::super::kinematics::NAO_LEG;
    use super::super::parameters::{default_parameters, paper_parameters};
    use super::super::trajectory::{foot_targets, half_period};
    use super::*;

    #[test]
    fn the_straight_step_is_the_papers_gait() {
        for parameters in [paper_parameters(), default_parameters()] {
            let half = half_period(&parameters);
            for (swing, offset) in [(Side::Left, 0.0), (Side::Right, half)] {
                let plan = HalfCycle::straight(&parameters, swing);
                for sample in 0..=40 {
                    let u = f64::from(sample) / 40.0;
                    let steered = plan.targets(&parameters, &NAO_LEG, u);
                    let paper = foot_targets(&parameters, &NAO_LEG, offset + u * half * 0.999_999_999);
                    for (a, b) in [(steered.left, paper.left), (steered.right, paper.right)] {
                        assert!(
                            (a.position - b.position).norm() < 1e-6,
                            "{swing:?} {u}: {a:?} vs {b:?}"
                        );
                        assert!(a.yaw.abs() < 1e-15 && (a.pitch - b.pitch).abs() < 1e-15);
                    }
                }
                // In steady state the next half cycle starts where this one ended.
                let next = HalfCycle::straight(&parameters, other(swing));
                assert!((next.stance_from.x - plan.swing_to.x).abs() < 1e-15);
                assert!((next.swing_from.x - plan.stance_to.x).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn a_turning_step_turns_the_stance_foot_under_the_waist_and_lands_the_swing_foot_half_a_turn_ahead() {
        let parameters = default_parameters();
        let lateral = parameters.foot_lateral_offset;
        let step = Step {
            turn: 0.2,
            ..Step::default()
        };
        let from = |y: f64| Footprint { x: 0.0, y, yaw: 0.0 };
        let plan = HalfCycle::plan(&parameters, Side::Left, from(lateral), from(-lateral), &step);
        // Turning left about the waist, the right foot falls behind and turns right relative to it.
        assert!((plan.stance_to.yaw + 0.2).abs() < 1e-15);
        assert!((plan.stance_to.x + lateral * 0.2f64.sin()).abs() < 1e-12);
        assert_eq!(
            plan.swing_to,
            Footprint {
                x: 0.0,
                y: lateral,
                yaw: 0.1
            }
        );
        // The next step of the same turn carries that foot from +0.1 to −0.1 rad: symmetric from then on.
        let next = HalfCycle::plan(&parameters, Side::Right, plan.stance_to, plan.swing_to, &step);
        assert!((next.stance_to.yaw + 0.1).abs() < 1e-15 && (next.swing_to.yaw - 0.1).abs() < 1e-15);
    }

    #[test]
    fn a_trailing_sideways_step_never_closes_the_feet() {
        let parameters = default_parameters();
        let lateral = parameters.foot_lateral_offset;
        let left = Step {
            left: 0.03,
            ..Step::default()
        };
        let from = |y: f64| Footprint { x: 0.0, y, yaw: 0.0 };
        // Moving left with the right (trailing) foot in the air: the left stance foot cannot move inwards.
        let waiting = HalfCycle::plan(&parameters, Side::Right, from(-lateral), from(lateral), &left);
        assert!((waiting.stance_to.y - lateral).abs() < 1e-15);
        // The leading left foot steps out by the step, and the right follows next.
        let leading = HalfCycle::plan(&parameters, Side::Left, from(lateral), from(-lateral), &left);
        assert!((leading.swing_to.y - (lateral + 0.03)).abs() < 1e-12);
        let following = HalfCycle::plan(
            &parameters,
            Side::Right,
            leading.stance_to,
            leading.swing_to,
            &left,
        );
        assert!((following.stance_to.y - lateral).abs() < 1e-12);
        assert!((following.swing_to.y + lateral).abs() < 1e-12);
    }
}
