//! [`Simulation`]: the lockstep simulator. Each [`Simulation::step`] takes one LoLA actuation, advances
//! one 12 ms cycle and returns the LoLA-level sensors; [`Simulation::ground_truth`] reports what really
//! happened, kept apart so that no controller reads it by accident.

use std::time::Duration;

use protocol::sensors::{Battery, Fsr};
use protocol::{Actuation, BodySensors, Joints, RobotConfig};
use rapier3d::prelude::*;

use crate::body::{self, ARM_JOINT_COUNT, LEG_JOINT_COUNT, RobotHandles};
use crate::config::{CYCLE, SimConfig, SimError, StartPose};
use crate::course::{Course, Profile, SegmentKind};
use crate::disturbance::PushScheduler;
use crate::fsr::FsrAccumulator;
use crate::impact::{self, Impacts};
use crate::imu::ImuModel;
use crate::model;
use crate::random::Random;
use crate::servo::{self, ServoBank};
use crate::stiction::Stiction;
use crate::truth::{GroundTruth, TorsoPose};

const GRAVITY: f32 = 9.81;
/// Battery capacity, A·h (NAO V6).
const BATTERY_CAPACITY: f32 = 2.9;
/// Current drawn by the electronics besides the motors, A.
const ELECTRONICS_CURRENT: f32 = 1.2;
/// The share of the model's motor currents the battery sees. The model's servos draw several times a real
/// NAO's currents (about 19 A summed over the joints while walking, where a NAO's battery gives about
/// 60 minutes of active use from 2.9 A·h, docs/nao.md), so the drain is scaled to that published autonomy:
/// walking empties the battery in about 60 minutes, standing in about two hours.
const MOTOR_DRAIN_SHARE: f32 = 0.09;
/// What the sonars read with nothing in front, m.
const SONAR_NOTHING: f32 = 2.55;

/// Purposes of the independent random streams.
const STREAM_IMU: u64 = 1;
const STREAM_PUSHES: u64 = 2;
const STREAM_ACTUATION: u64 = 3;
const STREAM_SENSORS: u64 = 4;
/// The arms' actuation noise draws from their own stream, so the legs' draws are those of a rigid-arm run.
const STREAM_ARM_ACTUATION: u64 = 5;

/// The LoLA identification the simulator reports: canonical widths (20-character IDs, "6.0.0"
/// versions), so that the sensor message is exactly 896 bytes like a real V6's.
pub fn robot_config() -> RobotConfig {
    protocol::lola::simulator_robot_config()
}

/// How far above the ground a lying start puts the robot's lowest part, m.
const LYING_DROP: f32 = 0.003;

/// The pose a lying start holds until the first command: legs straight, arms along the body.
pub fn lying_pose() -> Joints<f32> {
    let mut pose = nao::poses::INITIAL;
    pose.legs = protocol::LegJoints::splat(0.0);
    pose.hip_yaw_pitch = 0.0;
    let arm = protocol::Arm {
        shoulder_pitch: 1.55,
        shoulder_roll: 0.1,
        ..nao::poses::INITIAL_LEFT_ARM
    };
    pose.left_arm = arm;
    pose.right_arm = nao::poses::mirror_arm(arm);
    pose
}

/// The actuation the servos hold from the start of a run until the first command, at full stiffness.
pub fn start_actuation(start: StartPose) -> Actuation {
    match start {
        StartPose::Standing => stand_actuation(),
        StartPose::LyingFront | StartPose::LyingBack => Actuation {
            position: lying_pose(),
            stiffness: Joints::splat(1.0),
        },
    }
}

/// The start pose at full stiffness ([`nao::poses::INITIAL`]: knees bent 0.8 rad, torso upright, soles
/// flat, arms hanging). This is also what the servos hold until the first command arrives.
pub fn stand_actuation() -> Actuation {
    Actuation {
        position: nao::poses::INITIAL,
        stiffness: Joints::splat(1.0),
    }
}

/// The rigid-body NAO on its course.
pub struct Simulation {
    config: SimConfig,
    substeps: u32,
    world: PhysicsWorld,
    robot: RobotHandles,
    profile: Profile,
    servos: ServoBank,
    arm_servos: ServoBank<ARM_JOINT_COUNT>,
    arm_limits: servo::ChainLimits<ARM_JOINT_COUNT>,
    imu: ImuModel,
    fsr: FsrAccumulator,
    pushes: PushScheduler,
    actuation_random: Random,
    arm_actuation_random: Random,
    sensor_random: Random,
    pending: Actuation,
    cycles: u64,
    fallen: bool,
    battery_charge: f32,
    /// An impulse from [`Simulation::push`] waiting for the next physics step, N·s.
    pending_impulse: Vector,
    impacts: Impacts,
    stiction: Stiction,
}

