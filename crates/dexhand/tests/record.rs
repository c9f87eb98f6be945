//! The recording format (`dexhand::record`): the kinematic description reproduces the
//! model's forward kinematics through JSON, decimation keeps the ends and stays in sync,
//! readers reject what is inconsistent, and the closed loop records what it simulated.

use dexhand::kinematics::forward_kinematics;
use dexhand::model::builtin::shadow_hand;
use dexhand::random::SplitMix64;
use dexhand::record::*;
use dexhand::{HandData, HandModel};
use proptest::prelude::*;

fn tips_and_joints(model: &HandModel, q: &[f64]) -> Vec<[f64; 3]> {
    let mut d = HandData::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    d.joint_origins
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .chain((0..model.n_tips()).map(|t| d.tip_position(t).into()))
        .collect()
}

/// A one-run recording of `model` with `frames` frames at mid-range.
fn recording_of(model: &HandModel, frames: usize) -> Recording {
    let mut rec = Recording::new("test", "tests/record.rs");
    let m = rec.add_model(model);
    let mut run = RecordedRun::new("run", Some(m), "s").with_trace("trace.csv", "t");
    for i in 0..frames {
        run.time.push(i as f64 * 1e-3);
        run.q.push(model.mid_range());
        run.targets.push(vec![None; model.n_tips()]);
        run.contacts.push(Vec::new());
    }
    rec.add_run(run);
    rec
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// The description, written as JSON and read back, rebuilds a model whose FK equals the
    /// original's for random in-limit configurations.
    #[test]
    fn description_through_json_reproduces_fk(seed in any::<u64>()) {
        for model in [shadow_hand(), dexhand::model::builtin::by_name("thesis").unwrap().unwrap()] {
            let rec = recording_of(&model, 2);
            let back = Recording::from_json(&rec.to_json().unwrap()).unwrap();
            prop_assert_eq!(&back, &rec);
            let rebuilt = back.models[0].to_model().unwrap();
            prop_assert_eq!(rebuilt.joint_names(), model.joint_names());
            let q = SplitMix64::new(seed).configuration(&model);
            for (a, b) in tips_and_joints(&model, &q).iter().zip(tips_and_joints(&rebuilt, &q)) {
                for k in 0..3 {
                    prop_assert!((a[k] - b[k]).abs() < 1e-12, "{:?} vs {:?}", a, b);
                }
            }
        }
    }
}

#[test]
fn equal_models_are_stored_once() {
    let mut rec = Recording::new("t", "s");
    let a = rec.add_model(&shadow_hand());
    let b = rec.add_model(&shadow_hand());
    let c = rec.add_model(&dexhand::model::builtin::by_name("thesis").unwrap().unwrap());
    assert_eq!((a, b, c), (0, 0, 1));
    assert_eq!(rec.models.len(), 2);
}

#[test]
fn decimation_keeps_ends_and_spreads_evenly() {
    for (n, max) in [
        (0, 10),
        (1, 10),
        (10, 10),
        (11, 10),
        (5000, 2000),
        (2001, 2000),
        (7, 1),
    ] {
        let idx = decimation_indices(n, max);
        assert_eq!(idx.len(), n.min(max.max(2)), "n {n} max {max}");
        if n > 0 {
            assert_eq!(idx[0], 0);
            assert_eq!(*idx.last().unwrap(), n - 1);
        }
        assert!(idx.windows(2).all(|w| w[1] > w[0]), "strictly increasing");
        if n > max && idx.len() > 2 {
            let gaps: Vec<usize> = idx.windows(2).map(|w| w[1] - w[0]).collect();
            let (lo, hi) = (gaps.iter().min().unwrap(), gaps.iter().max().unwrap());
            assert!(hi - lo <= 1, "even gaps {lo}..{hi}");
        }
    }
}

