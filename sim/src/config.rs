//! The simulator's configuration: course, seed, sensor noise, disturbances, friction, servo gains,
//! timestep and fall thresholds, with the documented defaults and their validation.
//!
//! Noise defaults sit inside the assumed IMU ranges of docs/nao.md. Disturbances follow the rapier3d
//! prototype's protocol (docs/experiments/rapier3d-prototype.md) (a 50 ms push about every 3 s); the impulse
//! is tuned on this model so that the default open-loop walk falls now and then: with
//! `control::gait::default_parameters()` on flat ground, 1.0 N·s felled 0 of 8 60-s runs, 1.1 N·s 1 of 8,
//! 1.25 N·s (the default) 4 of 8 and 1.5 N·s 7 of 8 (docs/sim.md). Servo gains are the rapier3d prototype's
//! force-based motor that walked.

use std::time::Duration;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::course::{Course, CourseError};
use crate::heading::HeadingAssist;

/// The LoLA cycle: one [`crate::Simulation::step`] advances this much.
pub const CYCLE: Duration = Duration::from_millis(12);

/// Sensor noise, bias and quantization. Biases are drawn once per run, uniformly in ±the given bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Accelerometer white noise σ, m/s².
    pub accelerometer_noise: f64,
    /// Accelerometer bias bound per axis, m/s².
    pub accelerometer_bias: f64,
    /// Accelerometer resolution, m/s² (0 = none). ±2 g over 16 bits.
    pub accelerometer_resolution: f64,
    /// Gyroscope white noise σ, rad/s.
    pub gyroscope_noise: f64,
    /// Gyroscope bias bound per axis, rad/s.
    pub gyroscope_bias: f64,
    /// Gyroscope resolution, rad/s (0 = none). ±500 °/s over 16 bits.
    pub gyroscope_resolution: f64,
    /// Joint encoder resolution, rad (0 = none). The NAO's 12-bit magnetic encoders.
    pub joint_resolution: f64,
    /// FSR white noise σ, kg.
    pub fsr_noise: f64,
}

impl NoiseConfig {
    /// Perfect sensors: no noise, bias or quantization.
    pub fn none() -> Self {
        NoiseConfig {
            accelerometer_noise: 0.0,
            accelerometer_bias: 0.0,
            accelerometer_resolution: 0.0,
            gyroscope_noise: 0.0,
            gyroscope_bias: 0.0,
            gyroscope_resolution: 0.0,
            joint_resolution: 0.0,
            fsr_noise: 0.0,
        }
    }
}

impl Default for NoiseConfig {
    fn default() -> Self {
        NoiseConfig {
            accelerometer_noise: 0.03,
            accelerometer_bias: 0.2,
            accelerometer_resolution: 4.0 * 9.81 / 65536.0,
            gyroscope_noise: 0.007,
            gyroscope_bias: 0.02,
            gyroscope_resolution: 2.0 * 500.0_f64.to_radians() / 65536.0,
            joint_resolution: std::f64::consts::TAU / 4096.0,
            fsr_noise: 0.01,
        }
    }
}

/// Random pushes on the torso and imperfect actuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceConfig {
    /// Mean pushes per second (a Poisson process; 0 = none).
    pub push_rate: f64,
    /// Impulse of each push, N·s, in a uniformly random horizontal direction.
    pub push_impulse: f64,
    /// How long each push lasts.
    pub push_duration: Duration,
    /// σ of the white noise added to every leg joint target each cycle, rad.
    pub actuation_noise: f64,
    /// Gear backlash (dead band between command and output), rad.
    pub backlash: f64,
}

impl DisturbanceConfig {
    /// No pushes and perfect actuation.
    pub fn none() -> Self {
        DisturbanceConfig {
            push_rate: 0.0,
            push_impulse: 0.0,
            push_duration: Duration::from_millis(50),
            actuation_noise: 0.0,
            backlash: 0.0,
        }
    }
}

impl Default for DisturbanceConfig {
    fn default() -> Self {
        DisturbanceConfig {
            push_rate: 1.0 / 3.0,
            push_impulse: 1.25,
            push_duration: Duration::from_millis(50),
            actuation_noise: 0.002,
            backlash: 0.2_f64.to_radians(),
        }
    }
}

