//! Visual geometry of a hand model file: the meshes and primitives a viewer draws, each placed
//! in the file's world frame at `q = 0` and tagged with the nearest moving joint above it.
//!
//! The kinematics of a file are read by [`super::io`]; this module reads what a viewer needs
//! besides: the joints (name, parent, origin and axis at `q = 0`, to match and align the file
//! with a recorded model) and the visuals. A viewer attaches a visual to the moving frame of
//! its joint in *any* model with the same joints: a body moves rigidly with its nearest moving
//! joint, so its pose in that joint's frame is a constant (dexhand-view does this).
//!
//! The formats: [`urdf`] (every `<visual>`) and [`mjcf`] (visual geoms; the subset robot
//! hands use).
//!
//! **Mesh files.** `package://NAME/PATH` resolves through [`resolve_package`]; `file://PATH`
//! is a path; anything else is relative to the model's folder (URDF) or the mesh folder
//! (MJCF). A mesh that does not resolve or does not exist is skipped with a note in
//! [`VisualModel::notes`]; [`VisualModel::mesh_folders`] lists the folders meshes were looked
//! up in, so that a server can refuse any path outside them.

pub mod mjcf;
pub mod urdf;

pub use mjcf::parse_mjcf_visuals;
pub use urdf::parse_urdf_visuals;

use nalgebra::{IsometryMatrix3, Vector3};
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// Where `package://` mesh names are looked up besides the model file's ancestors.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VisualOptions {
    /// Folders that are packages themselves or hold packages (searched first, in order).
    pub package_path: Vec<PathBuf>,
}

/// A moving joint of the file, at `q = 0`, in the file's world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualJoint {
    /// Joint name, as written.
    pub name: String,
    /// The nearest moving joint above it.
    pub parent: Option<usize>,
    /// A point of the joint axis (URDF: the joint frame's origin; MJCF: the anchor), m.
    pub origin: Vector3<f64>,
    /// Unit axis.
    pub axis: Vector3<f64>,
}

/// What a visual looks like, in its own frame (cylinders and capsules along `z`).
#[derive(Debug, Clone, PartialEq)]
pub enum VisualShape {
    /// A box of these half extents, m.
    Box {
        /// Half extents along x, y, z.
        half_extents: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A cylinder along `z`, centred.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Half length, m.
        half_length: f64,
    },
    /// A capsule along `z`, centred (`half_length` excludes the caps).
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Half length of the cylinder part, m.
        half_length: f64,
    },
    /// An ellipsoid of these radii, m.
    Ellipsoid {
        /// Radii along x, y, z.
        radii: [f64; 3],
    },
    /// A mesh file, its vertices scaled per axis.
    Mesh {
        /// The resolved file (it exists).
        file: PathBuf,
        /// Scale per axis.
        scale: [f64; 3],
    },
}

/// One visual: a shape at a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// The link (URDF) or body (MJCF) it belongs to.
    pub body: String,
    /// The nearest moving joint at or above the body (`None`: fixed to the root).
    pub joint: Option<usize>,
    /// The visual's frame in the world frame at `q = 0`.
    pub pose: IsometryMatrix3<f64>,
    /// The shape.
    pub shape: VisualShape,
    /// Colour (RGBA in 0..1) when the file gives one.
    pub rgba: Option<[f64; 4]>,
}

/// The visual geometry of a model file.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualModel {
    /// The file read.
    pub source: PathBuf,
    /// Moving joints, parents first.
    pub joints: Vec<VisualJoint>,
    /// Visuals, in file order.
    pub visuals: Vec<Visual>,
    /// Folders mesh files were resolved in (the model's folder, package folders found, the
    /// MJCF mesh folder), without duplicates.
    pub mesh_folders: Vec<PathBuf>,
    /// What was skipped and why (one line each).
    pub notes: Vec<String>,
}

/// The visual geometry could not be read.
#[derive(Debug, Error)]
pub enum VisualError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not valid URDF / MJCF of the subset read here.
    #[error("{path}: {message}")]
    Malformed {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The extension is neither `.urdf` nor `.xml`.
    #[error("{path}: not a URDF (.urdf) or MJCF (.xml) file")]
    UnknownFormat {
        /// File.
        path: PathBuf,
    },
}

