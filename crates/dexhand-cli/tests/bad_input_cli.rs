//! Bad input to `dexhand problems`, `ik`, `fk`, `svd` and `bench`: a non-zero exit with a
//! message naming the input, never a panic, an abort, a NaN or an inf in the output; bounded
//! work and memory for any input; outputs written atomically.
//!
//! `DEXHAND_BIN` runs these against another build of the binary.

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;
use std::process::Output;

fn dexhand() -> Command {
    match std::env::var_os("DEXHAND_BIN") {
        Some(bin) => Command::new(bin),
        None => Command::cargo_bin("dexhand").unwrap(),
    }
}

fn std_command() -> std::process::Command {
    match std::env::var_os("DEXHAND_BIN") {
        Some(bin) => std::process::Command::new(bin),
        None => std::process::Command::new(assert_cmd::cargo::cargo_bin("dexhand")),
    }
}

fn run(args: &[&str]) -> Output {
    dexhand().args(args).output().unwrap()
}

/// No panic or abort text, and no NaN or inf among the printed numbers.
fn assert_sane(args: &[&str], out: &Output) {
    let err = String::from_utf8_lossy(&out.stderr);
    for bad in [
        "panicked",
        "overflow",
        "memory allocation",
        "RUST_BACKTRACE",
    ] {
        assert!(!err.contains(bad), "{args:?}: stderr has {bad:?}: {err}");
    }
    let text = String::from_utf8_lossy(&out.stdout).to_lowercase();
    for bad in ["nan", "inf", "null"] {
        assert!(!text.contains(bad), "{args:?}: stdout has {bad:?}: {text}");
    }
}

/// A non-zero exit whose stderr contains every needle.
fn fails_naming(args: &[&str], needles: &[&str]) -> Output {
    let out = run(args);
    assert_sane(args, &out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail; stderr {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr {err:?} lacks {n:?}");
    }
    out
}

fn succeeds(args: &[&str]) -> Output {
    let out = run(args);
    assert_sane(args, &out);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn jsonl(bytes: &[u8]) -> Vec<Value> {
    String::from_utf8_lossy(bytes)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Writes `count` reachable problems of `seed` to `path` (by the CLI).
fn problems(path: &Path, count: usize, seed: u64) {
    succeeds(&[
        "problems",
        "--count",
        &count.to_string(),
        "--seed",
        &seed.to_string(),
        "--out",
        s(path),
    ]);
}

/// Peak resident memory (kB) of `dexhand ARGS` (stdout discarded), polled from
/// `/proc/PID/status`; `None` off Linux.
fn peak_rss_kb(args: &[&str]) -> Option<u64> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let mut child = std_command()
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status) {
            if let Some(kb) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kb);
            }
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    Some(peak)
}

#[test]
fn problems_count_is_capped_and_named() {
    fails_naming(
        &["problems", "--count", "1000000000000"],
        &["--count", "10000000"],
    );
    fails_naming(
        &["problems", "--count", "18446744073709551615"],
        &["--count", "10000000"],
    );
    fails_naming(&["problems", "--count", "0"], &["--count"]);
    let help = String::from_utf8_lossy(&run(&["problems", "--help"]).stdout).to_string();
    assert!(help.contains("10000000"), "{help}");
}

#[test]
fn problems_stream_to_stdout_and_atomically_to_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/p.jsonl");
    problems(&path, 25, 4);
    let stdout = succeeds(&["problems", "--count", "25", "--seed", "4"]).stdout;
    assert_eq!(std::fs::read(&path).unwrap(), stdout);
    let lines = jsonl(&stdout);
    assert_eq!(lines.len(), 25);
    assert_eq!(lines[0]["targets"].as_object().unwrap().len(), 5);
    // only the target is left in the directory (no temporary file)
    let names: Vec<_> = std::fs::read_dir(dir.path().join("sub"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["p.jsonl"]);
    // the problems stream in memory that does not grow with their count
    let (small, large) = (
        peak_rss_kb(&["problems", "--count", "1000"]),
        peak_rss_kb(&["problems", "--count", "300000"]),
    );
    if let (Some(small), Some(large)) = (small, large) {
        assert!(large < small + 20_000, "peak RSS {small} kB -> {large} kB");
    }
}

