//! Joint-scenario settings, errors and robustness: no NaN for parameters in their documented range,
//! a typed error naming the key outside it.

use dexhand_experiments::chapter4::*;
use proptest::prelude::*;

#[test]
fn every_scenario_runs_briefly_with_finite_output() {
    for sc in JointScenario::ALL {
        let mut s = sc.default_settings();
        s.apply_overrides(&["duration=0.12"]).unwrap();
        let r = run_joint_scenario(sc, &s).unwrap_or_else(|e| panic!("{}: {e}", sc.name()));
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
    let mut s = JointSettings::default();
    let key_of = |e: JointError| match e {
        JointError::UnknownKey { key, .. }
        | JointError::BadValue { key, .. }
        | JointError::OutOfRange { key, .. } => key,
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
        Err(JointError::Malformed { .. })
    ));
    assert!(matches!(
        JointScenario::from_name("nope"),
        Err(JointError::UnknownScenario { .. })
    ));
    // error messages carry the key and the value
    let msg = JointSettings::default()
        .set("la", "-1")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("la") && msg.contains("-1"), "{msg}");
    // a sample period shorter than the step is a consistency error
    let mut s = JointSettings::default();
    s.set("sample_outer", "1e-7").unwrap();
    assert!(run_joint_scenario(JointScenario::Position, &s).is_err());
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
        scenario in 0usize..JointScenario::ALL.len(),
    ) {
        let sc = JointScenario::ALL[scenario];
        let mut s = sc.default_settings();
        let law = if sign { "sign" } else { "tanh" };
        s.apply_overrides(&[
            "duration=0.06".to_string(), "dt=1e-5".to_string(), "record_dt=1e-3".to_string(),
            format!("ra={ra}"), format!("la={la}"), format!("xi={xi}"), format!("gamma={gamma}"),
            format!("lambda={lambda}"), format!("c={c}"), format!("backlash={backlash}"),
            format!("friction_scale={friction}"), format!("u_max={u_max}"), format!("law={law}"),
        ]).unwrap();
        let r = run_joint_scenario(sc, &s).unwrap();
        for c in &r.trace.columns {
            prop_assert!(c.iter().all(|v| v.is_finite()));
        }
        let v = r.trace.column("voltage").unwrap();
        prop_assert!(v.iter().all(|x| x.abs() <= u_max + 1e-9));
    }
}

#[test]
fn open_loop_steady_speed_is_below_the_no_load_speed() {
    let r = run_joint_scenario(
        JointScenario::OpenLoop,
        &JointScenario::OpenLoop.default_settings(),
    )
    .unwrap();
    let v0 = r.metric("no_load_speed").unwrap();
    let pos = r.metric("steady_speed_positive").unwrap();
    let neg = r.metric("steady_speed_negative").unwrap();
    assert!((v0 - 5.0 / (10.4e-3 * 67.0)).abs() < 1e-9);
    assert!(pos > 0.5 && pos < v0, "{pos} vs {v0}");
    assert!(neg < -0.5 && -neg < v0, "{neg} vs {v0}");
    // crossing the play unloaded, the speed peaks above the loaded steady speed
    assert!(r.metric("peak_speed").unwrap() > pos);
    assert!(r.metric("backlash_time_per_half_period").unwrap() > 0.0);
}

#[test]
fn voltage_never_exceeds_the_saturation() {
    for (scenario, extra) in [
        (JointScenario::Position, vec![]),
        (JointScenario::Position, vec!["u_max=4"]),
        (JointScenario::Speed, vec![]),
        (JointScenario::Position, vec!["law=sign", "lambda=80"]),
        (JointScenario::Pwm, vec!["duration=0.15"]),
        (JointScenario::OpenLoop, vec!["voltage_amp=30"]),
    ] {
        let mut s = scenario.default_settings();
        s.apply_overrides(&["duration=0.3"]).unwrap();
        s.apply_overrides(&extra).unwrap();
        let r = run_joint_scenario(scenario, &s).unwrap();
        let v = r.trace.column("voltage").unwrap();
        let peak = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            peak <= s.u_max + 1e-12,
            "{scenario:?} {extra:?}: {peak} > {}",
            s.u_max
        );
        assert!(
            peak > 0.5 * s.u_max.min(5.0),
            "{scenario:?}: the loop should use the voltage"
        );
    }
}

