//! Model loaders. Each produces a [`crate::model::HandBuilder`]; `build()` checks the result.
//!
//! **Bounded work.** Every loader reads any input in time and memory linear in its size and
//! refuses, with a typed error naming the input, what exceeds these caps:
//!
//! | cap | value | error |
//! |---|---|---|
//! | model file size (each file; MJCF: the main file and its includes together) | [`MAX_FILE_BYTES`] = 64 MiB | [`ModelError::LimitExceeded`] |
//! | XML elements (MJCF: of the main file and its includes together) | [`MAX_XML_ELEMENTS`] = 1,000,000 | [`ModelError::LimitExceeded`] |
//! | URDF XML nesting depth (`urdf-rs` parses recursively) | [`MAX_URDF_DEPTH`] = 128 | [`ModelError::LimitExceeded`] |
//! | URDF `<joint>` elements (moving and fixed) | [`MAX_JOINTS`] = 100,000 | [`ModelError::LimitExceeded`] |
//! | MJCF `<include>` depth (an include inside an include ...) | [`MAX_INCLUDE_DEPTH`] = 32 | [`ModelError::LimitExceeded`] |
//! | MJCF `<include>` elements in all | [`MAX_INCLUDES`] = 1,000 | [`ModelError::LimitExceeded`] |
//! | moving joints of the model | [`MAX_JOINTS`] = 100,000 | [`ModelError::ModelTooLarge`] |
//! | fingertips of the model | [`MAX_TIPS`] = 10,000 | [`ModelError::ModelTooLarge`] |
//! | fingertips x joints (the size of the stacked Jacobian, and of the support lists) | [`MAX_TIP_JOINT_PAIRS`] = 4,000,000 | [`ModelError::ModelTooLarge`] |
//! | length of a placement's translation (joint, tip, base; URDF `origin`, MJCF `pos`, DH `a`, `d`) | [`MAX_LENGTH`] = 1e3 m | [`ModelError::ValueOutOfBounds`] |
//! | joint limits, DH angles, mimic multipliers and offsets | [`MAX_COORDINATE`] = 1e3 (rad or m) | [`ModelError::ValueOutOfBounds`] |
//! | worst-case distance of a fingertip from the origin (translation lengths and prismatic travel along its chain, summed) | [`MAX_REACH`] = 1e3 m | [`ModelError::ValueOutOfBounds`] |
//!
//! The MJCF element tree is built, walked and dropped without recursion, so its nesting
//! depth is bounded only by the file size. The reach bound keeps the forward kinematics of
//! every accepted model finite and every fingertip position a valid IK target (whose
//! coordinates are bounded by the same 1e3 m).
//!
//! **Errors name their input once.** The file loaders (`load_urdf`, `load_mjcf`,
//! `load_dh_file`) wrap every error whose message names no file (a duplicate or unknown name,
//! a link graph that is not a tree, an empty model, the builder's checks) in
//! [`ModelError::InFile`] with the file, and with the line where the MJCF element is known;
//! an error that names its file already is passed on as it is.
//! [`ModelError::without_file`] gives the error inside, to match on.

pub mod dh;
pub mod mjcf;
pub mod urdf;

pub use crate::model::builder::{
    MAX_COORDINATE, MAX_JOINTS, MAX_LENGTH, MAX_REACH, MAX_TIPS, MAX_TIP_JOINT_PAIRS,
};

use crate::error::ModelError;
use std::io::Read;
use std::path::Path;

/// Largest model file read, in bytes (64 MiB); for MJCF, of the main file and its includes
/// together.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Most XML elements of a model (for MJCF, of the main file and its includes together): an
/// element costs far more memory parsed than its few bytes of text.
pub const MAX_XML_ELEMENTS: usize = 1_000_000;

/// Deepest element nesting of a URDF file (the `<robot>` element is at depth 1).
pub const MAX_URDF_DEPTH: usize = 128;

