//! The viewer's folder checks, its server (127.0.0.1 only, one route, Host check, port in
//! use) and the exported page (self-contained: nothing to fetch).

use dexhand::model::builtin::shadow_hand;
use dexhand::record::{RecordedRun, Recording, FILE_NAME};
use dexhand_view::{export_page, ViewError, ViewServer, ViewerData, EXPORT_FILE};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::time::Duration;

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

/// One HTTP/1.0 GET (no chunked reply) with a `Host` header; returns (status, body).
fn get(port: u16, path: &str, host: &str) -> (u16, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.0\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    let status = reply
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap();
    let body = reply
        .split_once("\r\n\r\n")
        .map(|x| x.1)
        .unwrap_or("")
        .to_string();
    (status, body)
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
    // everything inline: no external script, style, image or font, no request API
    for needle in [
        "src=",
        "href=",
        "@import",
        "url(",
        "fetch(",
        "XMLHttpRequest",
        "http://",
        "https://",
    ] {
        assert!(!html.contains(needle), "the page contains `{needle}`");
    }
    assert!(html.contains("Content-Security-Policy"));
    assert!(html.contains("connect-src 'none'"));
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
