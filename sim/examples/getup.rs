//! The get-up motions measured in the simulator: 10 seeded tries from each side (laid flat on the front
//! and on the back) and, with `--pushed`, from lying where a push felled the robot, each with the robot
//! core (`robot::executor`) in the loop; counts the tries that stand upright 2 s after the motion ended.
//! Prints the table in docs/experiments/getup.md.
//!
//! `cargo run -p sim --example getup -- [tries] [--pushed] [--verbose] [--trace] [--keys FILE]
//! [--balance "hip ankle rate limit"] [--side front|back] [--first-seed N]`
//!
//! `--keys FILE` replaces both motions with a tuning table, one keyframe a line (`#` starts a comment):
//! `front|back name | duration_ms | legs_stiffness arms_stiffness | max_tilt, front, back or - |`
//! `hip_yaw_pitch hip_roll hip_pitch knee_pitch ankle_pitch [ankle_roll] | shoulder_pitch shoulder_roll elbow_yaw
//! elbow_roll | head_pitch [| torso_pitch]` (left side, rad); a last field balances the phase on that
//! IMU torso pitch (`Keyframe::torso_pitch`). `front` or `back` in the tilt field checks that the IMU
//! says the robot lies on that side when the phase ends (`Keyframe::lying`). The leg and arm fields may
//! give the right side its own posture after a `/` (`left numbers / right numbers`, the right written as
//! for the left: `KeyPose::right`). A line `back then front` appends the committed front motion to the
//! back's table (a roll onto the front, then the front get-up).

#[path = "../tests/getup/harness.rs"]
mod harness;

use std::time::Duration;

use harness::{GetUpOutcome, Lying, run};
use protocol::{Arm, Leg};
use robot::executor::getup::{FRONT, GetUpConfig, KeyPose, Keyframe, LyingSide, PhaseStiffness, SidePose};
use sim::StartPose;

fn numbers(field: &str, count: usize, line: usize) -> Result<Vec<f32>, String> {
    let values: Result<Vec<f32>, _> = field.split_whitespace().map(str::parse::<f32>).collect();
    match values {
        Ok(values) if values.len() == count => Ok(values),
        _ => Err(format!("line {line}: expected {count} numbers in \"{field}\"")),
    }
}

fn parse_keys(text: &str) -> Result<(Vec<Keyframe>, Vec<Keyframe>), String> {
    let (mut front, mut back) = (Vec::new(), Vec::new());
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        if content.split_whitespace().eq(["back", "then", "front"]) {
            // The roll's phases are followed by the committed front motion.
            back.extend_from_slice(FRONT);
            continue;
        }
        let fields: Vec<&str> = content.split('|').map(str::trim).collect();
        let (head, duration, stiffness, tilt, legs, arms, head_pitch, torso_pitch) = match fields[..] {
            [a, b, c, d, e, f, g] => (a, b, c, d, e, f, g, None),
            [a, b, c, d, e, f, g, h] => (a, b, c, d, e, f, g, Some(h)),
            _ => return Err(format!("line {line}: expected 7 or 8 fields separated by |")),
        };
        let torso_pitch = match torso_pitch {
            None | Some("-") => None,
            Some(field) => Some(numbers(field, 1, line)?[0]),
        };
        let (side, name) = head.split_once(' ').unwrap_or((head, "phase"));
        let duration = numbers(duration, 1, line)?[0];
        let stiffness = numbers(stiffness, 2, line)?;
        let (max_tilt, lying) = match tilt {
            "-" => (None, None),
            "front" => (None, Some(LyingSide::Front)),
            "back" => (None, Some(LyingSide::Back)),
            number => (Some(numbers(number, 1, line)?[0]), None),
        };
        // A side's legs or arms may differ: "left / right", the right written as for the left.
        // (The right legs have no HipYawPitch: hip_roll hip_pitch knee_pitch ankle_pitch [ankle_roll].)
        let (legs, right_legs) = legs.split_once('/').map_or((legs, None), |(l, r)| (l, Some(r)));
        let (arms, right_arms) = arms.split_once('/').unwrap_or((arms, arms));
        let asymmetric = right_legs.is_some() || arms.trim() != right_arms.trim();
        // The legs take an optional sixth number, AnkleRoll.
        let l = numbers(legs, 6, line).or_else(|_| numbers(legs, 5, line))?;
        let a = numbers(arms, 4, line)?;
        let rl = match right_legs {
            // Prefixed with the shared HipYawPitch so that it reads as the left legs do.
            Some(right) => [
                vec![l[0]],
                numbers(right, 5, line).or_else(|_| numbers(right, 4, line))?,
            ]
            .concat(),
            None => l.clone(),
        };
        let ra = numbers(right_arms, 4, line)?;
        let leg_of = |l: &[f32]| Leg {
            hip_roll: l[1],
            hip_pitch: l[2],
            knee_pitch: l[3],
            ankle_pitch: l[4],
            ankle_roll: l.get(5).copied().unwrap_or(0.0),
        };
        let arm_of = |a: &[f32]| Arm {
            shoulder_pitch: a[0],
            shoulder_roll: a[1],
            elbow_yaw: a[2],
            elbow_roll: a[3],
            wrist_yaw: 0.0,
            hand: 0.0,
        };
        let head_pitch = numbers(head_pitch, 1, line)?[0];
        let frame = Keyframe {
            name: Box::leak(name.trim().to_owned().into_boxed_str()),
            pose: KeyPose {
                hip_yaw_pitch: l[0],
                leg: leg_of(&l),
                arm: arm_of(&a),
                head_pitch,
                right: asymmetric.then(|| SidePose {
                    leg: leg_of(&rl),
                    arm: arm_of(&ra),
                }),
            },
            duration: Duration::from_millis(duration as u64),
            stiffness: PhaseStiffness {
                legs: stiffness[0],
                arms: stiffness[1],
            },
            max_tilt,
            torso_pitch,
            lying,
        };
        match side {
            "front" => front.push(frame),
            "back" => back.push(frame),
            other => return Err(format!("line {line}: \"{other}\" is neither front nor back")),
        }
    }
    Ok((front, back))
}

