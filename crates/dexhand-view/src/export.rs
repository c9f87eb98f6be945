//! `dexhand view --export`: the page as one file, `DIR/viewer.html` for a run folder,
//! `NAME.viewer.html` next to a retargeted run's `NAME.jsonl`.

use crate::meshes::MeshTable;
use crate::page::{render_page, PageKind};
use crate::source::ViewSource;
use crate::visuals::ModelGeometry;
use crate::ViewError;
use std::path::{Path, PathBuf};

/// The exported file's name inside the run folder.
pub const EXPORT_FILE: &str = "viewer.html";

/// What [`export_page_with`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The file.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: usize,
    /// Mesh files embedded.
    pub meshes: usize,
    /// What was left out of the visuals and why.
    pub notes: Vec<String>,
}

/// Writes `dir/viewer.html` (atomically) and returns its path. The file needs no server and
/// no network: the data, styles and scripts are inside it.
///
/// # Errors
/// As [`export_page_with`].
pub fn export_page(dir: &Path) -> Result<PathBuf, ViewError> {
    export_page_with(dir, None).map(|e| e.path)
}

/// Writes `dir/viewer.html` with the visuals of `geometry` and the mesh files they use
/// embedded (meshes are not decimated: the file carries them as they are, base64).
///
/// # Errors
/// As [`export_source`].
pub fn export_page_with(
    dir: &Path,
    geometry: Option<&ModelGeometry>,
) -> Result<Exported, ViewError> {
    export_source(&ViewSource::Folder(dir.to_path_buf()), geometry)
}

/// Writes the page of `source` to [`ViewSource::export_path`] (atomically), as
/// [`export_page_with`] does for a folder.
///
/// # Errors
/// What [`ViewSource::load`] finds, [`ViewError::Io`] for a mesh that cannot be read, or
/// [`ViewError::Write`].
pub fn export_source(
    source: &ViewSource,
    geometry: Option<&ModelGeometry>,
) -> Result<Exported, ViewError> {
    let data = source.load(geometry)?;
    let empty = MeshTable::default();
    let table = geometry.map_or(&empty, |g| &g.meshes);
    let html = render_page(&data, PageKind::Exported(table))?;
    let path = source.export_path();
    dexhand_report::write_text(&path, &html).map_err(ViewError::Write)?;
    Ok(Exported {
        path,
        bytes: html.len(),
        meshes: data.used_meshes().iter().filter(|u| **u).count(),
        notes: data.notes,
    })
}
