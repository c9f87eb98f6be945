//! The joint side of the backlash with the links' inertia: a free joint accelerates as
//! torque / inertia instead of jumping across the play, closes the gap as an inelastic impact
//! (momentum kept), and rests on its limits.

use dexhand::actuation::{
    Actuator, ActuatorParams, ActuatorState, BacklashState, ExternalLoad, JointSide, Side,
    TrapezoidLoad,
};

const DT: f64 = 1e-5;
const INERTIA: f64 = 1e-4;
const TORQUE: f64 = 0.01;

/// A load that pushes the joint towards positive angles with `TORQUE` N m at all times.
fn pushing_load() -> ExternalLoad {
    ExternalLoad {
        disturbance: Some(TrapezoidLoad {
            amplitude: -TORQUE,
            t_on: f64::NEG_INFINITY,
            t_off: f64::INFINITY,
            ramp: 0.0,
        }),
        ..ExternalLoad::default()
    }
}

fn params(joint_side: Option<JointSide>) -> ActuatorParams {
    let mut p = ActuatorParams::default();
    p.friction.scale = 0.0;
    p.joint_side = joint_side;
    p
}

fn free_joint(upper: f64) -> Option<JointSide> {
    Some(JointSide {
        inertia: INERTIA,
        lower: -1.0,
        upper,
    })
}

#[test]
fn a_released_joint_moves_as_torque_over_inertia() {
    let act = Actuator::new(params(free_joint(1.0)), DT).unwrap();
    let load = pushing_load();
    let mut s = ActuatorState::at_rest(0.0);
    act.step(&mut s, 0.0, &load, 0.0);
    assert!(
        s.joint_angle < 1e-6,
        "one step moved the joint by {} rad",
        s.joint_angle
    );
    let a = TORQUE / INERTIA;
    let n = 1000;
    for k in 1..n {
        act.step(&mut s, 0.0, &load, k as f64 * DT);
    }
    let t = n as f64 * DT;
    assert_eq!(s.backlash, BacklashState::Free);
    assert!(
        (s.joint_speed() - a * t).abs() < 1e-3 * a * t,
        "{}",
        s.joint_speed()
    );
    let expected = 0.5 * a * t * t;
    assert!(
        (s.joint_angle - expected).abs() < 0.01 * expected,
        "{} vs {expected}",
        s.joint_angle
    );
    // the massless joint side crosses the whole play in the first step
    let act = Actuator::new(params(None), DT).unwrap();
    let mut s = ActuatorState::at_rest(0.0);
    act.step(&mut s, 0.0, &load, 0.0);
    let b = act.params().backlash.half_width;
    assert!((s.joint_angle - b).abs() < 1e-6, "{}", s.joint_angle);
}

#[test]
fn closing_the_gap_keeps_the_momentum() {
    let act = Actuator::new(params(free_joint(1.0)), DT).unwrap();
    let load = pushing_load();
    let mut s = ActuatorState::at_rest(0.0);
    let mut k = 0;
    let mut before = 0.0;
    while s.backlash == BacklashState::Free {
        before = s.free_joint_speed;
        act.step(&mut s, 0.0, &load, k as f64 * DT);
        k += 1;
        assert!(k < 100_000, "never engaged");
    }
    // pushed forward, the joint meets the extensor side of the play
    assert_eq!(s.backlash, BacklashState::Engaged(Side::Negative));
    let j = act.params().inertia();
    let v = INERTIA * before / (j + INERTIA);
    // the last free step adds at most a * dt to the joint's speed
    let slack = TORQUE / INERTIA * DT * INERTIA / (j + INERTIA);
    assert!(
        s.speed > 0.0 && (s.speed - v).abs() <= slack + 1e-12,
        "{} vs {v}",
        s.speed
    );
    assert_eq!(s.joint_speed(), s.speed);
}

#[test]
fn the_joint_limit_stops_a_free_joint() {
    let act = Actuator::new(params(free_joint(0.01)), DT).unwrap();
    let load = pushing_load();
    let mut s = ActuatorState::at_rest(0.0);
    for k in 0..5000 {
        act.step(&mut s, 0.0, &load, k as f64 * DT);
    }
    assert_eq!(s.joint_angle, 0.01);
    assert_eq!(s.joint_speed(), 0.0);
    assert_eq!(s.backlash, BacklashState::Free);
}

#[test]
fn a_bad_joint_side_is_an_error_naming_it() {
    let mut side = free_joint(1.0).unwrap();
    side.inertia = 0.0;
    let e = Actuator::new(params(Some(side)), DT).unwrap_err();
    assert!(e.to_string().contains("joint inertia"), "{e}");
    side.inertia = INERTIA;
    side.lower = 2.0;
    let e = Actuator::new(params(Some(side)), DT).unwrap_err();
    assert!(e.to_string().contains("joint lower stop"), "{e}");
}