#[test]
fn long_runs_are_decimated_in_every_per_frame_vector() {
    let model = shadow_hand();
    let mut rec = Recording::new("t", "s");
    let m = rec.add_model(&model);
    let mut run = RecordedRun::new("long", Some(m), "s");
    let n = 5003;
    for i in 0..n {
        run.time.push(i as f64);
        let mut q = model.mid_range();
        q[0] = model.lower()[0] + (model.upper()[0] - model.lower()[0]) * i as f64 / n as f64;
        run.q.push(q);
        run.object_angle.push(i as f64 * 1e-4);
    }
    rec.add_run(run);
    let r = &rec.runs[0];
    assert_eq!(r.frames(), MAX_FRAMES);
    assert_eq!(r.recorded_frames, n);
    assert_eq!(r.q.len(), MAX_FRAMES);
    assert_eq!(r.object_angle.len(), MAX_FRAMES);
    assert_eq!(r.time[0], 0.0);
    assert_eq!(*r.time.last().unwrap(), (n - 1) as f64);
    // the kept frames are the same frames in every vector
    for (k, t) in r.time.iter().enumerate() {
        assert_eq!(r.object_angle[k], t * 1e-4);
    }
    rec.validate().unwrap();
}

fn rejected(rec: &Recording) -> String {
    let text = serde_json::to_string(rec).unwrap();
    Recording::from_json(&text).unwrap_err().to_string()
}

#[test]
fn readers_reject_inconsistent_recordings() {
    let model = shadow_hand();
    let good = recording_of(&model, 5);
    good.validate().unwrap();

    let mut r = good.clone();
    r.format = "something-else".into();
    assert!(rejected(&r).contains("not a dexhand recording"));

    let mut r = good.clone();
    r.version = VERSION + 1;
    assert!(rejected(&r).contains("not supported"), "{}", rejected(&r));

    let mut r = good.clone();
    r.runs[0].q[3].pop();
    let e = rejected(&r);
    assert!(
        e.contains("23 values at frame 3") && e.contains("24 joints"),
        "{e}"
    );

    let mut r = good.clone();
    r.runs[0].time[2] = -1.0;
    assert!(rejected(&r).contains("decrease at frame 2"));

    let mut r = good.clone();
    r.runs[0].model = Some(4);
    assert!(rejected(&r).contains("index 4"));

    let mut r = good.clone();
    r.runs[0].traces[0].file = "../../etc/passwd".into();
    assert!(rejected(&r).contains("not a plain name"));

    let mut r = good.clone();
    r.runs[0].targets[1].pop();
    assert!(rejected(&r).contains("4 tips at frame 1"));

    let mut r = good.clone();
    r.runs[0].contacts[0].push(ContactForce {
        tip: 9,
        point: [0.0; 3],
        force: [0.0; 3],
    });
    assert!(rejected(&r).contains("tip index 9"));

    let mut r = good.clone();
    r.models[0].joints[3].placement.rotation[0][0] = 2.0;
    assert!(rejected(&r).contains("not orthonormal"), "{}", rejected(&r));

    let mut r = good.clone();
    r.models[0].joints[3].parent = Some(7);
    assert!(
        rejected(&r).contains("does not precede"),
        "{}",
        rejected(&r)
    );

    let mut r = good.clone();
    r.runs[0].object = Some(ObjectShape::Knob {
        center: [0.0; 3],
        axis: [0.0, 0.0, 2.0],
        radius: 0.02,
        half_length: 0.01,
    });
    assert!(rejected(&r).contains("non-unit axis"));

    // NaN has no JSON spelling: written as null, it is a malformed file, not a number
    let mut r = good.clone();
    r.runs[0].q[0][0] = f64::NAN;
    assert!(r.to_json().is_err());
    assert!(rejected(&r).contains("malformed"));

    assert!(Recording::from_json("{")
        .unwrap_err()
        .to_string()
        .contains("malformed"));
    assert!(Recording::from_json("{\"format\": \"dexhand-recording\"}")
        .unwrap_err()
        .to_string()
        .contains("no `version`"));
}

#[test]
fn missing_file_is_a_clear_error() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-run-here");
    std::fs::create_dir_all(&dir).unwrap();
    let e = Recording::load(&dir).unwrap_err();
    assert!(matches!(e, RecordError::Missing { .. }));
    assert!(e.to_string().contains("not a dexhand run folder"));
}
