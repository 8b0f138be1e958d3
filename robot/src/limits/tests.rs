//! The limiter's promises, including 100,000 random command vectors with NaN and Inf.

use proptest::prelude::*;

use super::*;

fn within_limits(actuation: &Actuation) -> bool {
    JointId::ALL.into_iter().all(|joint| {
        JOINT_LIMITS.get(joint).contains(actuation.position.get(joint))
            && (0.0..=1.0).contains(&actuation.stiffness.get(joint))
    })
}

fn any_value() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -10.0f32..10.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => any::<f32>(),
    ]
}

fn any_actuation() -> impl Strategy<Value = Actuation> {
    (
        proptest::array::uniform25(any_value()),
        proptest::array::uniform25(any_value()),
    )
        .prop_map(|(position, stiffness)| Actuation {
            position: Joints::from_lola_array(position),
            stiffness: Joints::from_lola_array(stiffness),
        })
}

proptest! {
    // 1,000 sequences of 100 commands: 100,000 random command vectors.
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]
    #[test]
    fn every_command_ends_within_limits_and_rate_limited_or_rejected(
        initial in any_actuation(),
        commands in proptest::collection::vec(any_actuation(), 100),
    ) {
        let config = LimiterConfig::default();
        let mut limiter = ActuationLimiter::new(&initial, config);
        prop_assert!(within_limits(limiter.previous()));
        for command in &commands {
            let before = *limiter.previous();
            let (written, outcome) = limiter.limit(command);
            prop_assert!(within_limits(&written));
            match outcome {
                LimitOutcome::Rejected(rejection) => {
                    prop_assert_eq!(written, before);
                    prop_assert!(!rejection.value.is_finite());
                }
                LimitOutcome::Applied { .. } => {
                    prop_assert!(command.position.to_lola_array().iter().all(|v| v.is_finite()));
                    for joint in JointId::ALL {
                        let step = (written.position.get(joint) - before.position.get(joint)).abs();
                        prop_assert!(step <= config.max_step() * (1.0 + 1e-5), "{} moved {step}", joint.name());
                    }
                }
            }
        }
    }
}

#[test]
fn a_far_target_is_reached_in_steps() {
    let config = LimiterConfig::default();
    let mut limiter = ActuationLimiter::new(&Actuation::default(), config);
    let mut request = *limiter.previous();
    request.position.legs.left.knee_pitch = 1.0;
    let (first, outcome) = limiter.limit(&request);
    assert!((first.position.legs.left.knee_pitch - config.max_step()).abs() < 1e-6);
    assert_eq!(
        outcome,
        LimitOutcome::Applied {
            clamped: 0,
            rate_limited: 1
        }
    );
    for _ in 0..100 {
        limiter.limit(&request);
    }
    assert!((limiter.previous().position.legs.left.knee_pitch - 1.0).abs() < 1e-6);
}

#[test]
fn out_of_range_targets_are_clamped_and_counted() {
    let mut limiter = ActuationLimiter::new(&Actuation::default(), LimiterConfig::default());
    let mut request = *limiter.previous();
    request.position.head_yaw = 100.0;
    request.stiffness.head_yaw = 2.0;
    for _ in 0..1000 {
        limiter.limit(&request);
    }
    assert_eq!(limiter.previous().position.head_yaw, JOINT_LIMITS.head_yaw.max);
    assert_eq!(limiter.previous().stiffness.head_yaw, 1.0);
    assert_eq!(limiter.clamp_count(), 2000);
}

#[test]
fn nan_is_rejected_and_named() {
    let mut limiter = ActuationLimiter::new(&Actuation::default(), LimiterConfig::default());
    let mut request = Actuation::default();
    request.stiffness.legs.right.ankle_roll = f32::NAN;
    let (written, outcome) = limiter.limit(&request);
    assert_eq!(written, *limiter.previous());
    let LimitOutcome::Rejected(rejection) = outcome else {
        panic!("accepted NaN")
    };
    assert_eq!(rejection.joint, JointId::RAnkleRoll);
    assert!(rejection.to_string().contains("RAnkleRoll"), "{rejection}");
    assert_eq!(limiter.rejection_count(), 1);
}
