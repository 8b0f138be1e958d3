//! A robot's IMU offsets, measured while it stands still on a level floor, and their correction of the
//! readings the terrain recogniser sees.
//!
//! Why: a slope reaches the IMU as a steady tilt of the torso, and an accelerometer offset is a steady
//! tilt too. The simulator draws each robot's offsets up to ±0.2 m/s² per axis (`sim::NoiseConfig`),
//! which tilts the fused angles by up to 1.2°, half of a 2.5° slope, and real boards are mounted and
//! biased by similar amounts. The recogniser cannot tell the two apart on the robot it is walking, so the
//! offsets are measured once per robot where the ground is known to be level, as SPL teams calibrate
//! their robots' IMUs, and subtracted before recognition.
//!
//! The measurement needs no truth: on a level floor the soles are level, so the world's "up" in the torso
//! frame is the soles' normal, which the measured leg joints give through forward kinematics
//! ([`crate::gait::coupled::measured_foot_orientation`]). The offsets are what the IMU reads beyond that.

use nalgebra::Vector3 as Vec3;
use protocol::{Imu, ProgramKind, SensorFrame, Side, TorsoAngles, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::gait::coupled::measured_foot_orientation;

/// Standard gravity as LoLA's accelerometer reports it (m/s²).
const GRAVITY: f64 = 9.81;
/// Frames a measurement needs: one second of the 83 Hz body cycle.
pub const MIN_FRAMES: u32 = 83;
/// A frame turning faster than this (rad/s, any axis) is not standing still and is left out. Loose on
/// purpose: a standing robot's servos jitter, and keeping only the stillest frames of a jitter picks
/// its phase and biases the mean (0.1 rad/s left out most of the simulator's noisy stand and missed by
/// 0.02–0.04 m/s²; 0.3 keeps every frame and misses by 0.005).
pub const STILL_RATE: f32 = 0.3;
/// A frame whose feet carry less than this (kg, each) is not standing on both feet and is left out.
pub const MIN_FOOT_LOAD: f32 = 0.3;
/// How long the robot must have held its stand pose before its frames count (ns): the stand-up motion
/// moves the torso slowly enough to pass the stillness test, with the feet not yet flat.
pub const SETTLE_NS: u64 = 1_500_000_000;
/// The largest angle offset accepted (rad): more is a robot that was not on level ground.
pub const MAX_ANGLE_OFFSET: f32 = 0.1;
/// The largest accelerometer offset accepted per axis (m/s²).
pub const MAX_ACCELEROMETER_OFFSET: f32 = 1.0;

/// What to subtract from a robot's IMU readings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImuCalibration {
    /// Subtracted from every accelerometer reading, m/s², LoLA sign.
    pub accelerometer_offset: Vector3,
    /// Subtracted from the fused torso roll and pitch, rad.
    pub angle_offset: TorsoAngles,
    /// How many standing frames the offsets are the mean of.
    pub frames: u32,
}

/// Why a calibration cannot be made or used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImuCalibrationError {
    /// Too few frames were standing still on both feet.
    #[error(
        "only {usable} of {seen} frames were standing still on both feet ({settling} not in the stand pose or \
         not yet settled in it, {moving} turning faster than {STILL_RATE} rad/s, {unloaded} with a foot under \
         {MIN_FOOT_LOAD} kg, {not_finite} not finite); {MIN_FRAMES} are needed: stand the robot still \
         on a level floor"
    )]
    TooFewFrames {
        /// Frames seen.
        seen: u32,
        /// Frames used.
        usable: u32,
        /// Frames left out because the robot was not (yet) settled in its stand pose.
        settling: u32,
        /// Frames left out for turning.
        moving: u32,
        /// Frames left out for an unloaded foot.
        unloaded: u32,
        /// Frames left out for a NaN or infinite value.
        not_finite: u32,
    },
    /// An offset is out of range (or not finite).
    #[error("IMU calibration field `{field}` is {value}, expected a finite value within ±{limit}")]
    OutOfRange {
        /// The field, as a dotted path.
        field: &'static str,
        /// Its value.
        value: f32,
        /// The largest magnitude accepted.
        limit: f32,
    },
}

impl ImuCalibration {
    /// The readings with the offsets taken out. The gyroscope is left alone: its bias is learned
    /// while standing before every walk (`robot`'s heading estimate).
    pub fn correct(&self, imu: &Imu) -> Imu {
        let offset = self.accelerometer_offset;
        Imu {
            accelerometer: Vector3::new(
                imu.accelerometer.x - offset.x,
                imu.accelerometer.y - offset.y,
                imu.accelerometer.z - offset.z,
            ),
            gyroscope: imu.gyroscope,
            angles: TorsoAngles {
                roll: imu.angles.roll - self.angle_offset.roll,
                pitch: imu.angles.pitch - self.angle_offset.pitch,
            },
        }
    }

    /// A copy of `frame` with its IMU readings corrected ([`ImuCalibration::correct`]).
    pub fn correct_frame(&self, frame: &SensorFrame) -> SensorFrame {
        SensorFrame {
            imu: self.correct(&frame.imu),
            ..*frame
        }
    }

