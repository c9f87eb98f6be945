//! Offline retargeting (look-ahead inside the velocity limits): every bound holds exactly,
//! the tips are FK of q, and a move faster than the velocity limit is followed more closely
//! than by the causal tracker.

// the checks index q, the limits and the names by one joint index
#![allow(clippy::needless_range_loop)]

mod common;

use dexhand::model::load_model;
use dexhand::retarget::{
    builtin_map, parse_frame, retarget_offline, HandFrame, HandPose, HumanHand, OfflineSettings,
    RetargetMode, RetargetSettings, Retargeter, RunFigures, RunSummary,
};
use dexhand::HandModel;

/// Open, then a fist in 3 frames at 30 fps (well past 2 rad/s), held, then open again.
fn fast_fist() -> Vec<HandFrame> {
    let hand = HumanHand::new();
    let (open, fist) = (HandPose::open(), HandPose::fist());
    (0..60)
        .map(|i| {
            let s = match i {
                0..=19 => 0.0,
                20..=22 => (i - 19) as f64 / 3.0,
                23..=39 => 1.0,
                40..=42 => 1.0 - (i - 39) as f64 / 3.0,
                _ => 0.0,
            };
            HandFrame {
                t: i as f64 / 30.0,
                keypoints: hand.keypoints(&open.lerp(&fist, s)),
            }
        })
        .collect()
}

fn causal(model: &HandModel, mode: RetargetMode, frames: &[HandFrame]) -> RunFigures {
    let map = builtin_map(model).unwrap();
    let mut r = Retargeter::new(model, &map, mode, RetargetSettings::default()).unwrap();
    let mut summary = RunSummary::new();
    for f in frames {
        let step = r.step(f.t, &f.keypoints).unwrap().clone();
        summary.add(&r, &step, 0.0);
    }
    summary.finish()
}

/// The offline run's figures, asserting per frame the joint limits and the velocity bound
/// exactly and that the tips are FK of q.
fn offline_checked(model: &HandModel, mode: RetargetMode, frames: &[HandFrame]) -> RunFigures {
    let map = builtin_map(model).unwrap();
    let settings = RetargetSettings::default();
    let run = retarget_offline(
        model,
        &map,
        mode,
        settings,
        OfflineSettings::default(),
        frames,
    )
    .unwrap();
    assert_eq!(run.steps.len(), frames.len());
    assert!(run.rejected.is_empty());
    let mut summary = RunSummary::new();
    let mut data = dexhand::HandData::new(model);
    for (k, step) in run.steps.iter().enumerate() {
        summary.add(&run.retargeter, step, 0.0);
        for (j, v) in step.q.iter().enumerate() {
            let (lo, hi) = (model.lower()[j], model.upper()[j]);
            assert!(*v >= lo && *v <= hi, "frame {k}: joint {j} = {v}");
        }
        if k > 0 {
            let prev = &run.steps[k - 1];
            for j in 0..model.dof() {
                let d = (step.q[j] - prev.q[j]).abs();
                let bound = (model.velocity_limits()[j] * (step.t - prev.t)).min(0.3);
                assert!(d <= bound * (1.0 + 1e-12), "frame {k}: joint {j} moved {d}");
            }
        }
        dexhand::kinematics::forward_kinematics(model, &mut data, &step.q).unwrap();
        for (i, &tip) in run.retargeter.map().tip.iter().enumerate() {
            assert_eq!(
                data.tip_position(tip),
                step.tips[i],
                "tips are FK of q, exactly"
            );
        }
    }
    summary.finish()
}

#[test]
fn offline_keeps_every_bound_and_follows_a_fast_fist_closer_than_the_causal_tracker() {
    let model = load_model("shadow").unwrap();
    let frames = fast_fist();
    let online = causal(&model, RetargetMode::Vector, &frames);
    let offline = offline_checked(&model, RetargetMode::Vector, &frames);
    assert_eq!(offline.limit_violations, 0);
    // the causal tracker reaches the velocity limit on the fast move, so it lags there
    assert!(online.largest_speed.speed >= 0.999 * online.largest_speed.limit);
    assert!(
        offline.vector_angle_error_deg.mean < 0.9 * online.vector_angle_error_deg.mean,
        "offline {:?} causal {:?}",
        offline.vector_angle_error_deg,
        online.vector_angle_error_deg
    );
    let online = causal(&model, RetargetMode::Position, &frames);
    let offline = offline_checked(&model, RetargetMode::Position, &frames);
    assert!(
        offline.tip_error_mm.mean < online.tip_error_mm.mean,
        "offline {:?} causal {:?}",
        offline.tip_error_mm,
        online.tip_error_mm
    );
}

#[test]
fn offline_rejects_a_non_increasing_time_and_keeps_the_other_frames() {
    let model = load_model("shadow").unwrap();
    let mut frames = fast_fist();
    frames[10].t = frames[9].t;
    let map = builtin_map(&model).unwrap();
    let run = retarget_offline(
        &model,
        &map,
        RetargetMode::Vector,
        RetargetSettings::default(),
        OfflineSettings::default(),
        &frames,
    )
    .unwrap();
    assert_eq!(run.rejected.len(), 1);
    assert_eq!(run.rejected[0].frame, 10);
    assert_eq!(run.steps.len(), frames.len() - 1);
    assert_eq!(run.frame_of_step[10], 11);
}