/// The position servo of every leg joint: torque = s·(K·(target − q) + D·(target rate − q̇)), limited to
/// ±s·τmax, where s is the commanded stiffness (0..1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// K, N·m/rad.
    pub stiffness: f64,
    /// D, N·m·s/rad.
    pub damping: f64,
    /// τmax, N·m.
    pub torque_limit: f64,
    /// The gear train's friction felt at an unpowered joint, N·m: the largest torque a joint at
    /// stiffness 0 resists without moving (and resists with while it is back-driven). It fades out
    /// linearly up to stiffness [`crate::servo::PASSIVE_FRICTION_FADE`], where the identified PD gains
    /// above already stand for the powered joint (docs/sim.md, Servos).
    #[serde(default = "default_passive_friction")]
    pub passive_friction: f64,
}

fn default_passive_friction() -> f64 {
    PASSIVE_FRICTION
}

/// The default [`ServoConfig::passive_friction`], N·m. No NAO figure is published; a NAO stays in its
/// crouch with the motors off (the firmware's own `rest` ends there), which needs more than the
/// seated hip's load of about 0.37 N·m. 0.5 N·m just holds the simulated sit; 1 N·m (a fifth of the
/// stall torque) holds it with a margin (docs/experiments/relaxed-sit.md).
pub const PASSIVE_FRICTION: f64 = 1.0;

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            stiffness: 200.0,
            damping: 10.0,
            torque_limit: 5.0,
            passive_friction: PASSIVE_FRICTION,
        }
    }
}

/// When the robot counts as fallen (the state latches until reset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FallConfig {
    /// Torso tilt from vertical beyond which it has fallen, rad.
    pub max_tilt: f64,
    /// Torso height above the ground below which it has fallen, m (standing is about 0.32 m).
    pub min_torso_height: f64,
}

impl Default for FallConfig {
    fn default() -> Self {
        FallConfig {
            max_tilt: 50.0_f64.to_radians(),
            min_torso_height: 0.20,
        }
    }
}

/// Everything that defines a simulation run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// The terrain.
    pub course: Course,
    /// Seeds every random draw.
    pub seed: u64,
    /// Sensor noise.
    pub noise: NoiseConfig,
    /// Pushes and actuation imperfections.
    pub disturbances: DisturbanceConfig,
    /// Coulomb friction coefficient between feet and ground.
    pub friction: f64,
    /// Physics step; must divide the 12 ms cycle. 4 ms (three steps per cycle) by default.
    pub timestep: Duration,
    /// Leg servo model.
    pub servo: ServoConfig,
    /// Fall detection.
    pub fall: FallConfig,
    /// The heading assist experiment: a yaw torque from the true world yaw (docs/sim.md, "Heading"); off
    /// by default, and any run with it on says so.
    #[serde(default)]
    pub heading_assist: HeadingAssist,
    /// Whether the shoulders and elbows are servoed joints or the arms are rigid on the torso.
    #[serde(default)]
    pub arms: ArmModel,
    /// rapier's solver substeps per physics step (its `num_solver_iterations`): each physics step is
    /// integrated in this many substeps of `timestep / solver_iterations`. Fewer are faster and softer.
    #[serde(default = "default_solver_iterations")]
    pub solver_iterations: u32,
    /// How the robot starts: standing (every run but the get-up's), or lying on its front or back.
    #[serde(default)]
    pub start: StartPose,
    /// Whether a loaded sole keeps its place on the ground against the solver's drift (static friction
    /// with memory, [`crate::stiction`]); on by default. Off reproduces the soles' creep of earlier runs.
    #[serde(default = "default_stiction")]
    pub stiction: bool,
    /// How often rapier rebuilds the robot's mass matrices (assembly, factorisation, the joint rows' unit
    /// solves) within a physics step: at its start, then after every this many substeps; the substeps in
    /// between reuse the last matrices, while their forces, Coriolis and gyroscopic terms are computed
    /// afresh. 1 is upstream, every substep; [`SimConfig::solver_iterations`] or more (the default, 4)
    /// once per physics step, unless the motion limit below asks for a rebuild earlier
    /// (`vendor/rapier3d/PATCHED.md` item 13, docs/sim.md "Speed"). Missing from a stored config, it takes
    /// the default.
    #[serde(default = "default_mass_matrix_interval")]
    pub mass_matrix_interval: u32,
    /// Within that interval, the mass matrices are rebuilt as soon as the robot has moved by more than
    /// this since the last rebuild: the sum over substeps of the substep's length times the largest
    /// generalized velocity (weighted as `mass_matrix_motion_weighted` says), rad or m (0: the interval
    /// only). Missing from a stored config, the default.
    #[serde(default = "default_mass_matrix_motion_limit")]
    pub mass_matrix_motion_limit: f64,
    /// Whether that motion weights each generalized velocity by the share of the robot's mass it moves
    /// (its link's subtree; 0 for the torso's translation, which changes neither matrix): a forearm's
    /// swing then counts a small fraction of the torso's rotation, so the walk keeps its matrices more
    /// often while the get-ups' whole-body swings still rebuild them. `true` by default
    /// (`vendor/rapier3d/PATCHED.md` item 17, docs/sim.md "Speed", fifth round); `false` takes the
    /// largest unweighted velocity (item 13). Missing from a stored config, the default.
    #[serde(default = "default_mass_matrix_motion_weighted")]
    pub mass_matrix_motion_weighted: bool,
    /// A rebuild of the mass matrices at which every generalized velocity is below this (rad/s or m/s)
    /// treats the gyroscopic and Coriolis forces explicitly until the next rebuild, as MuJoCo's Euler
    /// integrator does: one matrix is assembled and factored instead of two. At or above it, rapier's
    /// semi-implicit terms, which the get-ups' fast swings need at 4 substeps. 0: always semi-implicit
    /// (upstream). `vendor/rapier3d/PATCHED.md` item 15, docs/sim.md "Speed". Missing from a stored config,
    /// the default.
    #[serde(default = "default_explicit_velocity_rate")]
    pub explicit_velocity_rate: f64,
}

