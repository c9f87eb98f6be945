//! Findings: what a case did wrong, a signature to tell repeats apart, the list of known
//! findings, and the folder a finding is written to.

use crate::case::{Case, Format};
use crate::exec::Outcome;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The kinds of wrong behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// Killed by a signal: a stack overflow, a failed allocation, a segmentation fault.
    Crash,
    /// A Rust panic.
    Panic,
    /// Still running at the time limit.
    Hang,
    /// A NaN, an infinity, or a `null` where a number belongs, in a result.
    NonFinite,
    /// A finite result too large to be a hand (an overflow accepted silently).
    Huge,
    /// A model that loads but that forward kinematics or IK then refuses.
    Inconsistent,
    /// An error message that is empty, quotes a panic, or repeats itself.
    BadError,
    /// An error message that names neither the input nor anything in it.
    UnnamedError,
    /// A bad input accepted without a word (e.g. a key given twice; exit 0 with errors).
    Silent,
    /// A successful run whose output is not what it should be (not JSON, lines lost).
    BadOutput,
}

impl Kind {
    /// The name in signatures and the known-findings list.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Crash => "crash",
            Kind::Panic => "panic",
            Kind::Hang => "hang",
            Kind::NonFinite => "nonfinite",
            Kind::Huge => "huge",
            Kind::Inconsistent => "inconsistent",
            Kind::BadError => "bad-error",
            Kind::UnnamedError => "unnamed-error",
            Kind::Silent => "silent",
            Kind::BadOutput => "bad-output",
        }
    }
}

/// One wrong behaviour of one case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finding {
    /// The format of the case.
    pub format: Format,
    /// What went wrong.
    pub kind: Kind,
    /// What went wrong, normalised (names, numbers and paths replaced) so that the same bug
    /// hit by different inputs gives the same signature.
    pub key: String,
    /// What went wrong, in full.
    pub detail: String,
}

impl Finding {
    /// A finding of `kind` whose key is `detail` normalised.
    pub fn new(format: Format, kind: Kind, detail: impl Into<String>) -> Self {
        let detail = detail.into();
        Self {
            format,
            kind,
            key: normalise(&detail),
            detail,
        }
    }

    /// `FORMAT/KIND/KEY`.
    pub fn signature(&self) -> String {
        format!("{}/{}/{}", self.format.name(), self.kind.name(), self.key)
    }
}

/// `text` with quoted names, parentheses, numbers and the case folder replaced, on one line
/// of at most 100 characters.
pub fn normalise(text: &str) -> String {
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    let mut quote: Option<char> = None;
    while let Some(c) = chars.next() {
        if let Some(q) = quote {
            if c == q {
                quote = None;
                out.push(c);
            }
            continue;
        }
        match c {
            '\'' | '"' | '`' | '(' => {
                quote = Some(if c == '(' { ')' } else { c });
                out.push(c);
                out.push('_');
            }
            '0'..='9' => {
                while chars
                    .peek()
                    .is_some_and(|d| d.is_ascii_alphanumeric() || matches!(d, '.' | '-' | '+'))
                {
                    chars.next();
                }
                out.push('N');
            }
            '\n' | '\r' | '\t' => out.push(' '),
            _ => out.push(c),
        }
        if out.len() >= 100 {
            break;
        }
    }
    // the case folder changes from case to case
    let mut clean = String::new();
    for word in out.split(' ') {
        if !clean.is_empty() {
            clean.push(' ');
        }
        if word.contains("/dexhand-fuzz-") {
            clean.push_str("PATH");
        } else {
            clean.push_str(word);
        }
    }
    clean
}

/// The known findings: regression cases by name, and fuzz findings by signature prefix
/// (`FORMAT/KIND` or `FORMAT/KIND/KEY-PREFIX`), that are expected until the fixes of other
/// branches are merged.
///
/// File format: one entry per line, `#` starts a comment. `case NAME` marks the regression
/// case `NAME`; `fuzz FORMAT/KIND[/KEY-PREFIX]` marks fuzz findings whose signature starts so.
#[derive(Debug, Clone, Default)]
pub struct KnownFindings {
    /// Regression case names.
    pub cases: Vec<String>,
    /// Signature prefixes of fuzz findings.
    pub fuzz: Vec<String>,
}

impl KnownFindings {
    /// Parses the file format of the type doc.
    ///
    /// # Errors
    /// A line that is neither a comment nor an entry, named by its number.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut known = Self::default();
        for (k, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            match line.split_once(char::is_whitespace) {
                Some(("case", name)) => known.cases.push(name.trim().to_string()),
                Some(("fuzz", sig)) => known.fuzz.push(sig.trim().to_string()),
                _ => {
                    return Err(format!(
                        "known findings line {}: '{line}' is neither 'case NAME' nor 'fuzz FORMAT/KIND[/KEY]'",
                        k + 1
                    ))
                }
            }
        }
        Ok(known)
    }

    /// The list kept beside the crate (`known_findings.txt`).
    pub fn bundled() -> Self {
        Self::parse(include_str!("../known_findings.txt")).expect("known_findings.txt parses")
    }

    /// Whether the regression case `name` is expected to fail.
    pub fn has_case(&self, name: &str) -> bool {
        self.cases.iter().any(|c| c == name)
    }

    /// Whether a fuzz finding is expected.
    pub fn matches(&self, finding: &Finding) -> bool {
        let sig = finding.signature();
        self.fuzz.iter().any(|p| sig.starts_with(p.as_str()))
    }
}

/// Writes a finding's case files, outcome and symptom into a new folder under `root`
/// (`root/FORMAT/KIND-HASH/`) and returns it.
///
/// # Errors
/// An I/O error of the file system.
pub fn write_finding(
    root: &Path,
    finding: &Finding,
    case: &Case,
    outcome: Option<&Outcome>,
) -> std::io::Result<PathBuf> {
    let dir = root.join(finding.format.name()).join(format!(
        "{}-{:016x}",
        finding.kind.name(),
        fnv1a(finding.signature().as_bytes())
    ));
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    let input = dir.join("input");
    std::fs::create_dir_all(&input)?;
    case.write(&input)?;
    let mut text = String::new();
    let _ = writeln!(text, "signature: {}", finding.signature());
    let _ = writeln!(text, "kind: {}", finding.kind.name());
    let _ = writeln!(text, "symptom: {}", finding.detail);
    let _ = writeln!(text, "origin: {}", case.origin);
    if let Some(o) = outcome {
        let _ = writeln!(text, "exit: {:?} after {:.3} s", o.exit, o.seconds);
        let _ = writeln!(text, "command: {}", o.command);
        let _ = writeln!(text, "--- stderr (first 4000 bytes)");
        let _ = writeln!(text, "{}", clip(&o.stderr_text(), 4000));
        let _ = writeln!(text, "--- stdout (first 4000 bytes)");
        let _ = writeln!(text, "{}", clip(&o.stdout_text(), 4000));
    }
    std::fs::write(dir.join("symptom.txt"), text)?;
    Ok(dir)
}

/// The first `n` bytes of `s` (on a character boundary).
pub fn clip(s: &str, n: usize) -> &str {
    if s.len() <= n {
        return s;
    }
    let mut end = n;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

/// FNV-1a, 64 bits: a stable folder name for a signature.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}
