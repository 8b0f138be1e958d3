//! The executor on a virtual clock, fed by a stand-in body: handshake, failsafes, latches, corrections.

use super::*;
use protocol::{BatteryLevel, HeatLevel, JointId};

const CYCLE: Duration = Duration::from_millis(12);

fn gait() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        // The paper's Table 2 gait: slow enough that any test machine keeps up.
        parameters: control::gait::parameters::paper_parameters(),
    }
}

struct Rig {
    executor: Executor,
    sensors: BodySensors,
    now: Duration,
    next_id: u64,
    last: Option<CycleOutput>,
    events: Vec<AgentEvent>,
}

impl Rig {
    fn new() -> Self {
        Rig::with_config(ExecutorConfig::default())
    }

    fn with_config(config: ExecutorConfig) -> Self {
        let mut executor = Executor::new(config);
        let hello = executor.hello().clone();
        assert!(matches!(
            executor.handle_message(Duration::ZERO, StationMessage::Hello(hello)),
            AgentMessage::Hello(_)
        ));
        Rig {
            executor,
            sensors: BodySensors::default(),
            now: Duration::ZERO,
            next_id: 1,
            last: None,
            events: Vec::new(),
        }
    }

    fn command(&mut self, command: Command) -> Reply {
        self.command_expiring(command, CommandEnvelope::NEVER_EXPIRES)
    }

    fn command_expiring(&mut self, command: Command, expires_at_robot_ns: u64) -> Reply {
        let id = self.next_id;
        self.next_id += 1;
        let message = StationMessage::Command(CommandEnvelope {
            id,
            command,
            expires_at_robot_ns,
        });
        match self.executor.handle_message(self.now, message) {
            AgentMessage::Reply(reply) => reply,
            other => panic!("unexpected {other:?}"),
        }
    }

    /// Run for `duration`, sending heartbeats and/or zero corrections every 96 ms.
    fn run(&mut self, duration: Duration, heartbeats: bool, setpoints: bool) {
        let end = self.now + duration;
        let mut sequence = self.now.as_millis() as u64;
        while self.now < end {
            if self.now.as_millis() % 96 < 12 {
                sequence += 1;
                if heartbeats {
                    self.executor.handle_datagram(
                        self.now,
                        StationDatagram::Heartbeat {
                            sequence,
                            station_time_ns: 0,
                        },
                    );
                }
                if setpoints {
                    let datagram = StationDatagram::Correction {
                        sequence,
                        correction: HipCorrection::default(),
                        valid_for_ms: 200,
                    };
                    self.executor.handle_datagram(self.now, datagram);
                }
            }
            let output = self.executor.cycle(self.now, &self.sensors);
            // Stand-in body: the joints follow the targets with a first-order lag.
            self.sensors.position = self
                .sensors
                .position
                .zip_with(output.actuation.position, |_, measured, target| {
                    measured + (target - measured) * 0.3
                });
            self.sensors.stiffness = output.actuation.stiffness;
            self.events.extend(output.events.iter().cloned());
            self.last = Some(output);
            self.now += CYCLE;
        }
    }

    fn state(&self) -> AgentState {
        self.last
            .as_ref()
            .map(|output| output.frame.agent)
            .unwrap_or_default()
    }

    fn stiffness_sum(&self) -> f32 {
        self.last.as_ref().map_or(0.0, |output| {
            output.actuation.stiffness.to_lola_array().iter().sum()
        })
    }
}

fn acked(reply: Reply) -> bool {
    matches!(reply, Reply::Ack { .. })
}

#[test]
fn nothing_is_accepted_before_the_handshake() {
    let mut executor = Executor::new(ExecutorConfig::default());
    let reply = executor.handle_message(
        Duration::ZERO,
        StationMessage::Command(CommandEnvelope {
            id: 1,
            command: Command::Arm,
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        }),
    );
    assert_eq!(
        reply,
        AgentMessage::Reply(Reply::Nack {
            id: 1,
            reason: NackReason::HandshakeRequired
        })
    );
    let datagram = StationDatagram::Correction {
        sequence: 1,
        correction: HipCorrection::default(),
        valid_for_ms: 100,
    };
    assert_eq!(executor.handle_datagram(Duration::ZERO, datagram), None);
    assert_eq!(executor.counters().rejected_corrections, 1);
    assert_eq!(executor.state().arm, ArmState::Disarmed);
}

