//! Sliding-mode controllers: the corrected current law, voltage saturation, and the lambda
//! trade-off of Fig. 4.28-4.30.

use dexhand::actuation::ActuatorParams;
use dexhand::control::*;

#[test]
fn corrected_current_law_converges_and_the_printed_sign_would_diverge() {
    // blocked rotor (w = 0): La di/dt = u - Ra i
    let p = ActuatorParams::default();
    let m = p.motor;
    let mut smc = CurrentSmc::new(CurrentSmcParams::default(), &p).unwrap();
    let (h, i_ref) = (1e-6, 0.3);
    let mut i = 0.0;
    let mut printed = 0.0f64;
    let (xi, gamma) = (5.0, 20.0);
    for _ in 0..200_000 {
        let u = smc.step(
            i_ref,
            &Measurement {
                current: i,
                ..Default::default()
            },
            h,
        );
        i += h * (u - m.resistance * i) / m.inductance;
        // Eq. 4.44 as printed, with the 1/a1 fixed but the reaching-law sign as printed
        let s = i_ref - printed;
        let u_p = (m.inductance * (-xi * s.signum() - gamma * s) + m.resistance * printed)
            .clamp(-10.0, 10.0);
        printed += h * (u_p - m.resistance * printed) / m.inductance;
    }
    // 0.2 s with gamma = 20 1/s: s decays as exp(-gamma t) plus the xi slope
    assert!((i - i_ref).abs() < 0.02, "{i}");
    assert!(
        (printed - i_ref).abs() > 0.3,
        "the printed sign should run away: {printed}"
    );
}

#[test]
fn switching_functions() {
    assert_eq!(SwitchLaw::Sign.apply(-0.1), -1.0);
    assert_eq!(SwitchLaw::Sign.apply(0.0), 0.0);
    assert!((SwitchLaw::Tanh.apply(0.5) - 0.5f64.tanh()).abs() < 1e-15);
}

#[test]
fn torque_pi_is_clamped_with_anti_windup() {
    let mut pi = TorquePi::new(TorquePiParams::default()).unwrap();
    let m = Measurement::default();
    let mut out = 0.0;
    for _ in 0..1000 {
        out = pi.step(1.0, &m, 0.02);
    }
    assert!((out - 10f64.to_radians()).abs() < 1e-12);
    // once the error reverses, the output leaves the clamp at once (no wound-up integral)
    let m2 = Measurement {
        current: 1.2,
        ..Default::default()
    };
    let back = pi.step(1.0, &m2, 0.02);
    assert!(back < 10f64.to_radians() - 1e-3, "{back}");
}

#[test]
fn force_pid_adds_displacement_when_the_force_is_short() {
    let mut pid = ForcePid::new(ForcePidParams::default()).unwrap();
    let m = Measurement {
        force: 0.5,
        ..Default::default()
    };
    let a = pid.step(1.0, &m, 0.02);
    let b = pid.step(1.0, &m, 0.02);
    assert!(a > 0.0 && b > a, "{a} {b}");
    let m = Measurement {
        force: 1.5,
        ..Default::default()
    };
    assert!(pid.step(1.0, &m, 0.02) < b);
}

#[test]
fn zoh_sampler_fires_every_period() {
    let mut s = ZohSampler::new(0.02, 5e-3).unwrap();
    let fired: Vec<bool> = (0..9).map(|_| s.due()).collect();
    assert_eq!(
        fired,
        [true, false, false, false, true, false, false, false, true]
    );
    assert!((s.period() - 0.02).abs() < 1e-15);
    assert!(ZohSampler::new(1e-4, 1e-3).is_err());
    assert!(ZohSampler::new(0.0, 1e-3).unwrap().due());
}

#[test]
fn speed_and_position_smc_follow_their_current_laws() {
    // Eq. 4.41 and 4.48 written out against the nominal friction, at rest and moving
    let p = ActuatorParams::default();
    let (b1, b2) = (p.b1(), p.b2());
    let friction = NominalFriction::new(&p);
    let mut speed = SpeedSmc::new(SpeedSmcParams::default(), &p).unwrap();
    let mut position = PositionSmc::new(PositionSmcParams::default(), &p).unwrap();
    let (c, lambda) = (1000.0, 30.0);
    for (theta, omega) in [(0.3, 0.0), (0.5, 2.0), (0.8, -1.5)] {
        let m = Measurement {
            theta,
            omega,
            ..Default::default()
        };
        let r = SpeedReference {
            omega: 1.0,
            accel: 4.0,
        };
        let s = r.omega - omega;
        let tl = friction.torque(theta, omega, s);
        let want = ((r.accel + b2 * tl).abs() + c * s.abs()) / b1 * s.tanh();
        assert!((speed.step(r, &m, 1e-4) - want).abs() <= 1e-12 * want.abs().max(1.0));
        let r = PositionReference {
            theta: 0.6,
            omega: 0.5,
            accel: -2.0,
        };
        let s = (r.omega - omega) + lambda * (r.theta - theta);
        let tl = friction.torque(theta, omega, s);
        let drive = r.accel + lambda * r.omega - lambda * omega;
        let want = ((drive + b2 * tl).abs() + c * s.abs()) / b1 * s.tanh();
        assert!((position.step(r, &m, 1e-4) - want).abs() <= 1e-12 * want.abs().max(1.0));
    }
}

#[test]
fn sine_derivatives_match_finite_differences_and_vanish_before_the_start() {
    let w = Waveform::Sine {
        before: 0.2,
        start: 0.5,
        offset: 0.65,
        amplitude: 0.5,
        frequency: 0.8,
    };
    let h = 1e-6;
    for t in [0.6, 1.3, 2.9] {
        let d = (w.value(t + h) - w.value(t - h)) / (2.0 * h);
        assert!((w.derivative(t) - d).abs() < 1e-6, "t = {t}");
        let dd = (w.derivative(t + h) - w.derivative(t - h)) / (2.0 * h);
        assert!((w.second_derivative(t) - dd).abs() < 1e-5, "t = {t}");
    }
    assert_eq!(w.derivative(0.4), 0.0);
    assert_eq!(w.second_derivative(0.4), 0.0);
    let step = Waveform::Step {
        before: 0.0,
        after: 1.0,
        at: 0.1,
    };
    assert_eq!(step.derivative(0.5), 0.0);
    assert_eq!(step.second_derivative(0.5), 0.0);
}
