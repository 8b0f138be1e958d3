//! The inertial unit: true specific force and rate turned into LoLA readings with bias, noise,
//! saturation and quantization, and the roll/pitch fusion the IMU board performs.
//!
//! LoLA's accelerometer reads the negated specific force, Rᵀ(g − a): about (0, 0, −9.81) upright, and its
//! x component has the sign of the torso pitch (leaning forward or standing downhill reads positive).
//! The `Angles` are a complementary filter on the direction of gravity in the torso frame: the gyroscope
//! turns the estimated direction each cycle, and it is pulled toward the accelerometer's direction with a
//! time constant of about 0.6 s, as the board's fusion does; roll and pitch are read off the estimate.
//! Filtering the direction rather than the two Euler angles has no singularity: a torso that turns over
//! through a quarter pitch (lying, rolling from the back onto the front) keeps an estimate that describes
//! one attitude, where integrating the Euler rates mixed the two ways of writing it, (roll, pitch) and
//! (roll ± π, π − pitch), and read the tilt 0.3 rad wrong for seconds after a roll. The roll is within
//! ±π, so a torso turned over (roll near ±π, as in a get-up or a fall onto the face) reads a steady roll
//! instead of one blended through 0 between +π and −π.

use protocol::sensors::{Imu, TorsoAngles, Vector3};

use crate::config::NoiseConfig;
use crate::random::Random;

/// Accelerometer range, m/s² (±2 g).
pub const ACCELEROMETER_RANGE: f64 = 2.0 * 9.81;
/// Gyroscope range, rad/s (±500 °/s).
pub const GYROSCOPE_RANGE: f64 = 500.0 * std::f64::consts::PI / 180.0;
/// Fraction of the accelerometer tilt blended in per 12 ms cycle (time constant ≈ 12 ms / 0.02 = 0.6 s).
pub const FUSION_GAIN: f64 = 0.02;

/// One sensor channel's imperfections applied to a true value.
pub fn degrade(value: f64, bias: f64, sigma: f64, range: f64, resolution: f64, random: &mut Random) -> f64 {
    let noisy = value
        + bias
        + if sigma > 0.0 {
            sigma * random.gaussian()
        } else {
            0.0
        };
    let saturated = noisy.clamp(-range, range);
    if resolution > 0.0 {
        (saturated / resolution).round() * resolution
    } else {
        saturated
    }
}

/// `angle` wrapped into [−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..=PI).contains(&angle) {
        angle
    } else {
        angle - TAU * ((angle + PI) / TAU).floor()
    }
}

/// Roll and pitch of the gravity direction seen by a LoLA-signed accelerometer reading.
pub fn tilt_from_accelerometer(lola: [f64; 3]) -> (f64, f64) {
    let [x, y, z] = lola;
    let roll = (-y).atan2(-z);
    let pitch = x.atan2((y * y + z * z).sqrt());
    (roll, pitch)
}

/// `vector` scaled to unit length, or `None` for a (near) zero or non-finite one.
fn unit(vector: [f64; 3]) -> Option<[f64; 3]> {
    let length = vector.iter().map(|value| value * value).sum::<f64>().sqrt();
    (length.is_finite() && length > 1e-6).then(|| vector.map(|value| value / length))
}

/// The IMU's state across cycles: per-run biases and the fused angles.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuModel {
    accelerometer_bias: [f64; 3],
    gyroscope_bias: [f64; 3],
    /// The estimated direction of gravity in the torso frame, LoLA-signed as the accelerometer (about
    /// (0, 0, −1) upright), unit length.
    gravity: [f64; 3],
    started: bool,
}

impl ImuModel {
    /// Draw the run's biases.
    pub fn new(noise: &NoiseConfig, random: &mut Random) -> Self {
        let mut draw = |bound: f64| {
            if bound > 0.0 {
                random.uniform_range(-bound, bound)
            } else {
                0.0
            }
        };
        let accelerometer_bias = [
            draw(noise.accelerometer_bias),
            draw(noise.accelerometer_bias),
            draw(noise.accelerometer_bias),
        ];
        let gyroscope_bias = [
            draw(noise.gyroscope_bias),
            draw(noise.gyroscope_bias),
            draw(noise.gyroscope_bias),
        ];
        ImuModel {
            accelerometer_bias,
            gyroscope_bias,
            gravity: [0.0, 0.0, -1.0],
            started: false,
        }
    }

