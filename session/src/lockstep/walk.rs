//! A scripted lockstep walk: arm, stand up, walk until a fall or the time limit, optionally recording —
//! the common core of `station run`, `collect`, `trial` and `demonstrate`. [`run_course`] is the same walk
//! driven by a scripted operator's [`VelocitySchedule`], so tests and batch tools can walk courses.

use std::path::PathBuf;
use std::time::Duration;

use control::station::OperatorEvent;
use control::tdsm::Terrain;
use control::terrain::{OnlinePhase, OnlineScore, debounce_truth};
use protocol::{GaitTag, HipCorrection, WalkVelocity};
use serde::Serialize;

use super::{Lockstep, LockstepConfig, LockstepRecorder};
use crate::topics::PushRecord;

/// When the scripted operator asks to walk: after arming, the agent stands up over 1.5 s first.
pub const WALK_AFTER: Duration = Duration::from_secs(2);

/// When a scripted operator who wants a straight walk asks for it ([`WalkPlan::standing_first`]): the
/// agent stands up over 1.5 s, and its heading hold learns the gyroscope's bias only once the robot has
/// stood still for a second after that (`robot::heading`). Asked for at [`WALK_AFTER`], the walk holds a
/// heading integrated with no bias learned, and the robot turns by the bias (up to 0.02 rad/s in the
/// simulator: a minute of walking turned development seed 4 by 0.9 rad).
pub const STAND_TO_LEARN_BIAS: Duration = Duration::from_secs(5);

/// How a scripted walk ends and what it measured. Field names are relied on by scripts (`--json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WalkSummary {
    /// Simulated seconds run.
    pub duration_s: f64,
    /// Distance along the course from ground truth, m (from the start of the walk).
    pub distance_m: f64,
    /// Whether the robot fell.
    pub fell: bool,
    /// Simulated time of the fall, s.
    pub fall_time_s: Option<f64>,
    /// Gait switches the station decided.
    pub gait_switches: u32,
    /// The gait at the end (`none`, `flat`, `uphill`, `downhill`, `custom`, the wire's snake_case).
    pub final_gait: GaitTag,
    /// The MCAP log, when recorded.
    pub log: Option<PathBuf>,
    /// Terrain recognition scored phase by phase against the simulator's ground truth, when the station
    /// classified any phase.
    pub online: Option<OnlineScore>,
    /// The decision switches, in order.
    pub decisions: Vec<DecisionSwitch>,
    /// The seed.
    pub seed: u64,
    /// Every random push of the run, in order.
    pub pushes: Vec<PushRecord>,
    /// Every classified slot in order, for scoring in seconds and metres and for `--plot` (not in
    /// `--json`, where it would dwarf the rest).
    #[serde(skip)]
    pub timeline: Vec<SlotRecord>,
    /// Where the torso ended relative to where it was when the walk was asked for, world frame (x along
    /// the course, y to its left), m, from ground truth.
    pub displacement_m: [f64; 2],
    /// How far the torso turned from when the walk was asked for, rad (positive left), from ground truth.
    pub heading_change_rad: f64,
    /// The robot's own heading estimate at the end (gyroscope only), rad, relative to the walk's start.
    pub estimated_heading_change_rad: f64,
    /// Set when the simulator's heading assist experiment was on: a run that no real robot could make.
    pub heading_assist: Option<String>,
}

/// A scripted operator's steering: from each time (after the walk was asked for, [`WALK_AFTER`]) the walk
/// request it sends, as `OperatorEvent::Steer`. Empty: the walk cruises straight ahead.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VelocitySchedule {
    /// (time after the walk request, request from then on), in time order.
    pub steps: Vec<(Duration, WalkVelocity)>,
    /// When the operator asks to walk, if not at [`WALK_AFTER`]: a longer stand lets the robot learn its
    /// gyroscope's bias for longer (`robot::heading`).
    pub walk_after: Option<Duration>,
}

impl VelocitySchedule {
    /// Send `velocity` from `after` the walk request on.
    pub fn then(mut self, after: Duration, velocity: WalkVelocity) -> Self {
        self.steps.push((after, velocity));
        self
    }

