//! Structure-aware edits of XML (URDF, MJCF): a tolerant scanner finds the elements and
//! attributes of a text (broken by earlier edits or not), and the edits delete, duplicate,
//! swap, nest, rename and re-value them.

use super::text::splice;
use std::ops::Range;

/// One element of a scanned text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// The tag name.
    pub name: Range<usize>,
    /// From `<` of the start tag to after `>` of the end tag (or of `/>`).
    pub whole: Range<usize>,
    /// After `>` of the start tag to `<` of the end tag (empty for `<x/>`).
    pub inner: Range<usize>,
    /// The attributes of the start tag.
    pub attrs: Vec<Attr>,
    /// Nesting depth (0 for the root).
    pub depth: usize,
}

/// One attribute of a start tag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attr {
    /// The attribute name.
    pub name: Range<usize>,
    /// The value, inside the quotes.
    pub value: Range<usize>,
    /// From the space before the name to after the closing quote.
    pub whole: Range<usize>,
}

/// The elements of `text` in document order. Comments, processing instructions, CDATA and
/// declarations are skipped; an unmatched end tag closes nothing; elements still open at the
/// end extend to it.
pub fn scan(text: &[u8]) -> Vec<Element> {
    let mut out: Vec<Element> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    let mut i = 0;
    let find = |from: usize, pat: &[u8]| -> Option<usize> {
        text.get(from..)?
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p)
    };
    while let Some(lt) = find(i, b"<") {
        let rest = &text[lt..];
        let skip_to = |pat: &[u8]| find(lt, pat).map(|p| p + pat.len()).unwrap_or(text.len());
        // comments, CDATA, processing instructions and declarations, to their end
        let skipped: [(&[u8], &[u8]); 4] = [
            (b"<!--", b"-->"),
            (b"<![CDATA[", b"]]>"),
            (b"<?", b"?>"),
            (b"<!", b">"),
        ];
        if let Some((_, close)) = skipped.iter().find(|(open, _)| rest.starts_with(open)) {
            i = skip_to(close);
            continue;
        }
        if rest.starts_with(b"</") {
            let gt = find(lt, b">").unwrap_or(text.len());
            let name = trim(text, lt + 2..gt.max(lt + 2));
            if let Some(pos) = open
                .iter()
                .rposition(|&e| text[out[e].name.clone()] == text[name.clone()])
            {
                for &e in &open[pos + 1..] {
                    out[e].whole.end = lt;
                    out[e].inner.end = lt;
                }
                let e = open[pos];
                out[e].inner.end = lt;
                out[e].whole.end = (gt + 1).min(text.len());
                open.truncate(pos);
            }
            i = gt + 1;
            continue;
        }
        // a start tag
        let mut j = lt + 1;
        while j < text.len() && !is_space(text[j]) && text[j] != b'>' && text[j] != b'/' {
            j += 1;
        }
        let name = lt + 1..j;
        let mut attrs = Vec::new();
        let mut self_closing = false;
        let mut end = text.len();
        while j < text.len() {
            let ws = j;
            while j < text.len() && is_space(text[j]) {
                j += 1;
            }
            match text.get(j) {
                None => break,
                Some(b'>') => {
                    end = j + 1;
                    break;
                }
                Some(b'/') if text.get(j + 1) == Some(&b'>') => {
                    self_closing = true;
                    end = j + 2;
                    break;
                }
                _ => {}
            }
            let an = j;
            while j < text.len() && !is_space(text[j]) && !b"=>/".contains(&text[j]) {
                j += 1;
            }
            let an = an..j;
            while j < text.len() && is_space(text[j]) {
                j += 1;
            }
            if text.get(j) != Some(&b'=') {
                if an.is_empty() {
                    j += 1;
                }
                continue;
            }
            j += 1;
            while j < text.len() && is_space(text[j]) {
                j += 1;
            }
            match text.get(j) {
                Some(&q) if q == b'"' || q == b'\'' => {
                    let close = find(j + 1, &[q]).unwrap_or(text.len());
                    attrs.push(Attr {
                        name: an,
                        value: j + 1..close,
                        whole: ws..(close + 1).min(text.len()),
                    });
                    j = close + 1;
                }
                _ => continue,
            }
        }
        if name.is_empty() {
            i = lt + 1;
            continue;
        }
        let depth = open.len();
        out.push(Element {
            name,
            whole: lt..end,
            inner: end..end,
            attrs,
            depth,
        });
        if !self_closing {
            open.push(out.len() - 1);
        }
        i = end.max(lt + 1);
    }
    for &e in &open {
        out[e].whole.end = text.len();
        out[e].inner.end = text.len();
    }
    out
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r')
}