/// Once per physics step (at the default 4 substeps) with the motion limit below: a third fewer
/// instructions per cycle than every substep (upstream) for the walk, the same walk within millimetres
/// and the same get-up figures within one try; once per step without the limit saves 40 % but loses back
/// get-ups (docs/sim.md, "Speed").
const DEFAULT_MASS_MATRIX_INTERVAL: u32 = DEFAULT_SOLVER_ITERATIONS;

fn default_mass_matrix_interval() -> u32 {
    DEFAULT_MASS_MATRIX_INTERVAL
}

/// 3 mrad of the mass-weighted motion (`mass_matrix_motion_weighted`): the walk seldom moves that much
/// within a 4 ms step, the get-ups' fast swings do (docs/sim.md, "Speed": with item 13's unweighted
/// measure 0.01 lost back get-ups and 0.005 none; weighted, 0.003 loses none).
const DEFAULT_MASS_MATRIX_MOTION_LIMIT: f64 = 0.003;

fn default_mass_matrix_motion_weighted() -> bool {
    true
}

fn default_mass_matrix_motion_limit() -> f64 {
    DEFAULT_MASS_MATRIX_MOTION_LIMIT
}

/// 3 rad/s: the walk's joints stay below it almost always (the 2 s walk keeps 98 % of the saving of
/// always-explicit terms), the back get-up's fast swings go above it. Always explicit lost back get-ups
/// (15 of 20 laid, 14 of 20 pushed, against 19 and 20; at 8 substeps it lost none, so it is the coarse
/// substep, not the get-up); 3 rad/s loses none (docs/sim.md, "Speed", fifth round).
const DEFAULT_EXPLICIT_VELOCITY_RATE: f64 = 3.0;

fn default_explicit_velocity_rate() -> f64 {
    DEFAULT_EXPLICIT_VELOCITY_RATE
}

fn default_stiction() -> bool {
    true
}

/// rapier's default, and what every figure before the knob existed was measured with.
const DEFAULT_SOLVER_ITERATIONS: u32 = 4;

fn default_solver_iterations() -> u32 {
    DEFAULT_SOLVER_ITERATIONS
}

