//! A stand-in body used until the rigid-body simulator lands: the measured joints follow the written
//! targets with a first-order lag, the IMU reads an upright, motionless torso, and the feet carry the
//! weight. It is honest about being a stand-in: it has no physics, so it can neither fall nor walk.

use std::time::Duration;

use protocol::{Actuation, BodySensors, FootPressure, Fsr, Joints, Vector3};

use super::{Body, BodyError, Pacing};

/// How much of the remaining distance to the target a joint covers per cycle.
const LAG_PER_CYCLE: f32 = 0.3;

/// A body with no physics; see the module documentation.
#[derive(Debug, Clone)]
pub struct StandInBody {
    sensors: BodySensors,
    cycle: Duration,
}

impl StandInBody {
    /// A seated, relaxed stand-in with a LoLA-rate cycle.
    pub fn new() -> Self {
        let foot = FootPressure {
            front_left: 0.66,
            front_right: 0.66,
            rear_left: 0.66,
            rear_right: 0.66,
        };
        let mut sensors = BodySensors {
            position: robot::executor::poses::sit_pose(),
            fsr: Fsr {
                left: foot,
                right: foot,
            },
            temperature: Joints::splat(30.0),
            ..BodySensors::default()
        };
        sensors.imu.accelerometer = Vector3::new(0.0, 0.0, -9.81);
        sensors.battery.charge = 1.0;
        StandInBody {
            sensors,
            cycle: Duration::from_millis(12),
        }
    }
}

impl Default for StandInBody {
    fn default() -> Self {
        Self::new()
    }
}

impl Body for StandInBody {
    fn read(&mut self) -> Result<BodySensors, BodyError> {
        Ok(self.sensors)
    }

    fn write(&mut self, actuation: &Actuation, _leds: &protocol::lola::Leds) -> Result<(), BodyError> {
        self.sensors.position = self
            .sensors
            .position
            .zip_with(actuation.position, |_, measured, target| {
                if target.is_finite() {
                    measured + (target - measured) * LAG_PER_CYCLE
                } else {
                    measured
                }
            });
        self.sensors.stiffness = actuation.stiffness;
        Ok(())
    }

    fn pacing(&self) -> Pacing {
        Pacing::Clocked(self.cycle)
    }

    fn name(&self) -> &'static str {
        "stand-in"
    }

    fn identity(&self) -> Option<protocol::RobotIdentity> {
        Some(super::made_up_identity(protocol::BodyKind::StandIn, "STAND-IN"))
    }
}
