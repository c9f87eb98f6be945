//! A JSON tree that keeps what `serde_json::Value` cannot: keys given twice, numbers as
//! written (`1e999`, `NaN`), and its own order; and the edits on it.

/// A JSON value as text.
#[derive(Debug, Clone, PartialEq)]
pub enum Json {
    /// A number or literal, written as is (`1e308`, `NaN`, `true`, `null`).
    Raw(String),
    /// A string (escaped when written).
    Str(String),
    /// An array.
    Arr(Vec<Json>),
    /// An object; keys may repeat.
    Obj(Vec<(String, Json)>),
}

/// Values an edit puts in place of a node: wrong types, wrong lengths, names.
pub const VALUES: &[&str] = &[
    "null",
    "true",
    "\"1\"",
    "[]",
    "{}",
    "[1, 2]",
    "[1, 2, 3, 4]",
    "[[0, 0, 0]]",
    "[\"0\", 0, 0]",
    "[0, 0, null]",
    "\"fftip\"",
    "{\"position\": [0, 0, 0]}",
    "{\"position\": [0.03, -0.01, 0.4], \"direction\": [0, 0, 0]}",
    "{\"position\": [0.03, -0.01, 0.4], \"orientation\": [0, 0, 0, 0]}",
    "{\"position\": [0.03, -0.01, 0.4], \"orientation\": [1, 0, 0, 0], \"direction\": [0, 0, 1]}",
    "{\"position\": [0.03, -0.01, 0.4], \"axis\": [0, 0, 1]}",
    "{\"position\": [0.03, -0.01, 0.4], \"weight\": -1}",
    "{\"position\": [0.03, -0.01, 0.4], \"weight\": 0}",
    "{\"position\": [0.03, -0.01, 0.4], \"extra\": 1}",
    "\"\"",
    "\"\\u0000\"",
];

/// Keys an edit renames a member to: tip and joint names of the built-in hand (and near
/// misses), and the keys of the problem format.
pub const KEYS: &[&str] = &[
    "fftip",
    "mftip",
    "rftip",
    "lftip",
    "thtip",
    "FFTIP",
    "fftip ",
    "",
    "nope",
    "targets",
    "q0",
    "position",
    "orientation",
    "direction",
    "axis",
    "weight",
    "FFJ3",
    "WRJ1",
    "THJ5",
    "ffj3",
    "rh_FFJ3",
    "\u{0}",
    "🤖",
];

impl Json {
    /// The JSON text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.write(&mut s);
        s
    }

    fn write(&self, s: &mut String) {
        match self {
            Json::Raw(r) => s.push_str(r),
            Json::Str(t) => s.push_str(&serde_json::to_string(t).unwrap_or_default()),
            Json::Arr(a) => {
                s.push('[');
                for (i, v) in a.iter().enumerate() {
                    if i > 0 {
                        s.push_str(", ");
                    }
                    v.write(s);
                }
                s.push(']');
            }
            Json::Obj(o) => {
                s.push('{');
                for (i, (k, v)) in o.iter().enumerate() {
                    if i > 0 {
                        s.push_str(", ");
                    }
                    s.push_str(&serde_json::to_string(k).unwrap_or_default());
                    s.push_str(": ");
                    v.write(s);
                }
                s.push('}');
            }
        }
    }

    /// A number.
    pub fn num(x: f64) -> Json {
        Json::Raw(format!("{x:?}"))
    }

    /// An array of numbers.
    pub fn nums(xs: &[f64]) -> Json {
        Json::Arr(xs.iter().map(|&x| Json::num(x)).collect())
    }

    /// The number of nodes (preorder count, the root included).
    pub fn count(&self) -> usize {
        1 + match self {
            Json::Arr(a) => a.iter().map(Json::count).sum(),
            Json::Obj(o) => o.iter().map(|(_, v)| v.count()).sum(),
            _ => 0,
        }
    }
}

/// What an edit does to the node it picks.
#[derive(Debug, Clone, Copy)]
pub enum JsonEdit<'a> {
    /// Replaces the node by this (raw) text.
    Set(&'a str),
    /// Removes it from its parent.
    Delete,
    /// Repeats it in its parent (a member: its key given twice).
    Duplicate,
    /// Renames it, if it is an object member.
    Rename(&'a str),
    /// Wraps it in this many arrays (as text).
    Nest(usize),
}

/// Applies `edit` to node `pick` (preorder, modulo the count; the root is node 0 and is only
/// replaced or nested, not deleted).
pub fn apply(root: &mut Json, pick: u32, edit: JsonEdit) {
    let n = root.count();
    let target = pick as usize % n;
    if target == 0 {
        match edit {
            JsonEdit::Set(t) => *root = Json::Raw(t.to_string()),
            JsonEdit::Nest(d) => nest(root, d),
            _ => {}
        }
        return;
    }
    let mut counter = 0;
    edit_child(root, target, &mut counter, edit);
}

/// Wraps `v` in `depth` arrays, as text: a tree that deep would overflow the stack of the
/// recursive functions here.
fn nest(v: &mut Json, depth: usize) {
    let text = v.to_text();
    let mut s = String::with_capacity(text.len() + 2 * depth);
    s.push_str(&"[".repeat(depth));
    s.push_str(&text);
    s.push_str(&"]".repeat(depth));
    *v = Json::Raw(s);
}

/// Walks the children of `v` (whose own preorder index is `*counter`); returns true when the
/// edit was applied.
fn edit_child(v: &mut Json, target: usize, counter: &mut usize, edit: JsonEdit) -> bool {
    let len = match v {
        Json::Arr(a) => a.len(),
        Json::Obj(o) => o.len(),
        _ => return false,
    };
    for i in 0..len {
        *counter += 1;
        if *counter == target {
            match v {
                Json::Arr(a) => apply_at_array(a, i, edit),
                Json::Obj(o) => apply_at_object(o, i, edit),
                _ => {}
            }
            return true;
        }
        let child = match v {
            Json::Arr(a) => &mut a[i],
            Json::Obj(o) => &mut o[i].1,
            _ => unreachable!(),
        };
        if edit_child(child, target, counter, edit) {
            return true;
        }
    }
    false
}

fn apply_at_array(a: &mut Vec<Json>, i: usize, edit: JsonEdit) {
    match edit {
        JsonEdit::Set(t) => a[i] = Json::Raw(t.to_string()),
        JsonEdit::Delete => {
            a.remove(i);
        }
        JsonEdit::Duplicate => {
            let c = a[i].clone();
            a.insert(i + 1, c);
        }
        JsonEdit::Rename(_) => {}
        JsonEdit::Nest(d) => nest(&mut a[i], d),
    }
}

fn apply_at_object(o: &mut Vec<(String, Json)>, i: usize, edit: JsonEdit) {
    match edit {
        JsonEdit::Set(t) => o[i].1 = Json::Raw(t.to_string()),
        JsonEdit::Delete => {
            o.remove(i);
        }
        JsonEdit::Duplicate => {
            let c = o[i].clone();
            o.insert(i + 1, c);
        }
        JsonEdit::Rename(k) => o[i].0 = k.to_string(),
        JsonEdit::Nest(d) => nest(&mut o[i].1, d),
    }
}