    /// A course of legs, each `(duration, velocity)` run one after the other from the walk request, ending
    /// with a request of zero.
    pub fn legs(legs: &[(Duration, WalkVelocity)]) -> Self {
        let mut schedule = VelocitySchedule::default();
        let mut at = Duration::ZERO;
        for (duration, velocity) in legs {
            schedule = schedule.then(at, *velocity);
            at += *duration;
        }
        schedule.then(at, WalkVelocity::ZERO)
    }

    /// When the last request is sent, after the walk request.
    pub fn end(&self) -> Duration {
        self.steps.last().map_or(Duration::ZERO, |(at, _)| *at)
    }
}

/// One classified slot of a walk, with the truth it is scored against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotRecord {
    /// Simulated time the slot was classified (the first frame after it), s.
    pub time_s: f64,
    /// Robot time of the frame it was classified on, ns (to line other recognisers up with it).
    pub frame_time_ns: u64,
    /// Distance walked along the course since the walk started, from ground truth (scoring only), m.
    pub distance_m: f64,
    /// Distance walked by the robot's own count: gait periods completed (and the fraction of the current
    /// one) times the active gait's stride (`2 × step_half_length`), m. No simulator truth.
    pub odometry_m: f64,
    /// The terrain under the stance foot (both feet in double support), debounced like `online`.
    pub actual: Terrain,
    /// The slot's own estimate.
    pub estimate: Terrain,
    /// Its probability.
    pub confidence: f64,
    /// The decision after the slot.
    pub decision: Terrain,
    /// The gait the agent ran.
    pub gait: GaitTag,
}

/// Truth runs shorter than this many slots between two slots of another terrain are not terrain changes
/// (`debounce_truth`). Scored by the stance foot, truth changes once at a slope's edge (the first foot
/// down on the new segment), so this only merges a foot sliding back over the edge.
pub const TRUTH_MINIMUM_RUN: usize = 8;

/// One change of the terrain decision during a walk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecisionSwitch {
    /// Simulated time of the switch, s.
    pub time_s: f64,
    /// Walk period of the phase that decided it.
    pub cycle: u64,
    /// Phase index of the phase that decided it.
    pub phase: u16,
    /// The new decision.
    pub decision: Terrain,
    /// The ground truth under the stance foot then.
    pub actual: Terrain,
    /// Distance along the course then, m.
    pub distance_m: f64,
}

/// The ground truth as a terrain class.
pub fn truth_terrain(kind: sim::SegmentKind) -> Terrain {
    match kind {
        sim::SegmentKind::Flat => Terrain::Flat,
        sim::SegmentKind::Uphill => Terrain::Uphill,
        sim::SegmentKind::Downhill => Terrain::Downhill,
    }
}

/// Something that corrects the walk each cycle (the scripted demonstrator, a test double).
pub trait Corrector {
    /// The correction for this cycle, given the frame the station just received.
    fn correction(&mut self, frame: &protocol::SensorFrame) -> Option<HipCorrection>;

    /// The whole demonstration for this cycle: hips and, for a demonstrator that steps, the foot
    /// placement. `truth` is the simulator's state after the cycle; only a teacher that stands in for a
    /// person watching the robot may read it (`lab::teacher`), never anything that runs on the robot.
    /// By default the hip correction alone, from the frame.
    fn demonstrate(&mut self, frame: &protocol::SensorFrame, truth: &sim::GroundTruth) -> Demonstration {
        let _ = truth;
        Demonstration {
            hips: self.correction(frame),
            feet: None,
        }
    }
}

/// One cycle's demonstration: what the station sends as the hip correction and the foot placement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Demonstration {
    /// The hip correction, `None` when nobody corrects the hips.
    pub hips: Option<HipCorrection>,
    /// The landing-point displacement of the next swing foot, `None` when nobody places the feet.
    pub feet: Option<protocol::FootPlacement>,
}

/// Nobody corrects.
pub struct NoCorrection;

impl Corrector for NoCorrection {
    fn correction(&mut self, _frame: &protocol::SensorFrame) -> Option<HipCorrection> {
        None
    }
}

