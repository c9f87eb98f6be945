//! A retargeted run in the viewer: the output file of known joint angles loads with every
//! frame's `q`, the targets and the 21 human keypoints a frame; a skipped frame holds the
//! hand; bad lines are errors naming the file, the line and the field; the export is one
//! self-contained page next to the file; the server answers the page and nothing else.

mod support;

use dexhand::record::{decimation_indices, MAX_FRAMES};
use dexhand_view::human::{HumanHand, HumanPlacement};
use dexhand_view::page::EXPORTED_POLICY;
use dexhand_view::retarget_file::read_keypoints;
use dexhand_view::{export_source, RetargetSource, ViewError, ViewServer, ViewSource, ViewerData};
use serde_json::json;
use support::{get, outside_scripts, write_lines, write_retarget_run, RetargetRun};

fn source(run: &RetargetRun, keypoints: bool) -> RetargetSource {
    RetargetSource {
        output: run.output.clone(),
        keypoints: keypoints.then(|| run.keypoints.clone()),
        model: run.model.clone(),
    }
}

/// The human keypoints drawn on frame `i`.
fn placed(human: &HumanHand, i: usize) -> &[[f64; 3]] {
    human.frames[i].as_deref().expect("keypoints on the frame")
}

fn load_error(run: &RetargetRun) -> String {
    ViewerData::load_retarget(&source(run, true), None)
        .unwrap_err()
        .to_string()
}

#[test]
fn a_retargeted_run_loads_with_its_joint_angles_targets_and_keypoints() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_retarget_run(tmp.path(), 40);
    let data = ViewerData::load_retarget(&source(&run, true), None).unwrap();
    let r = &data.recording.runs[0];
    assert_eq!(r.frames(), 40);
    assert_eq!(r.time_unit, "s");
    assert_eq!(r.q, run.q, "every frame's q, exactly, in model order");
    assert!((r.time[39] - 39.0 / 30.0).abs() < 1e-12);
    // each tip's target (1 mm from the tip along x)
    let t = r.targets[7][0].expect("fftip target");
    let p = run.lines[7]["tips"][0]["position"].as_array().unwrap();
    assert!((t[0] - p[0].as_f64().unwrap() - 1e-3).abs() < 1e-12);
    assert!(r.targets.iter().all(|f| f.iter().all(Option::is_some)));
    // the human hand: 21 points a frame, placed by the stated similarity (to 10 um)
    let human = data.human.as_ref().expect("keypoints given");
    assert_eq!(human.frames.len(), 40);
    assert!(human.frames.iter().all(|f| f.as_ref().unwrap().len() == 21));
    assert_eq!(human.bones.len(), 21);
    let frames: Vec<_> = read_keypoints(&run.keypoints)
        .unwrap()
        .into_iter()
        .map(Result::unwrap)
        .collect();
    let placement = HumanPlacement::beside(&run.model, &frames);
    assert_eq!(human.placement, placement);
    for (i, k) in [(0, 0), (20, 12), (39, 4)] {
        let want = placement.apply(&run.points[i][k]);
        let got = placed(human, i)[k];
        let d = (0..3).map(|a| (want[a] - got[a]).abs()).fold(0.0, f64::max);
        assert!(d <= 5e-6, "frame {i}, keypoint {k}: {d} m off");
    }
    // the closing human hand moves its drawn fingertips
    let tip_path = (0..3)
        .map(|a| placed(human, 39)[8][a] - placed(human, 0)[8][a])
        .map(|d| d * d)
        .sum::<f64>();
    assert!(tip_path.sqrt() > 0.02);
    // traces: the joint angles, the tip errors (1 mm), the solve time
    let trace = &data.traces[0][0];
    let signal = |name: &str| {
        &trace
            .signals
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("signal {name}"))
            .values
    };
    let ffj3 = run.model.joint_index("FFJ3").unwrap();
    assert_eq!(signal("FFJ3")[13], run.q[13][ffj3]);
    assert!((signal("fftip_error_mm")[5] - 1.0).abs() < 1e-9);
    assert!((signal("max_error_mm")[5] - 1.0).abs() < 1e-9);
    assert_eq!(signal("time_us")[3], 28.0);
    assert_eq!(data.frame_status[0], "converged");
    // the page's data holds them
    let json = data.to_script_json().unwrap();
    assert!(json.contains("\"human\":{\"frames\":[[["));
    assert!(json.contains("\"bones\":[[0,1]"));
    // without keypoints: no human hand
    let data = ViewerData::load_retarget(&source(&run, false), None).unwrap();
    assert!(data.human.is_none());
}

