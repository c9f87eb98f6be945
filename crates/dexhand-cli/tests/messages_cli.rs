//! Error messages of bad input, through the binary: each says every clause once and names its
//! input once; negative numbers reach the commands' own range checks; an unwritable `--out`
//! fails before any simulation; the shared-folder helper fails instead of skipping when asked.

mod common;

use common::dexhand;
use std::path::Path;

/// The bad inputs of one test: a temporary folder with the files they name.
struct Inputs {
    dir: tempfile::TempDir,
}

impl Inputs {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        std::fs::write(p.join("file"), "a regular file").unwrap();
        std::fs::write(p.join("malformed.urdf"), "<robot name=").unwrap();
        std::fs::write(p.join("params_syntax.toml"), "x = \n").unwrap();
        std::fs::write(
            p.join("params_range.toml"),
            "[motor.FFJ3]\nresistance = -1\n",
        )
        .unwrap();
        std::fs::write(p.join("params_motor.toml"), "[motor.XX]\nratio = 1\n").unwrap();
        std::fs::write(
            p.join("params_coupling.toml"),
            "[coupling]\nreturn_stiffness = -1\n",
        )
        .unwrap();
        std::fs::write(p.join("settings_key.toml"), "lambdax = 1\n").unwrap();
        std::fs::write(p.join("matrix.csv"), "1,2\n3\n").unwrap();
        for (name, recording) in [
            ("run_eof", b"{".to_vec()),
            ("run_utf8", vec![0xff, 0xfe, b'{']),
            ("run_version", br#"{"format":"dexhand-recording"}"#.to_vec()),
        ] {
            std::fs::create_dir(p.join(name)).unwrap();
            std::fs::write(p.join(name).join("recording.json"), recording).unwrap();
        }
        Inputs { dir }
    }

    /// `name` in the folder, as text.
    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).display().to_string()
    }
}

/// Runs `dexhand args`, asserts a failure without a panic, and returns stderr.
fn error_of(args: &[String]) -> String {
    let out = dexhand().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    err
}

/// The first `error: ...` line's message.
fn message(stderr: &str) -> String {
    stderr
        .lines()
        .find_map(|l| l.strip_prefix("error: "))
        .unwrap_or_else(|| panic!("no error line in {stderr:?}"))
        .to_string()
}

