//! A run's output folder as the page receives it: the recording, each run's traces read
//! from its CSV files and thinned to at most [`TRACE_POINTS`] rows, and the visuals of a
//! model file on the recorded models ([`crate::visuals`]).
//!
//! Only files inside the folder are read: `recording.json` and each trace file must resolve
//! (symbolic links followed) to a place inside the folder, else [`ViewError::Outside`].

use crate::csv::parse_table;
use crate::human::HumanHand;
use crate::meshes::MeshInfo;
use crate::visuals::{ModelGeometry, ModelVisuals};
use crate::ViewError;
use dexhand::record::{decimation_indices, Recording, FILE_NAME};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest number of rows of a trace sent to the page (the plot is narrower than that in
/// pixels; evenly spread rows, first and last kept).
pub const TRACE_POINTS: usize = 2000;

/// One signal of a trace file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Signal {
    /// Column name.
    pub name: String,
    /// `(rows)` values; `NaN` is sent as `null` (a gap in the plot).
    pub values: Vec<f64>,
}

/// One trace file of a run, thinned.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceData {
    /// File name in the folder.
    pub file: String,
    /// Name of the time column.
    pub time_column: String,
    /// Rows in the file.
    pub rows: usize,
    /// `(kept rows)` the time column.
    pub time: Vec<f64>,
    /// Every other column.
    pub signals: Vec<Signal>,
}

/// What the page receives: the folder's name, the recording, per run its traces, and the
/// visual geometry of the recorded models.
#[derive(Debug, Clone, Serialize)]
pub struct ViewerData {
    /// The folder's last path component.
    pub folder: String,
    /// The recording, as read and checked.
    pub recording: Recording,
    /// `traces[run]`: the run's trace files.
    pub traces: Vec<Vec<TraceData>>,
    /// `visuals[model]`: the model file's visuals on recorded model `model`, if they fit.
    pub visuals: Vec<Option<ModelVisuals>>,
    /// The mesh files the visuals index.
    pub meshes: Vec<MeshInfo>,
    /// What was left out of the visuals and why (and, for a retargeted run, what the page
    /// shows differently from the files).
    pub notes: Vec<String>,
    /// A retargeted run's human hand, drawn beside the robot's ([`crate::human`]).
    pub human: Option<HumanHand>,
    /// A retargeted run's `status` per frame (empty for a run folder).
    pub frame_status: Vec<String>,
}

/// `dir/name`, once links are resolved, if it is inside `dir` (canonical: `inside`).
///
/// # Errors
/// [`ViewError::Outside`]; `Ok(None)` when it does not exist.
fn file_inside(dir: &Path, inside: &Path, name: &str) -> Result<Option<PathBuf>, ViewError> {
    let path = dir.join(name);
    match path.canonicalize() {
        Ok(c) if c.starts_with(inside) && c.is_file() => Ok(Some(c)),
        Ok(c) if c.starts_with(inside) => Ok(None),
        Ok(_) => Err(ViewError::Outside { file: path }),
        Err(_) => Ok(None),
    }
}

fn read_text(path: &Path, shown: &Path) -> Result<String, ViewError> {
    std::fs::read_to_string(path).map_err(|source| ViewError::Io {
        path: shown.to_path_buf(),
        source,
    })
}

impl ViewerData {
    /// Reads `dir`: its `recording.json` (checked) and every trace file it names.
    ///
    /// # Errors
    /// As [`ViewerData::load_with`].
    pub fn load(dir: &Path) -> Result<Self, ViewError> {
        Self::load_with(dir, None)
    }

