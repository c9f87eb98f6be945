//! The viewer's folder checks, its server (127.0.0.1 only, the page and the model's mesh
//! files by index, Host check, port in use, links out of the run folder refused, error
//! bodies without file content, requests answered in parallel) and the exported page
//! (self-contained: nothing to fetch; the meshes inside).

mod support;

use base64::Engine;
use dexhand::model::builtin::shadow_hand;
use dexhand::record::{RecordedRun, Recording, FILE_NAME};
use dexhand_view::{
    export_page, export_page_with, ModelGeometry, ViewError, ViewServer, ViewerData, EXPORT_FILE,
};
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use support::{get, outside_scripts};

/// A small run folder: the Shadow Hand, 30 frames, a trace file.
fn write_run(dir: &Path, label: &str) {
    let model = shadow_hand();
    let mut rec = Recording::new("unit </script> test", "tests/serve_and_export.rs");
    let m = rec.add_model(&model);
    let mut run = RecordedRun::new(label, Some(m), "s").with_trace("trace.csv", "t");
    let mut csv = String::from("t,signal\n");
    for i in 0..30 {
        let t = i as f64 * 0.01;
        let mut q = model.mid_range();
        q[3] = t;
        run.time.push(t);
        run.q.push(q);
        csv.push_str(&format!("{t},{}\n", (t * 10.0).sin()));
    }
    rec.add_run(run);
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(FILE_NAME), rec.to_json().unwrap()).unwrap();
    std::fs::write(dir.join("trace.csv"), csv).unwrap();
}

#[test]
fn a_folder_that_is_not_a_run_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let e = ViewerData::load(tmp.path()).unwrap_err();
    assert!(matches!(e, ViewError::NotARun { .. }));
    let text = e.to_string();
    assert!(text.contains("is not a dexhand run folder"), "{text}");
    assert!(
        text.contains("dexhand run NAME"),
        "says how to make one: {text}"
    );
    // a parent of runs lists them
    write_run(&tmp.path().join("a"), "a");
    write_run(&tmp.path().join("nested").join("b"), "b");
    let text = ViewerData::load(tmp.path()).unwrap_err().to_string();
    assert!(text.contains("run folders inside it"), "{text}");
    assert!(
        text.contains(&tmp.path().join("a").display().to_string()),
        "{text}"
    );
    assert!(text.contains(&tmp.path().join("nested").join("b").display().to_string()));
    // not a folder at all
    let e = ViewerData::load(&tmp.path().join("missing")).unwrap_err();
    assert!(e.to_string().contains("is not a folder"), "{e}");
    // the server refuses to start on it
    assert!(matches!(
        ViewServer::bind(tmp.path(), 0),
        Err(ViewError::NotARun { .. })
    ));
}

#[test]
fn broken_runs_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    write_run(&dir, "r");
    ViewerData::load(&dir).unwrap();
    // a missing trace file
    std::fs::remove_file(dir.join("trace.csv")).unwrap();
    let e = ViewerData::load(&dir).unwrap_err();
    assert!(matches!(e, ViewError::MissingTrace { .. }), "{e}");
    // a malformed trace file names its line
    std::fs::write(dir.join("trace.csv"), "t,signal\n0,1\n0.1,oops\n").unwrap();
    let e = ViewerData::load(&dir).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("oops"), "{e}");
    // no time column
    std::fs::write(dir.join("trace.csv"), "x,signal\n0,1\n").unwrap();
    let e = ViewerData::load(&dir).unwrap_err().to_string();
    assert!(e.contains("no time column `t`"), "{e}");
    // a recording that is not JSON, or of another version
    std::fs::write(dir.join(FILE_NAME), "not json").unwrap();
    let e = ViewerData::load(&dir).unwrap_err();
    let e = format!("{e}: {}", std::error::Error::source(&e).unwrap());
    assert!(e.contains("malformed recording"), "{e}");
    std::fs::write(
        dir.join(FILE_NAME),
        r#"{"format":"dexhand-recording","version":99}"#,
    )
    .unwrap();
    let e = ViewerData::load(&dir).unwrap_err();
    let e = format!("{e}: {}", std::error::Error::source(&e).unwrap());
    assert!(e.contains("version 99 is not supported"), "{e}");
}

#[test]
fn a_port_in_use_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    write_run(tmp.path(), "r");
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    match ViewServer::bind(tmp.path(), port) {
        Err(e @ ViewError::PortInUse { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains(&format!("port {port}")) && text.contains("in use"),
                "{text}"
            );
        }
        Err(e) => panic!("expected PortInUse, got {e}"),
        Ok(_) => panic!("bound a port that is in use"),
    }
}