fn trim(text: &[u8], mut r: Range<usize>) -> Range<usize> {
    while r.start < r.end && is_space(text[r.start]) {
        r.start += 1;
    }
    while r.end > r.start && is_space(text[r.end - 1]) {
        r.end -= 1;
    }
    r
}

/// The elements below the root (the ones edits act on), or all if there is only a root.
fn inner_elements(els: &[Element]) -> Vec<&Element> {
    let inner: Vec<&Element> = els.iter().filter(|e| e.depth > 0).collect();
    if inner.is_empty() {
        els.iter().collect()
    } else {
        inner
    }
}

fn pick_element(text: &[u8], pick: u32) -> Option<Element> {
    let els = scan(text);
    let inner = inner_elements(&els);
    (!inner.is_empty()).then(|| inner[pick as usize % inner.len()].clone())
}

/// Deletes element `pick`.
pub fn delete_element(text: &[u8], pick: u32) -> Vec<u8> {
    match pick_element(text, pick) {
        Some(e) => splice(text, e.whole, b""),
        None => text.to_vec(),
    }
}

/// Repeats element `pick` `times` more times after itself.
pub fn duplicate_element(text: &[u8], pick: u32, times: u32) -> Vec<u8> {
    match pick_element(text, pick) {
        Some(e) => {
            let copy = text[e.whole.clone()].repeat(times as usize);
            splice(text, e.whole.end..e.whole.end, &copy)
        }
        None => text.to_vec(),
    }
}

/// Swaps elements `a` and `b` if neither contains the other.
pub fn swap_elements(text: &[u8], a: u32, b: u32) -> Vec<u8> {
    let els = scan(text);
    let inner = inner_elements(&els);
    if inner.len() < 2 {
        return text.to_vec();
    }
    let (mut x, mut y) = (
        inner[a as usize % inner.len()].whole.clone(),
        inner[b as usize % inner.len()].whole.clone(),
    );
    if x.start > y.start {
        std::mem::swap(&mut x, &mut y);
    }
    if x.end > y.start {
        return text.to_vec();
    }
    let mut out = Vec::with_capacity(text.len());
    out.extend_from_slice(&text[..x.start]);
    out.extend_from_slice(&text[y.clone()]);
    out.extend_from_slice(&text[x.end..y.start]);
    out.extend_from_slice(&text[x]);
    out.extend_from_slice(&text[y.end..]);
    out
}

/// Moves element `pick` to the start of the content of element `into` (if that is not inside
/// it): a `<joint>` moved into a `<link>`, a `<body>` into a `<geom>`.
pub fn move_element(text: &[u8], pick: u32, into: u32) -> Vec<u8> {
    let els = scan(text);
    let inner = inner_elements(&els);
    if inner.len() < 2 {
        return text.to_vec();
    }
    let m = inner[pick as usize % inner.len()].whole.clone();
    let target = inner[into as usize % inner.len()];
    let at = target.inner.start;
    if at >= m.start && at <= m.end {
        return text.to_vec();
    }
    let piece = text[m.clone()].to_vec();
    let removed = splice(text, m.clone(), b"");
    let at = if at > m.end { at - m.len() } else { at };
    if target.whole.end == target.inner.end && target.inner.is_empty() {
        // a self-closing target: nothing can go inside; put it after
        let end = target.whole.end;
        let end = if end > m.end { end - m.len() } else { end };
        return splice(&removed, end..end, &piece);
    }
    splice(&removed, at..at, &piece)
}

