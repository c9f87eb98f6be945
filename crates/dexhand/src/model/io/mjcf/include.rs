//! `<include file>`: replaced by the children of the included file's `<mujoco>`, the path
//! relative to the directory of the main file. Expanded while the XML is read, within the caps
//! [`MAX_INCLUDE_DEPTH`] (one include inside another ...), [`MAX_INCLUDES`] (over all files)
//! and [`MAX_FILE_BYTES`] (the main file and every included one together), so an include bomb
//! (a file including the next one twice, many levels deep) stops early with a named error.

use super::xml::{parse_xml, Element};
use crate::error::ModelError;
use crate::model::io::{
    read_model_file, MAX_FILE_BYTES, MAX_INCLUDES, MAX_INCLUDE_DEPTH, MAX_XML_ELEMENTS,
};
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The state of reading one model: the include expansion and the count of elements read.
pub(super) struct Includes {
    /// Directory the include paths are relative to (the main file's).
    base_dir: PathBuf,
    /// The file being read and the files including it, the main file first.
    chain: Vec<PathBuf>,
    /// Includes expanded so far.
    count: usize,
    /// Bytes read so far (the main file and the included ones).
    bytes: u64,
    /// Elements read so far, in all files.
    elements: usize,
}

impl Includes {
    /// The state before reading the main file `main` of `bytes` bytes.
    pub(super) fn new(main: &Path, bytes: u64) -> Self {
        Self {
            base_dir: main.parent().map(Path::to_path_buf).unwrap_or_default(),
            chain: vec![main.to_path_buf()],
            count: 0,
            bytes,
            elements: 0,
        }
    }

    /// Counts one more element of `file`, refusing more than [`MAX_XML_ELEMENTS`] in all.
    pub(super) fn count_element(&mut self, file: &Path) -> Result<(), ModelError> {
        if self.elements == MAX_XML_ELEMENTS {
            return Err(ModelError::LimitExceeded {
                path: file.to_path_buf(),
                what: "number of XML elements",
                value: MAX_XML_ELEMENTS as u64 + 1,
                limit: MAX_XML_ELEMENTS as u64,
            });
        }
        self.elements += 1;
        Ok(())
    }

    /// The children of the `<mujoco>` of the file that `include` names, read with their own
    /// includes expanded.
    pub(super) fn expand(&mut self, include: &Element) -> Result<Vec<Element>, ModelError> {
        let name = include
            .attr("file")
            .ok_or_else(|| include.missing("file", ""))?;
        let path = self.base_dir.join(name);
        if self.chain.contains(&path) {
            let cycle: Vec<String> = self
                .chain
                .iter()
                .skip_while(|p| **p != path)
                .chain([&path])
                .map(|p| p.display().to_string())
                .collect();
            return Err(include.bad(
                "file",
                name,
                format!("the file includes itself ({})", cycle.join(" -> ")),
            ));
        }
        let limit = |what, value: usize, limit: usize| ModelError::LimitExceeded {
            path: path.clone(),
            what,
            value: value as u64,
            limit: limit as u64,
        };
        let depth = self.chain.len();
        if depth > MAX_INCLUDE_DEPTH {
            return Err(limit("include depth", depth, MAX_INCLUDE_DEPTH));
        }
        if self.count == MAX_INCLUDES {
            return Err(limit("number of includes", MAX_INCLUDES + 1, MAX_INCLUDES));
        }
        self.count += 1;
        let text = read_model_file(&path, self.bytes)?;
        self.bytes += text.len() as u64;
        let file = Rc::new(path.clone());
        self.chain.push(path);
        let included = parse_xml(&text, &file, self);
        let path = self.chain.pop().expect("pushed above");
        let mut included = included?;
        if included.name != "mujoco" {
            return Err(ModelError::Malformed {
                path,
                message: format!(
                    "an included file's root must be <mujoco>, not <{}>",
                    included.name
                ),
            });
        }
        debug_assert!(self.bytes <= MAX_FILE_BYTES);
        Ok(std::mem::take(&mut included.children))
    }
}