fn describe(outcome: &GetUpOutcome) -> String {
    let ending = match (&outcome.refused, outcome.finished, &outcome.aborted) {
        (Some(refusal), _, _) => format!("refused: {refusal}"),
        (None, Some(at), _) => format!("finished after {at:.2} s"),
        (None, None, Some(reason)) => format!("aborted: {reason}"),
        _ => "did not end".to_owned(),
    };
    format!(
        "{} {ending}; 2 s later tilt {:.2} rad, torso {:.3} m high, largest tilt after the finish {:.2}",
        if outcome.stood() { "STOOD" } else { "down " },
        outcome.final_tilt,
        outcome.final_height,
        outcome.tilt_after_finish
    )
}

fn main() -> Result<(), String> {
    let mut tries: u64 = 10;
    let (mut pushed, mut verbose, mut trace, mut keys, mut balance) = (false, false, false, None, None);
    let mut side: Option<String> = None;
    // Seeds first..first + tries; the tables were tuned on 1..=10, so fresh seeds check them honestly.
    let mut first: u64 = 1;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--pushed" => pushed = true,
            "--verbose" => verbose = true,
            "--trace" => trace = true,
            "--keys" => keys = args.next(),
            "--balance" => balance = args.next(),
            "--side" => side = args.next(),
            "--first-seed" => {
                let text = args.next().unwrap_or_default();
                first = text
                    .parse()
                    .map_err(|_| format!("--first-seed takes a seed number, not \"{text}\""))?;
            }
            number => tries = number.parse().map_err(|_| format!("unknown argument {number}"))?,
        }
    }
    let mut getup = GetUpConfig::default();
    if let Some(gains) = balance {
        let [hip, ankle, rate, limit] = numbers(&gains, 4, 0)?[..] else {
            return Err("--balance takes \"hip ankle rate limit\"".to_owned());
        };
        getup.balance = robot::executor::getup::BalanceGains {
            hip,
            ankle,
            rate,
            limit,
        };
    }
    if let Some(path) = keys {
        let text = std::fs::read_to_string(&path).map_err(|error| format!("{path}: {error}"))?;
        let (front, back) = parse_keys(&text).map_err(|error| format!("{path}: {error}"))?;
        if !front.is_empty() {
            getup.front = Box::leak(front.into_boxed_slice());
        }
        if !back.is_empty() {
            getup.back = Box::leak(back.into_boxed_slice());
        }
    }
    let mut starts = vec![
        ("laid on its front", Lying::Laid(StartPose::LyingFront)),
        ("laid on its back", Lying::Laid(StartPose::LyingBack)),
    ];
    if pushed {
        starts = vec![
            (
                "pushed forward, 6 N·s",
                Lying::Pushed {
                    forward: true,
                    impulse: 6.0,
                },
            ),
            (
                "pushed backward, 6 N·s",
                Lying::Pushed {
                    forward: false,
                    impulse: 6.0,
                },
            ),
        ];
    }
    if let Some(side) = side {
        // "front" keeps the first start (laid on or pushed onto the front), "back" the second.
        let keep = usize::from(side == "back");
        starts = vec![starts.swap_remove(keep)];
    }
    let last = first + tries.saturating_sub(1);
    println!("| start | stood up | tries (seeds {first}..={last}) |");
    println!("|---|---|---|");
    for (name, lying) in starts {
        let mut stood = 0;
        for seed in first..=last {
            let outcome = run(seed, lying, getup).ok_or("the simulator refused its config")?;
            stood += usize::from(outcome.stood());
            if verbose {
                println!("  {name} seed {seed}: {}", describe(&outcome));
                for (phase, tilt) in &outcome.phase_tilts {
                    println!("    after \"{phase}\": true tilt {tilt:.2} rad");
                }
            }
            if trace {
                for row in &outcome.trace {
                    println!(
                        "    {:5.2} s {:28} pitch {:+.2} (IMU {:+.2}) roll {:+.2} turn {:+.2} height {:.3} CoM ahead {:+.3} FSR {:.1} {:.1} kg (left {:.1} {:.1} / {:.1} {:.1})",
                        row.time,
                        row.phase,
                        row.pitch,
                        row.imu_pitch,
                        row.roll,
                        row.turn,
                        row.height,
                        row.com_ahead,
                        row.fsr[0],
                        row.fsr[1],
                        row.left_fsr[0],
                        row.left_fsr[1],
                        row.left_fsr[2],
                        row.left_fsr[3]
                    );
                }
            }
        }
        println!("| {name} | {stood}/{tries} | |");
    }
    Ok(())
}
