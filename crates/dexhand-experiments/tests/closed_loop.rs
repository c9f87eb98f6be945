//! Closed-loop whole hand (sim): grasp, knob, contacts' passivity, the J0 coupling, NaN-free
//! runs, real-time statistics from measured timestamps, parameter files.

use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::record::{ObjectShape, Recording, MAX_FRAMES};
use dexhand::sim::actuated_hand::HandActuation;
use dexhand::sim::fingertip_contact::{compute_contacts, ContactParams, TipContact};
use dexhand::sim::object::{Object, ObjectSpec, Sphere};
use dexhand::sim::{ActuatedHand, SimError};
use dexhand::HandData;
use dexhand_experiments::closed_loop::{
    ensemble, run_loop_scenario, LoopScenario, LoopScenarioSettings, Summary,
};
use dexhand_experiments::settings::{apply_overrides, merge_toml, SettingsError};
use nalgebra::Vector3;
use std::collections::HashSet;
use std::path::Path;

/// The summaries of five runs of `scenario` on the Shadow Hand, run `i` perturbed as run `i`
/// of an ensemble (the slow joint-error gain times `1 + i 1e-12`, [`ensemble::perturbed`]).
/// Each run's joint references stay within the velocity limits.
fn perturbed_runs(scenario: LoopScenario) -> Vec<Summary> {
    perturbed_runs_of(scenario, &LoopScenarioSettings::default())
}

/// [`perturbed_runs`] from `settings`.
fn perturbed_runs_of(scenario: LoopScenario, settings: &LoopScenarioSettings) -> Vec<Summary> {
    let model = shadow_hand();
    (0..5)
        .map(|i| {
            let s = run_loop_scenario(&model, scenario, &ensemble::perturbed(settings, i))
                .unwrap()
                .summary;
            let fastest = &s.fastest_reference;
            assert!(
                fastest.speed_rad_s <= fastest.limit_rad_s * (1.0 + 1e-9),
                "run {i}: {fastest:?}"
            );
            s
        })
        .collect()
}

/// The median of five values.
fn median_of_five(mut v: Vec<f64>) -> f64 {
    assert_eq!(v.len(), 5);
    v.sort_by(f64::total_cmp);
    v[2]
}

#[test]
fn grasp_reaches_and_holds_the_sphere() {
    // The hold is one sample of a sensitive system: the loop's arithmetic changed at the
    // rounding level (here: the slow joint-error gain times 1 + i 1e-12) gives other
    // contact transients (`dexhand run NAME --ensemble N`; the ensembles are in
    // docs/BENCHMARKS.md section 11). So the band is stated on five such runs: in every run,
    // over the hold (from 1.4 s), no contact lost, every tip's mean |F - F*| below 0.10 N
    // and its mean force within 0.3 N of the 1 N reference, no error beyond 0.6 N (10 runs:
    // worst tip 0.080-0.082 N, largest 0.44-0.54 N; 0.27 N and 0.74 N with the thumb's play
    // left to the force loop, `compensate_play_on_redundant_chains = false`).
    for (i, s) in perturbed_runs(LoopScenario::GraspSphere).iter().enumerate() {
        for f in &s.force {
            assert!((f.mean_n - 1.0).abs() < 0.3, "run {i}: {:?}", s.force);
            assert!(f.mean_abs_error_n < 0.10, "run {i}: {:?}", s.force);
            assert_eq!(f.contact_losses, 0, "run {i}: {:?}", s.force);
        }
        let max = s.force_max_abs_error_n.unwrap();
        assert!(max < 0.6, "run {i}: largest |F - F*| {max} N");
        assert!(s.max_coupling_violation_rad <= 1e-12);
    }
}

/// The loop settings before the play compensation (docs/DESIGN.md section 12): the
/// joint-error integrator on `ref - joint`, frozen under load on every chain.
fn settings_before_play_compensation() -> LoopScenarioSettings {
    let mut settings = LoopScenarioSettings::default();
    settings.loop_settings.correction_excludes_lag = false;
    settings.loop_settings.compensate_play_on_redundant_chains = false;
    settings
}