/// Deepest chain of MJCF includes (the main file includes at depth 1).
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Most `<include>` elements expanded for one MJCF model, counted over all files.
pub const MAX_INCLUDES: usize = 1_000;

/// Reads a model file as text, when it fits in [`MAX_FILE_BYTES`] together with the `already`
/// bytes read for the same model (an MJCF file's includes): the size is checked before
/// reading, and again while reading for a file that grows or has no size (a pipe).
///
/// # Errors
/// [`ModelError::Io`] naming the file, [`ModelError::LimitExceeded`] for a file too large.
pub(crate) fn read_model_file(path: &Path, already: u64) -> Result<String, ModelError> {
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    let budget = MAX_FILE_BYTES.saturating_sub(already);
    let too_large = |size: u64| ModelError::LimitExceeded {
        path: path.to_path_buf(),
        what: if already == 0 {
            "file size in bytes"
        } else {
            "size in bytes of the model's files (the main file and its includes)"
        },
        value: already + size,
        limit: MAX_FILE_BYTES,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    if size > budget {
        return Err(too_large(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(budget + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > budget {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text: {e}"),
        ))
    })
}

/// Refuses in-memory model text longer than [`MAX_FILE_BYTES`].
pub(crate) fn check_text_size(text: &str, path: &Path) -> Result<(), ModelError> {
    let size = text.len() as u64;
    if size > MAX_FILE_BYTES {
        return Err(ModelError::LimitExceeded {
            path: path.to_path_buf(),
            what: "text size in bytes",
            value: size,
            limit: MAX_FILE_BYTES,
        });
    }
    Ok(())
}

/// The 1-based line of a byte offset of a text, counted incrementally: offsets asked for in
/// increasing order cost one pass over the text in all.
pub(crate) struct LineCounter<'a> {
    text: &'a [u8],
    offset: usize,
    line: usize,
}

impl<'a> LineCounter<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Self {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    /// The line of `offset` (an offset before the last one asked gives that one's line).
    pub(crate) fn line_at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        if offset > self.offset {
            self.line += self.text[self.offset..offset]
                .iter()
                .filter(|b| **b == b'\n')
                .count();
            self.offset = offset;
        }
        self.line
    }

    /// The line where the tag that ends at `end` starts (at the last `<` before `end`).
    pub(crate) fn tag_line(&mut self, end: usize) -> usize {
        let end = end.min(self.text.len());
        let start = self.text[..end]
            .iter()
            .rposition(|b| *b == b'<')
            .unwrap_or(0);
        self.line_at(start)
    }
}

impl ModelError {
    /// Whether the message names a file already (the error carries its path).
    fn names_file(&self) -> bool {
        matches!(
            self,
            Self::Io { .. }
                | Self::Malformed { .. }
                | Self::MissingAttribute { .. }
                | Self::BadAttribute { .. }
                | Self::UnknownFormat { .. }
                | Self::LimitExceeded { .. }
                | Self::MissingElement { .. }
                | Self::InFile { .. }
                | Self::BadSpec { .. }
        )
    }

    /// This error with the file it comes from, when its message names no file (else it is
    /// returned unchanged, so a file is named once): how the loaders name their input.
    #[must_use]
    pub fn in_file(self, path: &Path) -> Self {
        self.located(path, None)
    }

    /// As [`ModelError::in_file`], with the line when known.
    #[must_use]
    pub(crate) fn located(self, path: &Path, line: Option<usize>) -> Self {
        if self.names_file() {
            self
        } else {
            Self::InFile {
                path: path.to_path_buf(),
                line,
                error: Box::new(self),
            }
        }
    }

    /// The error without its file: the wrapped error of a [`ModelError::InFile`], else this
    /// one (for matching on what is wrong).
    pub fn without_file(&self) -> &Self {
        match self {
            Self::InFile { error, .. } => error,
            other => other,
        }
    }
}
