//! End to end in headless Chromium: `dexhand view` serves a short closed-loop run; the page
//! draws the hand (three.js; the canvas is not blank where the hand is, read from
//! screenshots), the time slider (moved with the keyboard through WebDriver) changes the
//! drawn hand, a trace plot appears, and the joint positions the page computes equal the
//! library's forward kinematics. The exported `viewer.html` works from a file. With a model
//! file (`--model`: the official Shadow Hand URDF with its COLLADA meshes, the Menagerie
//! MJCF with its OBJ meshes, the Allegro URDF) the page loads every mesh (`data-meshes` is
//! `N/N`), served and exported; without one it draws the stick figure (`0/0`). A retargeted
//! run (`dexhand view RUN.jsonl --keypoints INPUT.jsonl`) draws the robot hand on the file's
//! joint angles and the human keypoints beside it, both moving with the slider.
//! Screenshots go to `target/view-screenshots/`.
//!
//! Drives Debian's `chromedriver` over the WebDriver HTTP API. Without a browser the test
//! skips with a message, unless `DEXHAND_REQUIRE_BROWSER=1` (set by `.ci/run`), where it
//! fails. `DEXHAND_CHROMIUM` and `DEXHAND_CHROMEDRIVER` override the binaries. The tests
//! with model files skip (saying so) when the shared models are absent.

mod browser;
mod common;
#[path = "../../dexhand-view/tests/support/mod.rs"]
mod view_support;

