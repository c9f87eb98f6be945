//! What the viewer shows: a run's output folder or a retargeted run. The server reads it
//! again for every page request (a reload shows a re-run); the export writes the page next
//! to it.

use crate::export::EXPORT_FILE;
use crate::retarget_run::RetargetSource;
use crate::run_folder::ViewerData;
use crate::visuals::ModelGeometry;
use crate::ViewError;
use std::path::{Path, PathBuf};

/// A run folder or a retargeted run.
#[derive(Debug, Clone)]
pub enum ViewSource {
    /// A run's output folder (it holds `recording.json`).
    Folder(PathBuf),
    /// A retargeted run's files and model (boxed: the model is large).
    Retarget(Box<RetargetSource>),
}

impl ViewSource {
    /// The page's data, with the visuals of `geometry`.
    ///
    /// # Errors
    /// What [`ViewerData::load_with`] or [`ViewerData::load_retarget`] finds.
    pub fn load(&self, geometry: Option<&ModelGeometry>) -> Result<ViewerData, ViewError> {
        match self {
            Self::Folder(dir) => ViewerData::load_with(dir, geometry),
            Self::Retarget(r) => ViewerData::load_retarget(r, geometry),
        }
    }

    /// The folder or the output file, for messages.
    pub fn path(&self) -> &Path {
        match self {
            Self::Folder(dir) => dir,
            Self::Retarget(r) => &r.output,
        }
    }

    /// Where the export goes: `DIR/viewer.html`, or `NAME.viewer.html` next to a
    /// retargeted run's `NAME.jsonl`.
    pub fn export_path(&self) -> PathBuf {
        match self {
            Self::Folder(dir) => dir.join(EXPORT_FILE),
            Self::Retarget(r) => r.export_path(),
        }
    }
}
