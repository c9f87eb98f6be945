//! Unit tests of the offline passes (`offline.rs`): the path Jacobian columns, the exact
//! projection, and the calibration's anchors.

use super::{Projection, TipPaths};

/// The anchors are the sample's solutions of the round kept (not of the last round):
/// at every `calibration_stride`-th accepted frame, inside the limits, and their tips
/// under the kept transform give the kept round's sample error; the kept fit is no
/// worse than the first-frame fit it starts from.
#[test]
fn the_anchors_are_the_kept_rounds_sample_solutions() {
    use super::super::{HumanHand, RetargetMode, RetargetSettings, Retargeter};
    let model = crate::model::load_model("shadow").unwrap();
    let map = super::super::builtin_map(&model).unwrap();
    let frames = HumanHand::new().open_fist_pinch(30.0, 1.5);
    let free = RetargetSettings {
        velocity_limits: false,
        ..RetargetSettings::default()
    };
    let offline = super::OfflineSettings::default();
    let (accepted, _) = super::accept(&frames);
    let c = super::calibrate(&model, &map, free, &offline, &frames, &accepted)
        .unwrap()
        .unwrap();
    let stride = offline.calibration_stride;
    assert_eq!(c.anchors.len(), accepted.len().div_ceil(stride));
    let mut r = Retargeter::new(&model, &map, RetargetMode::Position, free).unwrap();
    r.step(frames[0].t, &frames[0].keypoints).unwrap();
    let first = (r.scale().unwrap(), r.map().rotation, *r.translation());
    let (mut data, mut tips) = (crate::data::HandData::new(&model), Vec::new());
    for (k, (at, q)) in c.anchors.iter().enumerate() {
        assert_eq!(*at, k * stride);
        for (j, v) in q.iter().enumerate() {
            assert!(*v >= model.lower()[j] && *v <= model.upper()[j]);
        }
        crate::kinematics::forward_kinematics(&model, &mut data, q).unwrap();
        tips.push(r.map().tip.iter().map(|&t| data.tip_position(t)).collect());
    }
    let keypoints = |k: usize| &frames[accepted[k * stride]].keypoints;
    let error = super::sample_error(r.map(), &tips, keypoints, c.transform);
    assert!((error - c.error).abs() < 1e-12, "{error} vs {}", c.error);
    // the first-frame fit with the sample tracked once is the rounds' starting point
    let mut tracked = Vec::new();
    let sparse = RetargetSettings {
        iterations: 2 * free.iterations,
        ..free
    };
    let mut t = Retargeter::new(&model, &map, RetargetMode::Position, sparse).unwrap();
    for &i in accepted.iter().step_by(stride) {
        tracked.push(
            t.step(frames[i].t, &frames[i].keypoints)
                .unwrap()
                .tips
                .clone(),
        );
    }
    assert!(c.error <= super::sample_error(r.map(), &tracked, keypoints, first));
}

/// The gradient's columns on the tips' paths are the whole-hand Jacobian's, followers
/// folded, and every other column of a mapped tip is zero.
#[test]
fn the_path_columns_equal_the_folded_whole_hand_jacobian() {
    use crate::kinematics::{compute_jacobians, fold_followers, forward_kinematics};
    for name in ["shadow", "thesis"] {
        let model = crate::model::load_model(name).unwrap();
        let map = super::super::builtin_map(&model).unwrap();
        let map = super::ResolvedMap::resolve(&map, &model).unwrap();
        let paths = TipPaths::new(&model, &map);
        let mut data = crate::data::HandData::new(&model);
        let mut rng = crate::random::SplitMix64::new(3);
        let mut q: Vec<f64> = (0..model.dof())
            .map(|j| model.lower()[j] + rng.uniform() * (model.upper()[j] - model.lower()[j]))
            .collect();
        crate::kinematics::derive_followers(&model, &mut q);
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        let mut full = data.jacobian_position.clone();
        fold_followers(&model, &mut full);
        for (tip, range) in &paths.tips {
            let p = data.tip_position(*tip);
            let listed: Vec<usize> = paths.joints[range.clone()].iter().map(|x| x.0).collect();
            for &j in &paths.free {
                let want = full.fixed_view::<3, 1>(3 * tip, j).into_owned();
                let got = match paths.joints[range.clone()].iter().find(|x| x.0 == j) {
                    Some((_, parts)) => paths.column(&model, &data, p, parts.clone()),
                    None => nalgebra::Vector3::zeros(),
                };
                assert!((got - want).norm() < 1e-12, "{name} tip {tip} joint {j}");
                assert!(listed.contains(&j) || want.norm() == 0.0);
            }
        }
    }
}

/// The projection by Dykstra's alternating projections onto the even and the odd pairs
/// (slow but plainly right), as the reference.
fn dykstra(y: &[f64], bound: &[f64], sweeps: usize) -> Vec<f64> {
    let mut x = y.to_vec();
    let mut e = vec![0.0; bound.len()];
    for _ in 0..sweeps {
        for first in [0, 1] {
            let mut t = first;
            while t + 1 < x.len() {
                let (a, b) = (x[t] - e[t], x[t + 1] + e[t]);
                let d = b - a;
                let excess = (d.abs() - bound[t]).max(0.0) * 0.5 * d.signum();
                (x[t], x[t + 1], e[t]) = (a + excess, b - excess, excess);
                t += 2;
            }
        }
    }
    x
}

#[test]
fn the_projection_is_feasible_and_equals_dykstras_limit() {
    let mut rng = crate::random::SplitMix64::new(7);
    for case in 0..20 {
        let n = 5 + 3 * case;
        // a random walk with fast moves, and bounds that bind on many frames
        let mut y = vec![0.0; n];
        for t in 1..n {
            y[t] = y[t - 1] + 0.4 * (rng.uniform() - 0.5) + if t % 9 == 0 { 0.5 } else { 0.0 };
        }
        let bound: Vec<f64> = (1..n).map(|_| 0.02 + 0.1 * rng.uniform()).collect();
        let mut x = vec![0.0; n];
        Projection::with_capacity(n).project(&y, &bound, &mut x);
        for t in 0..n - 1 {
            assert!((x[t + 1] - x[t]).abs() <= bound[t] * (1.0 + 1e-12) + 1e-15);
        }
        let reference = dykstra(&y, &bound, 50_000);
        for t in 0..n {
            assert!(
                (x[t] - reference[t]).abs() < 1e-6,
                "case {case} frame {t}: {} vs {}",
                x[t],
                reference[t]
            );
        }
    }
}

#[test]
fn a_feasible_trajectory_is_its_own_projection() {
    let y: Vec<f64> = (0..50).map(|t| (t as f64 * 0.1).sin()).collect();
    let bound = vec![0.2; 49];
    let mut x = vec![0.0; 50];
    Projection::with_capacity(50).project(&y, &bound, &mut x);
    for t in 0..50 {
        assert!((x[t] - y[t]).abs() < 1e-12);
    }
}
