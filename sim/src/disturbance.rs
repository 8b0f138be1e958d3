//! Seeded random pushes on the torso: a Poisson process of fixed-impulse, fixed-duration horizontal
//! pushes in uniformly random directions.

use crate::config::DisturbanceConfig;
use crate::random::Random;

/// When the next push comes and what the current one is doing.
#[derive(Debug, Clone, PartialEq)]
pub struct PushScheduler {
    random: Random,
    next_push: f64,
    remaining_steps: u32,
    force: [f64; 3],
    count: u32,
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
        Some(self.force)
    }

    /// How many pushes have started.
    pub fn count(&self) -> u32 {
        self.count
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
        assert!((count - 200.0).abs() < 45.0, "{count} pushes in 400 s at 0.5 Hz");
        assert!((impulse / count - 2.0).abs() < 1e-6);
        let none = DisturbanceConfig::none();
        let mut quiet = PushScheduler::new(&none, Random::new(9));
        assert!((0..1000).all(|s| quiet.force_for_step(f64::from(s) * dt, dt, &none).is_none()));
    }
}