/// Every `: `-separated clause of `message` occurs in it once, and `input` occurs once.
fn says_each_clause_once(message: &str, input: &str, case: &str) {
    for clause in message.split(": ").map(str::trim).filter(|c| c.len() >= 4) {
        assert_eq!(
            message.matches(clause).count(),
            1,
            "{case}: clause {clause:?} repeated in {message:?}"
        );
    }
    assert_eq!(
        message.matches(input).count(),
        1,
        "{case}: {input:?} should be named once in {message:?}"
    );
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

#[test]
fn every_error_says_each_clause_once_and_names_its_input_once() {
    let i = Inputs::new();
    let run_with_params = |file: &str| args(&["run", "grasp-sphere-closed", "--params", file]);
    let under_file = i.path("file/sub");
    // (case, arguments, the input the message names, a fragment it contains)
    let cases: Vec<(&str, Vec<String>, String, &str)> = vec![
        (
            "recording cut short",
            args(&["view", "--export", &i.path("run_eof")]),
            i.path("run_eof/recording.json"),
            "malformed recording",
        ),
        (
            "recording not UTF-8",
            args(&["view", "--export", &i.path("run_utf8")]),
            i.path("run_utf8/recording.json"),
            "cannot read",
        ),
        (
            "recording without a version",
            args(&["view", "--export", &i.path("run_version")]),
            i.path("run_version/recording.json"),
            "version",
        ),
        (
            "no run folder",
            args(&["view", "--export", &i.path("nothing")]),
            i.path("nothing"),
            "not a folder",
        ),
        (
            "malformed model file",
            args(&["model", "info", "--model", &i.path("malformed.urdf")]),
            i.path("malformed.urdf"),
            "malformed model file",
        ),
        (
            "missing model file",
            args(&["fk", "--model", &i.path("missing.urdf")]),
            i.path("missing.urdf"),
            "cannot read model file",
        ),
        (
            "missing MJCF with tips",
            args(&[
                "model",
                "info",
                "--model",
                &format!("{}#fftip=x", i.path("missing.xml")),
            ]),
            i.path("missing.xml"),
            "cannot read model file",
        ),
        (
            "missing parameter file",
            args(&[
                "run",
                "grasp-sphere-closed",
                "--params",
                &i.path("missing.toml"),
            ]),
            i.path("missing.toml"),
            "cannot read",
        ),
        (
            "malformed parameter file",
            args(&[
                "run",
                "grasp-sphere-closed",
                "--params",
                &i.path("params_syntax.toml"),
            ]),
            i.path("params_syntax.toml"),
            "malformed parameter file",
        ),
        (
            "parameter out of range",
            args(&[
                "run",
                "grasp-sphere-closed",
                "--params",
                &i.path("params_range.toml"),
            ]),
            "`resistance`".into(),
            "motor `FFJ3`",
        ),
        (
            "parameter out of range (the file)",
            run_with_params(&i.path("params_range.toml")),
            i.path("params_range.toml"),
            "`resistance`",
        ),
        (
            "unknown motor in a parameter file",
            run_with_params(&i.path("params_motor.toml")),
            i.path("params_motor.toml"),
            "unknown motor `XX`",
        ),
        (
            "coupling parameter out of range",
            run_with_params(&i.path("params_coupling.toml")),
            i.path("params_coupling.toml"),
            "`return_stiffness`",
        ),
        (
            "ik tolerance 0",
            args(&["ik", "--targets", "fftip=0.03,-0.06,0.42", "--tol", "0"]),
            "--tol 0".into(),
            "> 0 (m)",
        ),
        (
            "ik orientation tolerance NaN",
            args(&[
                "ik",
                "--targets",
                "fftip=0.03,-0.06,0.42",
                "--orientation-tol",
                "nan",
            ]),
            "--orientation-tol NaN".into(),
            "(deg)",
        ),
        (
            "problems written into a folder",
            args(&["problems", "--count", "1", "--out", &i.path("run_eof")]),
            i.path("run_eof"),
            "it is a folder",
        ),
        (
            "missing settings file",
            args(&[
                "control",
                "run",
                "speed",
                "--settings",
                &i.path("missing.toml"),
            ]),
            i.path("missing.toml"),
            "cannot read",
        ),
        (
            "unknown key in a settings file",
            args(&[
                "control",
                "run",
                "speed",
                "--settings",
                &i.path("settings_key.toml"),
            ]),
            i.path("settings_key.toml"),
            "lambdax",
        ),
        (
            "override out of range",
            args(&["control", "run", "speed", "--set", "duration=-1"]),
            "`duration`".into(),
            "out of range",
        ),
        (
            "missing batch file",
            args(&["ik", "--batch", &i.path("missing.jsonl")]),
            i.path("missing.jsonl"),
            "No such file",
        ),
        (
            "missing matrix",
            args(&["svd", "--matrix", &i.path("missing.csv")]),
            i.path("missing.csv"),
            "No such file",
        ),
        (
            "ragged matrix",
            args(&["svd", "--matrix", &i.path("matrix.csv")]),
            i.path("matrix.csv"),
            "",
        ),
        (
            "output folder under a file (control)",
            args(&["control", "run", "speed", "--out", &under_file]),
            under_file.clone(),
            "is a file, not a folder",
        ),
        (
            "output folder under a file (run)",
            args(&["run", "grasp-sphere-closed", "--out", &under_file]),
            under_file.clone(),
            "is a file, not a folder",
        ),
        (
            "output folder under a file (scenario)",
            args(&["scenario", "run", "knob-turn", "--out", &under_file]),
            under_file.clone(),
            "is a file, not a folder",
        ),
        (
            "output folder under a file (demo)",
            args(&["demo", "--out", &under_file]),
            under_file.clone(),
            "is a file, not a folder",
        ),
        (
            "problems written under a file",
            args(&["problems", "--count", "1", "--out", &i.path("file/p.jsonl")]),
            // the message names the path element in the way: the file
            i.path("file"),
            "",
        ),
    ];
    for (case, argv, input, fragment) in &cases {
        let err = error_of(argv);
        let m = message(&err);
        assert!(m.contains(fragment), "{case}: {m:?} lacks {fragment:?}");
        says_each_clause_once(&m, input, case);
    }
}

#[cfg(target_os = "linux")]
#[test]
fn an_unwritable_output_folder_is_named() {
    // /proc takes no new files, even for root
    for argv in [
        args(&["control", "run", "speed", "--out", "/proc"]),
        args(&["run", "grasp-sphere-closed", "--out", "/proc"]),
    ] {
        let m = message(&error_of(&argv));
        assert!(
            m.starts_with("cannot write in the output folder /proc"),
            "{m}"
        );
        says_each_clause_once(&m, "/proc", "/proc");
    }
}

#[test]
fn a_bad_batch_line_says_its_error_once() {
    let i = Inputs::new();
    let batch = i.dir.path().join("b.jsonl");
    std::fs::write(
        &batch,
        "{\"targets\":{\"fftip\":[0.03,-0.06,0.42]}}\n{bad\n",
    )
    .unwrap();
    let out = dexhand()
        .arg("ik")
        .arg("--batch")
        .arg(&batch)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line: serde_json::Value = stdout
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|v| v["status"] == "error")
        .expect("an error line");
    assert_eq!(line["line"], 2);
    let e = line["error"].as_str().unwrap();
    for clause in e.split(": ").filter(|c| c.len() >= 4) {
        assert_eq!(e.matches(clause).count(), 1, "{e}");
    }
}