/// How the simulator builds the arms.
///
/// Rigid is the default because the actuated arms make a physics step about 2.3 times as costly (rapier's
/// multibody mass matrix grows with the square of the degrees of freedom; docs/sim.md, "Speed"), and
/// lockstep batch work (trials, terrain data, tests) walks with the arms hanging anyway. The simulators
/// that stand in for a robot in real time (the station's loopback simulator, `agent --body sim`,
/// `sim lola`) build [`ArmModel::Actuated`], so that fall protection's poses move real arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmModel {
    /// ShoulderPitch, ShoulderRoll, ElbowYaw and ElbowRoll on each side are multibody joints driven by
    /// the legs' servo model; WristYaw and the hand ride on the forearm.
    Actuated,
    /// Each arm is one rigid piece on the torso at the initial hanging pose. Arm commands are ignored
    /// and the arms report the hanging pose.
    #[default]
    Rigid,
}

impl std::fmt::Display for ArmModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ArmModel::Actuated => "actuated arms",
            ArmModel::Rigid => "rigid arms",
        })
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            course: Course::flat(),
            seed: 0,
            noise: NoiseConfig::default(),
            disturbances: DisturbanceConfig::default(),
            friction: 0.8,
            timestep: Duration::from_millis(4),
            servo: ServoConfig::default(),
            fall: FallConfig::default(),
            heading_assist: HeadingAssist::default(),
            arms: ArmModel::default(),
            solver_iterations: DEFAULT_SOLVER_ITERATIONS,
            start: StartPose::default(),
            stiction: true,
            mass_matrix_interval: DEFAULT_MASS_MATRIX_INTERVAL,
            mass_matrix_motion_limit: DEFAULT_MASS_MATRIX_MOTION_LIMIT,
            mass_matrix_motion_weighted: default_mass_matrix_motion_weighted(),
            explicit_velocity_rate: DEFAULT_EXPLICIT_VELOCITY_RATE,
        }
    }
}

/// How the simulated robot starts a run.
///
/// Lying starts are for the get-up motion (docs/experiments/getup.md): the robot is laid flat with its
/// legs straight and its arms along the body, a few millimetres above the ground, and the servos hold that
/// pose until the first command (as they hold the stand pose in a standing start). A pushed fall lands in
/// a less tidy pose; `sim/examples/getup.rs` can start from one of those too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPose {
    /// On its feet in the initial stand ([`nao::poses::INITIAL`]).
    #[default]
    Standing,
    /// Face down, the torso's front on the ground.
    LyingFront,
    /// Face up, on its back.
    LyingBack,
}

impl std::fmt::Display for StartPose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StartPose::Standing => "standing",
            StartPose::LyingFront => "lying on its front",
            StartPose::LyingBack => "lying on its back",
        })
    }
}

/// Why a simulation could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A numeric setting is negative, NaN or out of its range.
    #[error("simulator config field {field} = {value} is invalid: {reason}")]
    InvalidField {
        /// The field's path, e.g. `noise.gyroscope_noise`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// The timestep does not divide the 12 ms cycle.
    #[error(
        "simulator timestep {timestep:?} must be between 0.5 ms and 12 ms and divide the 12 ms LoLA cycle"
    )]
    InvalidTimestep {
        /// The timestep given.
        timestep: Duration,
    },
    /// The course string was rejected.
    #[error(transparent)]
    Course(#[from] CourseError),
}

fn check(field: &'static str, value: f64, low: f64, high: f64, reason: &'static str) -> Result<(), SimError> {
    if value.is_finite() && value >= low && value <= high {
        Ok(())
    } else {
        Err(SimError::InvalidField { field, value, reason })
    }
}