/// How a scripted walk is run.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkPlan {
    /// Simulated time limit.
    pub duration: Duration,
    /// Stop once the walk has completed this many periods (data collection).
    pub periods: Option<u64>,
    /// Sent with the arm command, before walking (e.g. forcing a gait).
    pub setup: Vec<OperatorEvent>,
    /// When the operator asks to walk, if not at [`WALK_AFTER`] (a steering schedule's own time wins).
    pub walk_after: Option<Duration>,
}

impl WalkPlan {
    /// Walk for `duration`, letting the station choose the gait.
    pub fn for_duration(duration: Duration) -> Self {
        WalkPlan {
            duration,
            periods: None,
            setup: Vec::new(),
            walk_after: None,
        }
    }

    /// Stand [`STAND_TO_LEARN_BIAS`] before walking, so the heading hold knows its gyroscope's bias and
    /// the walk goes straight; `duration` counts from the start, the stand included.
    pub fn standing_first(duration: Duration) -> Self {
        WalkPlan {
            walk_after: Some(STAND_TO_LEARN_BIAS),
            ..WalkPlan::for_duration(duration)
        }
    }
}

/// Run a scripted walk.
pub fn run_walk(
    config: LockstepConfig,
    plan: &WalkPlan,
    recorder: Option<LockstepRecorder>,
    corrector: &mut dyn Corrector,
) -> Result<WalkSummary, Box<dyn std::error::Error + Send + Sync>> {
    run_course(config, plan, &VelocitySchedule::default(), recorder, corrector)
}

