//! Retargeting on generated human-hand trajectories (always) and on the shipped MediaPipe
//! recording (when the shared folder is present): limits exactly, the velocity and jump
//! bounds, reported tips equal to FK, the modes' errors, glitches, and bad input.

// the checks index q, the limits and the names by one joint index
#![allow(clippy::needless_range_loop)]

mod common;

use dexhand::model::load_model;
use dexhand::retarget::{
    builtin_map, parse_frame, FrameError, HandFrame, HumanHand, RetargetError, RetargetMap,
    RetargetMode, RetargetSettings, Retargeter, RunFigures, RunSummary,
};
use dexhand::HandModel;
use nalgebra::Vector3;

/// Retargets `frames` and asserts, per frame, the joint limits (exactly), the velocity bound
/// at the frame's dt and the 0.3 rad jump bound, and that the reported tips are FK of q.
fn run_checked(
    model: &HandModel,
    map: &RetargetMap,
    mode: RetargetMode,
    settings: RetargetSettings,
    frames: &[HandFrame],
) -> (RunFigures, Vec<Vec<f64>>) {
    let mut r = Retargeter::new(model, map, mode, settings).unwrap();
    let mut summary = RunSummary::new();
    let mut data = dexhand::HandData::new(model);
    let mut qs: Vec<Vec<f64>> = Vec::new();
    let mut t_prev = 0.0;
    for f in frames {
        let step = r.step(f.t, &f.keypoints).unwrap().clone();
        summary.add(&r, &step, 0.0);
        for (j, v) in step.q.iter().enumerate() {
            let (lo, hi) = (model.lower()[j], model.upper()[j]);
            let name = &model.joint_names()[j];
            assert!(
                *v >= lo && *v <= hi,
                "t {}: {name} = {v} outside [{lo}, {hi}]",
                f.t
            );
        }
        if let Some(q) = qs.last() {
            for j in 0..q.len() {
                let d = (step.q[j] - q[j]).abs();
                let v = if settings.velocity_limits {
                    model.velocity_limits()[j]
                } else {
                    f64::INFINITY
                };
                let bound = (v * (f.t - t_prev)).min(0.3);
                let name = &model.joint_names()[j];
                assert!(
                    d <= bound * (1.0 + 1e-12),
                    "t {}: {name} moved {d} > {bound}",
                    f.t
                );
            }
        }
        dexhand::kinematics::forward_kinematics(model, &mut data, &step.q).unwrap();
        for (i, &tip) in r.map().tip.iter().enumerate() {
            assert_eq!(
                data.tip_position(tip),
                step.tips[i],
                "tips are FK of q, exactly"
            );
        }
        t_prev = f.t;
        qs.push(step.q.clone());
    }
    (summary.finish(), qs)
}

fn run(model: &HandModel, mode: RetargetMode, frames: &[HandFrame]) -> RunFigures {
    let map = builtin_map(model).unwrap();
    run_checked(model, &map, mode, RetargetSettings::default(), frames).0
}

fn generated() -> Vec<HandFrame> {
    HumanHand::new().open_fist_pinch(30.0, 1.5)
}

fn shipped_frames() -> Option<Vec<HandFrame>> {
    let dir = common::shared_dir()?;
    let text =
        std::fs::read_to_string(dir.join("data/retarget/mediapipe_right_hand.jsonl")).unwrap();
    Some(text.lines().map(|l| parse_frame(l).unwrap()).collect())
}

fn shared_model(path: &str) -> Option<HandModel> {
    let dir = common::shared_dir()?;
    Some(load_model(dir.join("models").join(path).to_str().unwrap()).unwrap())
}

const ALLEGRO: &str = "dex-urdf/allegro_hand/allegro_hand_right.urdf";

#[test]
fn the_builtin_shadow_hand_follows_a_generated_hand_in_every_mode() {
    let model = load_model("shadow").unwrap();
    let frames = generated();
    let position = run(&model, RetargetMode::Position, &frames);
    assert_eq!(
        (position.limit_violations, position.jumps_over_0_3_rad),
        (0, 0)
    );
    assert!(position.tip_error_mm.mean <= 5.0, "{position:?}");
    let vector = run(&model, RetargetMode::Vector, &frames);
    assert_eq!((vector.limit_violations, vector.jumps_over_0_3_rad), (0, 0));
    assert!(vector.vector_angle_error_deg.mean <= 3.0, "{vector:?}");
    let pinch = run(&model, RetargetMode::Pinch, &frames);
    assert_eq!((pinch.limit_violations, pinch.jumps_over_0_3_rad), (0, 0));
}