use browser::{browser, dexhand, page_fk_error, painted, run_dexhand, serve, Browser};
use dexhand::record::{RecordedRun, Recording, FILE_NAME};
use dexhand::HandModel;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Records `dexhand run grasp-sphere-closed` for 1.3 s (approach, touch and the start of the
/// squeeze: contact forces in the last frames) into `out`; returns the run folder.
fn record_grasp(out: &Path) -> PathBuf {
    let args = [
        "run",
        "grasp-sphere-closed",
        "--duration",
        "1.3",
        "--no-plots",
    ];
    common::run_into(&args, out);
    out.join("grasp-sphere-closed")
}

#[test]
fn viewer_plays_a_closed_loop_run_in_headless_chromium() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = record_grasp(tmp.path());
    let rec = Recording::load(&dir).unwrap();
    let (_server, url) = serve(&dir, &[]);
    let b = Browser::start(&chromium, &chromedriver);
    b.goto(&url);
    b.wait_viewer();

    // no model file: no meshes, the stick figure; the hand covers a fair part of the view
    assert_eq!(b.wait_meshes(), "0/0");
    let first = b.scene_pixels();
    first.assert_drawn(0.03, "stick figure");
    let frames = b
        .js("return window.dexhandViewer.frameCount();")
        .as_u64()
        .unwrap() as usize;
    assert_eq!(frames, rec.runs[0].frames());
    assert!(frames > 100, "{frames} frames");

    // what the page draws is the library's FK of the recorded joint angles
    let shadow = dexhand::model::builtin::shadow_hand();
    for f in [0, frames / 2, frames - 1] {
        let e = page_fk_error(&b, &rec, &shadow, 0, f);
        assert!(
            e < 1e-9,
            "frame {f}: page FK differs from the library by {e:.3e} m"
        );
    }

    // frame 0: fingertips drawn, no contact yet; keep its pixels and fingertip positions
    let before = b.js("const v = window.dexhandViewer;
         return { frame: v.frame(), stats: v.sceneStats(), plot: v.plotStats() };");
    assert_eq!(before["stats"]["parts"], json!(0), "no visual parts");
    assert_eq!(before["frame"], json!(0));
    assert_eq!(before["stats"]["tips"].as_array().unwrap().len(), 5);
    assert_eq!(before["stats"]["arrows"], json!(0), "no contact at t = 0");
    assert_eq!(before["stats"]["object"], json!("sphere"));
    assert!(before["stats"]["targets"].as_u64().unwrap() >= 4);

    // move the time slider like a user: focus it and press End
    let slider = b.element("#slider");
    b.send_keys(&slider, "\u{E010}");
    let after = b.js("const v = window.dexhandViewer;
         return { frame: v.frame(), stats: v.sceneStats(), plot: v.plotStats(),
                  slider: Number(document.getElementById('slider').value) };");
    assert_eq!(
        after["frame"].as_u64().unwrap() as usize,
        frames - 1,
        "{after}"
    );
    assert_eq!(after["slider"].as_u64().unwrap() as usize, frames - 1);
    let changed = b.scene_pixels().cells_changed(&first);
    assert!(
        changed >= 10,
        "moving the slider changed only {changed} grid cells"
    );
    let moved = before["stats"]["tips"]
        .as_array()
        .unwrap()
        .iter()
        .zip(after["stats"]["tips"].as_array().unwrap())
        .map(|(a, b)| {
            (a["x"].as_f64().unwrap() - b["x"].as_f64().unwrap())
                .hypot(a["y"].as_f64().unwrap() - b["y"].as_f64().unwrap())
        })
        .fold(0.0, f64::max);
    assert!(moved > 10.0, "fingertips moved {moved:.1} px on screen");
    assert!(
        after["stats"]["arrows"].as_u64().unwrap() >= 1,
        "contact-force arrows at the end: {after}"
    );

    // the trace plot: a signal is plotted, with the cursor following the slider
    assert!(before["plot"]["points"].as_u64().unwrap() > 100, "{before}");
    let (line_px, _) = painted(&b, "plot", [255, 255, 255]);
    assert!(line_px > 500, "plot canvas nearly blank: {line_px} pixels");
    assert!(
        after["plot"]["cursorX"].as_f64().unwrap()
            > before["plot"]["cursorX"].as_f64().unwrap() + 50.0,
        "the plot's cursor follows the time"
    );
    // pick another signal through the page's select element
    let picked = b.js(
        "const s = document.getElementById('signal-select');
         const o = Array.from(s.options).find(o => JSON.parse(o.value)[1] === 'FFJ3');
         s.value = o.value; s.dispatchEvent(new Event('change'));
         return { signal: window.dexhandViewer.signal(), plot: window.dexhandViewer.plotStats() };",
    );
    assert_eq!(picked["signal"], json!("FFJ3"));
    assert!(picked["plot"]["points"].as_u64().unwrap() > 100);
    b.screenshot("viewer-grasp-sphere-closed.png");

    // the exported page, from a file (no server, no network)
    run_dexhand(&["view", "--export", dir.to_str().unwrap()]);
    let file = dir.join("viewer.html");
    b.goto(&format!("file://{}", file.display()));
    b.wait_viewer();
    assert_eq!(b.wait_meshes(), "0/0");
    b.scene_pixels().assert_drawn(0.03, "exported page");
    let e = page_fk_error(&b, &rec, &shadow, 0, frames / 3);
    assert!(e < 1e-9, "exported page FK differs by {e:.3e} m");
    b.screenshot("viewer-exported.png");
}

#[test]
fn viewer_shows_a_chapter3_knob_turn_and_a_traces_only_control_run() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let knob_turn = ["scenario", "run", "knob-turn", "--quick", "--no-plots"];
    common::run_into(&knob_turn, tmp.path());
    let ctl = tmp.path().join("control");
    let hybrid_force = [
        "control",
        "run",
        "hybrid-force",
        "--set",
        "duration=0.3",
        "--no-plots",
    ];
    common::run_into(&hybrid_force, &ctl);
    let knob = tmp.path().join("knob-turn");
    run_dexhand(&["view", "--export", knob.to_str().unwrap()]);
    let b = Browser::start(&chromium, &chromedriver);
    b.goto(&format!("file://{}", knob.join("viewer.html").display()));
    b.wait_viewer();
    let rec = Recording::load(&knob).unwrap();
    let model = dexhand_experiments::chapter3::ModelSource::Official
        .chains(&["FF", "TH"])
        .unwrap();
    let last = rec.runs[0].frames() - 1;
    let e = page_fk_error(&b, &rec, &model, 0, last);
    assert!(e < 1e-9, "knob-turn: page FK differs by {e:.3e} m");
    let s = b.js("window.dexhandViewer.setFrame(window.dexhandViewer.frameCount() - 1); return window.dexhandViewer.sceneStats();");
    assert_eq!(s["object"], json!("knob"));
    assert_eq!(s["tips"].as_array().unwrap().len(), 2);
    assert_eq!(s["targets"], json!(2));
    b.screenshot("viewer-knob-turn.png");

    // a single-joint control run has no hand: the page says so and plots its traces
    let (_server, url) = serve(&ctl.join("hybrid-force"), &[]);
    b.goto(&url);
    b.wait_viewer();
    let v = b.js("const v = window.dexhandViewer; return { geometry: v.geometry(0), stats: v.sceneStats(), plot: v.plotStats() };");
    assert_eq!(v["geometry"], Value::Null);
    assert_eq!(v["stats"]["tips"].as_array().unwrap().len(), 0);
    assert!(v["plot"]["points"].as_u64().unwrap() > 50, "{v}");
    b.screenshot("viewer-control-traces.png");
}

/// A run folder `root/NAME` recorded with `model`: 40 frames from 20 % to 70 % of each
/// joint's range (the fingers close).
fn write_sweep(root: &Path, name: &str, model: &HandModel) -> PathBuf {
    let mut rec = Recording::new(name, "tests/view_browser.rs");
    let m = rec.add_model(model);
    let mut run = RecordedRun::new("sweep", Some(m), "s");
    for k in 0..40 {
        let s = 0.2 + 0.5 * k as f64 / 39.0;
        run.time.push(k as f64 * 0.05);
        run.q.push(
            (0..model.dof())
                .map(|j| model.lower()[j] + s * (model.upper()[j] - model.lower()[j]))
                .collect(),
        );
    }
    rec.add_run(run);
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(FILE_NAME), rec.to_json().unwrap()).unwrap();
    dir
}

