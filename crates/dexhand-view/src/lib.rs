//! dexhand-view: a local web viewer for dexhand runs.
//!
//! A run's output folder (written by `dexhand scenario run`, `dexhand run`, `dexhand demo` or
//! `dexhand control run`) holds `recording.json` ([`dexhand::record`]) and its CSV traces.
//! [`ViewServer`] serves, on 127.0.0.1 only, one page that plays the run back: the hand in
//! 3D (forward kinematics in the page, from the recorded kinematic description and joint
//! angles), fingertip targets, the object, contact-force arrows, a time slider with
//! play/pause/speed, mouse orbit/zoom/pan, and a plot of any trace with a cursor at the
//! current time. [`export_page`] writes the same page as one self-contained file.
//!
//! Given a model file ([`ModelGeometry`]: the URDF or MJCF of the recorded hand), the page
//! draws the hand's meshes and primitives on the recorded frames ([`visuals`]); without one
//! it draws a stick figure. The server answers the mesh files the model names (and nothing
//! else, [`meshes`]); the export embeds them.
//!
//! A retargeted run ([`RetargetSource`]: the JSON-lines output of `dexhand retarget`, the
//! robot model it was solved for and, optionally, the human keypoints it was solved from)
//! plays the same way: the robot hand on each frame's joint angles, the tips' targets, the
//! human hand beside it ([`human`]), and the joint angles, tip errors and solve times as
//! traces ([`retarget_run`]). [`ViewSource`] names either kind.
//!
//! The page is dexhand's own HTML, CSS and JavaScript (`assets/`) rendering with three.js,
//! vendored as pinned files (`assets/vendor/three`, bundled by [`vendor`]); everything is
//! embedded in the binary and the page loads nothing from the network (its content security
//! policy allows connections to the viewer's own server only, and none for an export).
#![warn(missing_docs)]

pub mod csv;
pub mod export;
pub mod http;
pub mod human;
pub mod meshes;
pub mod page;
pub mod retarget_file;
pub mod retarget_run;
pub mod run_folder;
pub mod server;
pub mod source;
pub mod vendor;
pub mod visuals;

pub use export::{export_page, export_page_with, export_source, Exported, EXPORT_FILE};
pub use page::{render_page, PageKind};
pub use retarget_run::RetargetSource;
pub use run_folder::{ViewerData, TRACE_POINTS};
pub use server::ViewServer;
pub use source::ViewSource;
pub use visuals::ModelGeometry;

use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong when viewing a run folder.
#[derive(Debug, Error)]
pub enum ViewError {
    /// The path is not a folder.
    #[error("{dir} is not a folder")]
    NoFolder {
        /// The path given.
        dir: PathBuf,
    },
    /// The folder has no recording.
    #[error("{} is not a dexhand run folder (it has no recording.json){}", .dir.display(), runs_hint(.runs_inside))]
    NotARun {
        /// The folder given.
        dir: PathBuf,
        /// Run folders found below it.
        runs_inside: Vec<PathBuf>,
    },
    /// The recording is unreadable or inconsistent.
    #[error("{path}")]
    Recording {
        /// The file.
        path: PathBuf,
        /// Cause (boxed: it carries a model error).
        source: Box<dexhand::record::RecordError>,
    },
    /// A trace file the recording names is missing.
    #[error("{file} is missing (the recording names it as a trace file)")]
    MissingTrace {
        /// The file.
        file: PathBuf,
    },
    /// A trace file is malformed.
    #[error("{file}, line {line}: {message}")]
    Trace {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A line of a retargeted run's file is malformed or does not fit the model.
    #[error("{file}, line {line}: {}", field_message(.field, .message))]
    Line {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The field (`q.FFJ3`, `tips[2].target`, `keypoints`; empty: the whole line).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A retargeted run's file has no frame to show.
    #[error("{file} has {reason}")]
    NoFrames {
        /// The file.
        file: PathBuf,
        /// Why: no lines, or no frame with joint angles.
        reason: &'static str,
    },
    /// The keypoints file and the output file have different numbers of frames.
    #[error(
        "{keypoints} has {keypoint_frames} frames and {output} has {frames}; the keypoints \
         must be the run's input (frames are matched by index)"
    )]
    FrameCount {
        /// The keypoints file.
        keypoints: PathBuf,
        /// Its frames.
        keypoint_frames: usize,
        /// The output file.
        output: PathBuf,
        /// Its frames.
        frames: usize,
    },
    /// A file of the run folder resolves (through a symbolic link) to a place outside it.
    #[error(
        "{file} links to a place outside the run folder; dexhand view reads only files inside it"
    )]
    Outside {
        /// The file, as named in the folder.
        file: PathBuf,
    },
    /// The model file's visual geometry could not be read.
    #[error("the model file: {0}")]
    Visuals(dexhand::model::VisualError),
    /// A file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The page's data could not be serialised.
    #[error("json: {0}")]
    Json(serde_json::Error),
    /// The exported page could not be written.
    #[error("writing the page: {0}")]
    Write(dexhand_report::ReportError),
    /// The port is taken.
    #[error("port {port} on 127.0.0.1 is in use (choose another with --port, or --port 0 for any free port)")]
    PortInUse {
        /// The port asked for.
        port: u16,
    },
    /// The socket could not be bound.
    #[error("cannot listen on 127.0.0.1:{port}")]
    Bind {
        /// The port asked for.
        port: u16,
        /// Cause.
        source: std::io::Error,
    },
}

impl ViewError {
    /// What failed, for an HTTP error body: the kind of failure and the file's name in the
    /// run folder, never a file's content or a full path (the terminal gets the full error).
    pub fn public_message(&self) -> String {
        let name = |p: &std::path::Path| {
            p.file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        match self {
            Self::NoFolder { .. } => "the run folder is not there any more".into(),
            Self::NotARun { .. } => "the folder has no recording.json".into(),
            Self::Recording { .. } => "recording.json is malformed or inconsistent".into(),
            Self::MissingTrace { file } => format!("the trace file {} is missing", name(file)),
            Self::Trace { file, line, .. } => {
                format!("the trace file {} is malformed (line {line})", name(file))
            }
            Self::Outside { file } => format!(
                "{} links outside the run folder (links out of it are not followed)",
                name(file)
            ),
            Self::Io { path, .. } => format!("{} cannot be read", name(path)),
            Self::Line { file, line, .. } => {
                format!("{} is malformed (line {line})", name(file))
            }
            Self::NoFrames { file, reason } => format!("{} has {reason}", name(file)),
            Self::FrameCount { keypoints, .. } => {
                format!(
                    "{} has another number of frames than the run",
                    name(keypoints)
                )
            }
            _ => "the page could not be built".into(),
        }
    }

    /// The HTTP status of this error in the server: 403 for a link out of the folder, 500
    /// otherwise.
    pub fn http_status(&self) -> u16 {
        match self {
            Self::Outside { .. } => 403,
            _ => 500,
        }
    }
}

/// "`field` message", or the message alone for the whole line.
fn field_message(field: &str, message: &str) -> String {
    if field.is_empty() {
        message.to_string()
    } else {
        format!("`{field}` {message}")
    }
}

fn runs_hint(runs: &[PathBuf]) -> String {
    if runs.is_empty() {
        "; record a run with `dexhand scenario run NAME`, `dexhand run NAME`, `dexhand control run NAME` or `dexhand demo`".to_string()
    } else {
        let list: Vec<String> = runs.iter().map(|p| p.display().to_string()).collect();
        format!("; run folders inside it: {}", list.join(", "))
    }
}