#[test]
fn allegro_follows_a_generated_hand() {
    let Some(model) = shared_model(ALLEGRO) else {
        return;
    };
    let frames = generated();
    let position = run(&model, RetargetMode::Position, &frames);
    assert!(position.tip_error_mm.mean <= 5.0, "{position:?}");
    let vector = run(&model, RetargetMode::Vector, &frames);
    assert!(vector.vector_angle_error_deg.mean <= 3.3, "{vector:?}");
}

/// On the shipped recording: every bound holds, position mode's tips stay closer to their
/// targets than dex-retargeting's (10.5 / 11.6 mm with a free-floating base), and without
/// the velocity limits (which dex-retargeting ignores) vector mode's angle error is on par
/// with its 3.3 deg (Allegro) and 2.9 deg (Shadow).
#[test]
fn the_shipped_recording_keeps_every_bound_on_allegro_and_the_shadow_hand() {
    let Some(frames) = shipped_frames() else {
        return;
    };
    let shadow = shared_model("dex-urdf/shadow_hand/shadow_hand_right.urdf").unwrap();
    let allegro = shared_model(ALLEGRO).unwrap();
    for (model, position_mm, vector_deg) in [(&allegro, 10.5, 3.5), (&shadow, 11.6, 2.9)] {
        let map = builtin_map(model).unwrap();
        let settings = RetargetSettings::default();
        let (position, _) = run_checked(model, &map, RetargetMode::Position, settings, &frames);
        assert!(
            position.tip_error_mm.mean <= position_mm,
            "{}: {position:?}",
            model.name()
        );
        let (vector, _) = run_checked(model, &map, RetargetMode::Vector, settings, &frames);
        assert_eq!(vector.jumps_over_0_3_rad, 0);
        let unlimited = RetargetSettings {
            velocity_limits: false,
            ..settings
        };
        let (vector, _) = run_checked(model, &map, RetargetMode::Vector, unlimited, &frames);
        assert!(
            vector.vector_angle_error_deg.mean <= vector_deg,
            "{}: {vector:?}",
            model.name()
        );
        assert!(
            vector.keypoints_held > 0,
            "the recording's glitches are gated"
        );
    }
}

/// The open human hand maps onto the robot's open hand: its finger vectors, rotated by the
/// map, point along the robot's open fingers, and flexing a robot finger moves its tip
/// towards the rotated palm normal (`+x` of the data).
#[test]
fn the_maps_rotation_takes_the_open_human_hand_onto_the_open_robot_hand() {
    let mut models = vec![load_model("shadow").unwrap()];
    for path in [
        ALLEGRO,
        "dex-urdf/leap_hand/leap_hand_right.urdf",
        "dex-urdf/shadow_hand/shadow_hand_right.urdf",
        "mujoco_menagerie/shadow_hand/right_hand.xml",
        "sr_common/sr_hand_e3m5_right.urdf",
    ] {
        models.extend(shared_model(path));
    }
    let human = HumanHand::new().keypoints(&dexhand::retarget::HandPose::open());
    for model in &models {
        let map = builtin_map(model).unwrap();
        let r = dexhand::retarget::ResolvedMap::resolve(&map, model).unwrap();
        let mut data = dexhand::HandData::new(model);
        dexhand::kinematics::forward_kinematics(model, &mut data, &r.open).unwrap();
        let mut flexed = r.open.clone();
        for j in 0..model.dof() {
            if r.locked.iter().all(|(l, _)| *l != j) {
                flexed[j] = (flexed[j] + 0.3).min(model.upper()[j]);
            }
        }
        let mut bent = dexhand::HandData::new(model);
        dexhand::kinematics::forward_kinematics(model, &mut bent, &flexed).unwrap();
        for i in 0..r.len() {
            let k = r.keypoint[i];
            if k == 4 {
                continue; // robot thumbs differ most from the human's
            }
            let robot = (data.tip_position(r.tip[i]) - r.origin).normalize();
            let human = (r.rotation * human[k]).normalize();
            let angle = robot.dot(&human).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(angle < 25.0, "{} tip {i}: {angle} deg", model.name());
            let moved = bent.tip_position(r.tip[i]) - data.tip_position(r.tip[i]);
            assert!(
                moved.dot(&(r.rotation * Vector3::x())) > 0.0,
                "{} tip {i} flexes away from the palm",
                model.name()
            );
        }
    }
}