#[test]
fn a_long_run_is_thinned_alike_in_the_hand_the_keypoints_and_the_statuses() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_retarget_run(tmp.path(), MAX_FRAMES + 150);
    let data = ViewerData::load_retarget(&source(&run, true), None).unwrap();
    let r = &data.recording.runs[0];
    let keep = decimation_indices(MAX_FRAMES + 150, MAX_FRAMES);
    assert_eq!(r.frames(), MAX_FRAMES);
    assert_eq!(r.recorded_frames, MAX_FRAMES + 150);
    let human = data.human.as_ref().unwrap();
    assert_eq!(human.frames.len(), MAX_FRAMES);
    assert_eq!(data.frame_status.len(), MAX_FRAMES);
    for k in [1, 777, MAX_FRAMES - 1] {
        let i = keep[k];
        assert_eq!(r.q[k], run.q[i], "frame {k} is input frame {i}");
        let want = human.placement.apply(&run.points[i][8]);
        let d = (0..3)
            .map(|a| (want[a] - placed(human, k)[8][a]).abs())
            .fold(0.0, f64::max);
        assert!(d <= 5e-6, "keypoints of frame {k} are input frame {i}'s");
    }
}

#[test]
fn a_skipped_frame_holds_the_hand_and_leaves_a_gap_in_the_traces() {
    let tmp = tempfile::tempdir().unwrap();
    let mut run = write_retarget_run(tmp.path(), 12);
    // frame 5 skipped for a time that goes back, its input line unreadable
    run.lines[5] = json!({"t": 0.0, "tips": [], "status": "skipped"});
    let text = std::fs::read_to_string(&run.keypoints).unwrap();
    let mut kp: Vec<&str> = text.lines().collect();
    kp[5] = "{\"t\": NaN, \"keypoints\": []}";
    std::fs::write(&run.keypoints, kp.join("\n")).unwrap();
    // the first frame skipped too, without a time: it shows the first solved frame
    run.lines[0] = json!({"status": "skipped"});
    write_lines(&run.output, &run.lines);
    let data = ViewerData::load_retarget(&source(&run, true), None).unwrap();
    let r = &data.recording.runs[0];
    assert_eq!(r.frames(), 12);
    assert_eq!(r.q[5], run.q[4], "frame 5 holds frame 4's hand");
    assert_eq!(r.q[0], run.q[1], "frame 0 shows the first solved hand");
    assert_eq!(r.time[5], r.time[4], "at the time of the frame before");
    assert_eq!(r.time[0], r.time[1]);
    let human = data.human.as_ref().unwrap();
    assert!(human.frames[5].is_none() && human.frames[4].is_some());
    assert_eq!(r.targets[5], vec![None; 5]);
    assert_eq!(data.frame_status[5], "skipped");
    let ffj3 = &data.traces[0][0]
        .signals
        .iter()
        .find(|s| s.name == "FFJ3")
        .unwrap()
        .values;
    assert!(ffj3[5].is_nan() && ffj3[6].is_finite());
    assert!(data
        .notes
        .iter()
        .any(|n| n.contains("2 frames were skipped")));
    // every frame skipped: nothing to show
    let all: Vec<_> = (0..3)
        .map(|i| json!({"t": i as f64, "status": "skipped"}))
        .collect();
    write_lines(&run.output, &all);
    let e = ViewerData::load_retarget(&source(&run, false), None).unwrap_err();
    assert!(matches!(e, ViewError::NoFrames { .. }), "{e}");
    assert!(e.to_string().contains("every frame is skipped"), "{e}");
}

