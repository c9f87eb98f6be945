//! `dexhand problems`: seeded reachable IK problems as JSON lines, streamed.

use super::ModelArg;
use anyhow::{bail, Context};
use dexhand::ik::problems::ReachableProblems;
use serde_json::{json, Map, Value};
use std::fs::File;
use std::io::{BufWriter, StdoutLock, Write};
use std::path::{Path, PathBuf};

/// The most problems one call writes: ten million lines (about 4 GB of JSON, a few minutes)
/// is more than any benchmark needs, and bounds the work of a mistyped count.
pub const MAX_COUNT: u64 = 10_000_000;

/// Arguments of `dexhand problems`.
#[derive(clap::Args, Debug)]
pub struct ProblemsArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Number of problems, 1..=10000000 (written as they are made, in constant memory).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=MAX_COUNT))]
    count: u64,
    /// Seed of the generator (same seed, same problems).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write here (atomically: a temporary file renamed over it at the end) instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `dexhand problems`: every tip targeted at its FK position in a random in-limit
/// configuration (reachable by construction); no q0, so solvers start mid-range.
pub fn run(args: ProblemsArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let mut out = JsonLines::create(args.out.as_deref())?;
    let count = usize::try_from(args.count).context("--count")?;
    for p in ReachableProblems::new(&model, args.seed).take(count) {
        let targets: Map<String, Value> = (0..model.n_tips())
            .filter_map(|t| {
                p.targets
                    .position(t)
                    .map(|v| (model.tip_names()[t].clone(), json!([v.x, v.y, v.z])))
            })
            .collect();
        out.line(&serde_json::to_string(&json!({ "targets": targets }))?)?;
    }
    out.finish()
}

/// Where a command's JSON lines go, line by line: stdout, or a temporary sibling of the
/// output file that [`JsonLines::finish`] syncs and renames over it, so a reader never sees
/// half a file and a run that fails or is killed leaves the previous file as it was (a
/// failed run removes its temporary file; a killed one leaves it beside the target). A
/// device or pipe (`/dev/null`) is written in place: renaming over it would replace it.
pub struct JsonLines {
    out: BufWriter<Sink>,
    /// The output as messages name it: the path given, or `stdout`.
    name: String,
    /// `(temporary file, target)` while the file is not committed.
    pending: Option<(PathBuf, PathBuf)>,
}

enum Sink {
    Stdout(StdoutLock<'static>),
    File(File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Self::Stdout(s) => s.write(buf),
            Self::File(f) => f.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Self::Stdout(s) => s.flush(),
            Self::File(f) => f.flush(),
        }
    }
}

impl JsonLines {
    /// Lines to `path` (atomically, creating its directory) or, for `None`, to stdout.
    ///
    /// # Errors
    /// `path` is a folder, or its folder or temporary file cannot be created (naming the
    /// path).
    pub fn create(path: Option<&Path>) -> anyhow::Result<Self> {
        let Some(given) = path else {
            return Ok(Self::new(
                Sink::Stdout(std::io::stdout().lock()),
                "stdout",
                None,
            ));
        };
        let name = given.display().to_string();
        match std::fs::metadata(given) {
            Ok(m) if m.is_dir() => bail!("cannot write {name}: it is a folder"),
            Ok(m) if !m.is_file() => {
                let file = File::options()
                    .write(true)
                    .open(given)
                    .with_context(|| format!("cannot write {name}"))?;
                return Ok(Self::new(Sink::File(file), &name, None));
            }
            _ => {}
        }
        let path = link_target(given);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Err(e) = std::fs::create_dir_all(dir) {
                // the system's "File exists" does not say which component is in the way
                if let Some(file) = dir.ancestors().find(|d| d.is_file()) {
                    bail!("{} is a file, not a folder", file.display());
                }
                return Err(e)
                    .with_context(|| format!("cannot create the folder {}", dir.display()));
            }
        }
        let file_name = path
            .file_name()
            .with_context(|| format!("--out {name}: not a file name"))?;
        let tmp = path.with_file_name(format!(
            ".{}.tmp-{}",
            file_name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&tmp)
            .with_context(|| format!("cannot create a temporary file beside {name}"))?;
        Ok(Self::new(Sink::File(file), &name, Some((tmp, path))))
    }

    fn new(sink: Sink, name: &str, pending: Option<(PathBuf, PathBuf)>) -> Self {
        Self {
            out: BufWriter::with_capacity(1 << 16, sink),
            name: name.to_string(),
            pending,
        }
    }

    /// Writes `text` and a newline.
    ///
    /// # Errors
    /// The write fails (naming the output).
    pub fn line(&mut self, text: &str) -> anyhow::Result<()> {
        self.out
            .write_all(text.as_bytes())
            .and_then(|()| self.out.write_all(b"\n"))
            .with_context(|| format!("cannot write {}", self.name))
    }

    /// Flushes the lines; for a file, syncs it and renames it over the target.
    ///
    /// # Errors
    /// The flush, sync or rename fails (naming the output).
    pub fn finish(mut self) -> anyhow::Result<()> {
        let committed = self.out.flush().and_then(|()| {
            let Some((tmp, path)) = self.pending.take() else {
                return Ok(());
            };
            let synced = match self.out.get_ref() {
                Sink::File(f) => f.sync_all(),
                Sink::Stdout(_) => Ok(()),
            };
            synced
                .and_then(|()| std::fs::rename(&tmp, &path))
                .inspect_err(|_| {
                    let _ = std::fs::remove_file(&tmp);
                })
        });
        committed.with_context(|| format!("cannot write {}", self.name))
    }
}

/// `path` with its symbolic links followed to the file they name (which need not exist yet),
/// so that the rename replaces that file, not the link.
fn link_target(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    // as many links as the system follows in one path
    for _ in 0..40 {
        let Ok(target) = std::fs::read_link(&p) else {
            break;
        };
        // a relative target is relative to the link's folder
        p = p
            .parent()
            .map_or_else(|| target.clone(), |dir| dir.join(&target));
    }
    p
}

impl Drop for JsonLines {
    fn drop(&mut self) {
        if let Some((tmp, _)) = self.pending.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