#[test]
fn silence_stops_the_walk_then_seats_and_relaxes_and_nothing_resumes_until_arm() {
    let mut rig = Rig::new();
    assert!(acked(rig.command(Command::Arm)));
    rig.run(Duration::from_secs(2), true, true);
    assert!(acked(rig.command(Command::SetWalkProgram(gait()))));
    rig.run(Duration::from_secs(2), true, true);
    assert_eq!(rig.state().program, ProgramKind::Gait);
    assert_eq!(rig.state().watchdog, WatchdogState::Nominal);

    // The station dies: no heartbeats, no setpoints.
    let died = rig.now;
    let mut stopped_at = None;
    let mut seated_at = None;
    while rig.now < died + Duration::from_secs(4) {
        rig.run(CYCLE, false, false);
        if stopped_at.is_none() && rig.state().program != ProgramKind::Gait {
            stopped_at = Some(rig.now - died);
        }
        if seated_at.is_none() && rig.state().watchdog == WatchdogState::Seated && rig.stiffness_sum() == 0.0
        {
            seated_at = Some(rig.now - died);
        }
    }
    assert!(
        stopped_at.expect("stopped") <= Duration::from_millis(550),
        "{stopped_at:?}"
    );
    assert!(
        seated_at.expect("seated") <= Duration::from_secs(3),
        "{seated_at:?}"
    );
    let knee = rig.sensors.position.legs.left.knee_pitch;
    assert!(
        (knee - sit_pose().legs.left.knee_pitch).abs() < 0.05,
        "not seated: knee {knee}"
    );

    // The station is back: still in fallback, motion refused until Arm.
    rig.executor.connection_opened();
    let hello = rig.executor.hello().clone();
    rig.executor.handle_message(rig.now, StationMessage::Hello(hello));
    rig.next_id = 1;
    rig.run(Duration::from_secs(2), true, true);
    assert_eq!(rig.state().watchdog, WatchdogState::Seated);
    assert_eq!(rig.stiffness_sum(), 0.0);
    assert!(matches!(
        rig.command(Command::SetWalkProgram(gait())),
        Reply::Nack {
            reason: NackReason::NotArmed,
            ..
        }
    ));
    assert!(acked(rig.command(Command::Arm)));
    rig.run(Duration::from_secs(2), true, true);
    assert_eq!(rig.state().watchdog, WatchdogState::Nominal);
    assert_eq!(rig.state().program, ProgramKind::Stand);
    assert!(rig.stiffness_sum() > 0.0);
}

#[test]
fn replayed_identifiers_are_refused_and_change_nothing() {
    let mut rig = Rig::new();
    assert!(acked(rig.command(Command::Arm)));
    rig.next_id = 1;
    assert!(matches!(
        rig.command(Command::Disarm),
        Reply::Nack {
            reason: NackReason::StaleIdentifier { last: 1 },
            ..
        }
    ));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().arm, ArmState::Armed);
}

#[test]
fn a_late_command_is_refused_but_a_late_stop_still_runs() {
    let mut rig = Rig::new();
    rig.run(Duration::from_millis(600), true, true);
    let now_ns = rig.now.as_nanos() as u64;
    assert!(acked(rig.command_expiring(Command::Arm, now_ns)));
    assert!(acked(rig.command(Command::Disarm)));
    let late = rig.command_expiring(Command::Arm, now_ns - 1);
    assert!(
        matches!(
            late,
            Reply::Nack {
                reason: NackReason::Expired {
                    expires_at_robot_ns,
                    robot_time_ns,
                },
                ..
            } if expires_at_robot_ns == now_ns - 1 && robot_time_ns == now_ns
        ),
        "{late:?}"
    );
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().arm, ArmState::Disarmed);
    assert_eq!(rig.executor.counters().expired_commands, 1);
    // Stopping can only make the robot safer, so it runs however late it arrives.
    assert!(acked(rig.command_expiring(Command::EmergencyStop, 0)));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().arm, ArmState::EmergencyStopped);
    assert!(acked(rig.command_expiring(Command::Disarm, 0)));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().arm, ArmState::Disarmed);
}

