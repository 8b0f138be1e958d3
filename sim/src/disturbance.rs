//! Seeded random pushes on the torso: a Poisson process of fixed-impulse, fixed-duration horizontal
//! pushes in uniformly random directions.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::config::DisturbanceConfig;
use crate::random::Random;

/// One random push, as ground truth: what a trial names when it asks why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// Simulated time at which the push started.
    pub start: Duration,
    /// Direction of the force in the world's horizontal plane, rad: 0 pushes along the course (+x, from
    /// behind the robot), π/2 towards +y (the robot's left at the start heading).
    pub direction: f64,
    /// Impulse, N·s.
    pub impulse: f64,
    /// 1 for the first push of the run.
    pub number: u32,
}

/// When the next push comes and what the current one is doing.
#[derive(Debug, Clone, PartialEq)]
pub struct PushScheduler {
    random: Random,
    next_push: f64,
    remaining_steps: u32,
    force: [f64; 3],
    count: u32,
    last: Option<Push>,
}

impl PushScheduler {
    /// A schedule drawn from `random`.
    pub fn new(config: &DisturbanceConfig, mut random: Random) -> Self {
        let next_push = if config.push_rate > 0.0 {
            random.exponential(1.0 / config.push_rate)
        } else {
            f64::INFINITY
        };
        PushScheduler {
            random,
            next_push,
            remaining_steps: 0,
            force: [0.0; 3],
            count: 0,
            last: None,
        }
    }

    /// The force (N, world frame) to apply during the physics step starting at `time` seconds.
    pub fn force_for_step(&mut self, time: f64, dt: f64, config: &DisturbanceConfig) -> Option<[f64; 3]> {
        if self.remaining_steps > 0 {
            self.remaining_steps -= 1;
            return Some(self.force);
        }
        if time < self.next_push || config.push_impulse <= 0.0 {
            return None;
        }
        let steps = (config.push_duration.as_secs_f64() / dt).round().max(1.0);
        let direction = std::f64::consts::TAU * self.random.uniform();
        let magnitude = config.push_impulse / (steps * dt);
        self.force = [magnitude * direction.cos(), magnitude * direction.sin(), 0.0];
        self.remaining_steps = steps as u32 - 1;
        self.next_push = time + self.random.exponential(1.0 / config.push_rate.max(1e-9));
        self.count += 1;
        self.last = Some(Push {
            start: Duration::from_secs_f64(time.max(0.0)),
            direction,
            impulse: config.push_impulse,
            number: self.count,
        });
        Some(self.force)
    }

    /// How many pushes have started.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// The latest push that started, if any has.
    pub fn last(&self) -> Option<Push> {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_arrive_at_the_configured_rate_with_the_configured_impulse() {
        let config = DisturbanceConfig {
            push_rate: 0.5,
            push_impulse: 2.0,
            ..DisturbanceConfig::none()
        };
        let mut scheduler = PushScheduler::new(&config, Random::new(9));
        let dt = 0.004;
        let mut impulse = 0.0;
        let steps = (400.0 / dt) as usize;
        for step in 0..steps {
            if let Some(force) = scheduler.force_for_step(step as f64 * dt, dt, &config) {
                impulse += (force[0] * force[0] + force[1] * force[1]).sqrt() * dt;
            }
        }
        let count = f64::from(scheduler.count());
        let last = scheduler.last().expect("pushes arrived");
        assert_eq!(last.number, scheduler.count());
        assert!(last.start.as_secs_f64() < 400.0 && last.direction.abs() <= std::f64::consts::TAU);
        assert!((last.impulse - 2.0).abs() < 1e-12);
        assert!((count - 200.0).abs() < 45.0, "{count} pushes in 400 s at 0.5 Hz");
        assert!((impulse / count - 2.0).abs() < 1e-6);
        let none = DisturbanceConfig::none();
        let mut quiet = PushScheduler::new(&none, Random::new(9));
        assert!((0..1000).all(|s| quiet.force_for_step(f64::from(s) * dt, dt, &none).is_none()));
        assert_eq!(quiet.last(), None);
    }
}