#[test]
fn bad_lines_are_errors_naming_the_file_line_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let good = write_retarget_run(tmp.path(), 6);
    let file = good.output.display().to_string();
    let check = |edit: &dyn Fn(&mut Vec<serde_json::Value>), needles: &[&str]| {
        let mut lines = good.lines.clone();
        edit(&mut lines);
        write_lines(&good.output, &lines);
        let e = load_error(&good);
        assert!(e.contains(&file), "names the file: {e}");
        for n in needles {
            assert!(e.contains(n), "`{n}` in: {e}");
        }
    };
    // a frame without q that is not skipped (line 3)
    check(
        &|l| {
            l[2].as_object_mut().unwrap().remove("q");
        },
        &["line 3", "`q`", "is missing"],
    );
    // a joint the model lacks (line 2)
    check(
        &|l| l[1]["q"]["XXJ9"] = json!(0.1),
        &[
            "line 2",
            "`q.XXJ9`",
            "not a joint of the model `shadow-e3m5-right`",
        ],
    );
    // a joint without a value (line 4)
    check(
        &|l| {
            l[3]["q"].as_object_mut().unwrap().remove("MFJ2");
        },
        &["line 4", "no value for the joint `MFJ2`"],
    );
    // a value that is not a number, a tip the model lacks, time going back
    check(
        &|l| l[0]["q"]["FFJ3"] = json!("a lot"),
        &["line 1", "`q.FFJ3`", "not a finite number"],
    );
    check(
        &|l| l[4]["tips"][1]["name"] = json!("pinkytip"),
        &["line 5", "`tips[1].name` is `pinkytip`, not a fingertip"],
    );
    check(
        &|l| l[3]["tips"][0]["target"] = json!([0.1, 0.2]),
        &["line 4", "`tips[0].target`"],
    );
    check(&|l| l[5]["t"] = json!(0.0), &["line 6", "`t`", "decreases"]);
    // a line that is not JSON (line 2, after a blank line 1 that is ignored)
    std::fs::write(&good.output, "\n{\"t\": 0, \"q\": {\n").unwrap();
    let e = load_error(&good);
    assert!(e.contains("line 2: the line is not JSON"), "{e}");
    assert!(e.contains("at column") && !e.contains("line 1"), "{e}");
    assert!(!e.contains("panicked"));
    // an empty file
    std::fs::write(&good.output, "\n").unwrap();
    let e = load_error(&good);
    assert!(e.contains("run.jsonl has no lines"), "{e}");

    // the keypoints file: another number of frames, a frame with 20 points
    write_lines(&good.output, &good.lines);
    let text = std::fs::read_to_string(&good.keypoints).unwrap();
    let mut kp: Vec<&str> = text.lines().collect();
    kp.pop();
    std::fs::write(&good.keypoints, kp.join("\n")).unwrap();
    let e = load_error(&good);
    assert!(
        e.contains(&good.keypoints.display().to_string())
            && e.contains("has 5 frames")
            && e.contains("has 6"),
        "{e}"
    );
    // a bad keypoints line of a frame the retargeter solved (line 2)
    let with_line_2 = |bad: String| {
        let mut kp: Vec<String> = text.lines().map(str::to_string).collect();
        kp[1] = bad;
        std::fs::write(&good.keypoints, kp.join("\n")).unwrap();
        load_error(&good)
    };
    let t = 1.0 / 30.0;
    let e = with_line_2(json!({"t": t, "keypoints": vec![[0.0, 0.0, 0.0]; 20]}).to_string());
    assert!(
        e.contains("line 2") && e.contains("`keypoints` has 20 points, not 21"),
        "{e}"
    );
    let nan = json!({"t": t, "keypoints": vec![[0.0, 0.0, 0.0]; 21]})
        .to_string()
        .replacen("0.0]", "\"x\"]", 1);
    let e = with_line_2(nan);
    assert!(e.contains("line 2") && e.contains("`keypoints[0]`"), "{e}");
    let e = with_line_2("{\"t\": NaN}".into());
    assert!(e.contains("line 2: the line is not JSON"), "{e}");
}