#[test]
fn emergency_stop_latches_into_a_stand_until_disarm() {
    let mut rig = Rig::new();
    rig.command(Command::Arm);
    rig.command(Command::SetWalkProgram(gait()));
    rig.run(Duration::from_millis(500), true, true);
    assert!(acked(rig.command(Command::EmergencyStop)));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().arm, ArmState::EmergencyStopped);
    assert_eq!(rig.state().program, ProgramKind::Stand);
    assert!(matches!(
        rig.command(Command::Arm),
        Reply::Nack {
            reason: NackReason::EmergencyStopLatched,
            ..
        }
    ));
    assert!(matches!(
        rig.command(Command::SetWalkProgram(gait())),
        Reply::Nack {
            reason: NackReason::EmergencyStopLatched,
            ..
        }
    ));
    // Relaxing a standing robot would drop it, latched or not.
    assert!(matches!(
        rig.command(Command::Relax),
        Reply::Nack {
            reason: NackReason::Invalid(_),
            ..
        }
    ));
    assert!(acked(rig.command(Command::Disarm)));
    assert!(acked(rig.command(Command::SetWalkProgram(WalkProgram::Sit))));
    rig.run(Duration::from_millis(1600), true, true);
    assert!(acked(rig.command(Command::Relax)));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.stiffness_sum(), 0.0);
    assert!(acked(rig.command(Command::Arm)));
}

#[test]
fn a_forced_relax_drops_stiffness_from_a_standing_robot_and_disarms_it() {
    let mut rig = Rig::new();
    rig.command(Command::Arm);
    rig.command(Command::SetWalkProgram(WalkProgram::Stand));
    rig.run(Duration::from_millis(1500), true, true);
    assert!(rig.stiffness_sum() > 1.0, "standing stiff first");
    assert!(
        !acked(rig.command(Command::Relax)),
        "the safe relax refuses a standing robot"
    );
    assert!(acked(rig.command(Command::ForceRelax)));
    rig.run(CYCLE, true, true);
    assert_eq!(rig.stiffness_sum(), 0.0);
    assert_eq!(rig.state().arm, ArmState::Disarmed);
    assert_eq!(rig.state().program, ProgramKind::Relaxed);
}

#[test]
fn corrections_move_hips_and_the_opposite_ankles_and_expire() {
    // Two identical executors walk the same gait; only one is corrected, so the difference between their
    // outputs is the correction alone, whatever the gait does meanwhile.
    let mut corrected_rig = Rig::new();
    let mut plain_rig = Rig::new();
    for rig in [&mut corrected_rig, &mut plain_rig] {
        rig.command(Command::Arm);
        rig.run(Duration::from_secs(2), true, true);
        rig.command(Command::SetWalkProgram(gait()));
        rig.run(Duration::from_millis(200), true, true);
    }
    let tilt = HipCorrection {
        left_roll: 0.1,
        ..HipCorrection::default()
    };
    let mut sequence = 1_000_000;
    let end = corrected_rig.now + Duration::from_millis(300);
    while corrected_rig.now < end {
        sequence += 1;
        for (rig, correction) in [
            (&mut corrected_rig, tilt),
            (&mut plain_rig, HipCorrection::default()),
        ] {
            rig.executor.handle_datagram(
                rig.now,
                StationDatagram::Correction {
                    sequence,
                    correction,
                    valid_for_ms: 100,
                },
            );
            rig.run(CYCLE, true, false);
        }
    }
    let left = |rig: &Rig| rig.last.as_ref().expect("ran").actuation.position.legs.left;
    let (corrected, plain) = (left(&corrected_rig), left(&plain_rig));
    assert!(
        (corrected.hip_roll - plain.hip_roll - 0.1).abs() < 1e-4,
        "{corrected:?} vs {plain:?}"
    );
    assert!(
        (corrected.ankle_roll - plain.ankle_roll + 0.1).abs() < 1e-4,
        "{corrected:?} vs {plain:?}"
    );
    assert!(
        (corrected.knee_pitch - plain.knee_pitch).abs() < 1e-6,
        "knees are never corrected"
    );
    // Only heartbeats now: the correction expires, decays, and the walk stops for lack of setpoints.
    for rig in [&mut corrected_rig, &mut plain_rig] {
        rig.run(Duration::from_millis(400), true, false);
    }
    let (corrected, plain) = (left(&corrected_rig), left(&plain_rig));
    assert!(
        (corrected.hip_roll - plain.hip_roll).abs() < 1e-4,
        "{corrected:?} vs {plain:?}"
    );
}