/// A keypoint of a still hand that jumps away for one frame does not move the robot: the
/// gated run stays within a small fraction of one frame's velocity bound of the clean run,
/// while the ungated run follows the glitch at its velocity limit.
#[test]
fn a_one_frame_glitch_moves_the_robot_less_than_its_velocity_limit_allows() {
    let model = load_model("shadow").unwrap();
    let map = builtin_map(&model).unwrap();
    let hand = HumanHand::new();
    let half = dexhand::retarget::HandPose::open().lerp(&dexhand::retarget::HandPose::fist(), 0.4);
    let still = hand.keypoints(&half);
    let clean: Vec<HandFrame> = (0..30)
        .map(|i| HandFrame {
            t: i as f64 / 30.0,
            keypoints: still,
        })
        .collect();
    let mut glitched = clean.clone();
    let g = 20;
    glitched[g].keypoints[8] += Vector3::new(0.0, -0.05, -0.06); // 2.3 m/s away and back
    let settings = RetargetSettings::default();
    let (_, q_clean) = run_checked(&model, &map, RetargetMode::Vector, settings, &clean);
    let (_, q_gated) = run_checked(&model, &map, RetargetMode::Vector, settings, &glitched);
    let open = RetargetSettings {
        glitch_speed: f64::INFINITY,
        ..settings
    };
    let (_, q_open) = run_checked(&model, &map, RetargetMode::Vector, open, &glitched);
    let dt = 1.0 / 30.0;
    let worst = |qs: &[Vec<f64>]| {
        (g..g + 2)
            .flat_map(|f| (0..model.dof()).map(move |j| (f, j)))
            .map(|(f, j)| (qs[f][j] - q_clean[f][j]).abs() / (model.velocity_limits()[j] * dt))
            .fold(0.0, f64::max)
    };
    assert!(
        worst(&q_gated) < 0.05,
        "gated: {} of the bound",
        worst(&q_gated)
    );
    assert!(
        worst(&q_open) > 0.9,
        "ungated: {} of the bound",
        worst(&q_open)
    );
}

/// A hand with mimic joints (a finger whose two last joints follow its first, on a
/// continuous base) from a TOML map: the followers stay derived and every bound holds.
#[test]
fn a_mimic_finger_retargets_from_a_toml_map() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mimic_finger.urdf");
    let model = load_model(path).unwrap();
    let map = RetargetMap::from_toml(
        "vector_scale = 0.7\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n[[tips]]\ntip = \"tip\"\nkeypoint = 8\n",
        "finger.toml",
    )
    .unwrap();
    let (figures, qs) = run_checked(
        &model,
        &map,
        RetargetMode::Vector,
        RetargetSettings::default(),
        &generated(),
    );
    assert_eq!(figures.limit_violations, 0);
    for q in &qs {
        let mut derived = q.clone();
        dexhand::kinematics::derive_followers(&model, &mut derived);
        assert_eq!(&derived, q);
    }
    assert!(
        qs.iter().any(|q| (q[1] - qs[0][1]).abs() > 0.3),
        "the finger moves"
    );
}