    /// Check every offset is finite and plausible for a robot that stood on level ground.
    pub fn validate(&self) -> Result<(), ImuCalibrationError> {
        let a = self.accelerometer_offset;
        let checks = [
            ("accelerometer_offset.x", a.x, MAX_ACCELEROMETER_OFFSET),
            ("accelerometer_offset.y", a.y, MAX_ACCELEROMETER_OFFSET),
            ("accelerometer_offset.z", a.z, MAX_ACCELEROMETER_OFFSET),
            ("angle_offset.roll", self.angle_offset.roll, MAX_ANGLE_OFFSET),
            ("angle_offset.pitch", self.angle_offset.pitch, MAX_ANGLE_OFFSET),
        ];
        for (field, value, limit) in checks {
            if !value.is_finite() || value.abs() > limit {
                return Err(ImuCalibrationError::OutOfRange { field, value, limit });
            }
        }
        Ok(())
    }
}

/// Sums of the standing frames, for [`ImuCalibration`].
#[derive(Debug, Clone, Default)]
pub struct ImuCalibrationMeasurement {
    accelerometer: Vec3<f64>,
    angles: [f64; 2],
    expected_up: Vec3<f64>,
    usable: u32,
    seen: u32,
    settling: u32,
    stand_since: Option<u64>,
    settle_ns: u64,
    moving: u32,
    unloaded: u32,
    not_finite: u32,
}

impl ImuCalibrationMeasurement {
    /// An empty measurement that leaves out the first [`SETTLE_NS`] of every stand.
    pub fn new() -> Self {
        Self::with_settle(SETTLE_NS)
    }

    /// An empty measurement that leaves out the first `settle_ns` of every stand (0 for a caller that
    /// only feeds frames after the robot has settled).
    pub fn with_settle(settle_ns: u64) -> Self {
        ImuCalibrationMeasurement {
            settle_ns,
            ..Self::default()
        }
    }

    /// Add a frame; frames that are not standing still on both feet, and those of the first
    /// settling time of each stand, are counted and left out. Returns whether the frame was used.
    pub fn add(&mut self, frame: &SensorFrame) -> bool {
        self.seen += 1;
        if frame.agent.program != ProgramKind::Stand {
            self.stand_since = None;
            self.settling += 1;
            return false;
        }
        let since = *self.stand_since.get_or_insert(frame.robot_time_ns);
        if frame.robot_time_ns.saturating_sub(since) < self.settle_ns {
            self.settling += 1;
            return false;
        }
        let imu = &frame.imu;
        let legs = &frame.position.legs;
        let finite = imu.is_finite()
            && frame.position.hip_yaw_pitch.is_finite()
            && [legs.left, legs.right]
                .iter()
                .all(|leg| leg.to_array().iter().all(|v| v.is_finite()));
        if !finite {
            self.not_finite += 1;
            return false;
        }
        let rate = imu.gyroscope;
        if rate.x.abs().max(rate.y.abs()).max(rate.z.abs()) > STILL_RATE {
            self.moving += 1;
            return false;
        }
        let (left, right) = (frame.fsr.left.total(), frame.fsr.right.total());
        if !(left >= MIN_FOOT_LOAD && right >= MIN_FOOT_LOAD) {
            self.unloaded += 1;
            return false;
        }
        for side in [Side::Left, Side::Right] {
            self.expected_up += measured_foot_orientation(&frame.position, side).column(2);
        }
        let a = imu.accelerometer;
        self.accelerometer += Vec3::new(f64::from(a.x), f64::from(a.y), f64::from(a.z));
        self.angles[0] += f64::from(imu.angles.roll);
        self.angles[1] += f64::from(imu.angles.pitch);
        self.usable += 1;
        true
    }

    /// The offsets: the mean reading less what a level IMU would read in the mean standing pose.
    pub fn finish(&self) -> Result<ImuCalibration, ImuCalibrationError> {
        if self.usable < MIN_FRAMES {
            return Err(ImuCalibrationError::TooFewFrames {
                seen: self.seen,
                usable: self.usable,
                settling: self.settling,
                moving: self.moving,
                unloaded: self.unloaded,
                not_finite: self.not_finite,
            });
        }
        let count = f64::from(self.usable);
        let up = self.expected_up.normalize();
        // LoLA's accelerometer reads about −g along "up" when still.
        let offset = self.accelerometer / count + up * GRAVITY;
        let expected_pitch = (-up.x).clamp(-1.0, 1.0).asin();
        let expected_roll = up.y.atan2(up.z);
        let calibration = ImuCalibration {
            accelerometer_offset: Vector3::new(offset.x as f32, offset.y as f32, offset.z as f32),
            angle_offset: TorsoAngles {
                roll: (self.angles[0] / count - expected_roll) as f32,
                pitch: (self.angles[1] / count - expected_pitch) as f32,
            },
            frames: self.usable,
        };
        calibration.validate()?;
        Ok(calibration)
    }
}

#[cfg(test)]
mod tests;