#[test]
fn the_balance_stabiliser_turns_a_torso_pitched_back_forward_about_the_hips_and_off_adds_nothing() {
    // Two executors walk the same gait on the same (tilted) IMU; only one runs the stabiliser.
    // The stabiliser is off by default, so the balanced rig turns on its tuned gains.
    let mut balanced = Rig::with_config(ExecutorConfig {
        balance: control::walk::BalanceConfig::default(),
        ..ExecutorConfig::default()
    });
    let mut plain = Rig::new();
    let pitch = -0.15;
    for rig in [&mut balanced, &mut plain] {
        rig.sensors.imu.angles.pitch = pitch;
        rig.command(Command::Arm);
        rig.run(Duration::from_secs(2), true, true);
        rig.command(Command::SetWalkProgram(gait()));
        rig.run(Duration::from_millis(600), true, true);
    }
    let config = control::walk::BalanceConfig::default();
    let expected = (config.posture_pitch_gain * (f64::from(pitch) - config.lean_target)) as f32;
    let legs = |rig: &Rig| rig.last.as_ref().expect("ran").actuation.position.legs;
    let (with, without) = (legs(&balanced), legs(&plain));
    for (with, without) in [(with.left, without.left), (with.right, without.right)] {
        assert!(
            (with.hip_pitch - without.hip_pitch - expected).abs() < 1e-3,
            "{with:?} vs {without:?}"
        );
        assert!(
            (with.ankle_pitch - without.ankle_pitch + expected).abs() < 1e-3,
            "{with:?} vs {without:?}"
        );
        assert!((with.knee_pitch - without.knee_pitch).abs() < 1e-6);
    }
}

#[test]
fn non_finite_sensors_and_corrections_never_reach_the_joints() {
    let mut rig = Rig::new();
    rig.command(Command::Arm);
    rig.command(Command::SetWalkProgram(gait()));
    let bad = HipCorrection {
        right_pitch: f32::NAN,
        ..HipCorrection::default()
    };
    rig.executor.handle_datagram(
        rig.now,
        StationDatagram::Correction {
            sequence: 1,
            correction: bad,
            valid_for_ms: 100,
        },
    );
    rig.sensors.position = Joints::splat(f32::NAN);
    rig.sensors.imu.angles.roll = f32::NAN;
    rig.run(Duration::from_millis(100), true, true);
    let output = rig.last.as_ref().expect("ran");
    for joint in JointId::ALL {
        assert!(
            output.actuation.position.get(joint).is_finite(),
            "{}",
            joint.name()
        );
    }
    assert!(
        rig.events
            .iter()
            .any(|event| matches!(event, AgentEvent::CorrectionRejected(_)))
    );
}

#[test]
fn a_shutdown_sits_down_then_relaxes_and_refuses_arming() {
    let mut rig = Rig::new();
    assert!(matches!(rig.command(Command::Arm), Reply::Ack { .. }));
    rig.run(Duration::from_secs(2), true, true);
    assert!(rig.stiffness_sum() > 10.0, "standing stiff");
    rig.executor.begin_shutdown(rig.now);
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().program, ProgramKind::Sit);
    assert!(matches!(
        rig.command(Command::Arm),
        Reply::Nack {
            reason: NackReason::Invalid(_),
            ..
        }
    ));
    rig.run(Duration::from_millis(600), true, true);
    assert!(!rig.executor.shutdown_complete(), "still sitting down");
    assert!(rig.stiffness_sum() > 10.0, "stiff while sitting down");
    rig.run(Duration::from_millis(700), true, true);
    assert!(rig.executor.shutdown_complete());
    assert_eq!(rig.stiffness_sum(), 0.0);
    let knee = rig
        .last
        .as_ref()
        .map(|output| output.actuation.position.legs.left.knee_pitch);
    assert!(
        knee.is_some_and(|knee| knee > 1.9),
        "seated before relaxing: {knee:?}"
    );
}