/// Gives element `pick` the tag name `name` (start and end tag).
pub fn rename_element(text: &[u8], pick: u32, name: &str) -> Vec<u8> {
    let Some(e) = pick_element(text, pick) else {
        return text.to_vec();
    };
    let old = text[e.name.clone()].to_vec();
    let mut out = text.to_vec();
    // the end tag first (it comes later)
    let end_tag = [b"</".as_slice(), &old, b">"].concat();
    if e.whole.end >= end_tag.len() && text[e.whole.end - end_tag.len()..e.whole.end] == end_tag[..]
    {
        let r = e.whole.end - end_tag.len() + 2..e.whole.end - 1;
        out = splice(&out, r, name.as_bytes());
    }
    splice(&out, e.name, name.as_bytes())
}

/// Wraps element `pick` in `depth` nested `<tag ATTRS>` elements.
pub fn nest_element(text: &[u8], pick: u32, depth: u32, tag: &str, attrs: &str) -> Vec<u8> {
    let Some(e) = pick_element(text, pick) else {
        return text.to_vec();
    };
    let open = format!("<{tag}{attrs}>");
    let close = format!("</{tag}>");
    let d = depth as usize;
    let mut piece = Vec::with_capacity(d * (open.len() + close.len()) + e.whole.len());
    piece.extend_from_slice(&open.as_bytes().repeat(d));
    piece.extend_from_slice(&text[e.whole.clone()]);
    piece.extend_from_slice(&close.as_bytes().repeat(d));
    splice(text, e.whole, &piece)
}

fn all_attrs(text: &[u8]) -> Vec<Attr> {
    scan(text).into_iter().flat_map(|e| e.attrs).collect()
}

/// Deletes attribute `pick`.
pub fn delete_attribute(text: &[u8], pick: u32) -> Vec<u8> {
    let attrs = all_attrs(text);
    if attrs.is_empty() {
        return text.to_vec();
    }
    let a = &attrs[pick as usize % attrs.len()];
    splice(text, a.whole.clone(), b"")
}

/// Repeats attribute `pick` in its tag (an XML error a parser must report).
pub fn duplicate_attribute(text: &[u8], pick: u32) -> Vec<u8> {
    let attrs = all_attrs(text);
    if attrs.is_empty() {
        return text.to_vec();
    }
    let a = &attrs[pick as usize % attrs.len()];
    let copy = text[a.whole.clone()].to_vec();
    splice(text, a.whole.end..a.whole.end, &copy)
}

/// Sets the value of attribute `pick` to `value` (quotes in `value` are kept as they are).
pub fn set_attribute(text: &[u8], pick: u32, value: &[u8]) -> Vec<u8> {
    let attrs = all_attrs(text);
    if attrs.is_empty() {
        return text.to_vec();
    }
    let a = &attrs[pick as usize % attrs.len()];
    splice(text, a.value.clone(), value)
}

/// Sets attribute `pick` to the value of attribute `from` (a name where a name is expected:
/// a parent that is its own child, a mimic of itself, a class of another element).
pub fn copy_attribute(text: &[u8], pick: u32, from: u32) -> Vec<u8> {
    let attrs = all_attrs(text);
    if attrs.is_empty() {
        return text.to_vec();
    }
    let src = text[attrs[from as usize % attrs.len()].value.clone()].to_vec();
    set_attribute(text, pick, &src)
}

/// Inserts `piece` at the start of the content of the first element named `parent` (or of
/// the root), or before the end if `at_end`.
pub fn insert_into(text: &[u8], parent: &str, piece: &[u8], at_end: bool) -> Vec<u8> {
    let els = scan(text);
    let target = els
        .iter()
        .find(|e| &text[e.name.clone()] == parent.as_bytes())
        .or_else(|| els.first());
    match target {
        Some(e) if !(e.inner.is_empty() && e.whole.end == e.inner.end) => {
            let at = if at_end { e.inner.end } else { e.inner.start };
            splice(text, at..at, piece)
        }
        _ => [text, piece].concat(),
    }
}

/// The value of the first attribute `attr` of an element named `element`.
pub fn first_value(text: &[u8], element: &str, attr: &str) -> Option<String> {
    scan(text)
        .into_iter()
        .filter(|e| &text[e.name.clone()] == element.as_bytes())
        .flat_map(|e| e.attrs)
        .find(|a| &text[a.name.clone()] == attr.as_bytes())
        .map(|a| String::from_utf8_lossy(&text[a.value]).into_owned())
}
