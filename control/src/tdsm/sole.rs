//! The tilt of the ground under the loaded feet, from the robot's own sensors: the IMU's fused torso
//! roll and pitch, the measured leg joints (HipYawPitch included) and the feet's pressure sensors.
//!
//! Why: a slope reaches the IMU only through the torso, and the torso sways with the step and with every
//! push by more than a 4° slope tilts it. The sway is a rotation of the torso *relative to the feet*, and
//! the joint encoders measure exactly that rotation, so adding the leg chain to the torso's tilt cancels
//! it and leaves the soles' tilt against gravity: the slope, whenever the loaded foot stands flat on it.
//! It uses no simulator truth: on a NAO every input is in the LoLA frame.

use nalgebra::Vector3;
use protocol::{SensorFrame, Side};

use crate::gait::coupled::measured_foot_orientation;

/// Below this total FSR load (kg) the feet are treated as unloaded and weighted equally.
const UNLOADED_KG: f64 = 0.05;

/// The loaded soles' tilt against gravity, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleTilt {
    /// How far the sole's forward axis rises above the horizontal: positive toes up, as on an uphill
    /// slope walked straight up.
    pub pitch: f64,
    /// How far the sole's left axis rises above the horizontal: positive left edge up.
    pub roll: f64,
}

/// The tilt of each sole, weighted by the load its FSRs carry (equal weights when neither foot is
/// loaded). NaN in any input gives NaN, which the delay line skips.
pub fn loaded_sole_tilt(frame: &SensorFrame) -> SoleTilt {
    let up = torso_up(
        f64::from(frame.imu.angles.roll),
        f64::from(frame.imu.angles.pitch),
    );
    let tilt = |side: Side| {
        let foot = measured_foot_orientation(&frame.position, side);
        let rise = |axis: usize| foot.column(axis).dot(&up).clamp(-1.0, 1.0).asin();
        SoleTilt {
            pitch: rise(0),
            roll: rise(1),
        }
    };
    let (left, right) = (tilt(Side::Left), tilt(Side::Right));
    let load = |foot: f32| f64::from(foot).max(0.0);
    let (left_load, right_load) = (load(frame.fsr.left.total()), load(frame.fsr.right.total()));
    let total = left_load + right_load;
    let left_share = if total > UNLOADED_KG {
        left_load / total
    } else {
        0.5
    };
    SoleTilt {
        pitch: left_share * left.pitch + (1.0 - left_share) * right.pitch,
        roll: left_share * left.roll + (1.0 - left_share) * right.roll,
    }
}

/// The world's up direction in the torso frame, from the IMU's fused angles (LoLA convention: positive
/// pitch leans forward, so gravity gains a forward component; `sim::imu::tilt_from_accelerometer` is the
/// inverse of this).
fn torso_up(roll: f64, pitch: f64) -> Vector3<f64> {
    let (sin_roll, cos_roll) = roll.sin_cos();
    let (sin_pitch, cos_pitch) = pitch.sin_cos();
    Vector3::new(-sin_pitch, sin_roll * cos_pitch, cos_roll * cos_pitch)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::kinematics::{FootPose, NAO_LEG, inverse};
    use nalgebra::Vector3;
    use protocol::Leg;

    /// A frame whose legs put both soles at `sole_pitch` in the torso frame, with the torso pitched by
    /// `torso_pitch` and the weight on `loaded`.
    fn frame(torso_pitch: f64, sole_pitch: f64, loaded: Option<Side>) -> SensorFrame {
        let mut frame = SensorFrame::default();
        frame.imu.angles.pitch = torso_pitch as f32;
        for side in [Side::Left, Side::Right] {
            let y = if side == Side::Left { 0.05 } else { -0.05 };
            let pose = FootPose {
                position: Vector3::new(0.0, y, -0.30),
                pitch: sole_pitch,
                roll: 0.0,
                yaw: 0.0,
            };
            let leg = inverse(&NAO_LEG, side, &pose).unwrap();
            *frame.position.legs.side_mut(side) = Leg::from_array(leg.to_array().map(|v| v as f32));
            if Some(side) == loaded || loaded.is_none() {
                match side {
                    Side::Left => frame.fsr.left.front_left = 1.0,
                    Side::Right => frame.fsr.right.front_left = 1.0,
                }
            }
        }
        frame
    }

    #[test]
    fn a_torso_sway_over_flat_feet_reads_as_no_tilt() {
        // The torso leans forward by 0.1 rad and the legs hold the soles level in the world: the soles
        // are pitched by −0.1 rad in the torso frame (FootPose pitch turns X towards −Z).
        let tilt = loaded_sole_tilt(&frame(0.1, -0.1, None));
        assert!(tilt.pitch.abs() < 1e-5 && tilt.roll.abs() < 1e-5, "{tilt:?}");
    }

    #[test]
    fn toes_up_reads_as_positive_pitch_whatever_the_torso() {
        // A 4° uphill sole: toes up, which in FootPose's convention is a negative pitch.
        let slope = 4f64.to_radians();
        for torso in [-0.1, 0.0, 0.15] {
            let tilt = loaded_sole_tilt(&frame(torso, -slope - torso, Some(Side::Left)));
            assert!((tilt.pitch - slope).abs() < 1e-5, "torso {torso}: {tilt:?}");
        }
    }

    #[test]
    fn the_loaded_foot_decides_and_nan_passes_through() {
        let mut both = frame(0.0, 0.0, Some(Side::Right));
        // The unloaded left foot is tilted; the loaded right one is level.
        both.position.legs.left.ankle_pitch += 0.2;
        assert!(loaded_sole_tilt(&both).pitch.abs() < 1e-6);
        both.imu.angles.pitch = f32::NAN;
        assert!(loaded_sole_tilt(&both).pitch.is_nan());
    }
}