/// On the shipped recording (with the shared folder): position mode's whole-run transform,
/// pass 1 anchored at the calibration's sample solutions and the trajectory's gradient steps
/// bring the mean tip error under the bands below: Allegro within the 5 mm (the
/// causal tracker gives 10.1 mm on Allegro, 8.7 on the Shadow Hand; the offline run without
/// the anchors 5.6 and 3.7, an earlier one with three plain calibration rounds and the
/// joint-space projection alone 7.6 and 4.3), and vector mode's angle error under its bands
/// (earlier 3.77 and 3.21 deg), with every bound kept, and without shrinking the hand: the
/// scale stays at least 0.85 times the first-frame fit (its bound is the lower of 0.76
/// times the bone-length scale and 0.9 times the first-frame fit).
#[test]
fn offline_position_mode_fits_the_shipped_recording_without_shrinking_the_hand() {
    let Some(dir) = common::shared_dir() else {
        return;
    };
    let text =
        std::fs::read_to_string(dir.join("data/retarget/mediapipe_right_hand.jsonl")).unwrap();
    let frames: Vec<HandFrame> = text.lines().map(|l| parse_frame(l).unwrap()).collect();
    for (path, band_mm, band_deg) in [
        ("allegro_hand/allegro_hand_right.urdf", 5.0, 3.65),
        ("shadow_hand/shadow_hand_right.urdf", 3.75, 3.0),
    ] {
        let file = dir.join("models/dex-urdf").join(path);
        let model = load_model(file.to_str().unwrap()).unwrap();
        let offline = offline_checked(&model, RetargetMode::Position, &frames);
        assert_eq!(offline.limit_violations, 0);
        assert!(
            offline.tip_error_mm.mean <= band_mm,
            "{path}: {:?}",
            offline.tip_error_mm
        );
        let vector = offline_checked(&model, RetargetMode::Vector, &frames);
        assert!(
            vector.vector_angle_error_deg.mean <= band_deg,
            "{path}: {:?}",
            vector.vector_angle_error_deg
        );
        let map = builtin_map(&model).unwrap();
        let mut causal = Retargeter::new(
            &model,
            &map,
            RetargetMode::Position,
            RetargetSettings::default(),
        )
        .unwrap();
        causal.step(frames[0].t, &frames[0].keypoints).unwrap();
        let run = retarget_offline(
            &model,
            &map,
            RetargetMode::Position,
            RetargetSettings::default(),
            OfflineSettings::default(),
            &frames,
        )
        .unwrap();
        let (first, whole) = (causal.scale().unwrap(), run.retargeter.scale().unwrap());
        assert!(
            whole >= 0.85 * first && whole <= 2.0 * first,
            "{path}: scale {whole} against the first frame's {first}"
        );
    }
}

/// Position mode's 5 mm does not hang on which frames the calibration samples: the
/// generated hand (built-in Shadow Hand, and Allegro with the shared folder) and the
/// shipped recording (with the shared folder) stay under it at every sample stride from 8
/// to 32. The calibration that kept its best over-relaxed round by the sample's error gave
/// Allegro 4.6-11.0 mm and the Shadow Hand 3.7-12.3 mm over these strides on the shipped
/// frames (docs/BENCHMARKS.md section 17).
#[test]
fn position_mode_stays_under_5_mm_at_every_calibration_stride() {
    let shadow = load_model("shadow").unwrap();
    let generated = HumanHand::new().open_fist_pinch(30.0, 1.5);
    let mut cases = vec![(shadow.clone(), generated.clone())];
    if let Some(dir) = common::shared_dir() {
        let text =
            std::fs::read_to_string(dir.join("data/retarget/mediapipe_right_hand.jsonl")).unwrap();
        let shipped: Vec<HandFrame> = text.lines().map(|l| parse_frame(l).unwrap()).collect();
        let file = dir.join("models/dex-urdf/allegro_hand/allegro_hand_right.urdf");
        let allegro = load_model(file.to_str().unwrap()).unwrap();
        cases.push((allegro.clone(), generated));
        cases.push((shadow, shipped.clone()));
        cases.push((allegro, shipped));
    }
    for (model, frames) in &cases {
        let map = builtin_map(model).unwrap();
        for stride in (8..=32).step_by(4) {
            let offline = OfflineSettings {
                calibration_stride: stride,
                ..OfflineSettings::default()
            };
            let run = retarget_offline(
                model,
                &map,
                RetargetMode::Position,
                RetargetSettings::default(),
                offline,
                frames,
            )
            .unwrap();
            let mut summary = RunSummary::new();
            for step in &run.steps {
                summary.add(&run.retargeter, step, 0.0);
            }
            let figures = summary.finish();
            assert_eq!(
                (figures.limit_violations, figures.jumps_over_0_3_rad),
                (0, 0)
            );
            assert!(
                figures.tip_error_mm.mean <= 5.0,
                "{} frames {} stride {stride}: {:?}",
                model.name(),
                frames.len(),
                figures.tip_error_mm
            );
        }
    }
}