/// One page with a model file's meshes: every mesh loads (`data-meshes` = `N/N`, N > 0),
/// the hand is drawn where the camera looks, the wireframe toggle and the last frame change
/// the picture. Screenshots `NAME-*.png`. Returns N.
fn check_mesh_page(b: &Browser, url: &str, name: &str) -> usize {
    b.goto(url);
    b.wait_viewer();
    let meshes = b.wait_meshes();
    let state = b.js("return window.dexhandViewer.meshes();");
    eprintln!("{name}: meshes {state}");
    assert_eq!(state["failed"], json!([]), "{name}: {state}");
    let n = state["total"].as_u64().unwrap() as usize;
    assert!(n > 0, "{name}: no mesh to load");
    assert_eq!(meshes, format!("{n}/{n}"), "{name}");
    let stats = b.js("return window.dexhandViewer.sceneStats();");
    assert!(
        stats["parts"].as_u64().unwrap() >= n as u64,
        "{name}: {stats}"
    );
    let solid = b.scene_pixels();
    solid.assert_drawn(0.10, name);
    b.screenshot(&format!("{name}-solid.png"));
    b.js("window.dexhandViewer.display('wireframe');");
    let wire = b.scene_pixels();
    assert!(
        wire.cells_changed(&solid) >= 10,
        "{name}: the wireframe looks like the solid view"
    );
    b.screenshot(&format!("{name}-wireframe.png"));
    b.js("window.dexhandViewer.display('transparent');");
    b.screenshot(&format!("{name}-transparent.png"));
    b.js("window.dexhandViewer.display('solid'); window.dexhandViewer.setFrame(window.dexhandViewer.frameCount() - 1);");
    let last = b.scene_pixels();
    last.assert_drawn(0.10, name);
    assert!(
        last.cells_changed(&solid) >= 10,
        "{name}: the last frame looks like the first"
    );
    b.screenshot(&format!("{name}-last.png"));
    n
}

#[test]
fn viewer_draws_the_meshes_of_urdf_and_mjcf_hands_served_and_exported() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let Some(shared) = common::shared("the viewer's mesh tests") else {
        return;
    };
    let models = shared.join("models");
    let tmp = tempfile::tempdir().unwrap();
    // the built-in hand, with the official URDF (COLLADA meshes, package://) and the
    // Menagerie MJCF (OBJ meshes, classes, a world turned by the forearm's quaternion)
    let grasp = record_grasp(tmp.path());
    // the Allegro hand, recorded with its own URDF (OBJ meshes, relative paths)
    let allegro = models.join("dex-urdf/allegro_hand/allegro_hand_right.urdf");
    let allegro_model = dexhand::model::load_model(allegro.to_str().unwrap()).unwrap();
    let allegro_run = write_sweep(tmp.path(), "allegro-sweep", &allegro_model);
    let cases = [
        (
            "shadow-urdf",
            &grasp,
            models.join("sr_common/sr_hand_e3m5_right.urdf"),
        ),
        (
            "shadow-mjcf",
            &grasp,
            models.join("mujoco_menagerie/shadow_hand/right_hand.xml"),
        ),
        ("allegro-urdf", &allegro_run, allegro),
    ];
    let b = Browser::start(&chromium, &chromedriver);
    for (name, dir, model) in cases {
        let model = model.to_str().unwrap();
        let (_server, url) = serve(dir, &["--model", model]);
        let served = check_mesh_page(&b, &url, &format!("{name}-served"));
        if name == "shadow-urdf" {
            // the built-in hand's run as recorded: with meshes, the page's FK is still the
            // library's
            let rec = Recording::load(&grasp).unwrap();
            let shadow = dexhand::model::builtin::shadow_hand();
            let e = page_fk_error(&b, &rec, &shadow, 0, rec.runs[0].frames() / 2);
            assert!(e < 1e-9, "page FK differs by {e:.3e} m");
        }
        let out = Command::new(dexhand())
            .arg("view")
            .arg(dir)
            .args(["--export", "--model", model])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let said = String::from_utf8_lossy(&out.stdout);
        assert!(
            said.contains(&format!("{served} mesh files embedded")) && said.contains(" MB"),
            "{said}"
        );
        let file = format!("file://{}", dir.join("viewer.html").display());
        let exported = check_mesh_page(&b, &file, &format!("{name}-exported"));
        assert_eq!(served, exported, "{name}");
    }
    // --no-meshes: a small export with the stick figure
    run_dexhand(&[
        "view",
        grasp.to_str().unwrap(),
        "--export",
        "--no-meshes",
        "--model",
        models
            .join("sr_common/sr_hand_e3m5_right.urdf")
            .to_str()
            .unwrap(),
    ]);
    b.goto(&format!("file://{}", grasp.join("viewer.html").display()));
    b.wait_viewer();
    assert_eq!(b.wait_meshes(), "0/0");
    b.scene_pixels().assert_drawn(0.03, "--no-meshes");
    b.screenshot("shadow-no-meshes.png");
}