fn with_status(rig: &mut Rig, joint: JointId, status: u8) {
    let mut statuses = rig.sensors.status.to_lola_array();
    statuses[joint.lola_index()] = status;
    rig.sensors.status = Joints::from_lola_array(statuses);
}

#[test]
fn a_very_hot_joint_is_softened_and_refuses_walks_and_a_critical_one_sits_and_relaxes() {
    let mut rig = Rig::new();
    assert!(acked(rig.command(Command::Arm)));
    rig.run(Duration::from_secs(2), true, true);
    with_status(&mut rig, JointId::LKneePitch, 1);
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().heat, HeatLevel::Hot);
    assert!(rig.events.contains(&AgentEvent::Heat {
        joint: JointId::LKneePitch,
        level: HeatLevel::Hot
    }));
    with_status(&mut rig, JointId::LKneePitch, 2);
    rig.run(Duration::from_millis(500), true, true);
    let knee = rig
        .last
        .as_ref()
        .map(|output| output.actuation.stiffness.legs.left.knee_pitch);
    assert_eq!(knee, Some(0.6), "the very hot knee is softened");
    assert!(matches!(
        rig.command(Command::SetWalkProgram(gait())),
        Reply::Nack {
            reason: NackReason::Overheated {
                joint: JointId::LKneePitch,
                level: HeatLevel::VeryHot
            },
            ..
        }
    ));
    with_status(&mut rig, JointId::LKneePitch, 3);
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().program, ProgramKind::Sit);
    assert_eq!(rig.state().arm, ArmState::Disarmed);
    assert!(matches!(
        rig.command(Command::Arm),
        Reply::Nack {
            reason: NackReason::Overheated { .. },
            ..
        }
    ));
    rig.run(Duration::from_millis(1500), true, true);
    assert_eq!(rig.state().program, ProgramKind::Relaxed);
    assert_eq!(rig.stiffness_sum(), 0.0);
    // Cooled down for longer than the hysteresis: arming works again.
    with_status(&mut rig, JointId::LKneePitch, 0);
    rig.run(Duration::from_secs(6), true, true);
    assert_eq!(rig.state().heat, HeatLevel::Normal);
    assert!(acked(rig.command(Command::Arm)));
}

#[test]
fn a_critical_battery_stops_a_walk_and_sits_the_robot_down() {
    let mut rig = Rig::new();
    assert!(acked(rig.command(Command::Arm)));
    rig.run(Duration::from_secs(2), true, true);
    assert!(acked(rig.command(Command::SetWalkProgram(gait()))));
    rig.run(Duration::from_secs(1), true, true);
    rig.sensors.battery.current = -2.0;
    rig.sensors.battery.charge = 0.15;
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().battery, BatteryLevel::Low);
    assert_eq!(rig.state().program, ProgramKind::Gait, "low only warns");
    rig.sensors.battery.charge = 0.03;
    rig.run(CYCLE, true, true);
    assert_eq!(rig.state().battery, BatteryLevel::Critical);
    assert_eq!(rig.state().program, ProgramKind::Sit);
    rig.run(Duration::from_millis(1500), true, true);
    assert_eq!(rig.state().program, ProgramKind::Relaxed);
    assert!(rig.events.iter().any(|event| matches!(
        event,
        AgentEvent::Battery {
            level: BatteryLevel::Critical,
            ..
        }
    )));
}

