//! Actuator model constants, friction, open-loop behaviour and parameter validation.

use dexhand::actuation::*;
use dexhand::error::OutOfRange;

#[test]
fn reflected_inertia_and_time_constants_match_table_4_2() {
    let p = ActuatorParams::default();
    let (m, g) = (p.motor, p.gearbox);
    let j = 0.541e-7 * 67.0 * 67.0 * 0.75 + 0.015e-7;
    assert!((g.reflected_inertia(&m) - j).abs() < 1e-15);
    assert!((p.inertia() - j).abs() < 1e-15);
    // tau_m = Ra J / (eta N^2 Kt Kv) ~ 7 ms (Table 4.2: 6.91 ms)
    let tau_m = g.mechanical_time_constant(&m);
    assert!((tau_m - 14.1 * j / (0.75 * 67.0 * 67.0 * 10.4e-3 * 10.4e-3)).abs() < 1e-12);
    assert!((tau_m - 6.91e-3).abs() < 0.25e-3, "tau_m = {tau_m}");
    // La / Ra ~ 34 us
    assert!((m.electrical_time_constant() - 34.4e-6).abs() < 0.1e-6);
    // Eq. 4.37 with the gear ratio
    assert!((p.b1() - 67.0 * 0.75 * 10.4e-3 / j).abs() < 1e-9);
    assert!((p.b2() - 1.0 / j).abs() < 1e-6);
}

fn poly(a: [f64; 5], x: f64) -> f64 {
    a[0] * x.powi(4) + a[1] * x.powi(3) + a[2] * x.powi(2) + a[3] * x + a[4]
}

#[test]
fn friction_values_at_0_and_90_degrees() {
    let f = SheathFriction::default();
    let pos = [
        1.4554e-8,
        -3.297202e-6,
        1.51229149e-5,
        6.930741273e-4,
        -1.376147477,
    ];
    let neg = [
        -1.52716e-8,
        1.6828153e-6,
        -3.58629942e-5,
        -6.03088395e-4,
        0.9542918409,
    ];
    assert!((f.motor_side_mnm(0.0, Direction::Positive) + 1.376147477).abs() < 1e-12);
    assert!((f.motor_side_mnm(0.0, Direction::Negative) - 0.9542918409).abs() < 1e-12);
    let ninety = std::f64::consts::FRAC_PI_2;
    let p90 = poly(pos, 90.0);
    let n90 = poly(neg, 90.0);
    assert!((p90 + 2.6404).abs() < 1e-3, "{p90}");
    assert!((n90 - 0.8343).abs() < 1e-3, "{n90}");
    assert!((f.motor_side_mnm(ninety, Direction::Positive) - p90).abs() < 1e-9);
    assert!((f.motor_side_mnm(ninety, Direction::Negative) - n90).abs() < 1e-9);
    // clipped outside [-10, 90] deg
    assert_eq!(
        f.motor_side_mnm(2.0, Direction::Positive),
        f.motor_side_mnm(ninety, Direction::Positive)
    );
    // load side: N eta |Fc| 1e-3 N m, ~0.069 N m at 0 deg for positive motion
    let n_eta = 67.0 * 0.75;
    assert!(
        (f.load_side_magnitude(0.0, Direction::Positive, n_eta) - n_eta * 1.376147477e-3).abs()
            < 1e-12
    );
    // peak over 0.15..0.5 rad ~ 0.071 N m
    let peak = f.peak_load_side(0.15, 0.5, n_eta);
    assert!((peak - 0.071).abs() < 1e-3, "{peak}");
}

fn engaged_moving(w: f64) -> ActuatorState {
    ActuatorState {
        current: 0.0,
        speed: w,
        angle: 0.5,
        joint_angle: 0.5 - w.signum() * 0.03,
        free_joint_speed: 0.0,
        backlash: BacklashState::Engaged(if w > 0.0 {
            Side::Positive
        } else {
            Side::Negative
        }),
        stuck: false,
    }
}

