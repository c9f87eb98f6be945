//! The closed loop's hybrid task: a tip in force control is tracked by position only in its
//! contact's tangent plane.

use dexhand::data::HandData;
use dexhand::kinematics::forward_kinematics;
use dexhand::model::builtin::shadow_hand;
use dexhand::sim::stages::tangential_target;
use dexhand::sim::{ClosedLoop, LoopSettings, ObjectSpec, Sphere, TangentialHold, MOTOR_NAMES};
use nalgebra::Vector3;

#[test]
fn the_selection_removes_only_the_normal_component() {
    let n = Vector3::new(0.0, 0.6, 0.8);
    let held = Vector3::new(0.01, 0.02, 0.03);
    let target = held + 0.004 * n + Vector3::new(0.002, 0.0, 0.0);
    let p = tangential_target(&target, &held, &n);
    assert!((p - held).dot(&n).abs() < 1e-15);
    assert!((p - held - Vector3::new(0.002, 0.0, 0.0)).norm() < 1e-15);
    // a target already on the held plane is kept
    let t2 = held + Vector3::new(0.0, 0.8, -0.6) * 0.003;
    assert!((tangential_target(&t2, &held, &n) - t2).norm() < 1e-15);
}

/// The built-in hand with its first finger flexed (FFJ3 0.6, FFJ2 and FFJ1 0.4 rad) against a
/// 30 mm sphere on the finger's palmar side (normal +y), the sphere's surface `depth` m inside
/// the tip: the loop with `settings`, its start's kinematics and the unloaded tip targets.
struct FlexedFinger {
    model: dexhand::model::HandModel,
    data: HandData,
    /// the first finger's tip at the start, m
    p0: Vector3<f64>,
    normal: Vector3<f64>,
    lp: ClosedLoop,
    targets: Vec<Vector3<f64>>,
    /// 1 N on the first finger, none elsewhere
    forces: Vec<f64>,
}

fn flexed_finger(settings: LoopSettings, depth: f64) -> FlexedFinger {
    let model = shadow_hand();
    let mut q0 = vec![0.0; model.dof()];
    for (name, v) in [("FFJ3", 0.6), ("FFJ2", 0.4), ("FFJ1", 0.4)] {
        q0[model.joint_index(name).unwrap()] = v;
    }
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &q0).unwrap();
    let p0 = data.tip_position(0);
    let normal = Vector3::new(0.0, 1.0, 0.0);
    let radius = 0.03;
    let sphere = Sphere {
        center: (p0 - normal * (radius - depth)).into(),
        radius,
        mount: None,
    };
    let lp = ClosedLoop::new(model.clone(), settings, ObjectSpec::Sphere(sphere), &q0).unwrap();
    let nt = model.n_tips();
    let targets: Vec<Vector3<f64>> = (0..nt).map(|t| data.tip_position(t)).collect();
    let mut forces = vec![0.0; nt];
    forces[0] = 1.0;
    FlexedFinger {
        model,
        data,
        p0,
        normal,
        lp,
        targets,
        forces,
    }
}

/// The fingertip reference's displacement after `ticks` IK stages towards a target 3 mm into
/// a sphere touching the first finger and 2 mm along its surface, holding 1 N: (along the
/// normal, along the tangent), m.
fn reference_motion(hybrid_selection: bool) -> (f64, f64) {
    let settings = LoopSettings {
        hybrid_selection,
        ..LoopSettings::default()
    };
    let FlexedFinger {
        model,
        mut data,
        p0,
        normal,
        mut lp,
        mut targets,
        forces,
    } = flexed_finger(settings, 0.0);
    let tip = 0;
    let tangent = Vector3::new(1.0, 0.0, 0.0);
    // one tick at the current tip: the force reference's feed-forward step is taken
    lp.set_targets(&targets, &forces).unwrap();
    lp.ik_stage().unwrap();
    forward_kinematics(&model, &mut data, &lp.state.q_ref).unwrap();
    let start = data.tip_position(tip);
    targets[tip] = p0 - 0.003 * normal + 0.002 * tangent;
    for _ in 0..200 {
        lp.set_targets(&targets, &forces).unwrap();
        lp.ik_stage().unwrap();
    }
    forward_kinematics(&model, &mut data, &lp.state.q_ref).unwrap();
    let d = data.tip_position(tip) - start;
    (d.dot(&normal), d.dot(&tangent))
}

