//! The oracles: what a case's outcome must be. No crash, no panic, no hang; a result is
//! finite and plausible; an error is a non-empty message that names the input (the file, a
//! line, a flag, or a name from the input) once, without quoting a panic.

use crate::case::{Case, CliOutput, Format, Run, MAIN_STEM};
use crate::child::HUGE_METRES;
use crate::exec::{Exit, Outcome};
use crate::finding::{Finding, Kind};
use serde_json::Value;
use std::path::Path;

/// Judges the outcome of `case`, run in `dir`: the first wrong behaviour, or `None`.
pub fn judge(case: &Case, dir: &Path, outcome: &Outcome) -> Option<Finding> {
    let f = case.format;
    if let Some(finding) = judge_process(f, outcome) {
        return Some(finding);
    }
    match &case.run {
        Run::Load { .. } => judge_library(case, dir, outcome),
        Run::Cli { output, .. } => judge_cli(case, dir, outcome, *output),
    }
}

/// Crashes, hangs and panics, from the exit and stderr.
fn judge_process(f: Format, o: &Outcome) -> Option<Finding> {
    let stderr = o.stderr_text();
    match o.exit {
        Exit::Timeout => Some(Finding::new(
            f,
            Kind::Hang,
            format!("still running after {:.1} s", o.seconds),
        )),
        Exit::Signal(s) => {
            let what = if stderr.contains("has overflowed its stack") {
                "stack overflow".to_string()
            } else if let Some(line) = stderr.lines().find(|l| l.contains("memory allocation of")) {
                format!("out of memory ({})", line.trim())
            } else if s == libc::SIGXFSZ {
                "output larger than the file-size limit".to_string()
            } else if s == libc::SIGKILL {
                "killed (out of memory?)".to_string()
            } else {
                format!("signal {s}")
            };
            Some(Finding {
                format: f,
                kind: Kind::Crash,
                key: crash_key(&what),
                detail: format!(
                    "{what}; stderr: {}",
                    crate::finding::clip(stderr.trim(), 300)
                ),
            })
        }
        Exit::Code(_) => {
            let line = stderr.lines().find(|l| l.contains("panicked at"))?;
            // "thread 'main' panicked at src/x.rs:12:5:" -> the location is the key
            let location = line
                .split("panicked at")
                .nth(1)
                .unwrap_or("")
                .trim()
                .trim_end_matches(':')
                .to_string();
            let message = stderr
                .lines()
                .skip_while(|l| !l.contains("panicked at"))
                .nth(1)
                .unwrap_or("")
                .trim()
                .to_string();
            Some(Finding {
                format: f,
                kind: Kind::Panic,
                key: location.clone(),
                detail: format!("panic at {location}: {message}"),
            })
        }
    }
}

fn crash_key(what: &str) -> String {
    if what.starts_with("out of memory") {
        "out of memory".into()
    } else {
        what.into()
    }
}

/// The case runner's JSON line.
fn judge_library(case: &Case, dir: &Path, o: &Outcome) -> Option<Finding> {
    let f = case.format;
    let stdout = o.stdout_text();
    let Some(v) = stdout
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str::<Value>(l).ok())
    else {
        return Some(Finding::new(
            f,
            Kind::Crash,
            format!("the case runner exited ({:?}) without a result", o.exit),
        ));
    };
    match v["result"].as_str() {
        Some("panic") => Some(Finding::new(
            f,
            Kind::Panic,
            format!("panic: {}", v["message"].as_str().unwrap_or("")),
        )),
        Some("error") => {
            let message = v["message"].as_str().unwrap_or("");
            judge_error(case, dir, message)
        }
        Some("ok") => {
            let problems = v["problems"].as_array()?;
            let first = problems.first()?.as_str().unwrap_or("");
            let (kind, text) = match first.split_once(": ") {
                Some(("huge", t)) => (Kind::Huge, t),
                Some(("inconsistent", t)) => (Kind::Inconsistent, t),
                Some((_, t)) => (Kind::NonFinite, t),
                None => (Kind::NonFinite, first),
            };
            Some(Finding::new(f, kind, format!("model loads, but {text}")))
        }
        _ => Some(Finding::new(f, Kind::Crash, format!("unknown result {v}"))),
    }
}