impl Simulation {
    /// Build the world and stand the robot on the start of the course.
    pub fn new(config: SimConfig) -> Result<Simulation, SimError> {
        config.validate()?;
        let substeps = config.substeps()?;
        let profile = config.course.profile();
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -GRAVITY),
            ..PhysicsWorld::default()
        };
        let parameters = &mut world.integration_parameters;
        parameters.dt = config.timestep.as_secs_f32();
        parameters.num_solver_iterations = config.solver_iterations as usize;
        // Without friction in the bias pass the feet creep and a standing robot turns (docs/experiments/rapier3d-prototype.md).
        parameters.friction_in_bias_pass = true;
        let friction = config.friction as f32;
        body::build_ground(&mut world, &profile, friction);

        let stand = start_actuation(config.start);
        let angles = servo::leg_chain(&stand.position);
        let arm_angles = servo::arm_chain(&stand.position);
        let slope = profile.slope_at(0.0) as f32;
        // Stand the robot perpendicular to the ground under it, soles flat on the surface; or lay it flat
        // (a quarter turn about the lateral axis: forward onto its front, backward onto its back).
        let turn = match config.start {
            StartPose::Standing => -slope,
            StartPose::LyingFront => std::f32::consts::FRAC_PI_2,
            StartPose::LyingBack => -std::f32::consts::FRAC_PI_2,
        };
        let root = Pose::from_parts(Vector::new(0.0, 0.0, 0.4), Rotation::from_rotation_y(turn));
        let robot = body::build_robot(&mut world, root, angles, arm_angles, friction, config.arms).ok_or(
            SimError::InvalidField {
                field: "robot",
                value: 0.0,
                reason: "rapier rejected the NAO's joint tree",
            },
        )?;
        let clearance = match config.start {
            StartPose::Standing => body::sole_clearance(&world, &robot, &profile),
            // Lying starts are for flat ground: the lowest part a few millimetres above it, so the robot
            // settles without a jolt.
            StartPose::LyingFront | StartPose::LyingBack => {
                body::lowest_point(&world) - LYING_DROP - profile.height_at(0.0) as f32
            }
        };
        body::translate_robot(&mut world, &robot, Vector::new(0.0, 0.0, -clearance));
        if config.stiction {
            Stiction::enable(&mut world, &robot);
        }
        if let Some((multibody, _)) = world.multibody_joints.get_mut(robot.multibody_joint) {
            multibody.set_mass_matrix_interval(config.mass_matrix_interval);
            multibody.set_mass_matrix_motion_limit(config.mass_matrix_motion_limit as f32);
            // Exact (the skipped kinematics would give the same poses and Jacobians), so always on;
            // `Simulation::set_skip_unchanged_forward_kinematics` turns it off for comparisons.
            multibody.set_skip_unchanged_forward_kinematics(true);
            multibody.set_explicit_velocity_rate(config.explicit_velocity_rate as f32);
            multibody.set_mass_matrix_motion_weighted(config.mass_matrix_motion_weighted);
        }

        let mut imu_random = Random::derive(config.seed, STREAM_IMU);
        let imu = ImuModel::new(&config.noise, &mut imu_random);
        Ok(Simulation {
            substeps,
            world,
            robot,
            profile,
            servos: ServoBank::new(angles),
            arm_servos: ServoBank::new(arm_angles),
            arm_limits: [body::arm_limits(0), body::arm_limits(1)],
            imu,
            fsr: FsrAccumulator::default(),
            pushes: PushScheduler::new(&config.disturbances, Random::derive(config.seed, STREAM_PUSHES)),
            actuation_random: Random::derive(config.seed, STREAM_ACTUATION),
            arm_actuation_random: Random::derive(config.seed, STREAM_ARM_ACTUATION),
            sensor_random: Random::derive(config.seed, STREAM_SENSORS),
            pending: stand,
            cycles: 0,
            fallen: false,
            battery_charge: 1.0,
            pending_impulse: Vector::ZERO,
            impacts: Impacts::default(),
            stiction: Stiction::default(),
            config,
        })
    }

    /// The configuration this run was built from.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated time since the start (or the last reset).
    pub fn time(&self) -> Duration {
        CYCLE * u32::try_from(self.cycles).unwrap_or(u32::MAX)
    }

    /// See [`robot_config`].
    pub fn robot_config() -> RobotConfig {
        robot_config()
    }

    /// Advance one 12 ms LoLA cycle. The servos execute the *previous* call's actuation (one cycle of
    /// command delay, like LoLA); `actuation` takes effect on the next call. NaN targets are ignored and
    /// targets are clamped to the joint limits.
    pub fn step(&mut self, actuation: &Actuation) -> BodySensors {
        let next = servo::sanitize(actuation, &self.pending);
        let applied = std::mem::replace(&mut self.pending, next);
        let leg_limits = [body::leg_limits(0), body::leg_limits(1)];
        self.servos.begin_cycle(
            servo::leg_chain(&applied.position),
            servo::leg_chain(&applied.stiffness),
            &leg_limits,
            &self.config.disturbances,
            &mut self.actuation_random,
        );
        let arms = self.robot.arms.is_some();
        if arms {
            self.arm_servos.begin_cycle(
                servo::arm_chain(&applied.position),
                servo::arm_chain(&applied.stiffness),
                &self.arm_limits,
                &self.config.disturbances,
                &mut self.arm_actuation_random,
            );
        }

        let cycle_seconds = CYCLE.as_secs_f32();
        let dt = self.config.timestep.as_secs_f32();
        let velocity_before = self.imu_velocity();
        let (_, _, momentum_before) = self.mass_state();
        let mut rate_sum = Vector::ZERO;
        for step in 1..=self.substeps {
            let joints = body::read_joints(&self.world, &self.robot);
            let commands =
                self.servos
                    .motor_commands(step, self.substeps, cycle_seconds, &joints, &self.config.servo);
            body::drive_joints(&mut self.world, &self.robot, &commands);
            if arms {
                let arm_joints = body::read_arm_joints(&self.world, &self.robot);
                let arm_commands = self.arm_servos.motor_commands(
                    step,
                    self.substeps,
                    cycle_seconds,
                    &arm_joints,
                    &self.config.servo,
                );
                body::drive_arm_joints(&mut self.world, &self.robot, &arm_commands);
            }
            let time = self.cycles as f64 * CYCLE.as_secs_f64() + f64::from(step - 1) * f64::from(dt);
            let push = self
                .pushes
                .force_for_step(time, f64::from(dt), &self.config.disturbances);
            // Multibody links take external forces, not velocity changes, so an impulse is applied as
            // its force over one physics step.
            let impulse_force = std::mem::replace(&mut self.pending_impulse, Vector::ZERO) / dt;
            if let Some(torso) = self.world.bodies.get_mut(self.robot.torso) {
                torso.reset_forces(false);
                let random_force = push.map_or(Vector::ZERO, |[x, y, z]| {
                    Vector::new(x as f32, y as f32, z as f32)
                });
                let force = random_force + impulse_force;
                if force != Vector::ZERO {
                    torso.add_force(force, true);
                }
                torso.reset_torques(false);
                let yaw = TorsoPose::from_pose(torso.position()).yaw;
                let yaw_torque = self
                    .config
                    .heading_assist
                    .torque(yaw, f64::from(torso.angvel().z));
                if yaw_torque != 0.0 {
                    torso.add_torque(Vector::new(0.0, 0.0, yaw_torque as f32), true);
                }
            }
            let speeds = impact::part_speeds(&self.world, &self.robot);
            let rotation_before = self.torso_rotation();
            if self.config.stiction {
                let hooks = self.stiction.prepare(&self.world, &self.robot);
                self.world.step_with_events(&hooks, &());
            } else {
                self.world.step();
            }
            impact::record(
                &self.world,
                &self.robot,
                speeds,
                time + f64::from(dt),
                &mut self.impacts,
            );
            self.fsr.accumulate(&self.world, &self.robot, dt);
            rate_sum += Self::body_rate_between(rotation_before, self.torso_rotation(), dt);
        }
        self.cycles += 1;
        let mean_rate = rate_sum / self.substeps as f32;
        let velocity_after = self.imu_velocity();
        let (mass, centre_of_mass, momentum_after) = self.mass_state();
        // The ground's total push on the robot from its momentum balance: exact, unlike the solver's
        // per-contact impulses, which also carry the penetration-correction pass.
        let ground_force =
            (momentum_after - momentum_before) / cycle_seconds - Vector::new(0.0, 0.0, -GRAVITY) * mass;
        let slope = self.profile.slope_at(f64::from(centre_of_mass.x)) as f32;
        let normal = Vector::new(-slope.sin(), 0.0, slope.cos());
        let normal_force = ground_force.dot(normal).max(0.0);
        let sensors = self.read_sensors(&applied, velocity_before, velocity_after, mean_rate, normal_force);
        self.update_fall();
        sensors
    }

    fn imu_velocity(&self) -> Vector {
        self.world
            .bodies
            .get(self.robot.torso)
            .map_or(Vector::ZERO, |torso| {
                torso.velocity_at_point(torso.position().transform_point(model::IMU_POSITION))
            })
    }

    /// The torso's orientation in the world.
    fn torso_rotation(&self) -> Rotation {
        self.world
            .bodies
            .get(self.robot.torso)
            .map_or(Rotation::IDENTITY, |torso| torso.position().rotation)
    }

    /// The mean angular velocity in the body's own frame that turns `before` into `after` in `dt`
    /// seconds, rad/s: the rotation the step really made, which is what a gyroscope integrates. rapier's
    /// reported velocity is not that: each step moves the bodies with the velocities of its
    /// penetration-correcting solve and then reports the velocities of a second solve without that
    /// correction, so a walking torso's turn from the correction never shows in its velocity (0.001 rad/s
    /// over a straight walk, `session/tests/steering.rs::heading_error_budget`).
    fn body_rate_between(before: Rotation, after: Rotation, dt: f32) -> Vector {
        if dt > 0.0 {
            (before.inverse() * after).to_scaled_axis() / dt
        } else {
            Vector::ZERO
        }
    }

    /// `gyroscope`: the torso's body-frame rate averaged over the cycle's physics steps (from the rotation
    /// each step made, [`Simulation::body_rate_between`]), as a band-limited gyroscope reports it
    /// (docs/sim.md, "Sensors"); an instantaneous sample would alias the servos' within-cycle vibration
    /// into the reading.
    fn read_sensors(
        &mut self,
        applied: &Actuation,
        velocity_before: Vector,
        velocity_after: Vector,
        gyroscope: Vector,
        normal_force: f32,
    ) -> BodySensors {
        let cycle_seconds = CYCLE.as_secs_f32();
        let rotation = self
            .world
            .bodies
            .get(self.robot.torso)
            .map_or(Rotation::IDENTITY, |torso| *torso.rotation());
        let acceleration = (velocity_after - velocity_before) / cycle_seconds;
        let gravity = Vector::new(0.0, 0.0, -GRAVITY);
        let inverse = rotation.inverse();
        let accelerometer = inverse * (gravity - acceleration);
        let imu = self.imu.measure(
            [accelerometer.x, accelerometer.y, accelerometer.z].map(f64::from),
            [gyroscope.x, gyroscope.y, gyroscope.z].map(f64::from),
            CYCLE.as_secs_f64(),
            &self.config.noise,
            &mut self.sensor_random,
        );

        let joints = body::read_joints(&self.world, &self.robot);
        let resolution = self.config.noise.joint_resolution as f32;
        let quantize = |angle: f32| {
            if resolution > 0.0 {
                (angle / resolution).round() * resolution
            } else {
                angle
            }
        };
        let (leg_currents, leg_temperatures) = self.servos.end_cycle(cycle_seconds);
        let mut position = stand_actuation().position;
        let mut current = applied
            .stiffness
            .map(|s| if s > 0.0 { servo::IDLE_CURRENT } else { 0.0 });
        let mut temperature = Joints::splat(servo::AMBIENT_TEMPERATURE + 5.0);
        position.head_yaw = 0.0;
        position.head_pitch = 0.0;
        position.hip_yaw_pitch = quantize(joints[0][0].angle);
        current.hip_yaw_pitch = leg_currents[0][0] + leg_currents[1][0];
        temperature.hip_yaw_pitch = leg_temperatures[0][0].max(leg_temperatures[1][0]);
        for (side, leg) in [&mut position.legs.left, &mut position.legs.right]
            .into_iter()
            .enumerate()
        {
            let angles: [f32; LEG_JOINT_COUNT] = std::array::from_fn(|i| quantize(joints[side][i].angle));
            *leg = protocol::Leg::from_array([angles[1], angles[2], angles[3], angles[4], angles[5]]);
        }
        for (side, leg) in [&mut current.legs.left, &mut current.legs.right]
            .into_iter()
            .enumerate()
        {
            let c = leg_currents[side];
            *leg = protocol::Leg::from_array([c[1], c[2], c[3], c[4], c[5]]);
        }
        for (side, leg) in [&mut temperature.legs.left, &mut temperature.legs.right]
            .into_iter()
            .enumerate()
        {
            let t = leg_temperatures[side];
            *leg = protocol::Leg::from_array([t[1], t[2], t[3], t[4], t[5]]);
        }
        if self.robot.arms.is_some() {
            let arm_joints = body::read_arm_joints(&self.world, &self.robot);
            let (arm_currents, arm_temperatures) = self.arm_servos.end_cycle(cycle_seconds);
            let arms = [
                (
                    &mut position.left_arm,
                    &mut current.left_arm,
                    &mut temperature.left_arm,
                ),
                (
                    &mut position.right_arm,
                    &mut current.right_arm,
                    &mut temperature.right_arm,
                ),
            ];
            for (side, (angle, amperes, celsius)) in arms.into_iter().enumerate() {
                let [a, b, c, d] = arm_joints[side].map(|joint| quantize(joint.angle));
                (
                    angle.shoulder_pitch,
                    angle.shoulder_roll,
                    angle.elbow_yaw,
                    angle.elbow_roll,
                ) = (a, b, c, d);
                let [a, b, c, d] = arm_currents[side];
                (
                    amperes.shoulder_pitch,
                    amperes.shoulder_roll,
                    amperes.elbow_yaw,
                    amperes.elbow_roll,
                ) = (a, b, c, d);
                let [a, b, c, d] = arm_temperatures[side];
                (
                    celsius.shoulder_pitch,
                    celsius.shoulder_roll,
                    celsius.elbow_yaw,
                    celsius.elbow_roll,
                ) = (a, b, c, d);
            }
        }
        let status = temperature.map(servo::status_from_temperature);
        let fsr: Fsr = self
            .fsr
            .take(normal_force, &self.config.noise, &mut self.sensor_random);

        let total_current: f32 =
            MOTOR_DRAIN_SHARE * current.to_lola_array().iter().sum::<f32>() + ELECTRONICS_CURRENT;
        self.battery_charge =
            (self.battery_charge - total_current * cycle_seconds / (BATTERY_CAPACITY * 3600.0)).max(0.0);
        BodySensors {
            imu,
            position,
            stiffness: applied.stiffness,
            current,
            temperature,
            status,
            fsr,
            battery: Battery {
                charge: self.battery_charge,
                status: 0.0,
                current: -total_current,
                temperature: servo::AMBIENT_TEMPERATURE + 5.0,
            },
            touch: [0.0; 14],
            sonar: [SONAR_NOTHING; 2],
        }
    }

    fn robot_handles(&self) -> impl Iterator<Item = RigidBodyHandle> + '_ {
        let simulated = body::FIRST_SIMULATED_JOINT;
        std::iter::once(self.robot.torso)
            .chain(
                self.robot
                    .legs
                    .iter()
                    .flat_map(move |leg| leg.bodies[simulated..].iter().copied()),
            )
            .chain(self.robot.arms.iter().flatten().flat_map(|arm| arm.bodies))
    }

    /// Total mass (kg), mass-weighted centre of mass (m) and linear momentum (kg·m/s) of the robot.
    fn mass_state(&self) -> (f32, Vector, Vector) {
        let (mut mass, mut moment, mut momentum) = (0.0, Vector::ZERO, Vector::ZERO);
        for handle in self.robot_handles() {
            if let Some(body) = self.world.bodies.get(handle) {
                mass += body.mass();
                moment += body.center_of_mass() * body.mass();
                momentum += body.linvel() * body.mass();
            }
        }
        (mass, moment / mass.max(1e-6), momentum)
    }

    fn torso_pose(&self) -> TorsoPose {
        let pose = self
            .world
            .bodies
            .get(self.robot.torso)
            .map_or(Pose::IDENTITY, |torso| *torso.position());
        TorsoPose::from_pose(&pose)
    }

    fn update_fall(&mut self) {
        if self.fallen {
            return;
        }
        let torso = self.torso_pose();
        let height = torso.position[2] - self.profile.height_at(torso.position[0]);
        self.fallen = torso.tilt() > self.config.fall.max_tilt || height < self.config.fall.min_torso_height;
    }

    /// What really happened: time, progress along the course, the terrain under the robot, the true
    /// torso pose and whether it has fallen. Not a sensor: controllers must not read it.
    pub fn ground_truth(&self) -> GroundTruth {
        let torso = self.torso_pose();
        let x = torso.position[0];
        let piece = self.profile.piece_at(x);
        let segment_kind = self
            .config
            .course
            .segments()
            .get(piece.segment)
            .map_or(SegmentKind::Flat, |segment| segment.kind);
        let (_, centre_of_mass, _) = self.mass_state();
        GroundTruth {
            centre_of_mass: [centre_of_mass.x, centre_of_mass.y, centre_of_mass.z].map(f64::from),
            time: self.time(),
            distance: self.profile.distance_at(x),
            segment: piece.segment,
            segment_kind,
            slope: piece.slope,
            torso_height: torso.position[2] - piece.height_at(x),
            torso,
            fallen: self.fallen,
            pushes: self.pushes.count(),
            last_push: self.pushes.last(),
            feet: crate::feet::feet_truth(&self.world, &self.robot, &self.profile, &self.config.course),
        }
    }

    /// When the head, torso and arms first touched the ground and how fast (ground truth).
    pub fn impacts(&self) -> Impacts {
        self.impacts
    }

    /// The largest torque each arm motor (ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll; left then
    /// right) applied since the last call, N·m; zero with rigid arms.
    pub fn take_peak_arm_torques(&mut self) -> [[f32; ARM_JOINT_COUNT]; 2] {
        self.arm_servos.take_peak_torques()
    }

    /// How far the whole-body centre of mass lies ahead (+) of the midpoint between the two sole centres,
    /// along the world x axis (the course's direction), m. Each sole reaches
    /// `nao::dimensions::FOOT_BOX.half_length` (times the slope's cosine) either side of its centre, so this
    /// tells how much of the support polygon is left before the robot tips. Ground truth, like
    /// [`Simulation::ground_truth`]: not a sensor.
    pub fn centre_of_mass_over_soles(&self) -> f64 {
        let (_, centre_of_mass, _) = self.mass_state();
        let half = model::FOOT_HALF_EXTENTS;
        let centre = model::FOOT_BOX_CENTRE;
        let mut sum = 0.0;
        for (side, leg) in self.robot.legs.iter().enumerate() {
            let side_sign = if side == 0 { 1.0 } else { -1.0 };
            if let Some(foot) = self.world.bodies.get(leg.bodies[LEG_JOINT_COUNT - 1]) {
                let sole = Vector::new(centre.x, centre.y * side_sign, centre.z - half.z);
                sum += foot.position().transform_point(sole).x;
            }
        }
        f64::from(centre_of_mass.x - sum / 2.0)
    }

    /// The feet's true poses in the world (left, right), the foot frame as [`TorsoPose`] decomposes it.
    /// Ground truth, like [`Simulation::ground_truth`]: not a sensor. Used to tell a robot turning on
    /// its soles (both feet turn) from one turning in its legs (`sim/examples/creep.rs`).
    pub fn foot_poses(&self) -> [TorsoPose; 2] {
        let mut poses = [TorsoPose::default(); 2];
        for (pose, leg) in poses.iter_mut().zip(self.robot.legs.iter()) {
            if let Some(foot) = self.world.bodies.get(leg.bodies[LEG_JOINT_COUNT - 1]) {
                *pose = TorsoPose::from_pose(foot.position());
            }
        }
        poses
    }

    /// Start the run again from the start pose, with the same seed: the same inputs replay exactly.
    pub fn reset(&mut self) {
        if let Ok(fresh) = Simulation::new(self.config.clone()) {
            let dense = self.dense_mass_matrix();
            let tree = self.tree_factorisation();
            let interval = self.mass_matrix_interval();
            let motion_limit = self.mass_matrix_motion_limit();
            let skip_fk = self.skip_unchanged_forward_kinematics();
            let explicit_rate = self.explicit_velocity_rate();
            let weighted = self.mass_matrix_motion_weighted();
            *self = fresh;
            self.set_dense_mass_matrix(dense);
            self.set_tree_factorisation(tree);
            self.set_mass_matrix_interval(interval);
            self.set_mass_matrix_motion_limit(motion_limit);
            self.set_skip_unchanged_forward_kinematics(skip_fk);
            self.set_explicit_velocity_rate(explicit_rate);
            self.set_mass_matrix_motion_weighted(weighted);
        }
    }

    /// Selects how rapier assembles the robot's mass matrix every substep: the upstream dense sum over
    /// full Jacobians (`true`) or the patched sparse one on each link's ancestor columns (`false`, the
    /// default), which gives the same matrices faster (`vendor/rapier3d/PATCHED.md`). For the tests and
    /// speed measurements that run both side by side; kept across [`Simulation::reset`].
    pub fn set_dense_mass_matrix(&mut self, dense: bool) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_dense_mass_matrix(dense);
        }
    }

    /// Whether the robot's mass matrix is assembled by the dense path ([`Simulation::set_dense_mass_matrix`]).
    pub fn dense_mass_matrix(&self) -> bool {
        self.multibody()
            .is_some_and(|(multibody, _)| multibody.dense_mass_matrix())
    }

    /// Selects how rapier factors the sparse assembly's mass matrices every substep: the patched
    /// tree-sparse factorisation (`true`, the default: no fill-in, no pivoting, falls back to the LU on a
    /// small pivot) or upstream's dense LU with partial pivoting (`false`, which with the sparse assembly
    /// is bit for bit the upstream simulation). The two agree to rounding (`vendor/rapier3d/PATCHED.md`).
    /// The dense assembly ([`Simulation::set_dense_mass_matrix`]) always factors with the LU. Kept across
    /// [`Simulation::reset`].
    pub fn set_tree_factorisation(&mut self, tree: bool) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_tree_factorisation(tree);
        }
    }

    /// Whether the tree factorisation is selected ([`Simulation::set_tree_factorisation`]).
    pub fn tree_factorisation(&self) -> bool {
        self.multibody()
            .is_some_and(|(multibody, _)| multibody.tree_factorisation())
    }

    /// Selects how often rapier rebuilds the robot's mass matrices (assembly, factorisation, the joint
    /// rows' cached unit solves) within a physics step: at its start, then after every `interval`
    /// substeps (1: every substep, upstream; the substep count or more: once per physics step). The
    /// substeps' forces, Coriolis and gyroscopic terms are computed afresh either way
    /// (`vendor/rapier3d/PATCHED.md`, item 13). Starts as [`SimConfig::mass_matrix_interval`] says; kept
    /// across [`Simulation::reset`].
    pub fn set_mass_matrix_interval(&mut self, interval: u32) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_mass_matrix_interval(interval);
        }
    }

    /// Within the interval ([`Simulation::set_mass_matrix_interval`]), rebuild the mass matrices as soon as
    /// the robot has moved by more than `limit` since the last rebuild: the sum over substeps of the
    /// substep's length times the largest generalized velocity (rad or m); 0 turns it off. Starts as
    /// [`SimConfig::mass_matrix_motion_limit`] says; kept across [`Simulation::reset`].
    pub fn set_mass_matrix_motion_limit(&mut self, limit: f64) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_mass_matrix_motion_limit(limit as f32);
        }
    }

    /// The motion that makes a rebuild due early ([`Simulation::set_mass_matrix_motion_limit`]).
    pub fn mass_matrix_motion_limit(&self) -> f64 {
        self.multibody().map_or(0.0, |(multibody, _)| {
            f64::from(multibody.mass_matrix_motion_limit())
        })
    }

    /// Whether the motion of [`Simulation::set_mass_matrix_motion_limit`] weights each generalized
    /// velocity by the share of the robot's mass it moves (`true`; 0 for the torso's translation, which
    /// changes neither matrix; `vendor/rapier3d/PATCHED.md` item 17) or takes the largest unweighted one
    /// (`false`, item 13). Starts as [`SimConfig::mass_matrix_motion_weighted`] says; kept across
    /// [`Simulation::reset`].
    pub fn set_mass_matrix_motion_weighted(&mut self, weighted: bool) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_mass_matrix_motion_weighted(weighted);
        }
    }

    /// Whether the motion measure is weighted by the mass moved
    /// ([`Simulation::set_mass_matrix_motion_weighted`]).
    pub fn mass_matrix_motion_weighted(&self) -> bool {
        self.multibody()
            .is_some_and(|(multibody, _)| multibody.mass_matrix_motion_weighted())
    }

    /// Below this fastest generalized velocity (rad/s or m/s) at a rebuild of the mass matrices, the
    /// gyroscopic and Coriolis forces are treated explicitly until the next rebuild; 0 never
    /// (`vendor/rapier3d/PATCHED.md` item 15). Starts as [`SimConfig::explicit_velocity_rate`] says; kept
    /// across [`Simulation::reset`].
    pub fn set_explicit_velocity_rate(&mut self, rate: f64) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_explicit_velocity_rate(rate as f32);
        }
    }

    /// The rate below which the velocity terms are explicit ([`Simulation::set_explicit_velocity_rate`]).
    pub fn explicit_velocity_rate(&self) -> f64 {
        self.multibody().map_or(0.0, |(multibody, _)| {
            f64::from(multibody.explicit_velocity_rate())
        })
    }

    /// Whether rapier may skip a physics step's first forward kinematics (run for user changes) when
    /// nothing it reads changed since the previous step's last substep (`true`, the default: the same
    /// poses and body Jacobians, bit for bit, `vendor/rapier3d/PATCHED.md` item 14) or runs it every
    /// step (`false`, upstream). Kept across [`Simulation::reset`].
    pub fn set_skip_unchanged_forward_kinematics(&mut self, skip: bool) {
        if let Some(multibody) = self.multibody_mut() {
            multibody.set_skip_unchanged_forward_kinematics(skip);
        }
    }

    /// Whether the step's first forward kinematics may be skipped
    /// ([`Simulation::set_skip_unchanged_forward_kinematics`]).
    pub fn skip_unchanged_forward_kinematics(&self) -> bool {
        self.multibody()
            .is_some_and(|(multibody, _)| multibody.skip_unchanged_forward_kinematics())
    }

    /// The substeps between two rebuilds of the mass matrices ([`Simulation::set_mass_matrix_interval`]).
    pub fn mass_matrix_interval(&self) -> u32 {
        self.multibody()
            .map_or(1, |(multibody, _)| multibody.mass_matrix_interval())
    }

    /// The robot's multibody and the world's rigid bodies, read only: for tests that compare what rapier
    /// computes from them (a clone of the multibody can be re-assembled with either path).
    pub fn multibody(&self) -> Option<(&Multibody, &RigidBodySet)> {
        let (multibody, _) = self.world.multibody_joints.get(self.robot.multibody_joint)?;
        Some((multibody, &self.world.bodies))
    }

    /// The robot's multibody, to select its mass-matrix paths.
    fn multibody_mut(&mut self) -> Option<&mut Multibody> {
        let (multibody, _) = self.world.multibody_joints.get_mut(self.robot.multibody_joint)?;
        Some(multibody)
    }

    /// Start again with another seed (new noise biases, pushes and actuation noise).
    pub fn reset_with_seed(&mut self, seed: u64) {
        self.config.seed = seed;
        self.reset();
    }

    /// Push the torso's centre of mass with an impulse (N·s, world frame), delivered during the first
    /// physics step of the next cycle. Non-finite components are ignored.
    pub fn push(&mut self, impulse_newton_seconds: [f64; 3]) {
        if !impulse_newton_seconds.iter().all(|v| v.is_finite()) {
            return;
        }
        let [x, y, z] = impulse_newton_seconds.map(|v| v as f32);
        self.pending_impulse += Vector::new(x, y, z);
    }

    /// Replace the terrain and restart the run on it.
    pub fn set_course(&mut self, course: Course) {
        self.config.course = course;
        self.reset();
    }

    /// Stand the robot up again at the start of the course, keeping what a real robot keeps when it is
    /// put back on its feet: its battery charge and motor temperatures. The position, the clock, the
    /// pushes and the noise start again (as in [`Simulation::reset`]).
    pub fn restart_robot(&mut self) {
        let charge = self.battery_charge;
        let temperatures = self.servos.temperatures();
        self.reset();
        self.battery_charge = charge;
        self.servos.set_temperatures(temperatures);
    }

    /// Replace the terrain and stand the robot at its start, keeping battery and motor temperatures
    /// ([`Simulation::restart_robot`]).
    pub fn change_course(&mut self, course: Course) {
        self.config.course = course;
        self.restart_robot();
    }
}
