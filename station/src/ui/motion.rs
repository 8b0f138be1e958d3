//! Distance and speed for the header: [`Odometer`] turns the distance walked (the simulator's ground
//! truth; a real NAO has no such measure yet) into [`MotionStatus`], the speed over the last
//! [`SPEED_WINDOW`] so a single step's surge does not read as the walking speed.

use std::collections::VecDeque;
use std::time::Duration;

/// The window the speed is measured over.
pub const SPEED_WINDOW: Duration = Duration::from_secs(2);

/// A distance this much lower than the last one is a reset, not a step back (the torso sways by
/// centimetres, never by this much).
pub const RESET_DROP_M: f64 = 0.2;

/// What the header shows of the robot's progress.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionStatus {
    /// Distance along the course from its start, m.
    pub distance_m: f64,
    /// Mean speed over the last [`SPEED_WINDOW`], m/s (`None` until the window has two samples).
    pub speed_m_s: Option<f64>,
}

/// Distance samples of the last [`SPEED_WINDOW`].
#[derive(Debug, Clone, Default)]
pub struct Odometer {
    samples: VecDeque<(Duration, f64)>,
}

impl Odometer {
    /// Take the distance at `now` and return the status. A distance that jumps back (the simulated robot
    /// was stood up again at the start) starts the window afresh.
    pub fn update(&mut self, now: Duration, distance_m: f64) -> MotionStatus {
        if !distance_m.is_finite() {
            return MotionStatus {
                distance_m: self.samples.back().map_or(0.0, |(_, distance)| *distance),
                speed_m_s: None,
            };
        }
        if self
            .samples
            .back()
            .is_some_and(|(time, distance)| distance_m < distance - RESET_DROP_M || now < *time)
        {
            self.samples.clear();
        }
        self.samples.push_back((now, distance_m));
        while self
            .samples
            .front()
            .is_some_and(|(time, _)| now.saturating_sub(*time) > SPEED_WINDOW)
        {
            self.samples.pop_front();
        }
        let speed_m_s = match (self.samples.front(), self.samples.back()) {
            (Some((start, from)), Some((end, to))) if end > start => {
                Some((to - from) / end.saturating_sub(*start).as_secs_f64())
            }
            _ => None,
        };
        MotionStatus {
            distance_m,
            speed_m_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_is_the_mean_over_the_window_and_restarts_after_a_reset() {
        let mut odometer = Odometer::default();
        let mut status = MotionStatus::default();
        for step in 0..=300u64 {
            // 0.1 m/s for 3 s, sampled every 10 ms.
            status = odometer.update(Duration::from_millis(step * 10), step as f64 * 0.001);
        }
        assert!((status.distance_m - 0.3).abs() < 1e-9);
        let speed = status.speed_m_s.unwrap_or_default();
        assert!((speed - 0.1).abs() < 1e-6, "{speed}");
        let reset = odometer.update(Duration::from_millis(3_010), 0.0);
        assert_eq!(reset.speed_m_s, None);
        assert_eq!(reset.distance_m, 0.0);
    }
}
