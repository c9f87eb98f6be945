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