#[test]
fn server_answers_the_page_on_loopback_only() {
    let tmp = tempfile::tempdir().unwrap();
    write_run(tmp.path(), "first run");
    let server = ViewServer::bind(tmp.path(), 0).unwrap();
    let addr = server.addr();
    assert!(addr.ip().is_loopback(), "{addr}");
    let port = addr.port();
    std::thread::spawn(move || server.serve_forever());
    let host = format!("127.0.0.1:{port}");

    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 200);
    assert!(body.starts_with("<!DOCTYPE html>"));
    assert!(body.contains("first run"));
    // the title's `</script>` cannot close the data element early
    assert!(!body.contains("unit </script> test"));
    assert!(
        body.contains("unit &lt;/script&gt; test"),
        "title escaped in <title>"
    );
    // one route; others are 404; a foreign Host is refused
    assert_eq!(get(port, "/recording.json", &host).0, 404);
    assert_eq!(get(port, "/../../etc/passwd", &host).0, 404);
    assert_eq!(get(port, "/", &format!("localhost:{port}")).0, 200);
    assert_eq!(get(port, "/", "attacker.example:80").0, 403);

    // the page is rebuilt per request: a re-run shows on reload
    write_run(tmp.path(), "second run");
    let (_, body) = get(port, "/", &host);
    assert!(body.contains("second run") && !body.contains("first run"));
}

#[test]
fn exported_page_is_self_contained() {
    let tmp = tempfile::tempdir().unwrap();
    write_run(tmp.path(), "exported");
    let path = export_page(tmp.path()).unwrap();
    assert_eq!(path, tmp.path().join(EXPORT_FILE));
    let html = std::fs::read_to_string(&path).unwrap();
    // everything inline: no external script, style, image or font in the markup or the
    // styles (the scripts are three.js and the page's own; the policy forbids any
    // connection, so no code in them can fetch anything)
    let markup = outside_scripts(&html);
    for needle in ["src=", "href=", "@import", "url(", "http://", "https://"] {
        assert!(
            !markup.contains(needle),
            "the page's markup contains `{needle}`"
        );
    }
    assert!(html.contains("Content-Security-Policy"));
    assert!(html.contains("default-src 'none'"));
    assert!(html.contains("connect-src 'none'"));
    assert!(!html.contains("connect-src 'self'"));
    // three.js is inside, and nothing is embedded without a model file
    assert!(html.contains("const THREE = (function ()"));
    assert!(html.contains("<script type=\"application/json\" id=\"dexhand-meshes\">[]</script>"));
    // the data is there, and the scripts
    assert!(html.contains("\"label\":\"exported\""));
    assert!(html.contains("function forwardKinematics"));
    assert!(html.contains("window.dexhandViewer"));
    // the exported data equals what the server would send
    let data = ViewerData::load(tmp.path()).unwrap();
    assert!(html.contains(&data.to_script_json().unwrap()));
    assert_eq!(data.traces[0][0].time.len(), 30);
    assert_eq!(data.traces[0][0].signals[0].name, "signal");
}

/// A one-joint hand as a URDF in `root/model/hand.urdf`: a base mesh (`meshes/base.stl`), a
/// box on the finger, a mesh outside the model's folder and a link to it (both left out); a
/// run folder `root/run` recorded with that model. Returns (model file, run folder).
fn write_model_run(root: &Path, base_mesh: &[u8]) -> (PathBuf, PathBuf) {
    let model_dir = root.join("model");
    let meshes = model_dir.join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    std::fs::create_dir_all(root.join("outside")).unwrap();
    std::fs::write(meshes.join("base.stl"), base_mesh).unwrap();
    std::fs::write(
        root.join("outside").join("secret.stl"),
        "solid SECRET-MESH\n",
    )
    .unwrap();
    std::os::unix::fs::symlink(
        root.join("outside").join("secret.stl"),
        meshes.join("evil.stl"),
    )
    .unwrap();
    let urdf = r#"<robot name="toy">
      <link name="base"><visual><geometry><mesh filename="meshes/base.stl" scale="0.001 0.001 0.001"/></geometry></visual></link>
      <link name="finger">
        <visual><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry>
          <material name="red"><color rgba="1 0 0 1"/></material></visual>
        <visual><geometry><mesh filename="../outside/secret.stl"/></geometry></visual>
        <visual><geometry><mesh filename="meshes/evil.stl"/></geometry></visual>
      </link>
      <link name="tip"/>
      <joint name="toy_j1" type="revolute"><parent link="base"/><child link="finger"/>
        <origin xyz="0 0 0.05"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="tip_joint" type="fixed"><parent link="finger"/><child link="tip"/>
        <origin xyz="0 0 0.04"/></joint>
    </robot>"#;
    let file = model_dir.join("hand.urdf");
    std::fs::write(&file, urdf).unwrap();
    let model = dexhand::model::load_model(file.to_str().unwrap()).unwrap();
    let mut rec = Recording::new("toy", "tests/serve_and_export.rs");
    let m = rec.add_model(&model);
    let mut run = RecordedRun::new("swing", Some(m), "s");
    for i in 0..10 {
        run.time.push(i as f64 * 0.1);
        run.q.push(vec![i as f64 * 0.1]);
    }
    rec.add_run(run);
    let dir = root.join("run");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(FILE_NAME), rec.to_json().unwrap()).unwrap();
    (file, dir)
}