/// Reads the visual geometry of a `.urdf` or MJCF `.xml` file.
///
/// # Errors
/// [`VisualError`] for an unreadable or malformed file (a missing mesh is a note, not an
/// error).
pub fn load_visuals(path: &Path, options: &VisualOptions) -> Result<VisualModel, VisualError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let text = read(path)?;
    match ext.as_deref() {
        Some("urdf") => parse_urdf_visuals(&text, path, options),
        Some("xml") => parse_mjcf_visuals(&text, path, options),
        _ => Err(VisualError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

fn read(path: &Path) -> Result<String, VisualError> {
    std::fs::read_to_string(path).map_err(|source| VisualError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The folder of package `name`: the first of, for each folder `D` of `package_path` and then
/// each ancestor `D` of `model_dir` (itself first), `D` if it is named `name`, else `D/name`
/// if that is a folder.
pub fn resolve_package(name: &str, model_dir: &Path, package_path: &[PathBuf]) -> Option<PathBuf> {
    if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
        return None;
    }
    let ancestors = model_dir.ancestors().map(Path::to_path_buf);
    package_path.iter().cloned().chain(ancestors).find_map(|d| {
        if d.file_name().is_some_and(|f| f == name) && d.is_dir() {
            Some(d)
        } else {
            let inner = d.join(name);
            inner.is_dir().then_some(inner)
        }
    })
}

/// Collects resolved meshes and notes while a file is read.
struct MeshResolver<'a> {
    source: PathBuf,
    model_dir: PathBuf,
    options: &'a VisualOptions,
    folders: Vec<PathBuf>,
    notes: Vec<String>,
}

impl<'a> MeshResolver<'a> {
    fn new(path: &Path, options: &'a VisualOptions) -> Self {
        let model_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let model_dir = if model_dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            model_dir
        };
        let mut r = Self {
            source: path.to_path_buf(),
            model_dir: model_dir.clone(),
            options,
            folders: Vec::new(),
            notes: Vec::new(),
        };
        r.add_folder(model_dir);
        r
    }

    /// The file's model: `joints` and `visuals`, with the mesh folders and the notes gathered
    /// while resolving.
    fn into_model(self, joints: Vec<VisualJoint>, visuals: Vec<Visual>) -> VisualModel {
        VisualModel {
            source: self.source,
            joints,
            visuals,
            mesh_folders: self.folders,
            notes: self.notes,
        }
    }

    fn add_folder(&mut self, dir: PathBuf) {
        if !self.folders.contains(&dir) {
            self.folders.push(dir);
        }
    }

    /// The file of mesh name `name` (relative names under `base`), or `None` with a note.
    fn resolve(&mut self, name: &str, base: &Path, body: &str) -> Option<PathBuf> {
        let path = if let Some(rest) = name.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            match resolve_package(package, &self.model_dir, &self.options.package_path) {
                Some(dir) => {
                    self.add_folder(dir.clone());
                    dir.join(inner)
                }
                None => {
                    self.notes.push(format!(
                        "{body}: package `{package}` of {name} not found (neither in the package path nor beside the model)"
                    ));
                    return None;
                }
            }
        } else if let Some(rest) = name.strip_prefix("file://") {
            PathBuf::from(rest)
        } else {
            base.join(name)
        };
        let path = normalise(&path);
        if path.is_file() {
            Some(path)
        } else {
            self.notes
                .push(format!("{body}: mesh {} not found", path.display()));
            None
        }
    }
}

/// `path` with `.` removed and `..` applied lexically (so that prefix checks mean something).
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packages_resolve_from_the_search_path_then_the_ancestors() {
        let tmp = tempfile::tempdir().unwrap();
        let a = tmp.path().join("a");
        let pkg_here = a.join("pkg");
        let elsewhere = tmp.path().join("lib").join("pkg");
        std::fs::create_dir_all(&pkg_here).unwrap();
        std::fs::create_dir_all(&elsewhere).unwrap();
        let model_dir = a.join("urdf");
        std::fs::create_dir_all(&model_dir).unwrap();
        // an ancestor's child named like the package
        assert_eq!(
            resolve_package("pkg", &model_dir, &[]),
            Some(pkg_here.clone())
        );
        // the search path comes first: a folder holding the package, or the package itself
        let lib = tmp.path().join("lib");
        assert_eq!(
            resolve_package("pkg", &model_dir, &[lib]),
            Some(elsewhere.clone())
        );
        assert_eq!(
            resolve_package("pkg", &model_dir, std::slice::from_ref(&elsewhere)),
            Some(elsewhere)
        );
        // an ancestor named like the package
        assert_eq!(resolve_package("a", &model_dir, &[]), Some(a));
        assert_eq!(resolve_package("missing", &model_dir, &[]), None);
        assert_eq!(resolve_package("..", &model_dir, &[]), None);
        assert_eq!(resolve_package("a/b", &model_dir, &[]), None);
    }
}

/// What the loaders' tests share: a tolerance and a folder holding one file.
#[cfg(test)]
pub(crate) mod test_support {
    use nalgebra::Vector3;
    use std::path::{Path, PathBuf};

    /// Whether `a` is `b` within 1e-9 (m, or a unit vector's components).
    pub(crate) fn near(a: &Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).norm() < 1e-9
    }

    /// A temporary folder holding the file `rel` (its folders created) with `content`, and
    /// that file's path.
    pub(crate) fn folder_with_file(rel: &Path, content: &str) -> (tempfile::TempDir, PathBuf) {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join(rel);
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(&file, content).unwrap();
        (tmp, file)
    }
}