/// Run a scripted walk whose operator steers by `schedule`, asking to walk after
/// `schedule.walk_after` (else `plan.walk_after`, else [`WALK_AFTER`]).
pub fn run_course(
    config: LockstepConfig,
    plan: &WalkPlan,
    schedule: &VelocitySchedule,
    mut recorder: Option<LockstepRecorder>,
    corrector: &mut dyn Corrector,
) -> Result<WalkSummary, Box<dyn std::error::Error + Send + Sync>> {
    let walk_after = schedule.walk_after.or(plan.walk_after).unwrap_or(WALK_AFTER);
    let duration = plan.duration;
    let heading_assist = config.sim.heading_assist.describe();
    let mut first_events = vec![OperatorEvent::Arm];
    first_events.extend(plan.setup.iter().copied());
    let seed = config.sim.seed;
    let gaits = config.station.gaits.clone();
    let mut lockstep = Lockstep::new(config)?;
    let mut start_distance = None;
    let mut last_distance = 0.0;
    let (mut fall_time, mut switches) = (None, 0u32);
    let mut demonstration = None;
    let mut placement = None;
    let mut walk_requested = false;
    let mut online = Vec::new();
    let mut decisions = Vec::new();
    // A phase is classified on the first frame of the next one, so it is scored against the truth of the
    // frame before.
    let mut previous_truth = None;
    let mut pushes = Vec::new();
    let mut timeline = Vec::new();
    let mut odometry = Odometry::default();
    let mut events = Vec::new();
    let mut next_steer = 0;
    let mut start_pose = None;
    let mut start_estimate = 0.0;
    while lockstep.now() < duration {
        let now = lockstep.now();
        events.clear();
        if now.is_zero() {
            events.extend(first_events.iter().copied());
        } else if now >= walk_after && !walk_requested {
            walk_requested = true;
            events.push(OperatorEvent::Walk);
        }
        if walk_requested {
            while let Some((at, velocity)) = schedule.steps.get(next_steer)
                && now >= walk_after + *at
            {
                events.push(OperatorEvent::Steer(*velocity));
                next_steer += 1;
            }
        }
        let events = events.as_slice();
        lockstep.set_demonstrated_placement(placement);
        let estimate = lockstep.heading_estimate();
        let report = lockstep.cycle(events, demonstration);
        if now >= walk_after && start_pose.is_none() {
            start_pose = Some(report.truth.torso);
            start_estimate = estimate;
        }
        if report.output.telemetry.gait_switch.is_some() {
            switches += 1;
        }
        let walked = start_distance.map_or(0.0, |start| report.truth.distance - start);
        let odometry_m = odometry.update(report.frame, &gaits);
        if let (Some(estimate), Some(actual)) = (report.output.telemetry.terrain, previous_truth) {
            online.push(OnlinePhase {
                actual,
                estimate: estimate.terrain,
                decision: estimate.decision,
            });
            timeline.push(SlotRecord {
                time_s: now.as_secs_f64(),
                frame_time_ns: report.frame.robot_time_ns,
                distance_m: walked,
                odometry_m,
                actual,
                estimate: estimate.terrain,
                confidence: estimate.confidence,
                decision: estimate.decision,
                gait: report.frame.agent.gait,
            });
            if estimate.switched {
                decisions.push(DecisionSwitch {
                    time_s: now.as_secs_f64(),
                    cycle: estimate.cycle,
                    phase: estimate.phase,
                    decision: estimate.decision,
                    actual,
                    distance_m: report.truth.distance,
                });
            }
        }
        previous_truth = Some(truth_terrain(report.truth.feet.stance_terrain()));
        // Pushes last 50 ms, longer than a cycle, so at most one starts per cycle.
        if let Some(push) = report.truth.last_push
            && pushes
                .last()
                .is_none_or(|last: &PushRecord| last.number != push.number)
        {
            pushes.push(PushRecord::of(&push));
        }
        if now >= walk_after {
            let start = *start_distance.get_or_insert(report.truth.distance);
            last_distance = report.truth.distance - start;
        }
        if let Some(recorder) = recorder.as_mut() {
            recorder.record(&report, events, demonstration);
        }
        if report.truth.fallen {
            fall_time = Some(now.as_secs_f64());
            break;
        }
        let periods_done = report.frame.phase.map(|phase| phase.cycle);
        if plan.periods.is_some_and(|periods| periods_done >= Some(periods)) {
            break;
        }
        let demonstrated = corrector.demonstrate(report.frame, &report.truth);
        demonstration = demonstrated.hips;
        placement = demonstrated.feet;
    }
    let truth = lockstep.simulation_mut().ground_truth().torso;
    let start = start_pose.unwrap_or(truth);
    let estimated = wrap(lockstep.heading_estimate() - start_estimate);
    let log = recorder.map(LockstepRecorder::finish).transpose()?;
    debounce_truth(&mut online, TRUTH_MINIMUM_RUN);
    for (record, phase) in timeline.iter_mut().zip(&online) {
        record.actual = phase.actual;
    }
    Ok(WalkSummary {
        duration_s: lockstep.now().as_secs_f64(),
        distance_m: last_distance,
        fell: fall_time.is_some(),
        fall_time_s: fall_time,
        gait_switches: switches,
        final_gait: lockstep.station().gait(),
        log,
        online: (!online.is_empty()).then(|| OnlineScore::of(&online)),
        decisions,
        seed,
        pushes,
        timeline,
        displacement_m: [
            truth.position[0] - start.position[0],
            truth.position[1] - start.position[1],
        ],
        heading_change_rad: wrap(truth.yaw - start.yaw),
        estimated_heading_change_rad: estimated,
        heading_assist,
    })
}

/// The same angle in (−π, π].
fn wrap(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

/// The robot's own count of distance walked: each completed gait period advances one stride
/// (`2 × step_half_length` of the gait that ran it), the current one its fraction so far.
#[derive(Debug, Default)]
struct Odometry {
    completed_m: f64,
    last: Option<(u64, f64)>,
}

impl Odometry {
    /// Update with a frame and return the distance walked so far, m.
    fn update(&mut self, frame: &protocol::SensorFrame, gaits: &control::station::GaitChoices) -> f64 {
        let Some(phase) = frame.phase else {
            return self.completed_m;
        };
        let stride = gaits
            .get(frame.agent.gait)
            .map_or(0.0, |gait| 2.0 * gait.step_half_length);
        let position = (f64::from(phase.index) + f64::from(phase.fraction).clamp(0.0, 1.0))
            / f64::from(phase.phase_count.max(1));
        if let Some((cycle, last_stride)) = self.last
            && phase.cycle > cycle
        {
            self.completed_m += last_stride * (phase.cycle - cycle) as f64;
        }
        self.last = Some((phase.cycle, stride));
        self.completed_m + stride * position
    }
}