#[test]
fn correcting_the_unheld_joints_holds_the_thumb() {
    // With the joint-error integrator on the part of each motor its contact does not hold,
    // THJ2 (near-zero lever on the thumb's force) no longer crosses its backlash in the hold
    // (docs/BENCHMARKS.md section 11; 10 runs: mean 0.088-0.098 N, largest 0.34-0.38 N,
    // against 0.11-0.12 N and 0.74-0.75 N without): in five runs no contact lost, the mean
    // |F - F*| below 0.10 N and none beyond 0.45 N.
    let mut settings = settings_before_play_compensation();
    settings.loop_settings.correct_unheld_joints = true;
    for (i, s) in perturbed_runs_of(LoopScenario::GraspSphere, &settings)
        .iter()
        .enumerate()
    {
        for f in &s.force {
            assert_eq!(f.contact_losses, 0, "run {i}: {:?}", s.force);
        }
        let mean = s.force_mean_abs_error_n.unwrap();
        assert!(mean < 0.10, "run {i}: mean |F - F*| {mean} N");
        let max = s.force_max_abs_error_n.unwrap();
        assert!(max < 0.45, "run {i}: largest |F - F*| {max} N");
    }
}

#[test]
fn correcting_only_the_unheld_motors_meets_the_grasp_band() {
    // With the joint-error integrator in full on the motors whose share of the tip's normal
    // stiffness is below 0.1 (THJ1, THJ3, THJ4 in the grasp), the others frozen
    // (docs/BENCHMARKS.md section 11; 10 runs: mean 0.073-0.083 N, largest 0.40-0.41 N,
    // worst tip 0.083-0.094 N, against 0.11-0.12 N, 0.74-0.75 N and 0.27 N without): in five
    // runs no contact lost, every tip's mean |F - F*| below 0.10 N and none beyond 0.5 N.
    let mut settings = settings_before_play_compensation();
    settings.loop_settings.unheld_share_threshold = 0.1;
    for (i, s) in perturbed_runs_of(LoopScenario::GraspSphere, &settings)
        .iter()
        .enumerate()
    {
        for f in &s.force {
            assert_eq!(f.contact_losses, 0, "run {i}: {:?}", s.force);
            assert!(f.mean_abs_error_n < 0.10, "run {i}: {:?}", s.force);
        }
        let max = s.force_max_abs_error_n.unwrap();
        assert!(max < 0.5, "run {i}: largest |F - F*| {max} N");
    }
}

#[test]
fn the_pushed_sphere_stays_held() {
    // five runs perturbed as in the grasp test: every tip keeps its contact through the push
    // (at most one loss) with a mean |F - F*| below 0.2 N, and the mean over the tips below
    // 0.15 N (10 runs: worst tip 0.13-0.22 N, three runs with one loss; 0.19-0.30 N before
    // the play compensation)
    for (i, s) in perturbed_runs(LoopScenario::SpherePush).iter().enumerate() {
        for f in &s.force {
            assert!(f.contact_losses <= 1, "run {i}: {:?}", s.force);
            assert!(f.mean_abs_error_n < 0.2, "run {i}: {:?}", s.force);
        }
        let mean = s.force_mean_abs_error_n.unwrap();
        assert!(mean < 0.15, "run {i}: mean |F - F*| {mean} N");
    }
}

#[test]
fn knob_turns_by_the_asked_angle_with_regrasps() {
    // stated band, over five runs perturbed as in the grasp test (ensembles: docs/BENCHMARKS.md
    // section 11, -0.2..+1.0 deg over 10 runs): the released knob within 0.035 rad (2 deg) of
    // the asked angle in every run, the median within 0.0175 rad (1 deg), each with a
    // re-grasp
    let mut errors = Vec::new();
    for (i, s) in perturbed_runs(LoopScenario::KnobTurn).iter().enumerate() {
        let err = s.knob_angle_error_rad.unwrap();
        assert!(err.abs() < 0.035, "run {i}: knob error {err} rad");
        assert!(
            s.knob_strokes.unwrap() >= 2,
            "run {i}: a re-grasp was needed"
        );
        assert!(s.max_coupling_violation_rad <= 1e-12);
        errors.push(err.abs());
    }
    let median = median_of_five(errors);
    assert!(median < 0.0175, "median knob error {median} rad");
}