#[test]
fn export_is_one_self_contained_page_next_to_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_retarget_run(tmp.path(), 20);
    let e = export_source(&ViewSource::Retarget(Box::new(source(&run, true))), None).unwrap();
    assert_eq!(e.path, tmp.path().join("run.viewer.html"));
    let html = std::fs::read_to_string(&e.path).unwrap();
    assert_eq!(e.bytes, html.len());
    let markup = outside_scripts(&html);
    for needle in ["src=", "href=", "@import", "url(", "http://", "https://"] {
        assert!(!markup.contains(needle), "markup contains `{needle}`");
    }
    assert!(html.contains(EXPORTED_POLICY));
    let data = ViewerData::load_retarget(&source(&run, true), None).unwrap();
    assert!(html.contains(&data.to_script_json().unwrap()));
    assert!(
        html.contains("setHuman"),
        "the page's scripts draw the human hand"
    );
}

#[test]
fn the_server_answers_the_retargeted_page_and_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_retarget_run(tmp.path(), 10);
    let server =
        ViewServer::bind_source(ViewSource::Retarget(Box::new(source(&run, true))), 0, None)
            .unwrap();
    let port = server.addr().port();
    std::thread::spawn(move || server.serve_forever());
    let host = format!("127.0.0.1:{port}");
    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 200);
    assert!(body.contains("\"human\":{\"frames\""));
    for path in ["/run.jsonl", "/keypoints.jsonl", "/mesh/0", "/../run.jsonl"] {
        assert_eq!(get(port, path, &host).0, 404, "{path}");
    }
    assert_eq!(get(port, "/", "evil.example:80").0, 403);
    // the page is read again on each request: a broken file is an error naming its line
    let mut lines = run.lines.clone();
    lines[2]["q"]["XXJ9"] = json!(0.0);
    write_lines(&run.output, &lines);
    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 500);
    assert!(body.contains("run.jsonl is malformed (line 3)"), "{body}");
    assert!(
        !body.contains("XXJ9"),
        "no file content in the body: {body}"
    );
}

#[test]
fn mimic_followers_left_out_of_q_follow_their_leader() {
    let tmp = tempfile::tempdir().unwrap();
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dexhand/tests/data/mimic_finger.urdf"
    );
    let model = dexhand::model::load_model(urdf).unwrap();
    let output = tmp.path().join("finger.jsonl");
    let lines = [
        json!({"t": 0.0, "q": {"spin": 0.2, "j1": 0.4}, "status": "converged"}),
        json!({"t": 0.1, "q": {"spin": 0.2, "j1": 0.4, "j2": 0.25}}),
    ];
    write_lines(&output, &lines);
    let source = RetargetSource {
        output: output.clone(),
        keypoints: None,
        model,
    };
    let data = ViewerData::load_retarget(&source, None).unwrap();
    let q = &data.recording.runs[0].q;
    // j2 = 0.5 j1 + 0.1, j3 = 2 j2 - 0.05
    let want = [0.2, 0.4, 0.3, 0.55];
    for (a, b) in q[0].iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{:?}", q[0]);
    }
    assert_eq!(q[1][2], 0.25, "a follower given is drawn as given");
    // a follower left out follows the independent joint its chain starts at (j3 = j1 + 0.15)
    assert!((q[1][3] - 0.55).abs() < 1e-12, "{:?}", q[1]);
    // the leader left out: an error naming it
    write_lines(&output, &[json!({"t": 0.0, "q": {"spin": 0.2}})]);
    let e = ViewerData::load_retarget(&source, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("line 1") && e.contains("no value for the joint `j1`"),
        "{e}"
    );
}