#[test]
fn friction_opposes_motion_and_stops_the_joint_without_reversing_it() {
    // zero voltage: the back-emf current brakes too; friction must bring the joint to rest
    // from either direction and never reverse it (the gearbox itself may then drift into the
    // play on the residual current, where it carries no load)
    let act = Actuator::new(ActuatorParams::default(), 5e-6).unwrap();
    let load = ExternalLoad::default();
    for w0 in [3.0, -3.0] {
        let mut s = engaged_moving(w0);
        let mut prev = w0.abs();
        for k in 0..20_000 {
            let m = act.step(&mut s, 0.0, &load, k as f64 * 5e-6);
            if let TransmissionMode::Sliding { load_torque, dir } = m.mode {
                assert!(load_torque * dir > 0.0, "friction must oppose motion");
            }
            assert!(s.joint_speed() * w0 >= 0.0, "joint speed reversed");
            if s.backlash != BacklashState::Free {
                assert!(s.speed.abs() <= prev + 1e-9, "speed grew while coasting");
                prev = s.speed.abs();
            }
        }
        assert_eq!(s.joint_speed(), 0.0);
        let rest = s.joint_angle;
        // re-engage at rest
        let mut s = engaged_moving(w0);
        s.speed = 0.0;
        s.stuck = true;
        s.joint_angle = rest;
        s.angle = rest + w0.signum() * 0.03;
        // a drive below the friction keeps it stuck
        let hold = 0.5
            * act
                .params()
                .friction_torque(s.joint_angle, Direction::of(w0));
        let i = act.params().current_for_torque(hold) * w0.signum();
        let u = i * act.params().motor.resistance;
        for k in 0..20_000 {
            act.step(&mut s, u, &load, k as f64 * 5e-6);
        }
        assert_eq!(s.speed, 0.0, "moved under a drive below friction");
        assert_eq!(s.joint_angle, rest);
    }
}

#[test]
fn invalid_parameters_are_errors_naming_the_parameter() {
    let mut p = ActuatorParams::default();
    p.motor.inductance = -1e-3;
    match Actuator::new(p, 5e-6) {
        Err(ActuatorError::OutOfRange(OutOfRange { name, .. })) => assert_eq!(name, "inductance"),
        other => panic!("{other:?}"),
    }
    let p = ActuatorParams::default();
    assert!(matches!(
        Actuator::new(p, 0.0),
        Err(ActuatorError::OutOfRange(OutOfRange { name: "dt", .. }))
    ));
    // the message names the setting and the value, and the range it was checked against
    let e = Actuator::new(ActuatorParams::default(), -1.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "`dt` = -1 is out of range: expected [1e-8, 0.01] s"
    );
    let mut p = ActuatorParams::default();
    p.gearbox.efficiency = f64::NAN;
    assert!(p.validate().is_err());
    let mut p = ActuatorParams::default();
    p.backlash.half_width = -0.1;
    assert!(p.validate().is_err());
    let pwm = Pwm {
        frequency: 0.0,
        ..Pwm::default()
    };
    assert!(pwm.validate().is_err());
}

#[test]
fn wall_torque_is_lever_times_force_and_jt_f_agrees() {
    let w = Wall::default();
    let th = w.angle + 0.01;
    let f = w.force(th, 0.0);
    assert!((f - 1000.0 * 0.096 * 0.01).abs() < 1e-12);
    assert!((w.torque(th, 0.0) - 0.096 * f).abs() < 1e-15);
    assert_eq!(w.force(w.angle - 0.01, 0.0), 0.0);
    // straight finger, fingertip velocity along y for FFJ3: J = [0, L, 0]^T
    let j = nalgebra::DMatrix::from_row_slice(3, 1, &[0.0, 0.096, 0.0]);
    let mut tau = nalgebra::DVector::zeros(1);
    joint_torques_from_force(&j, &nalgebra::Vector3::new(0.0, f, 0.0), &mut tau).unwrap();
    assert!((tau[0] - w.torque(th, 0.0)).abs() < 1e-15);
    let mut bad = nalgebra::DVector::zeros(2);
    assert!(joint_torques_from_force(&j, &nalgebra::Vector3::zeros(), &mut bad).is_err());
}