/// An error message: non-empty, no panic quoted, names the input, says each part once.
pub fn judge_error(case: &Case, dir: &Path, message: &str) -> Option<Finding> {
    let f = case.format;
    let m = message.trim().trim_start_matches("error:").trim();
    if m.is_empty() {
        return Some(Finding::new(f, Kind::BadError, "empty error message"));
    }
    if m.contains("panicked") {
        return Some(Finding::new(
            f,
            Kind::BadError,
            format!("error message quotes a panic: {m}"),
        ));
    }
    if m.contains("out of memory") || m.contains("memory allocation of") {
        // the child's address-space limit was hit: without it, the machine's memory
        return Some(Finding {
            format: f,
            kind: Kind::Crash,
            key: "out of memory".into(),
            detail: format!("runs out of memory (the child's limit), then errs: {m}"),
        });
    }
    if let Some(part) = repeated_part(m) {
        return Some(Finding {
            format: f,
            kind: Kind::BadError,
            key: format!("repeats: {}", crate::finding::normalise(&part)),
            detail: format!("error message says '{part}' twice: {m}"),
        });
    }
    if !names_input(m, case, dir) {
        return Some(Finding {
            format: f,
            kind: Kind::UnnamedError,
            key: crate::finding::normalise(m),
            detail: format!("error names neither the input nor anything in it: {m}"),
        });
    }
    None
}

/// A part of `m` (between ": ") of 12 or more characters said twice.
pub fn repeated_part(m: &str) -> Option<String> {
    let parts: Vec<&str> = m.split(": ").map(str::trim).collect();
    for (i, p) in parts.iter().enumerate() {
        if p.len() >= 12 && parts[i + 1..].contains(p) {
            return Some(p.to_string());
        }
    }
    None
}

/// Whether `m` names the input: a case file, a line, a flag of the command, or a quoted name
/// that occurs in the input.
pub fn names_input(m: &str, case: &Case, dir: &Path) -> bool {
    if m.contains(MAIN_STEM) || m.contains(&*dir.to_string_lossy()) {
        return true;
    }
    if case.files.iter().any(|(n, _)| m.contains(n.as_str())) {
        return true;
    }
    if let Run::Cli { args, .. } = &case.run {
        let flags = args
            .iter()
            .map(|a| a.to_string_lossy())
            .filter(|a| a.starts_with("--"));
        for flag in flags {
            if m.contains(&*flag) {
                return true;
            }
        }
    }
    let haystacks: Vec<Vec<u8>> = match &case.run {
        Run::Cli { args, .. } => {
            use std::os::unix::ffi::OsStrExt;
            let mut h: Vec<Vec<u8>> = args.iter().map(|a| a.as_bytes().to_vec()).collect();
            h.extend(case.files.iter().map(|f| f.1.clone()));
            h
        }
        Run::Load { suffix } => {
            let mut h: Vec<Vec<u8>> = case.files.iter().map(|f| f.1.clone()).collect();
            h.push(suffix.as_bytes().to_vec());
            h
        }
    };
    // the names as XML text writes them (`&` as `&amp;`), and bytes that are not UTF-8 as a
    // message shows them (U+FFFD)
    let escaped: Vec<Vec<u8>> = haystacks
        .iter()
        .flat_map(|h| {
            [
                unescape_xml(h),
                String::from_utf8_lossy(h).into_owned().into_bytes(),
            ]
        })
        .collect();
    let found = |needle: &[u8]| {
        haystacks
            .iter()
            .chain(&escaped)
            .any(|h| contains(h, needle))
    };
    // quoted names, and words that look like paths (`/dev/zero`) given as a quoted value
    if quoted(m)
        .iter()
        .any(|q| !q.is_empty() && found(q.as_bytes()))
    {
        return true;
    }
    // words (a path, a link name in a list) that the input gives as a quoted value
    m.split(|c: char| c.is_whitespace() || matches!(c, ',' | ';' | '(' | ')' | '[' | ']'))
        .map(|w| w.trim_end_matches(':'))
        .filter(|w| (w.len() >= 2 && w.chars().any(char::is_alphabetic)) || w.contains('/'))
        .any(|w| found(format!("\"{w}\"").as_bytes()) || found(format!("'{w}'").as_bytes()))
}

/// `text` with the five predefined XML entities replaced.
fn unescape_xml(text: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len());
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        let hit = [
            (&b"&amp;"[..], b'&'),
            (b"&lt;", b'<'),
            (b"&gt;", b'>'),
            (b"&quot;", b'"'),
            (b"&apos;", b'\''),
        ]
        .into_iter()
        .find(|(e, _)| rest.starts_with(e));
        match hit {
            Some((e, c)) => {
                out.push(c);
                i += e.len();
            }
            None => {
                out.push(text[i]);
                i += 1;
            }
        }
    }
    out
}

