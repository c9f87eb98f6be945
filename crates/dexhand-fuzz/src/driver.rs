//! The fuzz loop: plans from proptest, cases built and run on worker threads until the time
//! or case budget, findings deduplicated by signature, shrunk, and written to disk.

use crate::build::{build_case, Seeds};
use crate::case::{Case, Format};
use crate::exec::{run_case, Exit, Limits, Outcome, Tools};
use crate::finding::{write_finding, Finding, KnownFindings};
use crate::mutate::{plan_strategy, Plan};
use crate::oracle::judge;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Settings of a fuzz run.
#[derive(Debug, Clone)]
pub struct FuzzConfig {
    /// Seconds per format.
    pub seconds: f64,
    /// Cases per format at most (`None`: until the time is up).
    pub max_cases: Option<u64>,
    /// Seed of the plan generator (same seed, same plans in the same order per worker).
    pub seed: u64,
    /// Limits of each child process.
    pub limits: Limits,
    /// Worker threads (each runs one child at a time).
    pub jobs: usize,
    /// Most elements of a generated large structure (nesting depth, chain length).
    pub big: usize,
    /// Seconds spent shrinking each new finding (0: none).
    pub shrink_seconds: f64,
    /// Where findings are written (`None`: not written).
    pub findings_dir: Option<PathBuf>,
    /// Findings that are expected (counted, not shrunk, not failures).
    pub known: KnownFindings,
    /// Print progress lines to stderr.
    pub progress: bool,
}

impl Default for FuzzConfig {
    fn default() -> Self {
        Self {
            seconds: 60.0,
            max_cases: None,
            seed: 1,
            limits: Limits::default(),
            jobs: 1,
            big: 20_000,
            shrink_seconds: 30.0,
            findings_dir: None,
            known: KnownFindings::default(),
            progress: true,
        }
    }
}

/// One distinct finding of a run.
#[derive(Debug, Clone)]
pub struct FoundRecord {
    /// The finding (of the shrunk case).
    pub finding: Finding,
    /// How many cases hit its signature.
    pub hits: u64,
    /// Whether it is in the known list.
    pub known: bool,
    /// The (shrunk) case.
    pub case: Case,
    /// The folder it was written to.
    pub folder: Option<PathBuf>,
}

/// What a run of one format did.
#[derive(Debug, Clone)]
pub struct FormatReport {
    /// The format.
    pub format: Format,
    /// Cases run.
    pub cases: u64,
    /// Cases that loaded or ran successfully (with no finding).
    pub accepted: u64,
    /// Cases that ended in a clean error.
    pub rejected: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Distinct findings, by signature.
    pub found: Vec<FoundRecord>,
}

impl FormatReport {
    /// The findings not in the known list.
    pub fn new_findings(&self) -> impl Iterator<Item = &FoundRecord> {
        self.found.iter().filter(|f| !f.known)
    }
}

struct Shared {
    cases: AtomicU64,
    accepted: AtomicU64,
    rejected: AtomicU64,
    stop: AtomicBool,
    found: Mutex<BTreeMap<String, FoundRecord>>,
}

