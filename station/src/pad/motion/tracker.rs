//! From accelerometer events to a handle tilt: low-pass filter, attitude, reference, scaling.

use std::time::Duration;

use control::demonstrator::HandleTilt;
use serde::{Deserialize, Serialize};

use super::axes::MotionAxes;
use super::evtest::MotionEvent;

/// How motion becomes a handle tilt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionConfig {
    /// Time constant of the first-order low-pass on the accelerometer: long enough to remove hand tremor
    /// and the linear acceleration of a quick flick, short enough that a deliberate tilt arrives promptly.
    pub time_constant: Duration,
    /// Tilt (rad) from the captured reference that is a full handle deflection.
    pub full_scale: f32,
}

impl Default for MotionConfig {
    fn default() -> Self {
        MotionConfig {
            time_constant: Duration::from_millis(100),
            full_scale: 0.5,
        }
    }
}

/// Attitude of one handle from its accelerometer.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTracker {
    axes: MotionAxes,
    config: MotionConfig,
    raw: [Option<i32>; 3],
    filtered: Option<[f64; 3]>,
    last_report: Option<Duration>,
    reference: Option<(f64, f64)>,
}

impl MotionTracker {
    /// A tracker for a device with this axis mapping.
    pub fn new(axes: MotionAxes, config: MotionConfig) -> Self {
        MotionTracker {
            axes,
            config,
            raw: [None; 3],
            filtered: None,
            last_report: None,
            reference: None,
        }
    }

    /// Feed one device event.
    pub fn push(&mut self, event: MotionEvent) {
        match event {
            MotionEvent::Absolute { code, value, .. } => {
                for (slot, source) in self.raw.iter_mut().zip([self.axes.x, self.axes.y, self.axes.z]) {
                    if source.code == code {
                        *slot = Some(if source.negate {
                            value.saturating_neg()
                        } else {
                            value
                        });
                    }
                }
            }
            MotionEvent::Report { time } => self.report(time),
        }
    }

    fn report(&mut self, time: Duration) {
        let [Some(x), Some(y), Some(z)] = self.raw else {
            return;
        };
        let reading = [f64::from(x), f64::from(y), f64::from(z)];
        let elapsed = match self.last_report {
            Some(last) if time >= last => time - last,
            // A clock that jumps back restarts the filter's time base but keeps its value.
            _ => Duration::ZERO,
        };
        self.last_report = Some(time);
        let tau = self.config.time_constant.as_secs_f64();
        self.filtered = Some(match self.filtered {
            None => reading,
            Some(previous) => {
                let follow = if tau > 0.0 {
                    1.0 - (-elapsed.as_secs_f64() / tau).exp()
                } else {
                    1.0
                };
                std::array::from_fn(|axis| previous[axis] + (reading[axis] - previous[axis]) * follow)
            }
        });
    }

    /// Roll (positive right) and pitch (positive forward) of the handle, rad, from the filtered gravity
    /// direction. `None` before the first complete reading or while the reading is (nearly) zero.
    pub fn attitude(&self) -> Option<(f64, f64)> {
        let [x, y, z] = self.filtered?;
        if x.hypot(y).hypot(z) < 1e-9 {
            return None;
        }
        // The accelerometer reads the reaction to gravity, pointing up: rolling right tips the pad's X axis
        // down, so up has a negative X component; tilting forward does the same to Y.
        Some(((-x).atan2(y.hypot(z)), (-y).atan2(x.hypot(z))))
    }

    /// Take the current attitude as neutral (called when the deadman is pressed). Returns whether an
    /// attitude was available.
    pub fn capture_reference(&mut self) -> bool {
        self.reference = self.attitude();
        self.reference.is_some()
    }

    /// Forget the reference (deadman released): the tilt reads zero until the next capture.
    pub fn release(&mut self) {
        self.reference = None;
    }

    /// The handle tilt relative to the reference, −1..1; zero without a reference.
    pub fn tilt(&self) -> HandleTilt {
        let (Some((reference_roll, reference_pitch)), Some((roll, pitch))) =
            (self.reference, self.attitude())
        else {
            return HandleTilt::default();
        };
        let scale = f64::from(self.config.full_scale).max(1e-3);
        let scaled = |angle: f64| ((angle / scale).clamp(-1.0, 1.0)) as f32;
        HandleTilt {
            roll: scaled(roll - reference_roll),
            pitch: scaled(pitch - reference_pitch),
        }
    }
}