/// The texts between matching `'`, `"`, `` ` `` or `<`/`>` in `m`.
pub fn quoted(m: &str) -> Vec<String> {
    let mut out = Vec::new();
    let chars: Vec<char> = m.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let close = match chars[i] {
            '\'' => '\'',
            '"' => '"',
            '`' => '`',
            '<' => '>',
            _ => {
                i += 1;
                continue;
            }
        };
        match chars[i + 1..].iter().position(|&c| c == close) {
            Some(len) if len <= 200 => {
                out.push(chars[i + 1..i + 1 + len].iter().collect());
                i += len + 2;
            }
            _ => i += 1,
        }
    }
    out
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    needle.len() <= hay.len() && hay.windows(needle.len()).any(|w| w == needle)
}

/// A `dexhand` run: its exit, its output, its error.
fn judge_cli(case: &Case, dir: &Path, o: &Outcome, output: CliOutput) -> Option<Finding> {
    let f = case.format;
    let stdout = o.stdout_text();
    let failed = o.exit != Exit::Code(0);
    if failed {
        let err = o.stderr_text();
        if is_batch(case) && !stdout.trim().is_empty() {
            // per-line results with their line numbers: the summary need not name the file
            if let Some(finding) = judge_error_in_line(case, dir, &err) {
                return Some(finding);
            }
        } else if let Some(finding) = judge_error(case, dir, &err) {
            return Some(finding);
        }
        if is_batch(case) && stdout.trim().is_empty() && nonempty_lines(case.main()) > 1 {
            let m = err.trim();
            if !mentions_line(m) {
                return Some(Finding {
                    format: f,
                    kind: Kind::UnnamedError,
                    key: format!(
                        "batch error without a line: {}",
                        crate::finding::normalise(m)
                    ),
                    detail: format!("the whole batch fails with an error that names no line: {m}"),
                });
            }
        }
    }
    if failed && stdout.trim().is_empty() {
        return None;
    }
    let docs: Vec<Value> = match output {
        CliOutput::Text => {
            return text_nonfinite(&stdout)
                .map(|w| Finding::new(f, Kind::NonFinite, format!("output contains '{w}'")))
        }
        CliOutput::Json => match serde_json::from_str(&stdout) {
            Ok(v) => vec![v],
            Err(e) => {
                return Some(Finding::new(
                    f,
                    Kind::BadOutput,
                    format!("stdout is not JSON: {e}"),
                ))
            }
        },
        CliOutput::JsonLines => {
            let mut docs = Vec::new();
            for (k, line) in stdout.lines().enumerate() {
                match serde_json::from_str(line) {
                    Ok(v) => docs.push(v),
                    Err(e) => {
                        return Some(Finding::new(
                            f,
                            Kind::BadOutput,
                            format!("stdout line {} is not JSON: {e}", k + 1),
                        ))
                    }
                }
            }
            docs
        }
    };
    for d in &docs {
        if let Some(path) = first_null(d, "") {
            return Some(Finding::new(
                f,
                Kind::NonFinite,
                format!("null (NaN or infinity) at {path} in the output"),
            ));
        }
        if let Some((path, v)) = huge_position(d, "") {
            return Some(Finding::new(
                f,
                Kind::Huge,
                format!("position {v:.3e} m at {path} in the output"),
            ));
        }
    }
    if is_batch(case) {
        return judge_batch_lines(case, dir, &docs, failed);
    }
    None
}

fn is_batch(case: &Case) -> bool {
    matches!(&case.run, Run::Cli { args, .. } if args.iter().any(|a| a == "--batch"))
}

fn nonempty_lines(text: &[u8]) -> usize {
    text.split(|&b| b == b'\n')
        .filter(|l| !l.iter().all(u8::is_ascii_whitespace))
        .count()
}

/// `line N`, `:N:` or `:N ` in a message.
fn mentions_line(m: &str) -> bool {
    let b = m.as_bytes();
    m.contains("line ") || b.windows(3).any(|w| w[0] == b':' && w[1].is_ascii_digit())
}