#[test]
fn knob_reaches_goals_other_than_the_default() {
    // 20 deg is less than one stroke (25 deg): the first stroke has no measured carry to aim
    // by, so it ends short and correction strokes finish (a single full stroke overshot by
    // about 2 deg); 60 deg takes four strokes. Band over five perturbed runs each (10 runs:
    // docs/BENCHMARKS.md section 11, 20 deg -0.2..+1.8, median +0.4; 60 deg -0.1..+1.0):
    // every run within 0.035 rad (2 deg), none with a single stroke, the median within
    // 0.0175 rad (1 deg) at 60 deg and 0.026 rad (1.5 deg) at 20 deg (these five: 1.1 deg)
    for (goal_deg, median_band) in [(20.0f64, 0.026), (60.0, 0.0175)] {
        let settings = LoopScenarioSettings {
            knob_angle: goal_deg.to_radians(),
            ..LoopScenarioSettings::default()
        };
        let mut errors = Vec::new();
        for (i, s) in perturbed_runs_of(LoopScenario::KnobTurn, &settings)
            .iter()
            .enumerate()
        {
            let err = s.knob_angle_error_rad.unwrap();
            assert!(
                err.abs() < 0.035,
                "{goal_deg} deg, run {i}: knob error {err} rad"
            );
            assert!(
                s.knob_strokes.unwrap() >= 2,
                "{goal_deg} deg, run {i}: one stroke"
            );
            errors.push(err.abs());
        }
        let median = median_of_five(errors);
        assert!(
            median < median_band,
            "{goal_deg} deg: median knob error {median} rad"
        );
    }
}

fn sphere_data(center: Vector3<f64>) -> (dexhand::HandModel, HandData, Object, ContactParams) {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &vec![0.0; model.dof()]).unwrap();
    compute_jacobians(&model, &mut data);
    let params = ContactParams::default();
    let object = Object::new(ObjectSpec::Sphere(Sphere {
        center: center.into(),
        radius: 0.02,
        mount: None,
    }))
    .unwrap();
    (model, data, object, params)
}

#[test]
fn contacts_are_passive_no_force_apart_no_pull() {
    let (model, data, _, params) = sphere_data(Vector3::zeros());
    let tip = data.tip_position(0);
    let n = model.dof();
    // apart: a sphere 1 mm beyond touching distance
    let dir = Vector3::new(0.0, -1.0, 0.0);
    let apart = tip - (0.02 + params.tip_radius + 1e-3) * dir;
    let (_, _, object, _) = sphere_data(apart);
    let mut c = vec![TipContact::default(); model.n_tips()];
    let qdot: Vec<f64> = (0..n)
        .map(|k| if k % 2 == 0 { 3.0 } else { -3.0 })
        .collect();
    compute_contacts(&params, &object, &data, &qdot, &mut c);
    assert!(!c[0].active && c[0].normal_force == 0.0);
    // touching (0.5 mm penetration), separating fast: the damper never pulls
    let inside = tip - (0.02 + params.tip_radius - 5e-4) * dir;
    let (_, _, object, _) = sphere_data(inside);
    for speed in [-50.0, -5.0, 0.0, 5.0, 50.0] {
        let qd: Vec<f64> = (0..n).map(|j| if j == 3 { speed } else { 0.0 }).collect();
        compute_contacts(&params, &object, &data, &qd, &mut c);
        assert!(c[0].normal_force >= 0.0);
        // friction dissipates
        assert!(c[0].friction_power() <= 1e-15, "{}", c[0].friction_power());
    }
}

