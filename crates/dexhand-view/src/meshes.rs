//! The mesh files a page may load: those the model file names, in a format the page reads
//! (STL, COLLADA, OBJ), inside the model's folders ([`VisualModel::mesh_folders`]) once every
//! symbolic link is resolved. The server answers only these files, by index; the export
//! embeds them.

use base64::Engine;
use dexhand::model::VisualModel;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A mesh file format the page's loaders read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MeshFormat {
    /// STL, binary or text.
    #[serde(rename = "stl")]
    Stl,
    /// COLLADA (`.dae`).
    #[serde(rename = "dae")]
    Collada,
    /// Wavefront OBJ (materials from `.mtl` files are not read).
    #[serde(rename = "obj")]
    Obj,
}

impl MeshFormat {
    /// The format of a file name's extension.
    pub fn of(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "stl" => Some(Self::Stl),
            "dae" => Some(Self::Collada),
            "obj" => Some(Self::Obj),
            _ => None,
        }
    }
}

/// One mesh file, as the page sees it (no path: the page needs none).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    /// File name (for messages).
    pub name: String,
    /// Format.
    pub format: MeshFormat,
    /// Where the served page fetches it (relative to the page).
    pub url: String,
    /// Size, bytes.
    pub bytes: u64,
}

/// The mesh files of one model file.
#[derive(Debug, Clone, Default)]
pub struct MeshTable {
    /// `(as the model resolved it, canonical)`, index-aligned with `info`.
    paths: Vec<(PathBuf, PathBuf)>,
    info: Vec<MeshInfo>,
}

impl MeshTable {
    /// The meshes of `model` that may be loaded, and a note for each one that may not.
    pub fn new(model: &VisualModel) -> (Self, Vec<String>) {
        let roots: Vec<PathBuf> = model
            .mesh_folders
            .iter()
            .filter_map(|d| d.canonicalize().ok())
            .collect();
        let mut table = Self::default();
        let mut notes = Vec::new();
        for v in &model.visuals {
            let dexhand::model::visual::VisualShape::Mesh { file, .. } = &v.shape else {
                continue;
            };
            if table.paths.iter().any(|(p, _)| p == file) {
                continue;
            }
            let Some(format) = MeshFormat::of(file) else {
                notes.push(format!(
                    "{}: {} is not drawn (the viewer reads STL, COLLADA .dae and OBJ meshes)",
                    v.body,
                    file.display()
                ));
                continue;
            };
            let canonical = match file.canonicalize() {
                Ok(c) if roots.iter().any(|r| c.starts_with(r)) => c,
                Ok(_) => {
                    notes.push(format!(
                        "{}: {} is outside the model's folders and is not served",
                        v.body,
                        file.display()
                    ));
                    continue;
                }
                Err(e) => {
                    notes.push(format!("{}: {}: {e}", v.body, file.display()));
                    continue;
                }
            };
            let bytes = std::fs::metadata(&canonical).map_or(0, |m| m.len());
            let index = table.info.len();
            table.info.push(MeshInfo {
                name: file
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                format,
                url: format!("mesh/{index}"),
                bytes,
            });
            table.paths.push((file.clone(), canonical));
        }
        (table, notes)
    }

    /// The index of the mesh the model resolved as `file`.
    pub fn index_of(&self, file: &Path) -> Option<usize> {
        self.paths.iter().position(|(p, _)| p == file)
    }

    /// What the page is told about each mesh.
    pub fn info(&self) -> &[MeshInfo] {
        &self.info
    }

    /// Number of meshes.
    pub fn len(&self) -> usize {
        self.info.len()
    }

    /// No meshes.
    pub fn is_empty(&self) -> bool {
        self.info.is_empty()
    }

    /// The bytes of mesh `index`, read only if the file still resolves to the same place
    /// (a link swapped in since is not followed).
    ///
    /// # Errors
    /// An I/O error, or [`std::io::ErrorKind::PermissionDenied`] when the file moved.
    pub fn read(&self, index: usize) -> std::io::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut self.open(index)?, &mut bytes)?;
        Ok(bytes)
    }

    /// Mesh `index` opened for reading, as [`MeshTable::read`] checks it.
    ///
    /// # Errors
    /// As [`MeshTable::read`].
    pub fn open(&self, index: usize) -> std::io::Result<std::fs::File> {
        let (file, canonical) = self
            .paths
            .get(index)
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))?;
        if file.canonicalize()? != *canonical {
            return Err(std::io::Error::from(std::io::ErrorKind::PermissionDenied));
        }
        std::fs::File::open(canonical)
    }

    /// The meshes `used` as the export embeds them: a JSON array, index-aligned with the
    /// table, of `{"base64": ...}` for a used mesh and `null` otherwise (no `<` appears).
    ///
    /// # Errors
    /// What [`MeshTable::read`] finds, with the file's name.
    pub fn embedded_json(&self, used: &[bool]) -> Result<String, (String, std::io::Error)> {
        let mut out = String::from("[");
        for i in 0..self.len() {
            if i > 0 {
                out.push(',');
            }
            if used.get(i).copied().unwrap_or(false) {
                let bytes = self.read(i).map_err(|e| (self.info[i].name.clone(), e))?;
                out.push_str("{\"base64\":\"");
                out.push_str(&base64::engine::general_purpose::STANDARD.encode(bytes));
                out.push_str("\"}");
            } else {
                out.push_str("null");
            }
        }
        out.push(']');
        Ok(out)
    }
}