#[test]
fn ik_batch_streams_in_order_with_the_single_solves_results() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.jsonl");
    // more lines than one chunk of the stream, with bad and blank lines between them
    problems(&path, 5000, 9);
    let mut text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(4095, "not json");
    lines.insert(4097, "");
    lines.insert(10, "{\"targets\": {}}");
    let joined = lines.join("\n") + "\n";
    text = joined;
    std::fs::write(&path, &text).unwrap();
    let out = dexhand()
        .args(["ik", "--batch", s(&path), "--max-iter", "40"])
        .output()
        .unwrap();
    assert_sane(&[], &out);
    assert!(!out.status.success());
    let results = jsonl(&out.stdout);
    assert_eq!(results.len(), 5002);
    // the library, one problem after the other, gives the same solves in the same order
    let model = dexhand::model::builtin::shadow_hand();
    let settings = dexhand::ik::IkSettings {
        max_iterations: 40,
        ..Default::default()
    };
    let method = dexhand::ik::IkMethod::from_name("sdls").unwrap();
    let mut ik = dexhand::ik::IkSolve::new(&model, method, settings).unwrap();
    let mut r = results.iter();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let got = r.next().unwrap();
        let Ok(v) = serde_json::from_str::<Value>(line) else {
            assert_eq!(got["status"], "error");
            assert_eq!(got["line"], k + 1);
            continue;
        };
        let targets = v["targets"].as_object().unwrap();
        if targets.is_empty() {
            assert_eq!(got["status"], "error");
            assert_eq!(got["line"], k + 1);
            continue;
        }
        let mut t = dexhand::ik::Targets::new(&model);
        for (name, p) in targets {
            let p: Vec<f64> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            t.set(&model, name, [p[0], p[1], p[2]]).unwrap();
        }
        let report = ik.solve(&model, &t, None).unwrap();
        assert_eq!(got["iterations"], report.iterations, "line {}", k + 1);
        for (j, name) in model.joint_names().iter().enumerate() {
            assert_eq!(got["q"][name].as_f64(), Some(report.q[j]), "line {}", k + 1);
        }
    }
    // the same on one thread
    let one = dexhand()
        .env("RAYON_NUM_THREADS", "1")
        .args(["ik", "--batch", s(&path), "--max-iter", "40"])
        .output()
        .unwrap();
    let one = jsonl(&one.stdout);
    for (a, b) in one.iter().zip(&results) {
        assert_eq!(a["q"], b["q"]);
        assert_eq!(a["status"], b["status"]);
    }
}

#[test]
fn ik_batch_memory_does_not_grow_with_the_batch() {
    let dir = tempfile::tempdir().unwrap();
    let (small, large) = (
        dir.path().join("small.jsonl"),
        dir.path().join("large.jsonl"),
    );
    problems(&small, 2000, 1);
    problems(&large, 40000, 1);
    let rss = |p: &Path| peak_rss_kb(&["ik", "--batch", s(p), "--max-iter", "3"]);
    if let (Some(a), Some(b)) = (rss(&small), rss(&large)) {
        eprintln!("ik --batch peak RSS: 2000 problems {a} kB, 40000 problems {b} kB");
        assert!(b < a + 30_000, "peak RSS {a} kB -> {b} kB");
    }
}