fn serve(dir: &Path, geometry: Option<ModelGeometry>) -> (u16, String) {
    let server = ViewServer::bind_with(dir, 0, geometry).unwrap();
    let port = server.addr().port();
    std::thread::spawn(move || server.serve_forever());
    (port, format!("127.0.0.1:{port}"))
}

#[test]
fn the_models_mesh_files_are_served_by_index_and_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let (file, dir) = write_model_run(tmp.path(), b"solid base\nendsolid base\n");
    let geometry = ModelGeometry::load(&file, &[], true).unwrap();
    // the mesh outside the model's folder and the link out of it are left out, with notes
    assert_eq!(geometry.meshes.len(), 1);
    let notes = geometry.notes.join("\n");
    assert!(
        notes.contains("secret.stl is outside the model's folders"),
        "{notes}"
    );
    assert!(
        notes.contains("evil.stl is outside the model's folders"),
        "{notes}"
    );
    let (port, host) = serve(&dir, Some(geometry));
    let (status, page) = get(port, "/", &host);
    assert_eq!(status, 200);
    assert!(
        page.contains(r#""meshes":[{"name":"base.stl","format":"stl","url":"mesh/0""#),
        "{page}"
    );
    assert!(page.contains(r#""shape":{"kind":"box","size":[0.01,0.01,0.04]}"#));
    assert!(page.contains(r#""color":[1.0,0.0,0.0,1.0]"#));
    let (status, body) = get(port, "/mesh/0", &host);
    assert_eq!(
        (status, body.as_str()),
        (200, "solid base\nendsolid base\n")
    );
    for path in [
        "/mesh/1",
        "/mesh/-1",
        "/mesh/+0",
        "/mesh/0/../../recording.json",
        "/mesh/..%2F..%2Foutside%2Fsecret.stl",
        "/mesh/../outside/secret.stl",
        "/meshes/base.stl",
        "/model/meshes/base.stl",
        "/outside/secret.stl",
        "/recording.json",
    ] {
        let (status, body) = get(port, path, &host);
        assert_eq!(status, 404, "{path}");
        assert!(!body.contains("SECRET"), "{path}");
    }
    // a mesh swapped for a link out of the model's folders since is not followed
    let base = file.parent().unwrap().join("meshes").join("base.stl");
    std::fs::remove_file(&base).unwrap();
    std::os::unix::fs::symlink(tmp.path().join("outside").join("secret.stl"), &base).unwrap();
    let (status, body) = get(port, "/mesh/0", &host);
    assert_eq!(status, 403);
    assert!(!body.contains("SECRET"), "{body}");
}

#[test]
fn the_export_embeds_the_meshes_it_uses_and_no_meshes_leaves_them_out() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = b"solid base\nfacet normal 0 0 1\nendsolid base\n";
    let (file, dir) = write_model_run(tmp.path(), mesh);
    let geometry = ModelGeometry::load(&file, &[], true).unwrap();
    let e = export_page_with(&dir, Some(&geometry)).unwrap();
    assert_eq!(e.meshes, 1);
    let html = std::fs::read_to_string(&e.path).unwrap();
    assert_eq!(e.bytes, html.len());
    let b64 = base64::engine::general_purpose::STANDARD.encode(mesh);
    assert!(html.contains(&format!(r#"[{{"base64":"{b64}"}}]"#)));
    assert!(!html.contains("SECRET"));
    let secret = base64::engine::general_purpose::STANDARD.encode("solid SECRET-MESH\n");
    assert!(!html.contains(&secret));
    // --no-meshes: the primitives stay, no mesh file is listed or embedded
    let geometry = ModelGeometry::load(&file, &[], false).unwrap();
    let e = export_page_with(&dir, Some(&geometry)).unwrap();
    assert_eq!(e.meshes, 0);
    let html = std::fs::read_to_string(&e.path).unwrap();
    assert!(!html.contains(&b64));
    assert!(html.contains(r#""meshes":[]"#));
    assert!(html.contains(r#""kind":"box""#));
}

/// A file outside the run folder with lines that must never reach a page or an error body.
fn write_secret(root: &Path) -> (PathBuf, Vec<&'static str>) {
    let lines = vec![
        "root:x:0:0:root:/root:/bin/bash",
        "daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin",
    ];
    let path = root.join("passwd");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    (path, lines)
}

#[test]
fn links_out_of_the_run_folder_are_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let (secret, lines) = write_secret(tmp.path());
    let dir = tmp.path().join("run");
    write_run(&dir, "linked");
    // a served folder whose trace becomes a link to a file outside: 403, no content
    let (port, host) = serve(&dir, None);
    assert_eq!(get(port, "/", &host).0, 200);
    std::fs::remove_file(dir.join("trace.csv")).unwrap();
    std::os::unix::fs::symlink(&secret, dir.join("trace.csv")).unwrap();
    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 403, "{body}");
    assert!(
        body.contains("trace.csv links outside the run folder"),
        "{body}"
    );
    for line in &lines {
        assert!(!body.contains(line), "the body quotes `{line}`: {body}");
    }
    // the loader and the export refuse it; no page is written
    assert!(matches!(
        ViewerData::load(&dir),
        Err(ViewError::Outside { .. })
    ));
    assert!(matches!(export_page(&dir), Err(ViewError::Outside { .. })));
    assert!(!dir.join(EXPORT_FILE).exists());
    // a well-formed CSV outside is not embedded either
    let csv = tmp.path().join("elsewhere.csv");
    std::fs::write(&csv, "t,leaked_column\n0,1\n").unwrap();
    std::fs::remove_file(dir.join("trace.csv")).unwrap();
    std::os::unix::fs::symlink(&csv, dir.join("trace.csv")).unwrap();
    assert!(matches!(export_page(&dir), Err(ViewError::Outside { .. })));
    assert!(!dir.join(EXPORT_FILE).exists());
    let (status, body) = get(port, "/", &host);
    assert!(
        status == 403 && !body.contains("leaked_column"),
        "{status} {body}"
    );
    // a link inside the folder is fine
    std::fs::remove_file(dir.join("trace.csv")).unwrap();
    std::fs::write(dir.join("real.csv"), "t,signal\n0,1\n").unwrap();
    std::os::unix::fs::symlink(dir.join("real.csv"), dir.join("trace.csv")).unwrap();
    let html = std::fs::read_to_string(export_page(&dir).unwrap()).unwrap();
    for line in &lines {
        assert!(!html.contains(line));
    }
    // a recording.json that links out
    let other = tmp.path().join("other");
    write_run(&other, "elsewhere");
    std::fs::remove_file(dir.join(FILE_NAME)).unwrap();
    std::os::unix::fs::symlink(other.join(FILE_NAME), dir.join(FILE_NAME)).unwrap();
    assert!(matches!(export_page(&dir), Err(ViewError::Outside { .. })));
    assert_eq!(get(port, "/", &host).0, 403);
}

#[test]
fn error_bodies_say_what_failed_without_the_files_content() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    write_run(&dir, "r");
    let (port, host) = serve(&dir, None);
    // a malformed trace inside the folder: the terminal may quote it, the body does not
    std::fs::write(
        dir.join("trace.csv"),
        "t,signal\n0,1\nroot:x:0:0:root:/root:/bin/bash,2\n",
    )
    .unwrap();
    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 500);
    assert!(body.contains("trace.csv is malformed (line 3)"), "{body}");
    assert!(!body.contains("root:x"), "{body}");
    assert!(
        !body.contains(&dir.display().to_string()),
        "no path: {body}"
    );
    std::fs::write(dir.join(FILE_NAME), "{\"secret\": \"root:x:0:0\"").unwrap();
    let (status, body) = get(port, "/", &host);
    assert_eq!(status, 500);
    assert!(body.contains("recording.json is malformed"), "{body}");
    assert!(!body.contains("root:x"), "{body}");
}

#[test]
fn a_slow_client_does_not_hold_up_the_others() {
    let tmp = tempfile::tempdir().unwrap();
    // a 64 MB mesh (a sparse file): far more than the sockets buffer
    let (file, dir) = write_model_run(tmp.path(), b"");
    let big = std::fs::OpenOptions::new()
        .write(true)
        .open(file.parent().unwrap().join("meshes").join("base.stl"))
        .unwrap();
    big.set_len(64 << 20).unwrap();
    let geometry = ModelGeometry::load(&file, &[], true).unwrap();
    let (port, host) = serve(&dir, Some(geometry));
    // two clients ask for the mesh and never read the answer
    let held: Vec<TcpStream> = (0..2)
        .map(|_| {
            let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
            write!(s, "GET /mesh/0 HTTP/1.0\r\nHost: {host}\r\n\r\n").unwrap();
            s
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    // the page and a small request are still answered at once
    let start = Instant::now();
    assert_eq!(get(port, "/", &host).0, 200);
    assert_eq!(get(port, "/nothing", &host).0, 404);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "answered after {:?}",
        start.elapsed()
    );
    drop(held);
}