#[test]
fn j0_split_free_motion_and_blocked_distal() {
    let model = shadow_hand();
    let mut hand = ActuatedHand::new(&model, &HandActuation::default(), 2e-5).unwrap();
    let mut q = vec![0.0; model.dof()];
    let ff1 = model.joint_index("FFJ1").unwrap();
    let ff2 = model.joint_index("FFJ2").unwrap();
    q[ff1] = 0.2;
    q[ff2] = 0.8;
    hand.reset(&q);
    let m = dexhand::sim::MOTOR_NAMES
        .iter()
        .position(|n| *n == "FFJ0")
        .unwrap();
    let zero = vec![0.0; model.dof()];
    let k0 = vec![0.0; hand.len()];
    // free motion: the split relaxes to J1 = J2 = J0 / 2
    for _ in 0..100 {
        hand.update_splits(&zero, &k0, &k0, 4e-5);
    }
    hand.joint_angles(&mut q);
    assert!(
        (q[ff1] - 0.5).abs() < 1e-9 && (q[ff2] - 0.5).abs() < 1e-9,
        "{} {}",
        q[ff1],
        q[ff2]
    );
    // a contact load opposing the distal joint holds it back: J1 < J2
    let mut load = vec![0.0; model.dof()];
    load[ff1] = 0.02;
    let mut k = vec![0.0; hand.len()];
    k[m] = 0.5;
    for _ in 0..200 {
        hand.update_splits(&load, &k, &k0, 4e-5);
    }
    hand.joint_angles(&mut q);
    assert!(q[ff1] < q[ff2] - 1e-3, "{} {}", q[ff1], q[ff2]);
    assert!((q[ff1] + q[ff2] - 1.0).abs() < 1e-12);
    // a load on the middle joint alone would want J1 > J2: clamped to J1 = J2
    let mut load = vec![0.0; model.dof()];
    load[ff2] = 0.02;
    for _ in 0..200 {
        hand.update_splits(&load, &k, &k0, 4e-5);
    }
    hand.joint_angles(&mut q);
    assert!(q[ff1] <= q[ff2] + 1e-12);
}

#[test]
fn a_pair_with_the_links_inertia_splits_in_finite_time() {
    use dexhand::model::builtin::SHADOW_SPLIT_INERTIA;
    let model = shadow_hand();
    let ff1 = model.joint_index("FFJ1").unwrap();
    let ff2 = model.joint_index("FFJ2").unwrap();
    let m = dexhand::sim::MOTOR_NAMES
        .iter()
        .position(|n| *n == "FFJ0")
        .unwrap();
    let mut q = vec![0.0; model.dof()];
    q[ff1] = 0.4;
    q[ff2] = 0.4;
    // a load opening the distal joint only: J1 leaves the J1 = J2 boundary
    let mut load = vec![0.0; model.dof()];
    let tau = 0.01;
    load[ff1] = tau;
    let zero = vec![0.0; 20];
    let h = 4e-5;
    let split_after = |params: &HandActuation, updates: usize| {
        let mut hand = ActuatedHand::new(&model, params, 2e-5).unwrap();
        hand.reset(&q);
        for _ in 0..updates {
            hand.update_splits(&load, &zero, &zero, h);
        }
        hand.split(m).unwrap()
    };
    // quasi-static (massless), the split jumps by its largest step in one update
    let massless = HandActuation::default();
    assert!((split_after(&massless, 1) - 0.35).abs() < 1e-12);
    // with the inertia it accelerates as tau / I
    let inertial = massless.with_link_inertia(&model).unwrap();
    assert!(0.4 - split_after(&inertial, 1) < 1e-5);
    let n = 100;
    let inertia = SHADOW_SPLIT_INERTIA[0].1;
    let t = n as f64 * h;
    let expected = 0.5 * tau / inertia * t * t;
    let moved = 0.4 - split_after(&inertial, n);
    assert!(
        (moved - expected).abs() < 0.05 * expected,
        "{moved} vs {expected} rad"
    );
}