/// Fuzzes `format` for the budget of `config`.
///
/// # Errors
/// An I/O error of the temporary folders, or a CLI format without a `dexhand` binary.
pub fn fuzz_format(
    format: Format,
    config: &FuzzConfig,
    tools: &Tools,
    seeds: &Seeds,
) -> std::io::Result<FormatReport> {
    if !format.is_library() && tools.dexhand.is_none() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!(
                "format {} runs the dexhand binary: set DEXHAND_BIN or build it (cargo build --release -p dexhand-cli)",
                format.name()
            ),
        ));
    }
    let shared = Shared {
        cases: AtomicU64::new(0),
        accepted: AtomicU64::new(0),
        rejected: AtomicU64::new(0),
        stop: AtomicBool::new(false),
        found: Mutex::new(BTreeMap::new()),
    };
    let t0 = Instant::now();
    let deadline = t0 + Duration::from_secs_f64(config.seconds);
    std::thread::scope(|s| -> std::io::Result<()> {
        let workers: Vec<std::thread::ScopedJoinHandle<'_, std::io::Result<()>>> =
            (0..config.jobs.max(1))
                .map(|w| {
                    let shared = &shared;
                    // a large stack: the edits of deep inputs recurse a little
                    std::thread::Builder::new()
                        .name(format!("fuzz-{}-{w}", format.name()))
                        .stack_size(64 << 20)
                        .spawn_scoped(s, move || {
                            worker(format, w, config, tools, seeds, shared, deadline)
                        })
                })
                .collect::<Result<_, _>>()?;
        let mut last = Instant::now();
        while workers.iter().any(|w| !w.is_finished()) {
            std::thread::sleep(Duration::from_millis(100));
            if config.progress && last.elapsed() >= Duration::from_secs(10) {
                last = Instant::now();
                progress_line(format, &shared, t0);
            }
        }
        for w in workers {
            w.join().expect("a fuzz worker panicked")?;
        }
        Ok(())
    })?;
    if config.progress {
        progress_line(format, &shared, t0);
    }
    let found = shared.found.into_inner().expect("no worker panicked");
    Ok(FormatReport {
        format,
        cases: shared.cases.load(Ordering::Relaxed),
        accepted: shared.accepted.load(Ordering::Relaxed),
        rejected: shared.rejected.load(Ordering::Relaxed),
        seconds: t0.elapsed().as_secs_f64(),
        found: found.into_values().collect(),
    })
}

fn progress_line(format: Format, shared: &Shared, t0: Instant) {
    let n = shared.cases.load(Ordering::Relaxed);
    let secs = t0.elapsed().as_secs_f64();
    let found = shared.found.lock().expect("no worker panicked");
    let known = found.values().filter(|f| f.known).count();
    eprintln!(
        "[{}] {secs:.0} s: {n} cases ({:.1}/s), {} accepted, {} clean errors, {} distinct findings ({known} known)",
        format.name(),
        n as f64 / secs.max(1e-9),
        shared.accepted.load(Ordering::Relaxed),
        shared.rejected.load(Ordering::Relaxed),
        found.len(),
    );
    let _ = std::io::stderr().flush();
}

fn worker(
    format: Format,
    index: usize,
    config: &FuzzConfig,
    tools: &Tools,
    seeds: &Seeds,
    shared: &Shared,
    deadline: Instant,
) -> std::io::Result<()> {
    let mut seed = [0u8; 32];
    seed[..8].copy_from_slice(&config.seed.to_le_bytes());
    seed[8] = format as u8;
    seed[9..17].copy_from_slice(&(index as u64).to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
    );
    let strategy = plan_strategy(format);
    let tmp = tempfile::Builder::new().prefix("dexhand-fuzz-").tempdir()?;
    loop {
        if shared.stop.load(Ordering::Relaxed) || Instant::now() >= deadline {
            return Ok(());
        }
        let n = shared.cases.fetch_add(1, Ordering::Relaxed);
        if config.max_cases.is_some_and(|m| n >= m) {
            shared.cases.fetch_sub(1, Ordering::Relaxed);
            shared.stop.store(true, Ordering::Relaxed);
            return Ok(());
        }
        let mut tree = strategy
            .new_tree(&mut runner)
            .expect("plan strategies do not reject");
        let plan = tree.current();
        let Some(case) = try_build(format, &plan, seeds, config.big) else {
            continue;
        };
        let (outcome, finding) = run_and_judge(&case, tmp.path(), tools, &config.limits)?;
        let Some(finding) = finding else {
            let counter = if outcome.exit == Exit::Code(0) && !is_error_result(&outcome) {
                &shared.accepted
            } else {
                &shared.rejected
            };
            counter.fetch_add(1, Ordering::Relaxed);
            continue;
        };
        let sig = finding.signature();
        let known = config.known.matches(&finding);
        {
            let mut found = shared.found.lock().expect("no worker panicked");
            if let Some(rec) = found.get_mut(&sig) {
                rec.hits += 1;
                continue;
            }
            // claim the signature before shrinking, so other workers only count it
            found.insert(
                sig.clone(),
                FoundRecord {
                    finding: finding.clone(),
                    hits: 1,
                    known,
                    case: case.clone(),
                    folder: None,
                },
            );
        }
        let (case, outcome, finding) = if known || config.shrink_seconds <= 0.0 {
            (case, outcome, finding)
        } else {
            shrink(
                format,
                &mut *tree,
                (case, outcome, finding),
                &sig,
                config,
                tools,
                seeds,
                tmp.path(),
            )?
        };
        let folder = match &config.findings_dir {
            Some(root) => Some(write_finding(root, &finding, &case, Some(&outcome))?),
            None => None,
        };
        if config.progress {
            eprintln!(
                "[{}] {}finding {}: {}{}",
                format.name(),
                if known { "known " } else { "" },
                finding.signature(),
                crate::finding::clip(&finding.detail, 300),
                folder
                    .as_ref()
                    .map(|f| format!(" -> {}", f.display()))
                    .unwrap_or_default()
            );
        }
        let mut found = shared.found.lock().expect("no worker panicked");
        if let Some(rec) = found.get_mut(&sig) {
            rec.finding = finding;
            rec.case = case;
            rec.folder = folder;
        }
    }
}

