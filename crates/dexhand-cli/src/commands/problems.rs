//! `dexhand problems`: seeded reachable IK problems as JSON lines, streamed.

use super::ModelArg;
use anyhow::Context;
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
/// failed run removes its temporary file; a killed one leaves it beside the target).
pub struct JsonLines {
    out: BufWriter<Sink>,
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
    /// The directory or the temporary file cannot be created (naming the path).
    pub fn create(path: Option<&Path>) -> anyhow::Result<Self> {
        let Some(path) = path else {
            return Ok(Self {
                out: BufWriter::new(Sink::Stdout(std::io::stdout().lock())),
                pending: None,
            });
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let name = path
            .file_name()
            .with_context(|| format!("--out {}: not a file name", path.display()))?;
        let tmp = path.with_file_name(format!(
            ".{}.tmp-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(Self {
            out: BufWriter::with_capacity(1 << 16, Sink::File(file)),
            pending: Some((tmp, path.to_path_buf())),
        })
    }

    /// Writes `text` and a newline.
    ///
    /// # Errors
    /// The write fails (naming the output).
    pub fn line(&mut self, text: &str) -> anyhow::Result<()> {
        self.out
            .write_all(text.as_bytes())
            .and_then(|()| self.out.write_all(b"\n"))
            .with_context(|| format!("writing {}", self.name()))
    }

    /// Flushes the lines; for a file, syncs it and renames it over the target.
    ///
    /// # Errors
    /// The flush, sync or rename fails (naming the output).
    pub fn finish(mut self) -> anyhow::Result<()> {
        let name = self.name();
        self.out
            .flush()
            .with_context(|| format!("writing {name}"))?;
        if let Some((tmp, path)) = self.pending.take() {
            let committed = match self.out.get_ref() {
                Sink::File(f) => f.sync_all(),
                Sink::Stdout(_) => Ok(()),
            }
            .and_then(|()| std::fs::rename(&tmp, &path));
            if let Err(e) = committed {
                let _ = std::fs::remove_file(&tmp);
                return Err(e).with_context(|| format!("writing {}", path.display()));
            }
        }
        Ok(())
    }

    fn name(&self) -> String {
        match &self.pending {
            Some((_, path)) => path.display().to_string(),
            None => "stdout".into(),
        }
    }
}

impl Drop for JsonLines {
    fn drop(&mut self) {
        if let Some((tmp, _)) = self.pending.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