#[test]
fn long_run_stays_finite_and_keeps_j1_le_j2() {
    let model = shadow_hand();
    let s = LoopScenarioSettings {
        duration: Some(6.0),
        record_every: 10,
        ..LoopScenarioSettings::default()
    };
    let out = run_loop_scenario(&model, LoopScenario::SpherePush, &s).unwrap();
    for c in out.motors.columns.iter().chain(&out.state.columns) {
        assert!(c.iter().all(|v| v.is_finite()));
    }
    assert!(out.summary.max_coupling_violation_rad <= 1e-12);
    assert!(
        out.summary.object_max_displacement_m > 1e-3,
        "the push moved the sphere"
    );
}

#[test]
fn realtime_stats_come_from_measured_timestamps() {
    let model = shadow_hand();
    let s = LoopScenarioSettings {
        duration: Some(0.2),
        realtime: true,
        ..LoopScenarioSettings::default()
    };
    let t0 = std::time::Instant::now();
    let out = run_loop_scenario(&model, LoopScenario::GraspSphere, &s).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let sm = &out.summary;
    assert_eq!(sm.ticks, 200);
    // paced: the run cannot finish before the last tick's slot
    assert!(sm.wall_s >= 0.199 && wall >= sm.wall_s);
    assert!(sm.latency.median_s > 0.0 && sm.latency.median_s <= sm.latency.p99_s);
    assert!(sm.latency.p99_s <= sm.latency.max_s);
    let latency = out.state.column("latency").unwrap();
    assert!(latency.iter().all(|v| *v > 0.0));
    let over = latency.iter().filter(|v| **v > 1e-3).count() as u64;
    assert!(
        sm.deadline_misses >= over,
        "misses counted from the same timestamps"
    );
    assert!(sm.deadline_misses_preempted <= sm.deadline_misses);
    let g = sm
        .realtime_scheduling
        .as_ref()
        .expect("a paced run says what it was granted");
    assert_eq!(
        g.fifo_priority.is_some() && g.cpu.is_some() && g.cpu_kept_awake && g.memory_locked,
        g.refused.is_empty(),
        "{g:?}"
    );
    // a FIFO loop sleeps through its slack (it would be throttled if it spun), else it spins
    assert_eq!(g.fifo_priority.is_some(), g.pacing.starts_with("sleep"));
}

