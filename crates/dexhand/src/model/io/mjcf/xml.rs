//! The XML document as an owned element tree (with file and line of every element, for
//! errors), read with `quick-xml`. The tree is built with an explicit stack and dropped
//! without recursion, so any nesting depth is safe; `<include>` elements are expanded while
//! reading (see [`super::include`]).

use super::include::Includes;
use crate::error::ModelError;
use crate::model::io::LineCounter;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashSet;
use std::path::PathBuf;
use std::rc::Rc;

/// One element of the document, owned (includes splice trees of several files).
pub(super) struct Element {
    pub(super) name: String,
    pub(super) attrs: Vec<(String, String)>,
    pub(super) children: Vec<Element>,
    pub(super) file: Rc<PathBuf>,
    pub(super) line: usize,
}

impl Drop for Element {
    /// Drops the subtree iteratively: the derived drop would recurse once per level.
    fn drop(&mut self) {
        let mut pending = std::mem::take(&mut self.children);
        while let Some(mut el) = pending.pop() {
            pending.append(&mut el.children);
        }
    }
}

impl Element {
    pub(super) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    pub(super) fn missing(&self, attribute: &'static str, note: &'static str) -> ModelError {
        ModelError::MissingAttribute {
            path: self.file.to_path_buf(),
            line: self.line,
            element: self.name.clone(),
            attribute,
            note,
        }
    }

    /// `error`, which names no file, located at this element (its file and line).
    pub(super) fn locate(&self, error: ModelError) -> ModelError {
        error.located(&self.file, Some(self.line))
    }

    pub(super) fn bad(
        &self,
        attribute: &'static str,
        value: &str,
        reason: impl Into<String>,
    ) -> ModelError {
        ModelError::BadAttribute {
            path: self.file.to_path_buf(),
            line: self.line,
            attribute,
            value: value.into(),
            reason: format!("{} (in <{}>)", reason.into(), self.name),
        }
    }
}

/// Parses XML text into an element tree, replacing each `<include>` by the children of the
/// included file's `<mujoco>` (read through `includes`).
pub(super) fn parse_xml(
    text: &str,
    file: &Rc<PathBuf>,
    includes: &mut Includes,
) -> Result<Element, ModelError> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().trim_text(true);
    let malformed = |line: usize, message: String| ModelError::Malformed {
        path: file.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    let mut lines = LineCounter::new(text);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let line = lines.line_at(reader.error_position() as usize);
                return Err(malformed(line, e.to_string()));
            }
        };
        let end = reader.buffer_position() as usize;
        let (element, open) = match event {
            Event::Start(tag) => (tag, true),
            Event::Empty(tag) => (tag, false),
            Event::End(_) => {
                let done = stack.pop().expect("quick-xml checks end tags");
                close(done, &mut stack, &mut root, file, includes)?;
                continue;
            }
            Event::Eof => break,
            Event::Text(t) => {
                if stack.is_empty() && !t.iter().all(u8::is_ascii_whitespace) {
                    let line = lines.line_at(end);
                    return Err(malformed(line, "text outside the root element".into()));
                }
                continue;
            }
            _ => continue,
        };
        includes.count_element(file)?;
        let line = lines.tag_line(end);
        let el = element_from(&element, &reader, file, line)?;
        if open {
            stack.push(el);
        } else {
            close(el, &mut stack, &mut root, file, includes)?;
        }
    }
    if let Some(open) = stack.last() {
        return Err(malformed(
            open.line,
            format!("<{}> is never closed", open.name),
        ));
    }
    root.ok_or_else(|| malformed(1, "no root element".into()))
}

fn element_from(
    tag: &BytesStart,
    reader: &quick_xml::Reader<&[u8]>,
    file: &Rc<PathBuf>,
    line: usize,
) -> Result<Element, ModelError> {
    let name = String::from_utf8_lossy(tag.name().as_ref()).into_owned();
    let malformed = |message: String| ModelError::Malformed {
        path: file.to_path_buf(),
        message: format!("line {line}: <{name}>: {message}"),
    };
    let mut attrs = Vec::new();
    // quick-xml's own check of repeated attributes is quadratic in their number
    for a in tag.attributes().with_checks(false) {
        let a = a.map_err(|e| malformed(e.to_string()))?;
        let value = a
            .decode_and_unescape_value(reader.decoder())
            .map_err(|e| malformed(e.to_string()))?;
        attrs.push((
            String::from_utf8_lossy(a.key.as_ref()).into_owned(),
            value.into_owned(),
        ));
    }
    if let Some(key) = repeated_key(&attrs) {
        return Err(malformed(format!("the attribute '{key}' is given twice")));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        file: file.clone(),
        line,
    })
}

/// The first attribute name given twice, in time linear in the number of attributes.
fn repeated_key(attrs: &[(String, String)]) -> Option<&str> {
    const FEW: usize = 16;
    if attrs.len() <= FEW {
        return attrs
            .iter()
            .enumerate()
            .find(|(i, (k, _))| attrs[..*i].iter().any(|(p, _)| p == k))
            .map(|(_, (k, _))| k.as_str());
    }
    let mut seen = HashSet::with_capacity(attrs.len());
    attrs
        .iter()
        .find(|(k, _)| !seen.insert(k.as_str()))
        .map(|(k, _)| k.as_str())
}

/// A finished element: an `<include>` inside another element is replaced by the included
/// children, anything else is attached to its parent (or becomes the root).
fn close(
    el: Element,
    stack: &mut [Element],
    root: &mut Option<Element>,
    file: &Rc<PathBuf>,
    includes: &mut Includes,
) -> Result<(), ModelError> {
    match stack.last_mut() {
        Some(parent) if el.name == "include" => {
            let mut children = includes.expand(&el)?;
            parent.children.append(&mut children);
        }
        Some(parent) => parent.children.push(el),
        None if root.is_none() => *root = Some(el),
        None => {
            return Err(ModelError::Malformed {
                path: file.to_path_buf(),
                message: format!("line {}: a second root element <{}>", el.line, el.name),
            })
        }
    }
    Ok(())
}
