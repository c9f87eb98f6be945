//! The XML document as an owned element tree (with file and line of every element, for
//! errors), read with `quick-xml`.

use crate::error::ModelError;
use quick_xml::events::{BytesStart, Event};
use std::path::PathBuf;
use std::rc::Rc;

/// One element of the document, owned (includes splice trees of several files).
#[derive(Debug)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) attrs: Vec<(String, String)>,
    pub(super) children: Vec<Element>,
    pub(super) file: Rc<PathBuf>,
    pub(super) line: usize,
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

/// Parses XML text into an element tree.
pub(super) fn parse_xml(text: &str, file: &Rc<PathBuf>) -> Result<Element, ModelError> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().trim_text(true);
    let malformed = |line: usize, message: String| ModelError::Malformed {
        path: file.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    // 1-based line of a byte offset, counted incrementally (offsets only grow)
    let mut counted = (0usize, 1usize);
    let mut line_at = |offset: usize| {
        let offset = offset.min(text.len());
        if offset >= counted.0 {
            counted.1 += text.as_bytes()[counted.0..offset]
                .iter()
                .filter(|b| **b == b'\n')
                .count();
            counted.0 = offset;
        }
        counted.1
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => {
                let line = line_at(reader.error_position() as usize);
                return Err(malformed(line, e.to_string()));
            }
        };
        let end = reader.buffer_position() as usize;
        let (element, open) = match event {
            Event::Start(tag) => (tag, true),
            Event::Empty(tag) => (tag, false),
            Event::End(_) => {
                let done = stack.pop().expect("quick-xml checks end tags");
                attach(done, &mut stack, &mut root, file)?;
                continue;
            }
            Event::Eof => break,
            Event::Text(t) => {
                if stack.is_empty() && !t.iter().all(u8::is_ascii_whitespace) {
                    let line = line_at(end);
                    return Err(malformed(line, "text outside the root element".into()));
                }
                continue;
            }
            _ => continue,
        };
        // the tag starts at the last '<' before its end
        let start = text[..end].rfind('<').unwrap_or(0);
        let line = line_at(start);
        let el = element_from(&element, &reader, file, line)?;
        if open {
            stack.push(el);
        } else {
            attach(el, &mut stack, &mut root, file)?;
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

pub(super) fn element_from(
    tag: &BytesStart,
    reader: &quick_xml::Reader<&[u8]>,
    file: &Rc<PathBuf>,
    line: usize,
) -> Result<Element, ModelError> {
    let name = String::from_utf8_lossy(tag.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in tag.attributes() {
        let a = a.map_err(|e| ModelError::Malformed {
            path: file.to_path_buf(),
            message: format!("line {line}: <{name}>: {e}"),
        })?;
        let value =
            a.decode_and_unescape_value(reader.decoder())
                .map_err(|e| ModelError::Malformed {
                    path: file.to_path_buf(),
                    message: format!("line {line}: <{name}>: {e}"),
                })?;
        attrs.push((
            String::from_utf8_lossy(a.key.as_ref()).into_owned(),
            value.into_owned(),
        ));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        file: file.clone(),
        line,
    })
}

pub(super) fn attach(
    el: Element,
    stack: &mut [Element],
    root: &mut Option<Element>,
    file: &Rc<PathBuf>,
) -> Result<(), ModelError> {
    match stack.last_mut() {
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