/// `ik --batch`: one output line per problem; error lines name their line; a problem with a
/// key given twice is an error; errors make the exit status non-zero.
fn judge_batch_lines(case: &Case, dir: &Path, docs: &[Value], failed: bool) -> Option<Finding> {
    let f = case.format;
    let input: Vec<&[u8]> = case
        .main()
        .split(|&b| b == b'\n')
        .filter(|l| !l.iter().all(u8::is_ascii_whitespace))
        .collect();
    let mut errors = 0;
    for (k, d) in docs.iter().enumerate() {
        if d["status"] == "error" {
            errors += 1;
            let message = d["error"].as_str().unwrap_or("");
            if message.trim().is_empty() || d["line"].as_u64().is_none() {
                return Some(Finding::new(
                    f,
                    Kind::BadError,
                    format!("batch error line without a message or line number: {d}"),
                ));
            }
            if let Some(finding) = judge_error_in_line(case, dir, message) {
                return Some(finding);
            }
        } else if docs.len() == input.len() {
            if let Some(key) = duplicate_key(input[k]) {
                return Some(Finding::new(
                    f,
                    Kind::Silent,
                    format!("a problem with the key '{key}' twice is solved (the last one wins)"),
                ));
            }
        }
    }
    if errors > 0 && !failed {
        return Some(Finding::new(
            f,
            Kind::Silent,
            format!(
                "ik --batch exits 0 although {errors} of {} problems are errors",
                docs.len()
            ),
        ));
    }
    None
}

/// A batch line's error: the line number is given beside it, so only emptiness, panics and
/// repeats are judged.
fn judge_error_in_line(case: &Case, _dir: &Path, m: &str) -> Option<Finding> {
    let f = case.format;
    if m.contains("panicked") {
        return Some(Finding::new(
            f,
            Kind::BadError,
            format!("error message quotes a panic: {m}"),
        ));
    }
    repeated_part(m).map(|part| Finding {
        format: f,
        kind: Kind::BadError,
        key: format!("repeats: {}", crate::finding::normalise(&part)),
        detail: format!("error message says '{part}' twice: {m}"),
    })
}

/// The path of the first `null` in `v`.
fn first_null(v: &Value, path: &str) -> Option<String> {
    match v {
        Value::Null => Some(if path.is_empty() {
            "/".into()
        } else {
            path.into()
        }),
        Value::Array(a) => a.iter().find_map(|x| first_null(x, &format!("{path}[]"))),
        Value::Object(o) => o
            .iter()
            .find_map(|(k, x)| first_null(x, &format!("{path}/{k}"))),
        _ => None,
    }
}

/// A `position` array (of a tip) farther than [`HUGE_METRES`] from the root.
fn huge_position(v: &Value, path: &str) -> Option<(String, f64)> {
    match v {
        Value::Array(a) => a
            .iter()
            .find_map(|x| huge_position(x, &format!("{path}[]"))),
        Value::Object(o) => o.iter().find_map(|(k, x)| {
            let p = format!("{path}/{k}");
            if k == "position" {
                let n = x
                    .as_array()?
                    .iter()
                    .filter_map(Value::as_f64)
                    .map(|c| c * c)
                    .sum::<f64>()
                    .sqrt();
                (n > HUGE_METRES).then_some((p, n))
            } else {
                huge_position(x, &p)
            }
        }),
        _ => None,
    }
}

/// A word `NaN`, `nan`, `inf`, `-inf` or `infinity` in free text.
fn text_nonfinite(text: &str) -> Option<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '+'))
        .map(|w| w.trim_start_matches(['-', '+']))
        .find(|w| {
            let l = w.to_ascii_lowercase();
            l == "nan" || l == "inf" || l == "infinity"
        })
        .map(str::to_string)
}

/// The first key given twice in one object of the JSON text `line`, if it parses.
pub fn duplicate_key(line: &[u8]) -> Option<String> {
    let mut de = serde_json::Deserializer::from_slice(line);
    let found = serde::Deserialize::deserialize(&mut de).ok();
    found.and_then(|d: DuplicateScan| d.0)
}

/// Deserialises any JSON value, keeping the first key repeated within one object.
struct DuplicateScan(Option<String>);

impl<'de> serde::Deserialize<'de> for DuplicateScan {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ScanVisitor)
    }
}

struct ScanVisitor;

impl<'de> serde::de::Visitor<'de> for ScanVisitor {
    type Value = DuplicateScan;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_i64<E>(self, _: i64) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_u64<E>(self, _: u64) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_f64<E>(self, _: f64) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_str<E>(self, _: &str) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_unit<E>(self) -> Result<Self::Value, E> {
        Ok(DuplicateScan(None))
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut first = None;
        while let Some(DuplicateScan(d)) = seq.next_element()? {
            first = first.or(d);
        }
        Ok(DuplicateScan(first))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut keys = std::collections::HashSet::new();
        let mut first = None;
        while let Some(k) = map.next_key::<String>()? {
            let DuplicateScan(inner) = map.next_value()?;
            if !keys.insert(k.clone()) {
                first = first.or(Some(k));
            }
            first = first.or(inner);
        }
        Ok(DuplicateScan(first))
    }
}