#[test]
fn ik_batch_with_error_lines_exits_non_zero_after_writing_every_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.jsonl");
    problems(&path, 5, 2);
    let good = std::fs::read(&path).unwrap();
    let mut bytes = good.clone();
    let bad = [
        &b"not json"[..],
        b"{\"targets\": {\"fftip\": [0, 0]}}",
        b"{\"targets\": {\"zztip\": [0, 0, 0.4]}}",
        b"{\"targets\": {\"fftip\": [0, 0, \"x\"]}}",
        b"{\"targets\": {}}",
        b"{\"targets\": {\"fftip\": [0.03, -0.01, 0.4]}, \"q0\": {\"FFJ9\": 0}}",
        b"{\"targets\": {\"fftip\": [0.03, -0.01, 0.4\xff]}}",
        b"{\"targets\": {\"fftip\": [1e300, 0, 0.4]}}",
        b"{\"targets\": {\"fftip\": {\"position\": [0.03, -0.01, 0.4], \"weight\": 1e300}}}",
        b"{\"targets\": {\"fftip\": [0.03, -0.01, 0.4], \"fftip\": [0.03, -0.01, 0.3]}}",
        b"{\"targets\": {\"fftip\": {\"position\": [0.03, -0.01, 0.4], \"position\": [0, 0, 0]}}}",
        b"{\"targets\": {\"fftip\": [0.03, -0.01, 0.4]}, \"q0\": {\"FFJ3\": 0.1, \"FFJ3\": 0.2}}",
        b"[1, 2",
    ];
    for line in bad {
        bytes.extend_from_slice(line);
        bytes.push(b'\n');
    }
    std::fs::write(&path, &bytes).unwrap();
    let out_path = dir.path().join("r.jsonl");
    let args = ["ik", "--batch", s(&path), "--out", s(&out_path)];
    let out = fails_naming(&args, &["13 errors", "13 of 18 problems failed", "line"]);
    // every line's result is written, the good ones solved
    let lines = jsonl(&std::fs::read(&out_path).unwrap());
    assert_eq!(lines.len(), 18);
    assert!(lines[..5].iter().all(|l| l["status"] == "converged"));
    let needles = [
        "not valid JSON",
        "array of 3 numbers",
        "zztip",
        "not a number",
        "no tip targeted",
        "FFJ9",
        "not valid UTF-8",
        "1e300",
        "1e300",
        "\"fftip\" is given twice",
        "\"position\" is given twice",
        "\"FFJ3\" is given twice",
        "not valid JSON",
    ];
    for (k, needle) in needles.iter().enumerate() {
        let l = &lines[5 + k];
        assert_eq!(l["status"], "error", "{l}");
        assert_eq!(l["line"], 6 + k, "{l}");
        let msg = l["error"].as_str().unwrap();
        assert!(msg.contains(needle), "line {}: {msg} lacks {needle}", 6 + k);
    }
    let summary = String::from_utf8_lossy(&out.stderr);
    assert!(summary.contains("18 problems"), "{summary}");
    // the help documents the exit status
    let help = String::from_utf8_lossy(&run(&["ik", "--help"]).stdout).to_string();
    assert!(help.contains("Exit status"), "{help}");
    // a clean batch exits 0
    std::fs::write(&path, &good).unwrap();
    succeeds(&["ik", "--batch", s(&path)]);
}

#[test]
fn ik_batch_out_is_atomic_when_the_run_is_killed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.jsonl");
    problems(&path, 20000, 5);
    let out_path = dir.path().join("r.jsonl");
    std::fs::write(&out_path, "previous\n").unwrap();
    let mut child = std_command()
        .args(["ik", "--batch", s(&path), "--out", s(&out_path)])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait until the run writes its temporary file, then SIGKILL it mid-way
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(dir.path())
        .unwrap()
        .any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp"))
    {
        assert!(t0.elapsed().as_secs() < 60, "no temporary file appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(std::time::Duration::from_millis(100));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run ended before the kill");
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), "previous\n");
}

