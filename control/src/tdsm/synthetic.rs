//! A seeded synthetic walker for tests, benches and examples: sensor frames whose IMU signature of a slope
//! follows the rapier3d prototype's numbers (docs/experiments/rapier3d-prototype.md), phase-locked gait oscillation, step impacts,
//! per-recording bias and white noise.
//!
//! It is *not* the simulator and proves nothing about the real robot; it exists so that the TDSM machinery
//! can be exercised end to end before recorded data exists. The slope the IMU sees is the ground slope
//! minus the active gait's compensation, which reproduces the trap: a compensating gait hides the
//! slope from the IMU.

use protocol::{GaitTag, SensorFrame, WalkPhase};

use super::random::SeededRandom;

/// Gravity, m/s².
const GRAVITY: f64 = 9.81;

/// Noise and timing of the synthetic walker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticSettings {
    /// Walk period, ns (12.8 s in the paper).
    pub period_ns: u64,
    /// Phases per period.
    pub phase_count: u16,
    /// Time between frames, ns (12 ms: LoLA's 83 Hz).
    pub frame_interval_ns: u64,
    /// Standard deviation of the accelerometer's white noise, m/s².
    pub accelerometer_noise: f64,
    /// Standard deviation of the gyroscope's white noise, rad/s.
    pub gyroscope_noise: f64,
    /// Standard deviation of the fused angles' noise, rad.
    pub angle_noise: f64,
    /// Largest per-recording bias of the accelerometer, m/s².
    pub accelerometer_bias: f64,
    /// Largest per-recording bias of the fused angles, rad.
    pub angle_bias: f64,
    /// Compensation (rad of slope it hides) of the uphill gait; the downhill gait hides the negative.
    pub slope_gait_compensation: f64,
}

impl Default for SyntheticSettings {
    fn default() -> Self {
        SyntheticSettings {
            period_ns: 12_800_000_000,
            phase_count: 32,
            frame_interval_ns: 12_000_000,
            accelerometer_noise: 0.05,
            gyroscope_noise: 0.01,
            angle_noise: 0.005,
            accelerometer_bias: 0.2,
            angle_bias: 0.01,
            slope_gait_compensation: 4.0_f64.to_radians(),
        }
    }
}

/// One synthetic recording in progress.
#[derive(Debug, Clone)]
pub struct SyntheticWalker {
    settings: SyntheticSettings,
    random: SeededRandom,
    step: u64,
    accelerometer_bias: [f64; 3],
    angle_bias: [f64; 2],
    /// Per-period amplitude jitter, redrawn at each period start.
    amplitude: f64,
    cycle: u64,
}

impl SyntheticWalker {
    /// A walker whose biases and noise are drawn from `seed`.
    pub fn new(settings: SyntheticSettings, seed: u64) -> Self {
        let mut random = SeededRandom::new(seed);
        let accelerometer_bias = std::array::from_fn(|_| {
            random.uniform_in(-settings.accelerometer_bias, settings.accelerometer_bias)
        });
        let angle_bias =
            std::array::from_fn(|_| random.uniform_in(-settings.angle_bias, settings.angle_bias));
        SyntheticWalker {
            settings,
            random,
            step: 0,
            accelerometer_bias,
            angle_bias,
            amplitude: 1.0,
            cycle: 0,
        }
    }

    /// The settings in use.
    pub fn settings(&self) -> &SyntheticSettings {
        &self.settings
    }

    /// The slope (rad) the active gait hides from the IMU.
    pub fn compensation(&self, gait: GaitTag) -> f64 {
        match gait {
            GaitTag::Uphill => self.settings.slope_gait_compensation,
            GaitTag::Downhill => -self.settings.slope_gait_compensation,
            GaitTag::None | GaitTag::Flat | GaitTag::Custom => 0.0,
        }
    }