#[test]
fn a_tip_in_force_control_keeps_its_reference_along_the_normal() {
    // each tick's linear IK step and the free-split projection leave a drift along the
    // normal, a tenth of the tangential motion
    let (normal, tangent) = reference_motion(true);
    assert!(normal.abs() < 5e-4, "moved {normal} m along the normal");
    assert!(tangent > 1e-3, "moved only {tangent} m along the tangent");
    // without the selection the position task pushes the reference into the object
    let (normal, _) = reference_motion(false);
    assert!(normal < -1e-3, "moved {normal} m along the normal");
}

/// The tangential error (m) of the commanded tip, the references plus a force-loop offset of
/// 0.05 rad held on FFJ3, after 200 IK stages towards the tip's start with 1 N asked.
fn commanded_tangential_error(hold: TangentialHold) -> f64 {
    let settings = LoopSettings {
        tangential_hold: hold,
        ..LoopSettings::default()
    };
    let FlexedFinger {
        model,
        mut data,
        p0,
        normal,
        mut lp,
        targets,
        forces,
    } = flexed_finger(settings, 0.0);
    let tip = 0;
    let motor = MOTOR_NAMES.iter().position(|&m| m == "FFJ3").unwrap();
    let joint = model.joint_index("FFJ3").unwrap();
    lp.state.offset[motor] = 0.05;
    for _ in 0..200 {
        lp.set_targets(&targets, &forces).unwrap();
        lp.ik_stage().unwrap();
    }
    let mut q = lp.state.q_ref.clone();
    q[joint] += 0.05;
    forward_kinematics(&model, &mut data, &q).unwrap();
    let e = data.tip_position(tip) - p0;
    (e - normal * normal.dot(&e)).norm()
}

#[test]
fn the_commanded_hold_cancels_the_offsets_motion_along_the_surface() {
    // without the hold the references stay on the target and the offset moves the tip
    let off = commanded_tangential_error(TangentialHold::Off);
    assert!(
        off > 3e-3,
        "the offset moved the commanded tip only {off} m"
    );
    // the IK's one iteration per tick and the free-split projection leave a residual (1.2 of
    // 3.7 mm here); a hold that tracked the references' tip would leave the whole motion
    let held = commanded_tangential_error(TangentialHold::Commanded);
    assert!(
        held < 0.5 * off,
        "held {held} m against {off} m without the hold"
    );
}

/// Under load the tangential correction moves the first finger's motors only across its
/// inward motor row (the force loop's direction): returns (the step's component along the
/// row, the step's norm), rad, over one tick after 50 pressing 1 N on a sphere.
fn correction_step_under_load(correct_tangential_under_load: bool) -> (f64, f64) {
    let settings = LoopSettings {
        correct_tangential_under_load,
        ..LoopSettings::default()
    };
    let FlexedFinger {
        mut lp,
        targets,
        forces,
        ..
    } = flexed_finger(settings, 1e-3);
    for _ in 0..50 {
        lp.set_targets(&targets, &forces).unwrap();
        lp.tick().unwrap();
    }
    let ff: Vec<usize> = ["FFJ4", "FFJ3", "FFJ0"]
        .iter()
        .map(|n| MOTOR_NAMES.iter().position(|m| m == n).unwrap())
        .collect();
    let before: Vec<f64> = ff.iter().map(|&m| lp.state.motor_correction[m]).collect();
    lp.set_targets(&targets, &forces).unwrap();
    lp.tick().unwrap();
    let step: Vec<f64> = ff
        .iter()
        .zip(&before)
        .map(|(&m, b)| lp.state.motor_correction[m] - b)
        .collect();
    let row: Vec<f64> = ff.iter().map(|&m| lp.state.motor_force_weight[m]).collect();
    let row_norm = row.iter().map(|r| r * r).sum::<f64>().sqrt();
    let along = row.iter().zip(&step).map(|(r, d)| r * d).sum::<f64>() / row_norm;
    let norm = step.iter().map(|d| d * d).sum::<f64>().sqrt();
    (along, norm)
}

#[test]
fn the_tangential_correction_leaves_the_force_loops_direction_alone() {
    // frozen under load by default
    let (_, norm) = correction_step_under_load(false);
    assert_eq!(norm, 0.0);
    let (along, norm) = correction_step_under_load(true);
    assert!(norm > 1e-7, "no correction under load ({norm} rad)");
    assert!(
        along.abs() <= 1e-9 * norm,
        "{along} rad along the row of {norm}"
    );
}
