//! Scenario settings, errors and robustness: no NaN for parameters in their documented range,
//! a typed error naming the key outside it.

use dexhand::control::scenarios::{ScenarioError, KEYS};
use dexhand::control::*;
use proptest::prelude::*;

#[test]
fn every_scenario_runs_briefly_with_finite_output() {
    for sc in Scenario::ALL {
        let mut s = sc.default_settings();
        s.apply_overrides(&["duration=0.12"]).unwrap();
        let r = run_scenario(sc, &s).unwrap_or_else(|e| panic!("{}: {e}", sc.name()));
        assert!(!r.trace.is_empty());
        assert_eq!(r.trace.names[0], "t");
        for (n, c) in r.trace.names.iter().zip(&r.trace.columns) {
            assert!(
                c.iter().all(|v| v.is_finite()),
                "{}: column {n} not finite",
                sc.name()
            );
        }
        assert!(!r.metrics.is_empty());
    }
}

#[test]
fn bad_input_is_a_typed_error_naming_the_key() {
    let mut s = ScenarioSettings::default();
    let key_of = |e: ScenarioError| match e {
        ScenarioError::UnknownKey { key, .. }
        | ScenarioError::BadValue { key, .. }
        | ScenarioError::OutOfRange { key, .. } => key,
        other => panic!("{other:?}"),
    };
    assert_eq!(key_of(s.set("la", "-0.001").unwrap_err()), "la");
    assert_eq!(
        key_of(s.set("voltage_period", "0").unwrap_err()),
        "voltage_period"
    );
    assert_eq!(
        key_of(s.set("omega_period", "0").unwrap_err()),
        "omega_period"
    );
    assert_eq!(key_of(s.set("pwm_freq", "0").unwrap_err()), "pwm_freq");
    assert_eq!(key_of(s.set("not_a_key", "1").unwrap_err()), "not_a_key");
    assert_eq!(key_of(s.set("lambda", "fast").unwrap_err()), "lambda");
    assert_eq!(key_of(s.set("dt", "NaN").unwrap_err()), "dt");
    assert_eq!(
        key_of(s.set("delay_model", "magic").unwrap_err()),
        "delay_model"
    );
    assert!(matches!(
        s.apply_overrides(&["lambda"]),
        Err(ScenarioError::Malformed { .. })
    ));
    assert!(matches!(
        Scenario::from_name("nope"),
        Err(ScenarioError::UnknownScenario { .. })
    ));
    // error messages carry the key and the value
    let msg = ScenarioSettings::default()
        .set("la", "-1")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("la") && msg.contains("-1"), "{msg}");
    // a sample period shorter than the step is a consistency error
    let mut s = ScenarioSettings::default();
    s.set("sample_outer", "1e-7").unwrap();
    assert!(run_scenario(Scenario::Position, &s).is_err());
    assert!(KEYS.len() > 50);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn no_nan_for_parameters_in_their_documented_ranges(
        ra in 1.0f64..100.0,
        la in 1e-5f64..1e-2,
        xi in 0.0f64..1e3,
        gamma in 0.0f64..1e3,
        lambda in 0.5f64..500.0,
        c in 0.0f64..1e4,
        backlash in 0.0f64..0.2,
        friction in 0.0f64..5.0,
        u_max in 1.0f64..50.0,
        sign in any::<bool>(),
        scenario in 0usize..Scenario::ALL.len(),
    ) {
        let sc = Scenario::ALL[scenario];
        let mut s = sc.default_settings();
        let law = if sign { "sign" } else { "tanh" };
        s.apply_overrides(&[
            "duration=0.06".to_string(), "dt=1e-5".to_string(), "record_dt=1e-3".to_string(),
            format!("ra={ra}"), format!("la={la}"), format!("xi={xi}"), format!("gamma={gamma}"),
            format!("lambda={lambda}"), format!("c={c}"), format!("backlash={backlash}"),
            format!("friction_scale={friction}"), format!("u_max={u_max}"), format!("law={law}"),
        ]).unwrap();
        let r = run_scenario(sc, &s).unwrap();
        for c in &r.trace.columns {
            prop_assert!(c.iter().all(|v| v.is_finite()));
        }
        let v = r.trace.column("voltage").unwrap();
        prop_assert!(v.iter().all(|x| x.abs() <= u_max + 1e-9));
    }
}