#[test]
fn an_unwritable_output_folder_fails_before_simulating() {
    let i = Inputs::new();
    let under_file = i.path("file/sub");
    for argv in [
        args(&["run", "grasp-sphere-closed", "--out", &under_file]),
        args(&["control", "run", "all", "--out", &under_file]),
        args(&["scenario", "run", "all", "--out", &under_file]),
        args(&["demo", "--out", &under_file]),
    ] {
        let t = std::time::Instant::now();
        let err = error_of(&argv);
        // no progress line: nothing ran
        assert!(!err.contains('%'), "{argv:?} simulated first: {err}");
        assert!(t.elapsed().as_secs() < 20, "{argv:?}");
    }
}

#[test]
fn the_output_check_leaves_no_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let new = tmp.path().join("new/deeper");
    // the check runs and the command then fails: the folders it created are gone again
    let m = message(&error_of(&[
        "control".into(),
        "run".into(),
        "no-such-scenario".into(),
        "--out".into(),
        new.display().to_string(),
    ]));
    assert!(m.contains("no-such-scenario"), "{m}");
    assert!(!tmp.path().join("new").exists());
    // a run into an existing folder leaves its other files and no probe
    std::fs::write(tmp.path().join("keep.txt"), "x").unwrap();
    dexhand()
        .args([
            "control",
            "run",
            "speed",
            "--set",
            "duration=0.01",
            "--no-plots",
        ])
        .arg("--out")
        .arg(tmp.path())
        .assert()
        .success();
    let mut names: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["keep.txt", "speed"]);
}

#[test]
fn negative_numbers_reach_the_range_checks() {
    for (argv, fragment) in [
        (
            args(&["run", "grasp-sphere-closed", "--duration", "-1"]),
            "`duration` = -1 is out of range: expected (0,",
        ),
        (
            args(&["run", "grasp-sphere-closed", "--ik-rate", "-5"]),
            "`ik_rate` = -5 is out of range",
        ),
        (
            args(&["bench", "ik", "--problems", "-3"]),
            "'--problems <PROBLEMS>'",
        ),
        (args(&["problems", "--count", "-1"]), "'--count <COUNT>'"),
        (args(&["view", ".", "--port", "-1"]), "'--port <PORT>'"),
    ] {
        let err = error_of(&argv);
        assert!(err.contains(fragment), "{argv:?}: {err}");
        assert!(!err.contains("to pass '-"), "{argv:?}: clap's tip: {err}");
    }
}

#[test]
fn flags_that_do_not_apply_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let err = error_of(&[
        "view".into(),
        "--export".into(),
        tmp.path().display().to_string(),
        "--port".into(),
        "9000".into(),
    ]);
    assert!(
        err.contains("'--export' cannot be used with '--port"),
        "{err}"
    );
}