    /// The next frame while walking with `gait` on ground of `slope` rad (positive climbs).
    pub fn next_frame(&mut self, slope: f64, gait: GaitTag) -> SensorFrame {
        let settings = self.settings;
        let time_ns = self.step * settings.frame_interval_ns;
        let cycle = time_ns / settings.period_ns;
        if cycle != self.cycle {
            self.cycle = cycle;
            self.amplitude = 1.0 + 0.1 * self.random.normal();
        }
        let within = (time_ns % settings.period_ns) as f64 / settings.period_ns as f64;
        let phase_position = within * f64::from(settings.phase_count);
        let angle = std::f64::consts::TAU * within;
        let omega = std::f64::consts::TAU / (settings.period_ns as f64 * 1e-9);
        let tilt = slope - self.compensation(gait);
        let amplitude = self.amplitude;
        // Foot strikes twice a period; a narrow bump in phase.
        let impact = [0.0, 0.5].iter().map(|strike| {
            let distance = (within - strike)
                .rem_euclid(1.0)
                .min((strike - within).rem_euclid(1.0));
            (-(distance / 0.02).powi(2)).exp()
        });
        let impact: f64 = impact.sum();
        let random = &mut self.random;
        let pitch = -1.2 * tilt + amplitude * (0.02 * (2.0 * angle).sin() + 0.01 * (4.0 * angle + 0.5).sin());
        let pitch_rate = amplitude * omega * (0.04 * (2.0 * angle).cos() + 0.04 * (4.0 * angle + 0.5).cos());
        let roll = amplitude * 0.06 * angle.sin();
        let roll_rate = amplitude * 0.06 * omega * angle.cos();
        let mut frame = SensorFrame {
            sequence: self.step,
            robot_time_ns: time_ns,
            phase: Some(WalkPhase {
                cycle,
                index: (phase_position as u16).min(settings.phase_count.saturating_sub(1)),
                phase_count: settings.phase_count,
                fraction: phase_position.fract() as f32,
            }),
            ..SensorFrame::default()
        };
        frame.agent.gait = gait;
        let imu = &mut frame.imu;
        imu.angles.pitch = (pitch + self.angle_bias[1] + settings.angle_noise * random.normal()) as f32;
        imu.angles.roll = (roll + self.angle_bias[0] + settings.angle_noise * random.normal()) as f32;
        imu.gyroscope.x = (roll_rate + settings.gyroscope_noise * random.normal()) as f32;
        imu.gyroscope.y = (pitch_rate + 0.02 * impact + settings.gyroscope_noise * random.normal()) as f32;
        imu.gyroscope.z = (settings.gyroscope_noise * random.normal()) as f32;
        let forward = GRAVITY * tilt.sin() * 1.2 + amplitude * 0.3 * (2.0 * angle).sin() + 0.4 * impact;
        let sideways = amplitude * 0.5 * angle.sin();
        let vertical = -GRAVITY * tilt.cos() + amplitude * 0.4 * (2.0 * angle).cos() - 1.0 * impact;
        let noise = settings.accelerometer_noise;
        imu.accelerometer.x = (forward + self.accelerometer_bias[0] + noise * random.normal()) as f32;
        imu.accelerometer.y = (sideways + self.accelerometer_bias[1] + noise * random.normal()) as f32;
        imu.accelerometer.z = (vertical + self.accelerometer_bias[2] + noise * random.normal()) as f32;
        // The ankles carry the commanded compensation plus a little of the residual tilt (tracking error).
        let ankle = (-self.compensation(gait) + 0.1 * tilt + 0.05 * angle.sin()) as f32;
        frame.position.legs.left.ankle_pitch = ankle;
        frame.position.legs.right.ankle_pitch = ankle;
        self.step += 1;
        frame
    }

    /// `periods` whole walk periods on constant ground with one gait.
    pub fn record(&mut self, periods: u32, slope: f64, gait: GaitTag) -> Vec<SensorFrame> {
        let frames = u64::from(periods) * self.settings.period_ns / self.settings.frame_interval_ns;
        (0..frames).map(|_| self.next_frame(slope, gait)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_signature_matches_the_prototype_and_compensation_hides_it() {
        let mean_pitch = |slope: f64, gait| {
            let mut walker = SyntheticWalker::new(SyntheticSettings::default(), 3);
            let frames = walker.record(1, slope, gait);
            frames.iter().map(|f| f64::from(f.imu.angles.pitch)).sum::<f64>() / frames.len() as f64
        };
        let uphill = 5.0_f64.to_radians();
        assert!((mean_pitch(uphill, GaitTag::Flat).to_degrees() + 6.0).abs() < 1.0);
        assert!(
            mean_pitch(4.0_f64.to_radians(), GaitTag::Uphill)
                .to_degrees()
                .abs()
                < 1.0
        );
    }

    #[test]
    fn phases_advance_through_the_period() {
        let mut walker = SyntheticWalker::new(SyntheticSettings::default(), 1);
        let frames = walker.record(1, 0.0, GaitTag::Flat);
        let last = frames.last().and_then(|f| f.phase).unwrap();
        assert_eq!((last.cycle, last.index), (0, 31));
        assert_eq!(frames[0].phase.unwrap().index, 0);
    }
}