#[test]
fn a_fallen_robot_is_armed_only_upright_and_walks_only_after_standing() {
    let mut rig = Rig::new();
    assert!(matches!(rig.command(Command::Arm), Reply::Ack { .. }));
    rig.run(Duration::from_secs(2), true, true);
    // It falls over: tilted beyond the limit.
    rig.sensors.imu.angles.pitch = FALL_TILT + 0.3;
    // Long enough for fall protection to pass impact and settle (FallConfig::settle) and lie down.
    rig.run(Duration::from_millis(1500), true, true);
    assert!(rig.state().fall_detected);
    assert_eq!(rig.state().arm, ArmState::Disarmed);
    // Lying: arming is accepted for getting up only: the robot stays relaxed and walks are refused.
    assert!(matches!(rig.command(Command::Arm), Reply::Ack { .. }));
    rig.run(Duration::from_millis(24), true, true);
    assert_eq!(rig.state().program, ProgramKind::Relaxed);
    match rig.command(Command::SetWalkProgram(gait())) {
        Reply::Nack { reason, .. } => assert_eq!(reason.to_string(), LYING_PROGRAM_REFUSAL),
        other => panic!("walking a lying robot: {other:?}"),
    }
    // Upright again (stood up by hand): arming works, the stand clears the fall, and it may walk.
    rig.sensors.imu.angles.pitch = 0.0;
    rig.run(Duration::from_millis(48), true, true);
    assert!(
        rig.state().fall_detected,
        "the fall stays until the robot is armed and stands"
    );
    assert!(matches!(rig.command(Command::Arm), Reply::Ack { .. }));
    match rig.command(Command::SetWalkProgram(gait())) {
        Reply::Nack { reason, .. } => assert_eq!(reason.to_string(), FALLEN_WALK_REFUSAL),
        other => panic!("walking before the re-armed robot stood: {other:?}"),
    }
    rig.run(Duration::from_millis(48), true, true);
    assert!(!rig.state().fall_detected);
    assert!(matches!(
        rig.command(Command::SetWalkProgram(gait())),
        Reply::Ack { .. }
    ));
}

#[test]
fn a_live_foot_placement_moves_a_swing_foot_through_the_legs_kinematics() {
    // As for the hips: two executors walk the same gait and only one is asked to place its feet 3 cm
    // forward, so the difference in where their soles are is the placement alone.
    use control::gait::kinematics::{NAO_LEG, forward};
    let mut placed_rig = Rig::new();
    let mut plain_rig = Rig::new();
    for rig in [&mut placed_rig, &mut plain_rig] {
        rig.command(Command::Arm);
        rig.run(Duration::from_secs(2), true, true);
        rig.command(Command::SetWalkProgram(gait()));
        rig.run(Duration::from_millis(200), true, true);
    }
    let placement = FootPlacement {
        forward: 0.03,
        left: 0.0,
    };
    let mut sequence = 1_000_000;
    let mut largest_shift: f64 = 0.0;
    let end = placed_rig.now + Duration::from_secs(3);
    while placed_rig.now < end {
        sequence += 1;
        for (rig, placement) in [
            (&mut placed_rig, placement),
            (&mut plain_rig, FootPlacement::ZERO),
        ] {
            rig.executor.handle_datagram(
                rig.now,
                StationDatagram::FootPlacement {
                    sequence,
                    placement,
                    valid_for_ms: 100,
                },
            );
            rig.run(CYCLE, true, true);
        }
        let legs = |rig: &Rig| {
            rig.last
                .as_ref()
                .expect("ran")
                .actuation
                .position
                .legs
                .map(f64::from)
        };
        let (placed, plain) = (legs(&placed_rig), legs(&plain_rig));
        for side in [protocol::Side::Left, protocol::Side::Right] {
            let shift = forward(&NAO_LEG, side, placed.side(side)).position
                - forward(&NAO_LEG, side, plain.side(side)).position;
            assert!(shift.x <= 0.03 + 1e-3, "never beyond the placement: {shift:?}");
            assert!(
                shift.y.abs() < 1e-3 && shift.z.abs() < 1e-3,
                "only forward: {shift:?}"
            );
            largest_shift = largest_shift.max(shift.x);
        }
    }
    assert!(
        largest_shift > 0.029,
        "a foot landed {largest_shift} m forward, not 0.03"
    );
}

#[test]
fn the_frame_carries_the_targets_written_to_lola_not_the_measurement() {
    let mut rig = Rig::new();
    rig.command(Command::Arm);
    rig.run(Duration::from_secs(1), true, true);
    rig.command(Command::SetWalkProgram(gait()));
    rig.run(Duration::from_millis(600), true, true);
    let output = rig.last.as_ref().expect("ran");
    let target = output
        .frame
        .target
        .expect("every frame of the core carries its targets");
    assert_eq!(target.position, output.actuation.position);
    // The stand-in body lags its targets, so a frame that reported the measurement would show no error.
    let lag: f32 = target
        .error(&output.frame.position)
        .legs
        .to_array()
        .iter()
        .map(|error| error.abs())
        .sum();
    assert!(
        lag > 1e-3,
        "the walking legs' targets equal their measurement: {lag}"
    );
}