    /// One cycle's reading from the true LoLA-signed specific force (m/s²) and torso-frame rate (rad/s).
    pub fn measure(
        &mut self,
        accelerometer: [f64; 3],
        gyroscope: [f64; 3],
        cycle_seconds: f64,
        noise: &NoiseConfig,
        random: &mut Random,
    ) -> Imu {
        let mut acc = [0.0; 3];
        let mut gyro = [0.0; 3];
        for axis in 0..3 {
            acc[axis] = degrade(
                accelerometer[axis],
                self.accelerometer_bias[axis],
                noise.accelerometer_noise,
                ACCELEROMETER_RANGE,
                noise.accelerometer_resolution,
                random,
            );
            gyro[axis] = degrade(
                gyroscope[axis],
                self.gyroscope_bias[axis],
                noise.gyroscope_noise,
                GYROSCOPE_RANGE,
                noise.gyroscope_resolution,
                random,
            );
        }
        let measured = unit(acc);
        if self.started {
            // A direction fixed in the world turns against the torso's rate: dv/dt = −ω × v.
            let [vx, vy, vz] = self.gravity;
            let [wx, wy, wz] = gyro;
            let dt = cycle_seconds;
            let predicted = [
                vx - (wy * vz - wz * vy) * dt,
                vy - (wz * vx - wx * vz) * dt,
                vz - (wx * vy - wy * vx) * dt,
            ];
            let blended = match measured {
                Some(m) => [0, 1, 2].map(|axis| predicted[axis] + FUSION_GAIN * (m[axis] - predicted[axis])),
                None => predicted,
            };
            if let Some(direction) = unit(blended) {
                self.gravity = direction;
            }
        } else if let Some(direction) = measured {
            // The board starts from the accelerometer's tilt: the robot is at rest at power-up.
            self.gravity = direction;
            self.started = true;
        }
        let (roll, pitch) = tilt_from_accelerometer(self.gravity);
        Imu {
            accelerometer: Vector3::new(acc[0] as f32, acc[1] as f32, acc[2] as f32),
            gyroscope: Vector3::new(gyro[0] as f32, gyro[1] as f32, gyro[2] as f32),
            angles: TorsoAngles {
                roll: roll as f32,
                pitch: pitch as f32,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tilt_signs_follow_lola() {
        let g = 9.81_f64;
        let pitch = 0.1_f64;
        // Leaning forward by `pitch`: gravity has a positive x component in the torso frame.
        let (roll, measured) = tilt_from_accelerometer([g * pitch.sin(), 0.0, -g * pitch.cos()]);
        assert!((measured - pitch).abs() < 1e-12);
        assert!(roll.abs() < 1e-12);
        let roll_angle = 0.2_f64;
        let (roll, _) = tilt_from_accelerometer([0.0, -g * roll_angle.sin(), -g * roll_angle.cos()]);
        assert!((roll - roll_angle).abs() < 1e-12);
    }

    #[test]
    fn filter_converges_to_the_tilt_and_degrade_quantizes() {
        let noise = NoiseConfig::none();
        let mut random = Random::new(3);
        let mut imu = ImuModel::new(&noise, &mut random);
        let g = 9.81_f64;
        let first = imu.measure([0.0, 0.0, -g], [0.0; 3], 0.012, &noise, &mut random);
        assert_eq!(first.angles.pitch, 0.0);
        let mut last = first;
        for _ in 0..500 {
            last = imu.measure(
                [g * 0.1_f64.sin(), 0.0, -g * 0.1_f64.cos()],
                [0.0; 3],
                0.012,
                &noise,
                &mut random,
            );
        }
        assert!((f64::from(last.angles.pitch) - 0.1).abs() < 1e-3);
        assert_eq!(
            degrade(0.26, 0.0, 0.0, 10.0, 0.1, &mut random),
            0.30000000000000004
        );
        assert_eq!(degrade(50.0, 0.0, 0.0, 19.62, 0.0, &mut random), 19.62);
    }

    #[test]
    fn a_roll_near_half_a_turn_stays_there_instead_of_blending_through_zero() {
        let noise = NoiseConfig::none();
        let mut random = Random::new(3);
        let mut imu = ImuModel::new(&noise, &mut random);
        let g = 9.81_f64;
        // Upside down with a slight lean: the accelerometer's roll alternates across ±π.
        let reading = |side: f64| [0.0, -g * (side * 0.01_f64).sin(), g * 0.99995];
        let first = imu.measure(reading(1.0), [0.0; 3], 0.012, &noise, &mut random);
        assert!(f64::from(first.angles.roll).abs() > 3.1, "{}", first.angles.roll);
        for cycle in 0..200 {
            let side = if cycle % 2 == 0 { -1.0 } else { 1.0 };
            let angles = imu
                .measure(reading(side), [0.0; 3], 0.012, &noise, &mut random)
                .angles;
            assert!(
                f64::from(angles.roll).abs() > 3.0,
                "cycle {cycle}: roll {} blended away from ±π",
                angles.roll
            );
        }
        assert!((wrap_angle(3.0 * std::f64::consts::PI).abs() - std::f64::consts::PI).abs() < 1e-9);
        assert!((wrap_angle(-4.0) - (2.0 * std::f64::consts::PI - 4.0)).abs() < 1e-9);
    }
}