#[test]
fn the_knob_flags_apply_to_the_knob_turn_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().display().to_string();
    for (scenario, flag) in [
        ("grasp-sphere-closed", "--knob-angle"),
        ("sphere-push-closed", "--stroke-angle"),
    ] {
        let m = message(&error_of(&args(&[
            "run", scenario, flag, "10", "--out", &out,
        ])));
        assert_eq!(
            m,
            format!("{flag} applies to knob-turn-closed, not to {scenario}")
        );
    }
}

#[cfg(unix)]
#[test]
fn an_argument_that_is_not_utf8_is_named_by_its_flag() {
    use std::ffi::OsString;
    use std::os::unix::ffi::OsStringExt;
    let bad = |bytes: &[u8]| OsString::from_vec(bytes.to_vec());
    let cases: Vec<(Vec<OsString>, &str)> = vec![
        (
            vec!["fk".into(), "--q".into(), bad(b"FFJ3=0.\xff")],
            "--q: the value 'FFJ3=0.\u{fffd}' (argument 3, byte 8) is not valid UTF-8",
        ),
        (
            vec!["fk".into(), bad(b"--q=\xff")],
            "--q: the value '\u{fffd}' (argument 2, byte 5) is not valid UTF-8",
        ),
        // a path may be any bytes: the text value after it is the one refused
        (
            vec![
                "ik".into(),
                "--batch".into(),
                bad(b"\xff.jsonl"),
                "--method".into(),
                bad(b"sd\xffls"),
            ],
            "--method: the value 'sd\u{fffd}ls' (argument 5, byte 3) is not valid UTF-8",
        ),
        (
            vec!["run".into(), bad(b"x\xff")],
            "the argument 'x\u{fffd}' (argument 2, byte 2) is not valid UTF-8",
        ),
    ];
    for (argv, want) in cases {
        let out = dexhand().args(&argv).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{argv:?}: a usage error");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(message(&err), want, "{argv:?}");
    }
}

#[cfg(unix)]
#[test]
fn lines_written_to_a_device_or_through_a_link_keep_it() {
    let tmp = tempfile::tempdir().unwrap();
    // a pipe (as a device) is written in place, not replaced by a regular file
    let fifo = tmp.path().join("pipe");
    let c_path = std::ffi::CString::new(fifo.display().to_string()).unwrap();
    // SAFETY: a valid NUL-terminated path
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    dexhand()
        .args(["problems", "--count", "2", "--out"])
        .arg(&fifo)
        .assert()
        .success();
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(!kind.is_file(), "the pipe was replaced by a file");
    assert_eq!(reader.join().unwrap().lines().count(), 2);
    // a link stays a link; the file it names gets the lines
    let link = tmp.path().join("link.jsonl");
    std::os::unix::fs::symlink("real.jsonl", &link).unwrap();
    dexhand()
        .args(["problems", "--count", "2", "--out"])
        .arg(&link)
        .assert()
        .success();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(tmp.path().join("real.jsonl")).unwrap();
    assert_eq!(text.lines().count(), 2);
}

#[test]
fn an_absent_shared_folder_skips_or_fails_as_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let absent = tmp.path().join("shared");
    assert_eq!(
        common::shared_in(absent.clone(), false, "these tests"),
        None
    );
    let required = std::panic::catch_unwind(|| common::shared_in(absent.clone(), true, "tests"));
    let e = required.expect_err("a required shared folder that is absent panics");
    let text = e.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(
        text.contains("DEXHAND_REQUIRE_SHARED=1") && text.contains("not found"),
        "{text}"
    );
    std::fs::create_dir_all(absent.join("models")).unwrap();
    assert_eq!(
        common::shared_in(absent.clone(), true, "tests").as_deref(),
        Some(Path::new(&absent))
    );
}

#[test]
fn a_full_standard_output_is_an_error_not_a_crash() {
    use std::os::unix::fs::FileTypeExt;
    let device = std::fs::metadata("/dev/full").is_ok_and(|m| m.file_type().is_char_device());
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("SKIP: no /dev/full on this machine");
        return;
    };
    if !device {
        eprintln!("SKIP: /dev/full is not the full device on this machine");
        return;
    }
    for args in [&["model", "info", "--json"][..], &["fk", "--q", "FFJ3=0.5"]] {
        let bin = assert_cmd::cargo::cargo_bin("dexhand");
        let out = std::process::Command::new(bin)
            .args(args)
            .stdout(full.try_clone().unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
}
