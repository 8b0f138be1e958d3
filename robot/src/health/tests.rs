use super::*;

fn statuses(joint: JointId, status: u8) -> Joints<u8> {
    let mut values = [0u8; JOINT_COUNT];
    values[joint.lola_index()] = status;
    Joints::from_lola_array(values)
}

fn battery(charge: f32, current: f32) -> Battery {
    Battery {
        charge,
        status: 0.0,
        current,
        temperature: 30.0,
    }
}

const DISCHARGING: f32 = -1.5;

fn seconds(value: f64) -> Duration {
    Duration::from_secs_f64(value)
}

#[test]
fn a_level_rises_at_once_and_falls_only_after_the_cool_down() {
    let mut health = Health::new(HealthConfig::default());
    let full = battery(1.0, DISCHARGING);
    let knee = JointId::LKneePitch;
    let changes = health.update(seconds(0.0), &statuses(knee, 2), &full);
    assert_eq!(changes.heat, Some((knee, HeatLevel::VeryHot)));
    // The firmware flaps back to hot: the level holds for the cool-down.
    assert_eq!(health.update(seconds(1.0), &statuses(knee, 1), &full).heat, None);
    assert_eq!(health.update(seconds(5.9), &statuses(knee, 1), &full).heat, None);
    assert_eq!(health.hottest(), (knee, HeatLevel::VeryHot));
    // Back up briefly: the cool-down starts over.
    assert_eq!(health.update(seconds(6.0), &statuses(knee, 2), &full).heat, None);
    assert_eq!(health.update(seconds(7.0), &statuses(knee, 1), &full).heat, None);
    assert_eq!(health.update(seconds(11.9), &statuses(knee, 1), &full).heat, None);
    assert_eq!(
        health.update(seconds(12.0), &statuses(knee, 1), &full).heat,
        Some((knee, HeatLevel::Hot))
    );
}

#[test]
fn very_hot_caps_that_joint_and_refuses_walks_critical_refuses_arming() {
    let mut health = Health::new(HealthConfig::default());
    let full = battery(1.0, DISCHARGING);
    let ankle = JointId::RAnklePitch;
    assert_eq!(health.refuse_walk(), None);
    health.update(seconds(0.0), &statuses(ankle, 2), &full);
    let mut stiffness = Joints::splat(1.0f32);
    health.limit_stiffness(&mut stiffness);
    assert_eq!(stiffness.get(ankle), 0.6);
    assert_eq!(stiffness.get(JointId::LAnklePitch), 1.0);
    assert_eq!(
        health.refuse_walk(),
        Some(NackReason::Overheated {
            joint: ankle,
            level: HeatLevel::VeryHot
        })
    );
    assert_eq!(health.refuse_arm(), None);
    let changes = health.update(seconds(1.0), &statuses(ankle, 3), &full);
    assert!(changes.critical());
    assert!(health.refuse_arm().is_some());
}

#[test]
fn the_battery_warns_then_sits_with_hysteresis_and_never_while_charging() {
    let mut health = Health::new(HealthConfig::default());
    let cool = Joints::splat(0u8);
    let mut at = |charge: f32, current: f32| {
        health
            .update(seconds(0.0), &cool, &battery(charge, current))
            .battery
    };
    assert_eq!(at(0.5, DISCHARGING), None);
    assert_eq!(at(0.19, DISCHARGING), Some(BatteryLevel::Low));
    // Noise around the threshold does not flap: 0.22 is within the 0.03 margin.
    assert_eq!(at(0.22, DISCHARGING), None);
    assert_eq!(at(0.24, DISCHARGING), Some(BatteryLevel::Normal));
    assert_eq!(at(0.04, DISCHARGING), Some(BatteryLevel::Critical));
    assert_eq!(at(0.06, DISCHARGING), None);
    // Plugged in: charging clears the level whatever the charge.
    assert_eq!(at(0.06, 0.8), Some(BatteryLevel::Normal));
    assert_eq!(at(f32::NAN, DISCHARGING), None);
}

#[test]
fn a_critical_battery_refuses_walks_and_arming() {
    let mut health = Health::new(HealthConfig::default());
    let changes = health.update(seconds(0.0), &Joints::splat(0), &battery(0.01, DISCHARGING));
    assert!(changes.critical());
    assert_eq!(health.refuse_walk(), Some(NackReason::BatteryCritical));
    assert_eq!(health.refuse_arm(), Some(NackReason::BatteryCritical));
}
