//! A streaming pre-scan of URDF text with `quick-xml`, before `urdf-rs` (which parses
//! recursively) sees it: refuses a nesting deeper than [`MAX_URDF_DEPTH`], more elements than
//! [`MAX_XML_ELEMENTS`] or more `<joint>` elements than [`MAX_JOINTS`], and records, per `<joint>`, its line and whether it has a
//! `<limit>` (which `urdf-rs` does not tell: it gives a joint without one the range `[0, 0]`).

use crate::error::ModelError;
use crate::model::io::{LineCounter, MAX_JOINTS, MAX_URDF_DEPTH, MAX_XML_ELEMENTS};
use quick_xml::events::Event;
use std::path::Path;

/// One `<joint>` element of the `<robot>`, in file order (the order of `urdf_rs::Robot::joints`).
#[derive(Debug, Clone, Copy)]
pub(super) struct ScannedJoint {
    /// Line of the `<joint>` tag (1-based).
    pub(super) line: usize,
    /// It has a `<limit>` child.
    pub(super) has_limit: bool,
}

/// Scans `text` in one pass, without recursion.
pub(super) fn scan(text: &str, path: &Path) -> Result<Vec<ScannedJoint>, ModelError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut lines = LineCounter::new(text);
    let mut depth = 0usize;
    let mut elements = 0usize;
    let mut joints: Vec<ScannedJoint> = Vec::new();
    // the `<joint>` open at depth 2, if any
    let mut open_joint = false;
    loop {
        let event = reader.read_event().map_err(|e| ModelError::Malformed {
            path: path.to_path_buf(),
            message: format!(
                "line {}: {e}",
                lines.line_at(reader.error_position() as usize)
            ),
        })?;
        let (name, open) = match &event {
            Event::Start(tag) => (tag.local_name(), true),
            Event::Empty(tag) => (tag.local_name(), false),
            Event::End(_) => {
                if depth == 2 {
                    open_joint = false;
                }
                depth = depth.saturating_sub(1);
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        if elements == MAX_XML_ELEMENTS {
            return Err(ModelError::LimitExceeded {
                path: path.to_path_buf(),
                what: "number of XML elements",
                value: MAX_XML_ELEMENTS as u64 + 1,
                limit: MAX_XML_ELEMENTS as u64,
            });
        }
        elements += 1;
        let element_depth = depth + 1;
        if element_depth > MAX_URDF_DEPTH {
            return Err(ModelError::LimitExceeded {
                path: path.to_path_buf(),
                what: "XML nesting depth",
                value: element_depth as u64,
                limit: MAX_URDF_DEPTH as u64,
            });
        }
        match (element_depth, name.as_ref()) {
            (2, b"joint") => {
                if joints.len() == MAX_JOINTS {
                    return Err(ModelError::LimitExceeded {
                        path: path.to_path_buf(),
                        what: "number of <joint> elements",
                        value: MAX_JOINTS as u64 + 1,
                        limit: MAX_JOINTS as u64,
                    });
                }
                joints.push(ScannedJoint {
                    line: lines.tag_line(reader.buffer_position() as usize),
                    has_limit: false,
                });
                open_joint = open;
            }
            (3, b"limit") if open_joint => {
                if let Some(j) = joints.last_mut() {
                    j.has_limit = true;
                }
            }
            _ => {}
        }
        if open {
            depth += 1;
        }
    }
    Ok(joints)
}
