//! dexhand-report: file writing and plots for dexhand reports.
//!
//! * Atomic file writing ([`write_atomic`], [`write_text`], [`write_json`], [`write_csv`]):
//!   the bytes go to a temporary file in the target's directory, which is then renamed over
//!   the target, so a reader never sees a half-written file.
//! * CSV of named `f64` columns ([`csv_string`]).
//! * Line plots ([`LinePlot`], one panel) and stacked panels sharing the x axis
//!   ([`Figure`]), rendered to PNG and SVG with an embedded font (DejaVu Sans from the
//!   `dejavu` crate), so no system font is needed. Tick rules ([`Ticks`]), durations shown
//!   in s/ms/us/ns ([`TimeUnit`], [`LinePlot::y_unit_seconds`]); see the `plot` module docs
//!   for what every plot does on its own (integer ticks, label formats, legend placement,
//!   NaN/inf gaps).
//! * Joint trajectories of a hand, a panel per finger with each joint's limits
//!   ([`joint_trajectories_plot`]).
#![warn(missing_docs)]

mod joints;
mod plot;

pub use joints::{groups_by_name, joint_trajectories_plot, JointGroup, JointTrajectories, CHUNK};
pub use plot::{Figure, LinePlot, Series, Ticks, TimeUnit};

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Errors of this crate.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A file-system operation failed.
    #[error("i/o error on {path}")]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Columns and names disagree.
    #[error("bad table: {0}")]
    Table(String),
    /// JSON serialisation failed.
    #[error("JSON serialisation failed")]
    Json(#[from] serde_json::Error),
    /// Plot rendering failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// Output path.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A temporary sibling path of `path` that keeps its extension (`dir/.name.tmp-PID-N.ext`).
pub(crate) fn temp_sibling(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let name = format!(".{stem}.tmp-{}-{n}{ext}", std::process::id());
    path.with_file_name(name)
}

/// Renames `tmp` over `path` (removing `tmp` on failure).
pub(crate) fn commit(tmp: &Path, path: &Path) -> Result<(), ReportError> {
    fs::rename(tmp, path).map_err(|e| {
        let _ = fs::remove_file(tmp);
        ReportError::Io {
            path: path.to_path_buf(),
            source: e,
        }
    })
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, flushed and
/// synced, then renamed). Creates the parent directory if needed. A device or pipe
/// (`/dev/null`, a FIFO) is written in place: renaming over it would replace it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    if fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| f.write_all(bytes))
            .map_err(io_err(path));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(ReportError::Io {
            path: path.to_path_buf(),
            source: e,
        });
    }
    commit(&tmp, path)
}

/// Writes text atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    write_atomic(path, text.as_bytes())
}

/// Writes a value as pretty JSON atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), ReportError> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    write_text(path, &s)
}

/// CSV text of named columns: a header line, then one line per row. Numbers are written with
/// Rust's shortest round-trip formatting. All columns must have the same length.
pub fn csv_string<S: AsRef<str>, C: AsRef<[f64]>>(
    names: &[S],
    columns: &[C],
) -> Result<String, ReportError> {
    if names.len() != columns.len() {
        return Err(ReportError::Table(format!(
            "{} names for {} columns",
            names.len(),
            columns.len()
        )));
    }
    let rows = columns.first().map_or(0, |c| c.as_ref().len());
    if let Some((k, _)) = columns
        .iter()
        .enumerate()
        .find(|(_, c)| c.as_ref().len() != rows)
    {
        return Err(ReportError::Table(format!(
            "column `{}` has {} rows, expected {rows}",
            names[k].as_ref(),
            columns[k].as_ref().len()
        )));
    }
    for n in names {
        let n = n.as_ref();
        if n.contains([',', '"', '\n']) {
            return Err(ReportError::Table(format!(
                "column name `{n}` needs quoting"
            )));
        }
    }
    let mut out = String::with_capacity(rows * columns.len() * 12 + 64);
    out.push_str(
        &names
            .iter()
            .map(|n| n.as_ref())
            .collect::<Vec<_>>()
            .join(","),
    );
    out.push('\n');
    for r in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let v = c.as_ref()[r];
            if v.is_finite() {
                out.push_str(&format!("{v}"));
            } else {
                out.push_str("NaN");
            }
        }
        out.push('\n');
    }
    Ok(out)
}

/// Writes named columns as CSV atomically.
pub fn write_csv<S: AsRef<str>, C: AsRef<[f64]>>(
    path: &Path,
    names: &[S],
    columns: &[C],
) -> Result<(), ReportError> {
    write_text(path, &csv_string(names, columns)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_header_and_rows() {
        let s = csv_string(&["t", "y"], &[vec![0.0, 0.5], vec![1.0, -2.25]]).unwrap();
        assert_eq!(s, "t,y\n0,1\n0.5,-2.25\n");
        assert!(csv_string(&["t"], &[vec![0.0], vec![1.0]]).is_err());
        assert!(csv_string(&["t", "y"], &[vec![0.0], vec![1.0, 2.0]]).is_err());
    }

    #[test]
    fn a_pipe_is_written_in_place_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        if !std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .is_ok_and(|s| s.success())
        {
            eprintln!("skipped: no mkfifo on this machine");
            return;
        }
        let reader = std::thread::spawn({
            let fifo = fifo.clone();
            move || fs::read(fifo)
        });
        write_text(&fifo, "line\n").unwrap();
        // a rename over it would leave a regular file (and the reader blocked: not joined then)
        assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(reader.join().unwrap().unwrap(), b"line\n");
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub").join("a.json");
        write_json(&p, &serde_json::json!({"a": 1})).unwrap();
        write_json(&p, &serde_json::json!({"a": 2})).unwrap();
        assert!(fs::read_to_string(&p).unwrap().contains('2'));
        let n = fs::read_dir(p.parent().unwrap()).unwrap().count();
        assert_eq!(n, 1);
    }
}