#[test]
fn ik_targets_and_weights_out_of_range_are_named_and_no_result_is_null() {
    fails_naming(
        &["ik", "--targets", "fftip=1e300,0,0.4"],
        &["fftip", "1e300", "1000"],
    );
    fails_naming(
        &[
            "ik",
            "--targets",
            "fftip=0.03,-0.01,0.4;thtip=0,0,-1e4",
            "--json",
        ],
        &["thtip", "1e4"],
    );
    // the extremes that are accepted give finite results (assert_sane: no null, NaN, inf)
    for targets in [
        "fftip=1000,-1000,1000",
        "fftip=0.03,-0.01,0.4^1e300,1e300,0",
        "fftip=0.03,-0.01,0.4^1e-10,0,1e-10",
    ] {
        let out = succeeds(&["ik", "--targets", targets, "--json"]);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["max_error"].as_f64().unwrap().is_finite(), "{targets}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("w.jsonl");
    std::fs::write(
        &path,
        "{\"targets\": {\"fftip\": {\"position\": [0.03, -0.06, 0.42], \"weight\": 1e6}, \"thtip\": {\"position\": [0.03, -0.05, 0.35], \"weight\": 1e-6}}}\n",
    )
    .unwrap();
    succeeds(&["ik", "--batch", s(&path)]);
}

#[test]
fn ik_flags_without_effect_and_unbounded_counts_are_errors() {
    fails_naming(
        &[
            "ik",
            "--targets",
            "fftip=0.03,-0.01,0.4",
            "--out",
            "r.jsonl",
        ],
        &["--out", "--batch"],
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.jsonl");
    problems(&path, 2, 1);
    for flag in [
        &["--q0", "FFJ3=0.1"][..],
        &["--json"],
        &["--direction-axis", "0,1,0"],
    ] {
        let mut args = vec!["ik", "--batch", s(&path)];
        args.extend_from_slice(flag);
        fails_naming(&args, &[flag[0], "--batch"]);
    }
    let t = "fftip=0.03,-0.01,0.4";
    fails_naming(&["ik", "--targets", t, "--max-iter", "0"], &["--max-iter"]);
    fails_naming(
        &["ik", "--targets", t, "--max-iter", "1000000000000"],
        &["--max-iter", "100000"],
    );
    fails_naming(
        &[
            "ik",
            "--targets",
            t,
            "--method",
            "reduced-sdls",
            "--k",
            "1000000000",
        ],
        &["--k", "1000"],
    );
    fails_naming(
        &["ik", "--targets", t, "--method", "dls", "--k", "0"],
        &["--k"],
    );
}

#[test]
fn configurations_empty_entries_are_errors_and_out_of_limits_warn() {
    fails_naming(&["fk", "--q", ""], &["--q", "empty"]);
    fails_naming(&["fk", "--q", "1,,2"], &["--q", "entry 2 is empty"]);
    fails_naming(&["fk", "--q", "FFJ3=1,,FFJ4=0.1"], &["entry 2 is empty"]);
    fails_naming(&["fk", "--q", "FFJ3=0.1,"], &["entry 2 is empty"]);
    let t = "fftip=0.03,-0.01,0.4";
    fails_naming(&["ik", "--targets", t, "--q0", ""], &["--q0", "empty"]);
    fails_naming(
        &["ik", "--targets", t, "--q0", "FFJ3=1,,FFJ4=0.1"],
        &["--q0", "entry 2 is empty"],
    );
    // out of the limits: FK still computed, a warning names the joint, value and limits
    let out = succeeds(&["fk", "--q", "FFJ3=5", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("FFJ3 = 5") && err.contains("1.5708"), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings = v["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].as_str().unwrap().contains("FFJ3"));
    let inside = succeeds(&["fk", "--q", "FFJ3=0.5", "--json"]);
    assert!(inside.stderr.is_empty());
    let v: Value = serde_json::from_slice(&inside.stdout).unwrap();
    assert!(v.get("warnings").is_none());
    // no --q: the zero configuration, no warning
    let zero = succeeds(&["fk", "--json"]);
    assert_eq!(
        zero.stdout,
        succeeds(&["fk", "--q", &vec!["0"; 24].join(","), "--json"]).stdout
    );
    let out = succeeds(&["ik", "--targets", t, "--q0", "FFJ3=5", "--json"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("FFJ3 = 5"));
}

#[test]
fn svd_bad_matrices_and_flags_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.csv");
    std::fs::write(&m, "1e308,1\n2,3\n").unwrap();
    for method in ["full", "estimate"] {
        fails_naming(
            &["svd", "--matrix", s(&m), "--method", method],
            &["m.csv", "1e308", "row 1, column 1"],
        );
    }
    // squarable entries are fine for either method; a value that Alg. 3 cannot resolve
    // beside a much larger one is finite and said to be unresolved, not a silent zero
    std::fs::write(&m, "1e150,0\n0,1e-150\n").unwrap();
    succeeds(&["svd", "--matrix", s(&m), "--json"]);
    std::fs::write(&m, "1e100,0\n0,1\n").unwrap();
    let out = succeeds(&["svd", "--matrix", s(&m), "--method", "estimate", "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let values = v["singular_values"].as_array().unwrap();
    assert!(
        (values[0].as_f64().unwrap() / 1e100 - 1.0).abs() < 1e-12,
        "{v}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: ") && err.contains("m.csv") && err.contains("sigma_2 below"),
        "{err}"
    );
    assert!(err.contains("--method full"), "{err}");
    // far from unit scale, the values themselves
    for (large, small) in [(1e140, 1e139), (1e-140, 1e-141)] {
        std::fs::write(&m, format!("{large:e},0\n0,{small:e}\n")).unwrap();
        let out = succeeds(&[
            "svd",
            "--matrix",
            s(&m),
            "--method",
            "estimate",
            "--k",
            "30",
            "--json",
        ]);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let values = v["singular_values"].as_array().unwrap();
        for (got, want) in values.iter().zip([large, small]) {
            let got = got.as_f64().unwrap();
            assert!((got - want).abs() <= 1e-9 * want, "{got} vs {want}");
        }
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::write(&m, "1e10,0\n0,1\n").unwrap();
    succeeds(&["svd", "--matrix", s(&m), "--method", "estimate", "--json"]);
    std::fs::write(&m, "0,2,0,0\n-3,0,0,0\n0,0,0,1\n").unwrap();
    fails_naming(
        &["svd", "--matrix", s(&m), "--k", "5"],
        &["--k", "--method estimate"],
    );
    fails_naming(
        &["svd", "--matrix", s(&m), "--count", "1"],
        &["--count", "--method estimate"],
    );
    let est = ["svd", "--matrix", s(&m), "--method", "estimate"];
    fails_naming(
        &[&est[..], &["--k", "1000000000"]].concat(),
        &["--k", "1000"],
    );
    fails_naming(&[&est[..], &["--k", "0"]].concat(), &["--k"]);
    fails_naming(&[&est[..], &["--count", "0"]].concat(), &["--count"]);
    // the two smallest of three values are sigma_2 and sigma_3
    let two = [&est[..], &["--count", "2", "--k", "30"]].concat();
    let table = String::from_utf8_lossy(&succeeds(&two).stdout).to_string();
    assert!(
        table.contains("sigma_2 = ") && table.contains("sigma_3 = "),
        "{table}"
    );
    assert!(!table.contains("sigma_1"), "{table}");
    let v: Value =
        serde_json::from_slice(&succeeds(&[&two[..], &["--json"]].concat()).stdout).unwrap();
    assert_eq!(v["index"], serde_json::json!([2, 3]));
    let values = v["singular_values"].as_array().unwrap();
    assert!((values[0].as_f64().unwrap() - 2.0).abs() < 1e-6, "{v}");
    assert!((values[1].as_f64().unwrap() - 1.0).abs() < 1e-6, "{v}");
    let full: Value =
        serde_json::from_slice(&succeeds(&["svd", "--matrix", s(&m), "--json"]).stdout).unwrap();
    assert_eq!(full["index"], serde_json::json!([1, 2, 3]));
    // bounded size
    let wide = vec!["1"; 1001].join(",");
    std::fs::write(&m, wide).unwrap();
    fails_naming(&["svd", "--matrix", s(&m)], &["m.csv", "1000 x 1000"]);
    std::fs::write(&m, b"1,2\n3,\xff\n").unwrap();
    fails_naming(&["svd", "--matrix", s(&m)], &["m.csv:2", "UTF-8"]);
}

#[test]
fn bench_problems_and_methods_are_checked_first() {
    fails_naming(&["bench", "ik", "--problems", "0"], &["--problems"]);
    fails_naming(
        &["bench", "ik", "--problems", "1000000000"],
        &["--problems", "100000"],
    );
    fails_naming(
        &["bench", "ik", "--problems", "1", "--methods", "dls,dls"],
        &["dls", "twice"],
    );
    // an unknown name is refused before the first method is timed
    let t0 = std::time::Instant::now();
    fails_naming(
        &[
            "bench",
            "ik",
            "--problems",
            "100000",
            "--methods",
            "sdls,magic",
        ],
        &["magic"],
    );
    assert!(t0.elapsed().as_secs() < 20);
}