#[test]
fn unknown_map_entries_are_errors_naming_the_entry() {
    let model = load_model("shadow").unwrap();
    let settings = RetargetSettings::default();
    for (text, needle) in [
        (
            "[[tips]]\ntip = \"nosuchtip\"\nkeypoint = 8\n",
            "`tips[0].tip = \"nosuchtip\"`",
        ),
        (
            "[[tips]]\ntip = \"fftip\"\nkeypoint = 21\n",
            "`tips[0].keypoint = 21`",
        ),
        (
            "[[tips]]\ntip = \"fftip\"\nkeypoint = 8\n[locked]\nXXJ9 = 0.0\n",
            "`locked.XXJ9`",
        ),
        (
            "[[tips]]\ntip = \"fftip\"\nkeypoint = 8\n[origin]\njoint = \"XXJ9\"\n",
            "`origin.joint = \"XXJ9\"`",
        ),
        ("[[tips]]\ntip = \"fftip\"\nkeypoint = 8\n", "`rotation`"),
    ] {
        let map = RetargetMap::from_toml(text, "m.toml").unwrap();
        let e = Retargeter::new(&model, &map, RetargetMode::Vector, settings).unwrap_err();
        assert!(matches!(e, RetargetError::BadEntry { .. }), "{e}");
        assert!(e.to_string().contains(needle), "{text}: {e}");
    }
    let e = RetargetMap::from_toml(
        "scale = 2\n[[tips]]\ntip = \"fftip\"\nkeypoint = 8\n",
        "m.toml",
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("m.toml") && e.to_string().contains("scale"),
        "{e}"
    );
}

#[test]
fn bad_frames_are_typed_errors_and_leave_the_retargeter_as_it_was() {
    let model = load_model("shadow").unwrap();
    let map = builtin_map(&model).unwrap();
    let mut r = Retargeter::new(
        &model,
        &map,
        RetargetMode::Vector,
        RetargetSettings::default(),
    )
    .unwrap();
    let frames = generated();
    r.step(frames[0].t, &frames[0].keypoints).unwrap();
    let q = r.last().q.clone();
    let mut nan = frames[1].keypoints;
    nan[5].y = f64::NAN;
    let e = r.step(frames[1].t, &nan).unwrap_err();
    assert!(e.to_string().contains("keypoints[5][1]"), "{e}");
    let e = r.step(frames[0].t, &frames[1].keypoints).unwrap_err();
    assert!(matches!(e, FrameError::NotIncreasing { .. }), "{e}");
    assert!(e.to_string().contains("`t`"), "{e}");
    let e = r.step(f64::INFINITY, &frames[1].keypoints).unwrap_err();
    assert!(e.to_string().contains("`t`"), "{e}");
    assert_eq!((r.frames(), &r.last().q), (1, &q));
    r.step(frames[1].t, &frames[1].keypoints).unwrap();
}

/// Pinch mode closes a near pinch on the robot: with the human thumb and index tips 35 mm
/// apart (between `close_below` and `open_above`), the robot's thumb-index targets and tips
/// end closer than vector mode's, by about the pinch weight `w = (50 - 35) / 30`.
#[test]
fn pinch_mode_pulls_a_near_pinch_together_on_the_robot() {
    let model = load_model("shadow").unwrap();
    let map = builtin_map(&model).unwrap();
    let hand = HumanHand::new();
    let mut k = hand.keypoints(&hand.pinch());
    let apart = (k[4] - k[8]).normalize();
    k[4] = k[8] + 0.035 * apart;
    let frames: Vec<HandFrame> = (0..45)
        .map(|i| HandFrame {
            t: i as f64 / 30.0,
            keypoints: k,
        })
        .collect();
    let distance = |mode| {
        let mut r = Retargeter::new(&model, &map, mode, RetargetSettings::default()).unwrap();
        for f in &frames {
            r.step(f.t, &f.keypoints).unwrap();
        }
        let th = r.map().thumb.unwrap();
        let ff = r.map().keypoint.iter().position(|&k| k == 8).unwrap();
        let s = r.last();
        (
            (s.targets[th] - s.targets[ff]).norm(),
            (s.tips[th] - s.tips[ff]).norm(),
        )
    };
    let (vector_targets, vector_tips) = distance(RetargetMode::Vector);
    let (pinch_targets, pinch_tips) = distance(RetargetMode::Pinch);
    assert!(
        (vector_targets - 1.2 * 0.035).abs() < 1e-9,
        "{vector_targets}"
    );
    // w = 0.5 pulls the pair half way to the 10 mm gap (the thumb by the mean of its pairs)
    assert!(
        pinch_targets < 0.8 * vector_targets,
        "{pinch_targets} vs {vector_targets}"
    );
    assert!(
        pinch_tips < vector_tips - 0.005,
        "pinch {pinch_tips} vs vector {vector_tips}"
    );
}