/// The case of `plan`, or `None` (with a message) if building it panics: a bug of the
/// fuzzer, not of dexhand, which must not end the run.
fn try_build(format: Format, plan: &Plan, seeds: &Seeds, big: usize) -> Option<Case> {
    let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        build_case(format, plan, seeds, big)
    }));
    if built.is_err() {
        eprintln!(
            "[{}] fuzzer bug: building the case of {plan:?} panicked",
            format.name()
        );
    }
    built.ok()
}

/// Whether a library case ended in a clean error (its result line says so).
fn is_error_result(o: &Outcome) -> bool {
    let pat = b"\"result\":\"error\"";
    o.stdout.windows(pat.len()).any(|w| w == pat)
}

/// Runs `case` in a fresh folder under `tmp` and judges it.
///
/// # Errors
/// An I/O error of the folder or of starting the child.
pub fn run_and_judge(
    case: &Case,
    tmp: &Path,
    tools: &Tools,
    limits: &Limits,
) -> std::io::Result<(Outcome, Option<Finding>)> {
    let dir = tmp.join("case");
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(&dir)?;
    let outcome = run_case(case, &dir, tools, limits)?;
    let finding = judge(case, &dir, &outcome);
    Ok((outcome, finding))
}

/// Shrinks a failing plan with proptest's value tree: simpler plans are kept while they give
/// the same signature, until the tree is exhausted or the time is up.
#[allow(clippy::too_many_arguments)]
fn shrink(
    format: Format,
    tree: &mut dyn ValueTree<Value = Plan>,
    first: (Case, Outcome, Finding),
    sig: &str,
    config: &FuzzConfig,
    tools: &Tools,
    seeds: &Seeds,
    tmp: &Path,
) -> std::io::Result<(Case, Outcome, Finding)> {
    let deadline = Instant::now() + Duration::from_secs_f64(config.shrink_seconds);
    let mut best = first;
    if !tree.simplify() {
        return Ok(best);
    }
    while Instant::now() < deadline {
        let plan = tree.current();
        let Some(case) = try_build(format, &plan, seeds, config.big) else {
            if !tree.complicate() {
                break;
            }
            continue;
        };
        let (outcome, finding) = run_and_judge(&case, tmp, tools, &config.limits)?;
        match finding {
            Some(f) if f.signature() == sig => {
                best = (case, outcome, f);
                if !tree.simplify() {
                    break;
                }
            }
            _ => {
                if !tree.complicate() {
                    break;
                }
            }
        }
    }
    Ok(best)
}

/// A plain-text summary of reports: per format the cases, the rate and each distinct
/// finding.
pub fn summary(reports: &[FormatReport]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    for r in reports {
        let _ = writeln!(
            s,
            "{}: {} cases in {:.0} s ({:.1}/s): {} accepted, {} clean errors, {} distinct findings ({} new)",
            r.format.name(),
            r.cases,
            r.seconds,
            r.cases as f64 / r.seconds.max(1e-9),
            r.accepted,
            r.rejected,
            r.found.len(),
            r.new_findings().count()
        );
        for f in &r.found {
            let _ = writeln!(
                s,
                "  {}{} ({} hits): {}{}",
                if f.known { "[known] " } else { "" },
                f.finding.signature(),
                f.hits,
                crate::finding::clip(&f.finding.detail, 240),
                f.folder
                    .as_ref()
                    .map(|p| format!("\n    -> {}", p.display()))
                    .unwrap_or_default()
            );
        }
    }
    s
}