#[test]
fn reaching_time_falls_and_chattering_rises_with_lambda() {
    let mut rise = vec![];
    let mut chatter = vec![];
    for lambda in [8.0, 30.0, 80.0] {
        let mut s = JointScenario::Position.default_settings();
        s.apply_overrides(&["duration=0.8", &format!("lambda={lambda}")])
            .unwrap();
        let r = run_joint_scenario(JointScenario::Position, &s).unwrap();
        rise.push(r.metric("rise_time").unwrap());
        chatter.push(r.metric("chatter_current_rms_after_step").unwrap());
    }
    assert!(
        rise[0] > rise[1] && rise[1] > rise[2],
        "rise times {rise:?}"
    );
    assert!(
        chatter[0] < chatter[1] && chatter[1] < chatter[2],
        "chattering {chatter:?}"
    );
}

#[test]
fn speed_loop_tracks_with_a_friction_induced_steady_state_error() {
    let mut s = JointScenario::Speed.default_settings();
    s.apply_overrides(&["duration=0.25"]).unwrap();
    let r = run_joint_scenario(JointScenario::Speed, &s).unwrap();
    let e = r.metric("steady_state_error").unwrap();
    // the speed reaches the reference up to a finite error set by the friction
    assert!(e > 0.0 && e < 0.2 * 5.0, "{e}");
    assert!(r.metric("rise_time").unwrap() < 0.05);
}

#[test]
fn the_report_reads_only_folders_that_run_all_writes() {
    use dexhand_experiments::report::chapter4::{report_jobs, report_markdown};
    let jobs = report_jobs(&[]);
    let dirs: Vec<&str> = jobs.iter().map(|j| j.dir.as_str()).collect();
    let mut unique = dirs.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), dirs.len(), "two runs write one folder");
    for s in JointScenario::ALL {
        assert!(dirs.contains(&s.name()), "{}", s.name());
    }
    // with no runs every table row reads `n/a`; each row names its folder as (`dir`)
    let md = report_markdown(&[]);
    let mut rows = 0;
    for part in md.split("(`").skip(1) {
        let dir = part.split('`').next().unwrap();
        assert!(
            dirs.contains(&dir),
            "the report reads `{dir}`, which no run writes"
        );
        rows += 1;
    }
    assert!(rows >= 20, "{rows} rows");
    assert!(!md.contains("holds in the model"));
    // every variant's overrides are valid on top of its scenario's defaults
    for j in &jobs {
        j.settings(None)
            .unwrap_or_else(|e| panic!("{}: {e}", j.dir));
    }
    let with_set = report_jobs(&["duration=0.1".to_string()]);
    assert!(with_set
        .iter()
        .all(|j| j.overrides.first().map(String::as_str) == Some("duration=0.1")));
}

#[test]
fn summary_json_holds_the_metrics_and_settings_that_reproduce_the_run() {
    use dexhand_experiments::report::chapter4::summary_json;
    let sc = JointScenario::HybridTorque;
    let mut s = sc.default_settings();
    s.apply_overrides(&["duration=0.2", "torque_wave=sine", "law=sign"])
        .unwrap();
    let r = run_joint_scenario(sc, &s).unwrap();
    let summary = summary_json(&r, 0.5);
    assert_eq!(summary["scenario"], "hybrid-torque");
    let metrics = summary["metrics"].as_object().unwrap();
    assert_eq!(metrics.len(), r.metrics.len());
    for m in &r.metrics {
        assert_eq!(metrics[&m.name].as_f64(), m.value, "{}", m.name);
        assert_eq!(summary["metric_units"][&m.name], m.unit.as_str());
    }
    assert_eq!(summary["real_time_factor"].as_f64(), Some(0.2 / 0.5));
    // the settings block reads back as the settings of the run
    let back: JointSettings = serde_json::from_value(summary["settings"].clone()).unwrap();
    assert_eq!(back, s);
    assert_eq!(summary["settings"]["law"], "Sign");
    assert_eq!(summary["settings"]["torque_wave"], "sine");
}
