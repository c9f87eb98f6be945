//! `dexhand view`'s bad input (a folder that is not a run, a port in use, a model file that
//! cannot be read), the model file's meshes in an export (`--model`, `--package-path`,
//! `--no-meshes`), and the recordings that `scenario run`, `control run` and `demo` write
//! for it; a retargeted run's export (`dexhand view FILE.jsonl --keypoints INPUT.jsonl`)
//! and its bad files.

mod common;
#[path = "../../dexhand-view/tests/support/mod.rs"]
mod view_support;

use common::{dexhand, run_into};
use dexhand::record::Recording;
use std::net::TcpListener;
use std::path::Path;

fn stderr_of(args: &[&str], dir: &Path) -> String {
    let out = dexhand().args(args).arg(dir).output().unwrap();
    assert!(!out.status.success(), "dexhand {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

/// Every trace file a recording names exists, and the export of the folder works.
fn check_run_folder(dir: &Path) -> Recording {
    let rec = Recording::load(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for run in &rec.runs {
        for t in &run.traces {
            assert!(
                dir.join(&t.file).is_file(),
                "{}: {} missing",
                dir.display(),
                t.file
            );
        }
    }
    dexhand()
        .args(["view", "--export"])
        .arg(dir)
        .assert()
        .success();
    assert!(dir.join("viewer.html").is_file());
    rec
}

#[test]
fn view_of_a_folder_that_is_not_a_run_fails_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let e = stderr_of(&["view"], tmp.path());
    assert!(e.contains("is not a dexhand run folder"), "{e}");
    let e = stderr_of(&["view", "--export"], tmp.path());
    assert!(e.contains("is not a dexhand run folder"), "{e}");
    let e = stderr_of(&["view"], &tmp.path().join("nowhere"));
    assert!(e.contains("is not a folder"), "{e}");
}

#[test]
fn view_on_a_port_in_use_fails_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    run_into(
        &[
            "control",
            "run",
            "hybrid-force",
            "--set",
            "duration=0.05",
            "--no-plots",
        ],
        tmp.path(),
    );
    let dir = tmp.path().join("hybrid-force");
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let out = dexhand()
        .args(["view", "--port", &port])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(
        e.contains(&format!("port {port} on 127.0.0.1 is in use")),
        "{e}"
    );
}

#[test]
fn scenario_runs_and_the_demo_record_what_the_viewer_needs() {
    let tmp = tempfile::tempdir().unwrap();
    run_into(&["demo", "--quick", "--no-plots"], tmp.path());
    // the demo's top folder is not a run, and says which folders are
    let e = stderr_of(&["view"], tmp.path());
    assert!(
        e.contains("run folders inside it") && e.contains("knob-turn"),
        "{e}"
    );

    let grasp = check_run_folder(&tmp.path().join("hand-grasp-sphere"));
    assert_eq!(grasp.models.len(), 1);
    assert_eq!(grasp.runs.len(), 7, "one run per method");
    for run in &grasp.runs {
        assert_eq!(run.time_unit, "iteration");
        assert!(run.frames() >= 2);
        assert!(
            run.targets.iter().all(|t| t.iter().all(Option::is_some)),
            "five targets"
        );
        assert!(matches!(
            run.object,
            Some(dexhand::record::ObjectShape::Sphere { .. })
        ));
    }

    let knob = check_run_folder(&tmp.path().join("knob-turn"));
    let run = &knob.runs[0];
    assert_eq!(run.time_unit, "waypoint");
    assert_eq!(run.object_angle.len(), run.frames());
    assert!(
        run.object_angle.last().unwrap() > &0.1,
        "the knob turns with the fingers"
    );
    assert_eq!(
        run.targets[0].iter().filter(|t| t.is_some()).count(),
        2,
        "index and thumb targets"
    );

    let control = check_run_folder(&tmp.path().join("control").join("hybrid-force"));
    assert!(
        control.models.is_empty(),
        "single-joint control: traces only"
    );
    assert_eq!(control.runs[0].model, None);
    assert_eq!(control.runs[0].traces[0].file, "trace.csv");

    // a numerical study has no hand motion either
    run_into(
        &["scenario", "run", "svd-k-study", "--quick", "--no-plots"],
        tmp.path(),
    );
    let svd = check_run_folder(&tmp.path().join("svd-k-study"));
    assert!(svd.runs.iter().all(|r| r.model.is_none()));
    assert_eq!(
        svd.runs.len(),
        4,
        "two matrices, error and singular values each"
    );

    // the index study: one 6-joint model, one run per method
    run_into(
        &["scenario", "run", "index-reach", "--quick", "--no-plots"],
        tmp.path(),
    );
    let index = check_run_folder(&tmp.path().join("index-reach"));
    assert_eq!(index.models[0].dof(), 6);
    assert_eq!(index.runs.len(), 8);
}

#[test]
fn view_with_a_model_file_that_cannot_be_read_fails_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let out = dexhand()
        .args(["view", "--export", "--model", "/nonexistent/hand.urdf"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(
        e.contains("the model file") && e.contains("/nonexistent/hand.urdf"),
        "{e}"
    );
    let txt = tmp.path().join("hand.txt");
    std::fs::write(&txt, "x").unwrap();
    let e = stderr_of(
        &["view", "--export", "--model", txt.to_str().unwrap()],
        tmp.path(),
    );
    assert!(e.contains("not a URDF (.urdf) or MJCF (.xml) file"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

/// `dexhand view DIR --export ARGS`: (stdout, stderr).
fn export_with(dir: &Path, args: &[&str]) -> (String, String) {
    let out = dexhand()
        .args(["view", "--export"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    let (o, e) = (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    );
    assert!(out.status.success(), "{args:?}: {e}");
    (o, e)
}

#[test]
fn view_export_embeds_the_model_files_meshes_found_through_the_package_path() {
    let Some(shared) = common::shared("the viewer's model-file tests") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    run_into(
        &[
            "run",
            "grasp-sphere-closed",
            "--duration",
            "0.05",
            "--no-plots",
        ],
        tmp.path(),
    );
    let dir = tmp.path().join("grasp-sphere-closed");
    let sr_common = shared.join("models/sr_common");
    let urdf = sr_common.join("sr_hand_e3m5_right.urdf");
    // beside its package: the 11 COLLADA files of the 23 mesh visuals
    let (o, e) = export_with(&dir, &["--model", urdf.to_str().unwrap()]);
    assert!(
        o.contains("11 mesh files embedded") && o.contains(" MB"),
        "{o}"
    );
    assert!(e.is_empty(), "{e}");
    let html = std::fs::read_to_string(dir.join("viewer.html")).unwrap();
    assert!(html.contains(r#""source":"sr_hand_e3m5_right.urdf""#));
    // the same file elsewhere: the package is not found, the page has the stick figure
    let copy = tmp.path().join("elsewhere").join("hand.urdf");
    std::fs::create_dir_all(copy.parent().unwrap()).unwrap();
    std::fs::copy(&urdf, &copy).unwrap();
    let (o, e) = export_with(&dir, &["--model", copy.to_str().unwrap()]);
    assert!(o.contains("0 mesh files embedded"), "{o}");
    assert!(e.contains("package `sr_description`"), "{e}");
    // ... until the package path names the folder that holds it
    let (o, _) = export_with(
        &dir,
        &[
            "--model",
            copy.to_str().unwrap(),
            "--package-path",
            sr_common.to_str().unwrap(),
        ],
    );
    assert!(o.contains("11 mesh files embedded"), "{o}");
    // --no-meshes: a small page
    let (o, _) = export_with(&dir, &["--model", urdf.to_str().unwrap(), "--no-meshes"]);
    assert!(o.contains("0 mesh files embedded"), "{o}");
    let small = std::fs::metadata(dir.join("viewer.html")).unwrap().len();
    assert!(small < 3_000_000, "{small} bytes");
}

#[test]
fn view_of_a_retargeted_run_exports_next_to_the_file_and_bad_files_fail_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let run = view_support::write_retarget_run(tmp.path(), 15);
    let (output, keypoints) = (
        run.output.to_str().unwrap(),
        run.keypoints.to_str().unwrap(),
    );
    for model in [&[][..], &["--model", "shadow"][..]] {
        let out = dexhand()
            .args(["view", "--export", output, "--keypoints", keypoints])
            .args(model)
            .output()
            .unwrap();
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let page = tmp.path().join("run.viewer.html");
        assert!(
            stdout.contains(&format!("wrote {}", page.display())),
            "{stdout}"
        );
        let html = std::fs::read_to_string(&page).unwrap();
        assert!(html.contains("\"human\":{\"frames\""));
        assert!(html.contains("\"name\":\"shadow-e3m5-right\""));
        std::fs::remove_file(page).unwrap();
    }
    // a joint the model lacks: the file, the line and the field
    let mut lines = run.lines.clone();
    lines[1]["q"]["XXJ9"] = serde_json::json!(0.0);
    view_support::write_lines(&run.output, &lines);
    let e = stderr_of(&["view", "--export", "--keypoints", keypoints], &run.output);
    assert!(
        e.contains(output) && e.contains("line 2") && e.contains("`q.XXJ9`"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    // the model it was not solved for: its joints are not the file's
    view_support::write_lines(&run.output, &run.lines);
    let e = stderr_of(&["view", "--export", "--model", "thesis-ff"], &run.output);
    assert!(
        e.contains("line 1") && e.contains("not a joint of the model"),
        "{e}"
    );
    // keypoints of another run length
    let short: String = std::fs::read_to_string(&run.keypoints)
        .unwrap()
        .lines()
        .take(10)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&run.keypoints, short).unwrap();
    let e = stderr_of(&["view", "--export", "--keypoints", keypoints], &run.output);
    assert!(e.contains("has 10 frames") && e.contains("has 15"), "{e}");
    // keypoints belong to a retargeted run, not to a run folder
    let e = stderr_of(&["view", "--export", "--keypoints", keypoints], tmp.path());
    assert!(
        e.contains("--keypoints") && e.contains("is a run folder"),
        "{e}"
    );
}