#[test]
fn parameter_file_overrides_and_errors_name_the_key() {
    let p = Path::new("<string>");
    let h = HandActuation::from_toml_str(
        "[default]\nfriction_scale = 0.5\n[motor.THJ5]\nratio = 100.0\n",
        p,
    )
    .unwrap();
    assert_eq!(h.motors[0].friction.scale, 0.5);
    assert_eq!(h.motors[15].gearbox.ratio, 100.0);
    assert_eq!(h.motors[14].gearbox.ratio, 67.0);
    match HandActuation::from_toml_str("[motor.XXJ9]\nratio = 2.0\n", p) {
        Err(SimError::UnknownName { name, .. }) => assert_eq!(name, "XXJ9"),
        other => panic!("{other:?}"),
    }
    match HandActuation::from_toml_str("[default]\nratoi = 2.0\n", p) {
        Err(SimError::Toml { message, .. }) => assert!(message.contains("ratoi"), "{message}"),
        other => panic!("{other:?}"),
    }
    match HandActuation::from_toml_str("[motor.FFJ3]\nresistance = -1.0\n", p) {
        Err(SimError::Motor { motor, .. }) => assert_eq!(motor, "FFJ3"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_relieved_contact_stops_a_free_joint_inside_the_play() {
    use dexhand::actuation::{Actuator, ActuatorParams, ActuatorState, Direction};
    use dexhand::sim::actuated_hand::{contact_load, held_load};
    let p = ActuatorParams::default();
    let b = p.backlash.half_width;
    let act = Actuator::new(p, 2e-5).unwrap();
    let f_neg = p.friction_torque(0.5, Direction::Negative);
    // a contact pushing the free joint back with 3x the friction
    let tau = 3.0 * f_neg;
    let k = 10.0; // N m/rad: 1000 N/m through a 0.1 m lever
                  // held constant, the load throws the massless joint across the whole play
    let mut held = ActuatorState::at_rest(0.5);
    act.step(&mut held, 0.0, &held_load(tau), 0.0);
    assert!(
        (held.joint_angle - (0.5 - b)).abs() < 1e-5,
        "{}",
        held.joint_angle
    );
    // linearised, the joint backs off only until the relieved contact meets the friction
    let mut relieved = ActuatorState::at_rest(0.5);
    act.step(&mut relieved, 0.0, &contact_load(tau, 0.5, k), 0.0);
    let expected = 0.5 - (tau - f_neg) / k;
    assert!(expected > 0.5 - b);
    assert!(
        (relieved.joint_angle - expected).abs() < 1e-6,
        "{} vs {expected}",
        relieved.joint_angle
    );
    // the relieved load never pulls
    let l = contact_load(tau, 0.5, k);
    assert_eq!(l.torque(0.0, 0.0, 0.0), 0.0);
    assert!(l.torque(0.0, 0.6, 0.0) > tau);
}

/// The closed loop records the measured hand: the FK of each recorded `q` is the fingertip
/// position of the trace row at the same time, contacts carry the traced normal force, the
/// sphere and the targets are there.
#[test]
fn closed_loop_recording_matches_its_traces() {
    let model = shadow_hand();
    let settings = LoopScenarioSettings {
        duration: Some(1.25),
        ..LoopScenarioSettings::default()
    };
    let out = run_loop_scenario(&model, LoopScenario::GraspSphere, &settings).unwrap();
    let rec = Recording::from_json(&out.recording.to_json().unwrap()).unwrap();
    assert_eq!(rec.runs.len(), 1);
    let run = &rec.runs[0];
    assert_eq!(run.time_unit, "s");
    assert!(run.frames() <= MAX_FRAMES);
    assert_eq!(run.recorded_frames, out.tips.len());
    assert!(matches!(run.object, Some(ObjectShape::Sphere { .. })));
    assert_eq!(run.object_position.len(), run.frames());
    let t = out.tips.column("t").unwrap();
    let mut touching = 0;
    for (k, &time) in run.time.iter().enumerate() {
        let row = t
            .iter()
            .position(|&x| x == time)
            .expect("a trace row at the frame's time");
        let mut d = HandData::new(&model);
        forward_kinematics(&model, &mut d, &run.q[k]).unwrap();
        for (tip, name) in model.tip_names().iter().enumerate() {
            let p = d.tip_position(tip);
            for (axis, v) in [("x", p.x), ("y", p.y), ("z", p.z)] {
                let traced = out.tips.column(&format!("{name}_{axis}")).unwrap()[row];
                assert!((v - traced).abs() < 1e-12, "{name}_{axis} at t = {time}");
                let target = out.tips.column(&format!("{name}_{axis}_ref")).unwrap()[row];
                let recorded = run.targets[k][tip].unwrap();
                assert_eq!(
                    recorded[["x", "y", "z"].iter().position(|a| *a == axis).unwrap()],
                    target
                );
            }
        }
        for c in &run.contacts[k] {
            let name = &model.tip_names()[c.tip];
            let normal = out.tips.column(&format!("{name}_force")).unwrap()[row];
            let f = (c.force[0].powi(2) + c.force[1].powi(2) + c.force[2].powi(2)).sqrt();
            assert!(normal > 0.0);
            // the total force has the traced normal part and a friction part
            assert!(f >= normal - 1e-9, "{name}: |F| {f} < F_n {normal}");
            touching += 1;
        }
    }
    assert!(
        touching > 10,
        "the grasp touches the sphere ({touching} contact frames)"
    );
}

/// `KEY=VALUE` overrides and TOML map onto the scenario settings through the generic
/// settings mechanism: each key changes its field and nothing else (the actuation from a
/// parameter file survives), an unknown key is an error that names it.
#[test]
fn overrides_map_onto_the_scenario_settings() {
    let mut base = LoopScenarioSettings::default();
    base.loop_settings.actuation =
        HandActuation::from_toml_str("[motor.THJ5]\nratio = 100.0\n", Path::new("<string>"))
            .unwrap();
    assert_eq!(apply_overrides(&base, &[] as &[&str]).unwrap(), base);
    let s = apply_overrides(
        &base,
        &[
            "push_force=3",
            "duration=1.5",
            "realtime=true",
            "record_every=5",
            "loop_settings.contact_every=1",
            "loop_settings.ik_method=dls",
            "loop_settings.ik_seed=measured",
            "loop_settings.contact.stiffness=2000",
            "loop_settings.hybrid.force.ki=5",
        ],
    )
    .unwrap();
    let mut expected = base.clone();
    expected.push_force = 3.0;
    expected.duration = Some(1.5);
    expected.realtime = true;
    expected.record_every = 5;
    let ls = &mut expected.loop_settings;
    ls.contact_every = 1;
    ls.ik_method = dexhand::ik::IkMethod::from_name("dls").unwrap();
    ls.ik_seed = dexhand::sim::IkSeed::Measured;
    ls.contact.stiffness = 2000.0;
    if let dexhand::sim::HybridMode::Force(p) = &mut ls.hybrid {
        p.ki = 5.0;
    }
    assert_eq!(s, expected);
    assert_eq!(s.loop_settings.actuation.motors[15].gearbox.ratio, 100.0);
    for key in [
        "pushforce",
        "loop_settings.nope",
        "loop_settings.contact.stifness",
    ] {
        let e = apply_overrides(&base, &[format!("{key}=1")]).unwrap_err();
        assert!(
            matches!(&e, SettingsError::UnknownKey { key: k, .. } if k == key),
            "{key}: {e}"
        );
        assert!(e.to_string().contains(key), "{e}");
    }
    let e = apply_overrides(&base, &["loop_settings.ik_method=nope"]).unwrap_err();
    assert!(
        matches!(&e, SettingsError::Value { key, .. } if key == "loop_settings.ik_method"),
        "{e}"
    );
    // an IK method with non-default parameters has no name: refused, not silently replaced
    let mut custom = base.clone();
    custom.loop_settings.ik_method.set_iterations(7).unwrap();
    let e = apply_overrides(&custom, &["grasp_force=2"]).unwrap_err();
    assert!(e.to_string().contains("unknown IK method"), "{e}");
    let file = Path::new("run.toml");
    let s = merge_toml(
        &base,
        "grasp_force = 2\n[loop_settings]\nik_rate = 500\n",
        file,
    )
    .unwrap();
    assert_eq!((s.grasp_force, s.loop_settings.ik_rate), (2.0, 500.0));
    assert_eq!(s.loop_settings.actuation, base.loop_settings.actuation);
    let e = merge_toml(&base, "[loop_settings]\nik_rat = 500\n", file).unwrap_err();
    assert!(e.to_string().contains("ik_rat"), "{e}");
}

/// Every trace of a run has one name per column, unique names, and one value per column in
/// every recorded row; an override (`duration`) changes the run.
#[test]
fn traces_have_one_unique_name_per_column() {
    let model = shadow_hand();
    let settings = apply_overrides(&LoopScenarioSettings::default(), &["duration=0.05"]).unwrap();
    let out = run_loop_scenario(&model, LoopScenario::KnobTurn, &settings).unwrap();
    assert_eq!(out.summary.ticks, 50);
    for trace in [&out.motors, &out.tips, &out.state] {
        assert_eq!(trace.names.len(), trace.columns.len());
        let unique: HashSet<&String> = trace.names.iter().collect();
        assert_eq!(unique.len(), trace.names.len(), "{:?}", trace.names);
        // ticks 0, 2, ..., 48
        assert!(trace.columns.iter().all(|c| c.len() == 25));
        assert_eq!(trace.names[0], "t");
    }
}
