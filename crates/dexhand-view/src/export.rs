//! `dexhand view --export DIR`: the page as one file, `DIR/viewer.html`.

use crate::page::render_page;
use crate::run_folder::ViewerData;
use crate::ViewError;
use std::path::{Path, PathBuf};

/// The exported file's name inside the run folder.
pub const EXPORT_FILE: &str = "viewer.html";

/// Writes `dir/viewer.html` (atomically) and returns its path. The file needs no server and
/// no network: the data, styles and scripts are inside it.
///
/// # Errors
/// What [`ViewerData::load`] finds, or [`ViewError::Write`].
pub fn export_page(dir: &Path) -> Result<PathBuf, ViewError> {
    let data = ViewerData::load(dir)?;
    let html = render_page(&data)?;
    let path = dir.join(EXPORT_FILE);
    dexhand_report::write_text(&path, &html).map_err(ViewError::Write)?;
    Ok(path)
}
