//! The regression corpus: every case of `dexhand_fuzz::regressions` (the crashing, hanging
//! and silently accepted inputs of the issue, built in code, and the files of
//! `corpus/regressions/`) gives a clean error or a finite result, except the cases listed in
//! `known_findings.txt`, which must still fail (so the list is cleared as fixes land).

mod common;

use dexhand_fuzz::regressions::{all, judge_regression, Regression};
use dexhand_fuzz::KnownFindings;
use std::sync::Mutex;

#[test]
fn regression_cases_fail_only_when_known() {
    let tools = common::tools();
    // a case still running after 30 s is a hang: the largest case (a 100,000-joint URDF
    // chain, about 4 s of CPU) gets room on a loaded shared machine
    let limits = common::limits(30.0);
    let known = KnownFindings::bundled();
    let cases: Vec<Regression> = all();
    assert!(
        cases.len() >= 20,
        "the generated regression cases are missing"
    );
    let next = Mutex::new(0usize);
    let results = Mutex::new(Vec::new());
    // two at a time: the hangs wait for their time limit in parallel
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                let tmp = tempfile::Builder::new()
                    .prefix("dexhand-fuzz-")
                    .tempdir()
                    .unwrap();
                loop {
                    let k = {
                        let mut n = next.lock().unwrap();
                        *n += 1;
                        *n - 1
                    };
                    let Some(r) = cases.get(k) else { break };
                    if !r.case.format.is_library() && tools.dexhand.is_none() {
                        results
                            .lock()
                            .unwrap()
                            .push((r.name.clone(), None, 0.0, true));
                        continue;
                    }
                    let dir = tmp.path().join(&r.name);
                    std::fs::create_dir_all(&dir).unwrap();
                    let o = dexhand_fuzz::exec::run_case(&r.case, &dir, &tools, &limits).unwrap();
                    let f = judge_regression(r, &dir, &o);
                    results
                        .lock()
                        .unwrap()
                        .push((r.name.clone(), f, o.seconds, false));
                    let _ = std::fs::remove_dir_all(&dir);
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by(|a, b| a.0.cmp(&b.0));
    let mut unexpected = Vec::new();
    let mut stale = Vec::new();
    for (name, finding, secs, skipped) in &results {
        let is_known = known.has_case(name);
        let status = match (skipped, finding) {
            (true, _) => "skipped (no dexhand binary)".to_string(),
            (false, None) if is_known => {
                stale.push(name.clone());
                "passes, but is listed as known: remove it from known_findings.txt".into()
            }
            (false, None) => "ok".into(),
            (false, Some(f)) if is_known => format!("known: {}", f.signature()),
            (false, Some(f)) => {
                unexpected.push(format!("{name}: {} ({})", f.signature(), f.detail));
                format!("FAILS: {}", f.detail)
            }
        };
        eprintln!(
            "{name:<32} {secs:6.2} s  {}",
            dexhand_fuzz::finding::clip(&status, 200)
        );
    }
    assert!(
        unexpected.is_empty(),
        "regression cases fail (fix them, or list them as `case NAME` in known_findings.txt):\n{}",
        unexpected.join("\n")
    );
    assert!(
        stale.is_empty(),
        "known findings no longer fail; delete their lines from known_findings.txt: {stale:?}"
    );
}