impl SimConfig {
    /// How many physics steps make one 12 ms cycle.
    pub fn substeps(&self) -> Result<u32, SimError> {
        let step = self.timestep.as_nanos();
        let cycle = CYCLE.as_nanos();
        if step < 500_000 || step > cycle || !cycle.is_multiple_of(step) {
            return Err(SimError::InvalidTimestep {
                timestep: self.timestep,
            });
        }
        u32::try_from(cycle / step).map_err(|_| SimError::InvalidTimestep {
            timestep: self.timestep,
        })
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SimError> {
        self.substeps()?;
        check(
            "solver_iterations",
            f64::from(self.solver_iterations),
            1.0,
            16.0,
            "must be a whole number from 1 to 16",
        )?;
        check(
            "mass_matrix_interval",
            f64::from(self.mass_matrix_interval),
            1.0,
            f64::from(u32::MAX),
            "must be at least 1 substep",
        )?;
        check(
            "mass_matrix_motion_limit",
            self.mass_matrix_motion_limit,
            0.0,
            1.0,
            "must be from 0 (off) to 1 (rad or m)",
        )?;
        check(
            "explicit_velocity_rate",
            self.explicit_velocity_rate,
            0.0,
            1000.0,
            "must be from 0 (never explicit) to 1000 (rad/s or m/s)",
        )?;
        const NONNEG: &str = "must be finite and not negative";
        let n = &self.noise;
        check(
            "noise.accelerometer_noise",
            n.accelerometer_noise,
            0.0,
            10.0,
            NONNEG,
        )?;
        check(
            "noise.accelerometer_bias",
            n.accelerometer_bias,
            0.0,
            10.0,
            NONNEG,
        )?;
        check(
            "noise.accelerometer_resolution",
            n.accelerometer_resolution,
            0.0,
            1.0,
            NONNEG,
        )?;
        check("noise.gyroscope_noise", n.gyroscope_noise, 0.0, 10.0, NONNEG)?;
        check("noise.gyroscope_bias", n.gyroscope_bias, 0.0, 10.0, NONNEG)?;
        check(
            "noise.gyroscope_resolution",
            n.gyroscope_resolution,
            0.0,
            1.0,
            NONNEG,
        )?;
        check("noise.joint_resolution", n.joint_resolution, 0.0, 0.1, NONNEG)?;
        check("noise.fsr_noise", n.fsr_noise, 0.0, 10.0, NONNEG)?;
        let d = &self.disturbances;
        check("disturbances.push_rate", d.push_rate, 0.0, 100.0, NONNEG)?;
        check("disturbances.push_impulse", d.push_impulse, 0.0, 100.0, NONNEG)?;
        check(
            "disturbances.push_duration",
            d.push_duration.as_secs_f64(),
            0.0,
            10.0,
            "must be at most 10 s",
        )?;
        check(
            "disturbances.actuation_noise",
            d.actuation_noise,
            0.0,
            0.5,
            NONNEG,
        )?;
        check("disturbances.backlash", d.backlash, 0.0, 0.5, NONNEG)?;
        check("friction", self.friction, 0.0, 10.0, NONNEG)?;
        let s = &self.servo;
        check("servo.stiffness", s.stiffness, 0.0, 1.0e5, NONNEG)?;
        check("servo.damping", s.damping, 0.0, 1.0e4, NONNEG)?;
        check("servo.torque_limit", s.torque_limit, 0.0, 100.0, NONNEG)?;
        let h = &self.heading_assist;
        check("heading_assist.stiffness", h.stiffness, 0.0, 1.0e3, NONNEG)?;
        check("heading_assist.damping", h.damping, 0.0, 1.0e3, NONNEG)?;
        check("heading_assist.torque_limit", h.torque_limit, 0.0, 100.0, NONNEG)?;
        check(
            "heading_assist.heading",
            h.heading,
            -std::f64::consts::PI,
            std::f64::consts::PI,
            "must be within −π..π rad",
        )?;
        check(
            "fall.max_tilt",
            self.fall.max_tilt,
            0.0,
            std::f64::consts::PI,
            "must be within 0..π rad",
        )?;
        check(
            "fall.min_torso_height",
            self.fall.min_torso_height,
            0.0,
            1.0,
            "must be within 0..1 m",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert_eq!(SimConfig::default().validate(), Ok(()));
        assert_eq!(SimConfig::default().substeps(), Ok(3));
        let mut config = SimConfig::default();
        config.noise.gyroscope_noise = f64::NAN;
        let message = config.validate().err().map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("noise.gyroscope_noise"), "{message}");
        let config = SimConfig {
            timestep: Duration::from_millis(5),
            ..SimConfig::default()
        };
        assert!(matches!(config.validate(), Err(SimError::InvalidTimestep { .. })));
        let config = SimConfig {
            friction: -1.0,
            ..SimConfig::default()
        };
        assert!(config.validate().is_err());
    }
}
