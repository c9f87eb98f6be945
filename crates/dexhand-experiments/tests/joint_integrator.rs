//! Integrator accuracy: exact ZOH against an independent RK4 reference, and step-size
//! convergence of the closed loop (h against h/2 changes results by < 3 %).

use dexhand::actuation::*;
use dexhand_experiments::chapter4::{run_joint_scenario, JointScenario};

/// RK4 of Eq. 4.37 (with the gear ratio) for a constant voltage and load torque.
fn rk4(p: &ActuatorParams, x: [f64; 3], u: f64, tl: f64, h: f64, n: usize) -> [f64; 3] {
    let m = p.motor;
    let f = |x: [f64; 3]| {
        [
            (u - m.resistance * x[0] - m.speed_constant * p.gearbox.ratio * x[1]) / m.inductance,
            p.b1() * x[0] - p.b2() * tl,
            x[1],
        ]
    };
    let mut x = x;
    for _ in 0..n {
        let k1 = f(x);
        let a = |k: [f64; 3], s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
        let k2 = f(a(k1, h / 2.0));
        let k3 = f(a(k2, h / 2.0));
        let k4 = f(a(k3, h));
        for j in 0..3 {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    x
}

#[test]
fn exact_zoh_matches_rk4_while_sliding_against_friction() {
    let p = ActuatorParams::default();
    let act = Actuator::new(p, 20e-6).unwrap();
    let mut s = ActuatorState {
        current: 0.3,
        speed: 2.0,
        angle: 0.5,
        joint_angle: 0.47,
        free_joint_speed: 0.0,
        backlash: BacklashState::Engaged(Side::Positive),
        stuck: false,
    };
    let load = ExternalLoad::default();
    // the friction at the joint angle changes slowly; take it from the first step
    let m = act.step(&mut s, 8.0, &load, 0.0);
    let tl = m.load_torque;
    let x0 = rk4(&p, [0.3, 2.0, 0.5], 8.0, tl, 1e-7, 200);
    assert!((s.current - x0[0]).abs() < 1e-9 && (s.speed - x0[1]).abs() < 1e-9);
    // 10 ms of sliding with the ZOH step vs a fine RK4 with the friction frozen
    let mut s2 = s;
    let mut x = [s.current, s.speed, s.angle];
    for k in 0..500 {
        let m = act.step(&mut s2, 8.0, &load, k as f64 * 20e-6);
        x = rk4(&p, x, 8.0, m.load_torque, 1e-7, 200);
        assert!((s2.current - x[0]).abs() < 1e-7, "step {k}");
        assert!((s2.speed - x[1]).abs() < 1e-7);
        assert!((s2.angle - x[2]).abs() < 1e-9);
    }
}

fn run_with_dt(
    scenario: JointScenario,
    dt: f64,
    duration: f64,
) -> dexhand_experiments::chapter4::JointResult {
    let mut s = scenario.default_settings();
    s.set("dt", &dt.to_string()).unwrap();
    s.set("duration", &duration.to_string()).unwrap();
    run_joint_scenario(scenario, &s).unwrap()
}

fn rel_rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let d: f64 = (0..n).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    let r: f64 = (0..n).map(|k| a[k].powi(2)).sum::<f64>();
    (d / r.max(1e-300)).sqrt()
}

#[test]
fn halving_the_default_step_changes_the_position_response_by_less_than_3_percent() {
    let h = JointScenario::Position.default_settings().dt;
    let a = run_with_dt(JointScenario::Position, h, 0.6);
    let b = run_with_dt(JointScenario::Position, h / 2.0, 0.6);
    let (ta, tb) = (
        a.trace.column("theta").unwrap(),
        b.trace.column("theta").unwrap(),
    );
    assert_eq!(ta.len(), tb.len());
    let max_d = ta
        .iter()
        .zip(tb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(max_d < 0.03 * 1.0, "max |dtheta| = {max_d}");
    let di = rel_rms_diff(
        a.trace.column("current").unwrap(),
        b.trace.column("current").unwrap(),
    );
    assert!(di < 0.03, "relative RMS current difference {di}");
    let dw = rel_rms_diff(
        a.trace.column("omega").unwrap(),
        b.trace.column("omega").unwrap(),
    );
    assert!(dw < 0.03, "relative RMS speed difference {dw}");
    for key in ["rise_time", "settling_time_5pct"] {
        let (x, y) = (a.metric(key).unwrap(), b.metric(key).unwrap());
        assert!((x - y).abs() <= 0.03 * x, "{key}: {x} vs {y}");
    }
}

#[test]
fn halving_the_default_step_changes_the_open_loop_response_by_less_than_3_percent() {
    let h = JointScenario::OpenLoop.default_settings().dt;
    let a = run_with_dt(JointScenario::OpenLoop, h, 0.4);
    let b = run_with_dt(JointScenario::OpenLoop, h / 2.0, 0.4);
    for c in ["theta", "omega", "current"] {
        let d = rel_rms_diff(a.trace.column(c).unwrap(), b.trace.column(c).unwrap());
        assert!(d < 0.03, "{c}: {d}");
    }
}