    /// Reads `dir` and puts the visuals of `geometry` (a model file) on its recorded models.
    ///
    /// # Errors
    /// [`ViewError::NoFolder`], [`ViewError::NotARun`] (with the run folders found below
    /// `dir`, if any), [`ViewError::Outside`] (a file that links out of the folder),
    /// [`ViewError::Recording`], [`ViewError::MissingTrace`], [`ViewError::Trace`] (a
    /// malformed CSV or a missing time column), [`ViewError::Io`].
    pub fn load_with(dir: &Path, geometry: Option<&ModelGeometry>) -> Result<Self, ViewError> {
        let inside = match dir.canonicalize() {
            Ok(c) if c.is_dir() => c,
            _ => {
                return Err(ViewError::NoFolder {
                    dir: dir.to_path_buf(),
                })
            }
        };
        let Some(recording_file) = file_inside(dir, &inside, FILE_NAME)? else {
            return Err(ViewError::NotARun {
                dir: dir.to_path_buf(),
                runs_inside: run_folders_below(dir, 2),
            });
        };
        let shown = dir.join(FILE_NAME);
        let recording =
            Recording::from_json(&read_text(&recording_file, &shown)?).map_err(|source| {
                ViewError::Recording {
                    path: shown.clone(),
                    source: Box::new(source),
                }
            })?;
        let mut traces = Vec::with_capacity(recording.runs.len());
        for run in &recording.runs {
            let mut files = Vec::with_capacity(run.traces.len());
            for t in &run.traces {
                let path = dir.join(&t.file);
                let Some(real) = file_inside(dir, &inside, &t.file)? else {
                    return Err(ViewError::MissingTrace { file: path });
                };
                let table = parse_table(&read_text(&real, &path)?, &path)?;
                let time = table
                    .column(&t.time_column)
                    .ok_or_else(|| ViewError::Trace {
                        file: path.clone(),
                        line: 1,
                        message: format!(
                            "no time column `{}` (columns: {})",
                            t.time_column,
                            table.names.join(", ")
                        ),
                    })?;
                let keep = decimation_indices(table.rows(), TRACE_POINTS);
                let pick = |c: &[f64]| keep.iter().map(|&i| c[i]).collect::<Vec<f64>>();
                files.push(TraceData {
                    file: t.file.clone(),
                    time_column: t.time_column.clone(),
                    rows: table.rows(),
                    time: pick(time),
                    signals: table
                        .names
                        .iter()
                        .zip(&table.columns)
                        .filter(|(n, _)| **n != t.time_column)
                        .map(|(n, c)| Signal {
                            name: n.clone(),
                            values: pick(c),
                        })
                        .collect(),
                });
            }
            traces.push(files);
        }
        let folder = inside
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| dir.display().to_string());
        Ok(Self::from_recording(folder, recording, traces, geometry))
    }

    /// The page's data for `recording` and its `traces` (by run), with the visuals of
    /// `geometry` on its models; `folder` names where it came from.
    pub(crate) fn from_recording(
        folder: String,
        recording: Recording,
        traces: Vec<Vec<TraceData>>,
        geometry: Option<&ModelGeometry>,
    ) -> Self {
        let (visuals, meshes, notes) = match geometry {
            None => (vec![None; recording.models.len()], Vec::new(), Vec::new()),
            Some(g) => {
                let (visuals, notes) = g.attach(&recording);
                (visuals, g.meshes.info().to_vec(), notes)
            }
        };
        Self {
            folder,
            recording,
            traces,
            visuals,
            meshes,
            notes,
            human: None,
            frame_status: Vec::new(),
        }
    }

    /// Per mesh of [`ViewerData::meshes`]: whether a visual uses it.
    pub fn used_meshes(&self) -> Vec<bool> {
        let mut used = vec![false; self.meshes.len()];
        for part in self.visuals.iter().flatten().flat_map(|v| &v.parts) {
            if let crate::visuals::PartShape::Mesh { mesh, .. } = part.shape {
                if let Some(u) = used.get_mut(mesh) {
                    *u = true;
                }
            }
        }
        used
    }

    /// The page's data as JSON that is safe inside a `<script>` element (every `<` is
    /// written as `\u003c`, so no `</script>` can appear).
    ///
    /// # Errors
    /// [`ViewError::Json`] (not expected).
    pub fn to_script_json(&self) -> Result<String, ViewError> {
        let json = serde_json::to_string(self).map_err(ViewError::Json)?;
        Ok(json.replace('<', "\\u003c"))
    }
}

/// Folders below `dir` (up to `depth` levels) that hold a recording, sorted.
pub fn run_folders_below(dir: &Path, depth: usize) -> Vec<PathBuf> {
    let mut found = Vec::new();
    if depth == 0 {
        return found;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return found;
    };
    let mut subdirs: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    for d in subdirs {
        if d.join(FILE_NAME).is_file() {
            found.push(d.clone());
        }
        found.extend(run_folders_below(&d, depth - 1));
    }
    found
}
