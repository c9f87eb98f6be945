//! The failure of writing a run's output folder.

use crate::chapter3::ExperimentError;
use dexhand::record::RecordError;
use dexhand_report::ReportError;
use std::path::PathBuf;

/// Writing a run's files failed.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The output folder could not be created.
    #[error("creating {}", path.display())]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A CSV, JSON, text or plot file could not be written.
    #[error(transparent)]
    File(#[from] ReportError),
    /// The recording is inconsistent.
    #[error(transparent)]
    Recording(#[from] RecordError),
    /// The run's targets could not be rebuilt for its recording.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
}

/// Creates `dir` and its parents.
///
/// # Errors
/// [`WriteError::CreateDir`].
pub fn create_dir(dir: &std::path::Path) -> Result<(), WriteError> {
    std::fs::create_dir_all(dir).map_err(|source| WriteError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })
}