#[test]
fn viewer_plays_a_retargeted_run_with_the_human_hand_beside_the_robot() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let run = view_support::write_retarget_run(tmp.path(), 60);
    let source = dexhand_view::RetargetSource {
        output: run.output.clone(),
        keypoints: Some(run.keypoints.clone()),
        model: run.model.clone(),
    };
    let data = dexhand_view::ViewerData::load_retarget(&source, None).unwrap();
    let human = data.human.as_ref().unwrap();
    let (output, keypoints) = (
        run.output.to_str().unwrap(),
        run.keypoints.to_str().unwrap(),
    );
    let (_server, url) = serve(&run.output, &["--keypoints", keypoints]);
    let b = Browser::start(&chromium, &chromedriver);
    let check = |what: &str| {
        b.wait_viewer();
        assert_eq!(b.wait_meshes(), "0/0", "{what}");
        let frames = b.js("return window.dexhandViewer.frameCount();");
        assert_eq!(frames, json!(60), "{what}");
        // the robot hand: the library's FK of the file's joint angles
        for f in [0, 30, 59] {
            let e = page_fk_error(&b, &data.recording, &run.model, 0, f);
            assert!(e < 1e-9, "{what}, frame {f}: page FK off by {e:.3e} m");
        }
        // the human hand: the placed keypoints, every one in view, drawn in its colour
        let v = b.js("const v = window.dexhandViewer; v.setFrame(0);
             return { human: v.human(0), stats: v.sceneStats() };");
        assert_eq!(v["human"], json!(human.frames[0]), "{what}");
        assert_eq!(
            v["stats"]["human"].as_array().unwrap().len(),
            21,
            "{what}: {v}"
        );
        let first = b.scene_pixels();
        first.assert_drawn(0.02, what);
        assert!(first.purple > 100, "{what}: {} purple pixels", first.purple);
        // the last frame: both hands have moved on screen
        let last = b.js(
            "const v = window.dexhandViewer; v.setFrame(v.frameCount() - 1);
             return v.sceneStats();",
        );
        let moved = |a: &Value, b: &Value| {
            (a["x"].as_f64().unwrap() - b["x"].as_f64().unwrap())
                .hypot(a["y"].as_f64().unwrap() - b["y"].as_f64().unwrap())
        };
        let human_moved = moved(&v["stats"]["human"][8], &last["human"][8]);
        let robot_moved = moved(&v["stats"]["tips"][0], &last["tips"][0]);
        assert!(
            human_moved > 5.0,
            "{what}: human index tip moved {human_moved:.1} px"
        );
        assert!(
            robot_moved > 5.0,
            "{what}: robot fftip moved {robot_moved:.1} px"
        );
        assert!(b.scene_pixels().cells_changed(&first) >= 10, "{what}");
        // a joint's trace is plotted with its two limits
        let picked = b.js("const v = window.dexhandViewer; v.selectSignal('FFJ3');
             return v.plotStats();");
        assert_eq!(picked["limits"], json!(2), "{what}: {picked}");
        assert_eq!(picked["points"], json!(60), "{what}: {picked}");
    };
    b.goto(&url);
    check("served");
    b.screenshot("viewer-retarget-served.png");
    run_dexhand(&["view", "--export", output, "--keypoints", keypoints]);
    b.goto(&format!(
        "file://{}",
        tmp.path().join("run.viewer.html").display()
    ));
    check("exported");
    b.screenshot("viewer-retarget-exported.png");
}
