//! MJCF (MuJoCo XML) loader: the subset robot hands use, parsed with `quick-xml` into one
//! [`HandBuilder`].
//!
//! Read:
//! - `<include file>` anywhere: replaced by the children of the included file's `<mujoco>`
//!   element; the path is relative to the directory of the main file (MuJoCo's rule);
//! - `<compiler angle="degree|radian" eulerseq="xyz" autolimits>`: MuJoCo's defaults (degrees,
//!   `xyz`, autolimits on). Angles in degrees are `euler`, `axisangle`, and a hinge's `range`
//!   and `ref`; quaternions and slide ranges are never converted;
//! - `<default>` classes, nested (a class inherits its parent's `joint` and `site` defaults),
//!   the top-level one being `main`; an element takes its own `class`, else the nearest
//!   enclosing `childclass` (of a `<body>` or `<frame>`, the element's own body included),
//!   else `main`;
//! - the `<worldbody>` tree: `<body>` and `<frame>` poses from `pos` and one of `quat`
//!   (`w x y z`, normalised), `axisangle`, `euler` (per `eulerseq`: lower case about the moving
//!   axes, upper case about the fixed ones), `xyaxes`, `zaxis`;
//! - `<joint>` of type `hinge` (the default) or `slide` with `axis` (default `0 0 1`), `pos`
//!   (a point of the axis in the body frame), `range`, `limited` and `ref`. A body's joints act
//!   in file order, each about its own anchor, as in `mj_kinematics`:
//!   `X_body(q) = X_body0 T(p_1) R(a_1, q_1 - ref_1) T(-p_1) T(p_2) ...`. A hinge without limits
//!   gets `[-pi, pi]` (one turn, as for a URDF continuous joint); a slide needs a range.
//!   `ball`, `free` and `<freejoint>` are refused ([`ModelError::UnsupportedJoint`]);
//! - `<site>`: fingertips (see below);
//! - couplings: a `<tendon><fixed>` over two joints, one the parent of the other, with equal
//!   positive coefficients (the Shadow Hand's `J0 = J1 + J2`, one motor) is
//!   [`crate::model::Coupling::Underactuated`] with the child as the distal joint; an
//!   `<equality><joint joint1 joint2 polycoef="c0 c1 0 0 0">` is
//!   [`crate::model::Coupling::Mimic`] `q1 = c1 q2 + c0`. Other tendons are transmissions,
//!   not kinematic relations, and are not read; so are equalities with a nonlinear
//!   polynomial or without `joint2`.
//!
//! Everything else (geoms, inertials, assets, actuators, sensors...) does not change the
//! kinematics and is skipped.
//!
//! **Fingertips.** By default: every named `<site>` carried by a *finger-end* joint (a moving
//! joint with no moving descendant), named after the site; a finger-end joint that carries no
//! site gives one tip at the frame of its deepest body, named after that body. Sites on the
//! palm (the Menagerie's `grasp_site`) are not tips. [`MjcfOptions::tips`] names the tips
//! instead, each as a site or body plus an offset in its frame, which is how a model without
//! fingertip sites (the Menagerie Shadow Hand) gets its real fingertips:
//! `right_hand.xml#fftip=rh_ffdistal@0,0,0.026;...` (see [`MjcfOptions::parse`]).
//!
//! Every number must be finite; every joint needs a name (dexhand addresses joints by name).

use crate::error::ModelError;
use crate::model::builder::{HandBuilder, JointSpec, TipSpec};
use crate::model::HandModel;
use nalgebra::{
    IsometryMatrix3, Matrix3, Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// A fingertip chosen by the caller: a site's or body's frame moved by `offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfTip {
    /// Tip name in the model (e.g. `fftip`).
    pub name: String,
    /// A `<site>` name, or else a `<body>` name.
    pub frame: String,
    /// Offset of the tip in that frame (m); the tip keeps the frame's orientation.
    pub offset: Vector3<f64>,
}

/// Options of the MJCF loader.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MjcfOptions {
    /// The fingertips; `None`: the default rule of the module doc.
    pub tips: Option<Vec<MjcfTip>>,
}

impl MjcfOptions {
    /// Parses the tip list of a model specification, `NAME=FRAME[@x,y,z];...` (offsets in m),
    /// e.g. `fftip=rh_ffdistal@0,0,0.026;thtip=rh_thdistal@0,0,0.0275`.
    ///
    /// # Errors
    /// [`ModelError::Malformed`] naming the entry (`path` only names the model in it).
    pub fn parse(text: &str, path: &Path) -> Result<Self, ModelError> {
        let bad = |item: &str, why: &str| ModelError::Malformed {
            path: path.to_path_buf(),
            message: format!("tip '{item}': {why} (expected NAME=SITE_OR_BODY[@x,y,z])"),
        };
        let mut tips = Vec::new();
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, rest) = item.split_once('=').ok_or_else(|| bad(item, "no '='"))?;
            let (frame, offset) = match rest.split_once('@') {
                None => (rest, Vector3::zeros()),
                Some((f, o)) => {
                    let v: Vec<f64> = o
                        .split(',')
                        .map(|x| x.trim().parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(item, &format!("offset: {e}")))?;
                    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                        return Err(bad(item, "the offset needs 3 finite numbers"));
                    }
                    (f, Vector3::new(v[0], v[1], v[2]))
                }
            };
            let (name, frame) = (name.trim(), frame.trim());
            if name.is_empty() || frame.is_empty() {
                return Err(bad(item, "empty name"));
            }
            tips.push(MjcfTip {
                name: name.to_string(),
                frame: frame.to_string(),
                offset,
            });
        }
        if tips.is_empty() {
            return Err(bad(text, "no tip given"));
        }
        Ok(Self { tips: Some(tips) })
    }
}

/// Reads an MJCF file (and its includes) and builds the model.
///
/// # Errors
/// [`ModelError::Io`] for an unreadable file or include (naming it),
/// [`ModelError::Malformed`] for invalid XML or a root that is not `<mujoco>`,
/// [`ModelError::MissingAttribute`], [`ModelError::BadAttribute`] (bad numbers, counts or
/// words), [`ModelError::UnsupportedJoint`], [`ModelError::UnknownName`] (a class, tendon
/// joint or tip frame that does not exist), and the checks of [`HandBuilder::build`].
pub fn load_mjcf(path: &Path, options: &MjcfOptions) -> Result<HandModel, ModelError> {
    let text = read(path)?;
    parse_mjcf_str(&text, path, options)?.build()
}

/// Parses MJCF text into a builder; `path` names the source in errors and locates includes
/// (relative to its directory).
///
/// # Errors
/// As [`load_mjcf`].
pub fn parse_mjcf_str(
    text: &str,
    path: &Path,
    options: &MjcfOptions,
) -> Result<HandBuilder, ModelError> {
    let file = Rc::new(path.to_path_buf());
    let mut root = parse_xml(text, &file)?;
    if root.name != "mujoco" {
        return Err(ModelError::Malformed {
            path: path.to_path_buf(),
            message: format!("the root element is <{}>, not <mujoco>", root.name),
        });
    }
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut stack = vec![path.to_path_buf()];
    expand_includes(&mut root, &base_dir, &mut stack)?;

    let compiler = Compiler::read(&root)?;
    let mut classes = HashMap::new();
    for d in root.children.iter().filter(|c| c.name == "default") {
        read_defaults(d, &ClassDefaults::default(), true, &mut classes)?;
    }
    let mut walker = Walker {
        compiler,
        classes,
        joints: Vec::new(),
        has_moving_child: Vec::new(),
        bodies: Vec::new(),
        sites: Vec::new(),
    };
    for w in root.children.iter().filter(|c| c.name == "worldbody") {
        walker.walk(w, None, IsometryMatrix3::identity(), None)?;
    }

    let name = root
        .attr("model")
        .map(str::to_string)
        .or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "mjcf".into());
    let mut builder = HandBuilder::new(name);
    let joint_name = |j: Option<usize>| j.map(|j| walker.joints[j].name.clone());
    for j in &walker.joints {
        builder = builder.joint(j.clone());
    }
    for tip in walker.tips(options)? {
        builder = builder.tip(TipSpec {
            name: tip.0,
            parent: joint_name(tip.1),
            offset: tip.2,
        });
    }
    builder = read_couplings(&root, &walker, builder)?;
    Ok(builder)
}

fn read(path: &Path) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })
}

// ---------------------------------------------------------------------------------------
// the XML tree

/// One element of the document, owned (includes splice trees of several files).
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
    file: Rc<PathBuf>,
    line: usize,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn missing(&self, attribute: &'static str, note: &'static str) -> ModelError {
        ModelError::MissingAttribute {
            path: self.file.to_path_buf(),
            line: self.line,
            element: self.name.clone(),
            attribute,
            note,
        }
    }

    fn bad(&self, attribute: &'static str, value: &str, reason: impl Into<String>) -> ModelError {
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
fn parse_xml(text: &str, file: &Rc<PathBuf>) -> Result<Element, ModelError> {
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

fn element_from(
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

fn attach(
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

/// Replaces every `<include file>` by the children of the included `<mujoco>`.
fn expand_includes(
    el: &mut Element,
    base_dir: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<(), ModelError> {
    let children = std::mem::take(&mut el.children);
    let mut out = Vec::with_capacity(children.len());
    for mut child in children {
        if child.name != "include" {
            expand_includes(&mut child, base_dir, stack)?;
            out.push(child);
            continue;
        }
        let name = child
            .attr("file")
            .ok_or_else(|| child.missing("file", ""))?;
        let path = base_dir.join(name);
        if stack.contains(&path) || stack.len() > 32 {
            return Err(child.bad("file", name, "the file includes itself"));
        }
        let text = read(&path)?;
        let file = Rc::new(path.clone());
        let mut included = parse_xml(&text, &file)?;
        if included.name != "mujoco" {
            return Err(ModelError::Malformed {
                path,
                message: format!(
                    "an included file's root must be <mujoco>, not <{}>",
                    included.name
                ),
            });
        }
        stack.push(path);
        expand_includes(&mut included, base_dir, stack)?;
        stack.pop();
        out.extend(included.children);
    }
    el.children = out;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// numbers, words and poses

/// The `n` whitespace-separated finite numbers of attribute `key`.
fn numbers<const N: usize>(
    el: &Element,
    key: &'static str,
    value: &str,
) -> Result<[f64; N], ModelError> {
    let mut out = [0.0; N];
    let mut count = 0;
    for word in value.split_whitespace() {
        let x: f64 = word
            .parse()
            .map_err(|_| el.bad(key, value, format!("'{word}' is not a number")))?;
        if !x.is_finite() {
            return Err(el.bad(key, value, format!("{word} is not finite")));
        }
        if count < N {
            out[count] = x;
        }
        count += 1;
    }
    if count != N {
        return Err(el.bad(key, value, format!("expected {N} numbers, got {count}")));
    }
    Ok(out)
}

/// The compiler settings that change how numbers are read.
#[derive(Debug, Clone, Copy)]
struct Compiler {
    /// Angles in degrees (MuJoCo's default) or radians.
    degrees: bool,
    /// The Euler sequence (`xyz` by default).
    eulerseq: [u8; 3],
    /// A joint with a `range` and `limited="auto"` is limited.
    autolimits: bool,
}

impl Compiler {
    fn read(root: &Element) -> Result<Self, ModelError> {
        let mut c = Self {
            degrees: true,
            eulerseq: *b"xyz",
            autolimits: true,
        };
        for el in root.children.iter().filter(|e| e.name == "compiler") {
            if let Some(v) = el.attr("angle") {
                c.degrees = match v {
                    "degree" => true,
                    "radian" => false,
                    _ => return Err(el.bad("angle", v, "expected 'degree' or 'radian'")),
                };
            }
            if let Some(v) = el.attr("eulerseq") {
                let b = v.as_bytes();
                if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                    return Err(el.bad("eulerseq", v, "expected 3 letters of x, y, z, X, Y, Z"));
                }
                c.eulerseq = [b[0], b[1], b[2]];
            }
            if let Some(v) = el.attr("autolimits") {
                c.autolimits = boolean(el, "autolimits", v)?;
            }
        }
        Ok(c)
    }

    fn angle(&self, x: f64) -> f64 {
        if self.degrees {
            x.to_radians()
        } else {
            x
        }
    }
}

fn boolean(el: &Element, key: &'static str, v: &str) -> Result<bool, ModelError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(el.bad(key, v, "expected 'true' or 'false'")),
    }
}

/// Attribute lookup: the element's own value, else its default class's.
struct Attrs<'a> {
    el: &'a Element,
    class: &'a [(String, String)],
}

impl<'a> Attrs<'a> {
    fn get(&self, key: &str) -> Option<&'a str> {
        self.el.attr(key).or_else(|| {
            self.class
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
        })
    }
}

const ORIENTATIONS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

/// The frame of a `<body>`, `<frame>`, `<site>` (`pos` and one orientation attribute).
fn pose(a: &Attrs, c: &Compiler) -> Result<IsometryMatrix3<f64>, ModelError> {
    let el = a.el;
    let pos = match a.get("pos") {
        Some(v) => Vector3::from(numbers::<3>(el, "pos", v)?),
        None => Vector3::zeros(),
    };
    // the element's own orientation wins over its class's
    let own: Vec<&str> = ORIENTATIONS
        .iter()
        .copied()
        .filter(|k| el.attr(k).is_some())
        .collect();
    if own.len() > 1 {
        return Err(el.bad(
            own[1],
            el.attr(own[1]).unwrap_or_default(),
            format!("more than one orientation ({})", own.join(", ")),
        ));
    }
    let key = own
        .first()
        .copied()
        .or_else(|| ORIENTATIONS.iter().copied().find(|k| a.get(k).is_some()));
    let rotation = match key {
        None => Rotation3::identity(),
        Some(key) => {
            let v = a.get(key).unwrap_or_default();
            orientation(el, key, v, c)?
        }
    };
    Ok(IsometryMatrix3::from_parts(
        Translation3::from(pos),
        rotation,
    ))
}

fn orientation(
    el: &Element,
    key: &'static str,
    v: &str,
    c: &Compiler,
) -> Result<Rotation3<f64>, ModelError> {
    Ok(match key {
        "quat" => {
            let [w, x, y, z] = numbers::<4>(el, key, v)?;
            let q = Quaternion::new(w, x, y, z);
            if !(q.norm() > 1e-12) {
                return Err(el.bad(key, v, "a zero quaternion is no rotation"));
            }
            UnitQuaternion::from_quaternion(q).to_rotation_matrix()
        }
        "axisangle" => {
            let [x, y, z, angle] = numbers::<4>(el, key, v)?;
            let axis = Vector3::new(x, y, z);
            if !(axis.norm() > 1e-12) {
                return Err(el.bad(key, v, "the axis is zero"));
            }
            Rotation3::from_axis_angle(&Unit::new_normalize(axis), c.angle(angle))
        }
        "euler" => {
            let angles = numbers::<3>(el, key, v)?;
            let mut r = Rotation3::identity();
            for (k, axis) in c.eulerseq.iter().enumerate() {
                let unit = match axis.to_ascii_lowercase() {
                    b'x' => Vector3::x_axis(),
                    b'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                let step = Rotation3::from_axis_angle(&unit, c.angle(angles[k]));
                // lower case: about the moving axes (post-multiply); upper: the fixed ones
                r = if axis.is_ascii_lowercase() {
                    r * step
                } else {
                    step * r
                };
            }
            r
        }
        "xyaxes" => {
            let [x1, x2, x3, y1, y2, y3] = numbers::<6>(el, key, v)?;
            let x = Vector3::new(x1, x2, x3);
            let y = Vector3::new(y1, y2, y3);
            let xn = x.norm();
            if !(xn > 1e-12) {
                return Err(el.bad(key, v, "the x axis is zero"));
            }
            let x = x / xn;
            let y = y - x * x.dot(&y);
            let yn = y.norm();
            if !(yn > 1e-12) {
                return Err(el.bad(key, v, "the y axis is parallel to the x axis"));
            }
            let y = y / yn;
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, x.cross(&y)]))
        }
        _ => {
            // zaxis: the smallest rotation taking z to the given axis
            let z = Vector3::from(numbers::<3>(el, key, v)?);
            let zn = z.norm();
            if !(zn > 1e-12) {
                return Err(el.bad(key, v, "the axis is zero"));
            }
            Rotation3::rotation_between(&Vector3::z(), &(z / zn)).unwrap_or_else(|| {
                Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            })
        }
    })
}

// ---------------------------------------------------------------------------------------
// default classes

/// The merged defaults of one class (its ancestors' values overridden by its own).
#[derive(Debug, Clone, Default)]
struct ClassDefaults {
    joint: Vec<(String, String)>,
    site: Vec<(String, String)>,
}

fn merge(into: &mut Vec<(String, String)>, from: &[(String, String)]) {
    for (k, v) in from {
        match into.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.clone(),
            None => into.push((k.clone(), v.clone())),
        }
    }
}

fn read_defaults(
    el: &Element,
    parent: &ClassDefaults,
    top: bool,
    classes: &mut HashMap<String, ClassDefaults>,
) -> Result<(), ModelError> {
    let name = match el.attr("class") {
        Some(n) => n.to_string(),
        None if top => "main".to_string(),
        None => return Err(el.missing("class", " (a nested default class needs a name)")),
    };
    let mut merged = parent.clone();
    for child in &el.children {
        match child.name.as_str() {
            "joint" => merge(&mut merged.joint, &child.attrs),
            "site" => merge(&mut merged.site, &child.attrs),
            _ => {}
        }
    }
    for child in el.children.iter().filter(|c| c.name == "default") {
        read_defaults(child, &merged, false, classes)?;
    }
    if classes.insert(name.clone(), merged).is_some() {
        return Err(ModelError::DuplicateName {
            what: "default class",
            name,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// the body tree

struct BodyRecord {
    name: Option<String>,
    /// The nearest moving joint at or above the body.
    joint: Option<usize>,
    /// The body frame in that joint's moving frame.
    frame: IsometryMatrix3<f64>,
}

struct SiteRecord {
    name: String,
    joint: Option<usize>,
    frame: IsometryMatrix3<f64>,
}

struct Walker {
    compiler: Compiler,
    classes: HashMap<String, ClassDefaults>,
    joints: Vec<JointSpec>,
    has_moving_child: Vec<bool>,
    bodies: Vec<BodyRecord>,
    sites: Vec<SiteRecord>,
}

impl Walker {
    /// The defaults an element uses: its `class`, else the enclosing `childclass`, else main.
    fn class_of(
        &self,
        el: &Element,
        childclass: Option<&str>,
    ) -> Result<&ClassDefaults, ModelError> {
        static EMPTY: ClassDefaults = ClassDefaults {
            joint: Vec::new(),
            site: Vec::new(),
        };
        match el.attr("class").or(childclass) {
            Some(name) => self
                .classes
                .get(name)
                .ok_or_else(|| ModelError::UnknownName {
                    what: "default class",
                    name: name.to_string(),
                }),
            None => Ok(self.classes.get("main").unwrap_or(&EMPTY)),
        }
    }

    /// Walks the children of `el` (the world body, a body or a frame); `acc` is the frame of
    /// `el` in the moving frame of `joint`. A body's own joints are read by the caller.
    fn walk(
        &mut self,
        el: &Element,
        joint: Option<usize>,
        acc: IsometryMatrix3<f64>,
        childclass: Option<&str>,
    ) -> Result<(), ModelError> {
        let in_body = el.name == "body";
        for child in &el.children {
            match child.name.as_str() {
                "body" => {
                    let cc = child.attr("childclass").or(childclass);
                    if let Some(name) = cc {
                        if !self.classes.contains_key(name) {
                            return Err(ModelError::UnknownName {
                                what: "default class",
                                name: name.to_string(),
                            });
                        }
                    }
                    let own = Attrs {
                        el: child,
                        class: &[],
                    };
                    let mut frame = acc * pose(&own, &self.compiler)?;
                    let mut parent = joint;
                    for j in &child.children {
                        match j.name.as_str() {
                            "joint" => {
                                let (spec, anchor) = self.joint(j, cc, parent, frame)?;
                                if let Some(p) = parent {
                                    self.has_moving_child[p] = true;
                                }
                                self.joints.push(spec);
                                self.has_moving_child.push(false);
                                parent = Some(self.joints.len() - 1);
                                frame = IsometryMatrix3::from_parts(
                                    Translation3::from(-anchor),
                                    Rotation3::identity(),
                                );
                            }
                            "freejoint" => {
                                return Err(ModelError::UnsupportedJoint {
                                    joint: j.attr("name").unwrap_or("(unnamed)").to_string(),
                                    kind: "free".into(),
                                })
                            }
                            _ => {}
                        }
                    }
                    self.bodies.push(BodyRecord {
                        name: child.attr("name").map(str::to_string),
                        joint: parent,
                        frame,
                    });
                    self.walk(child, parent, frame, cc)?;
                }
                "frame" => {
                    let cc = child.attr("childclass").or(childclass);
                    let own = Attrs {
                        el: child,
                        class: &[],
                    };
                    let frame = acc * pose(&own, &self.compiler)?;
                    self.walk(child, joint, frame, cc)?;
                }
                "joint" | "freejoint" if !in_body => {
                    return Err(ModelError::Malformed {
                        path: child.file.to_path_buf(),
                        message: format!(
                            "line {}: a <{}> must be a child of a <body>, not of <{}>",
                            child.line, child.name, el.name
                        ),
                    })
                }
                "site" => {
                    let class = &self.class_of(child, childclass)?.site;
                    let a = Attrs { el: child, class };
                    let frame = acc * pose(&a, &self.compiler)?;
                    // an unnamed site cannot be targeted by name
                    if let Some(name) = child.attr("name") {
                        self.sites.push(SiteRecord {
                            name: name.to_string(),
                            joint,
                            frame,
                        });
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// One `<joint>` of a body whose frame (before this joint) is `frame` in the moving frame
    /// of `parent`: the joint spec and its anchor `pos` in the body frame.
    fn joint(
        &self,
        el: &Element,
        childclass: Option<&str>,
        parent: Option<usize>,
        frame: IsometryMatrix3<f64>,
    ) -> Result<(JointSpec, Vector3<f64>), ModelError> {
        let class = &self.class_of(el, childclass)?.joint;
        let a = Attrs { el, class };
        let name = el
            .attr("name")
            .ok_or_else(|| el.missing("name", " (dexhand addresses joints by name)"))?;
        let kind = a.get("type").unwrap_or("hinge");
        let revolute = match kind {
            "hinge" => true,
            "slide" => false,
            "ball" | "free" => {
                return Err(ModelError::UnsupportedJoint {
                    joint: name.to_string(),
                    kind: kind.to_string(),
                })
            }
            _ => {
                return Err(el.bad(
                    "type",
                    kind,
                    "unknown joint type (MJCF has hinge, slide, ball, free)",
                ))
            }
        };
        let vec3 = |key: &'static str, default: Vector3<f64>| -> Result<Vector3<f64>, ModelError> {
            match a.get(key) {
                Some(v) => Ok(Vector3::from(numbers::<3>(el, key, v)?)),
                None => Ok(default),
            }
        };
        let axis = vec3("axis", Vector3::z())?;
        let anchor = vec3("pos", Vector3::zeros())?;
        let angle = |x: f64| {
            if revolute {
                self.compiler.angle(x)
            } else {
                x
            }
        };
        let reference = match a.get("ref") {
            Some(v) => angle(numbers::<1>(el, "ref", v)?[0]),
            None => 0.0,
        };
        let range = match a.get("range") {
            Some(v) => {
                let [lo, hi] = numbers::<2>(el, "range", v)?;
                Some((angle(lo), angle(hi)))
            }
            None => None,
        };
        let limited = match a.get("limited").unwrap_or("auto") {
            "auto" => self.compiler.autolimits && range.is_some(),
            other => boolean(el, "limited", other)?,
        };
        let (lower, upper) = match (limited, range) {
            (true, Some(r)) => r,
            (true, None) => return Err(el.missing("range", " (limited=\"true\")")),
            (false, _) if revolute => (-std::f64::consts::PI, std::f64::consts::PI),
            (false, _) => {
                return Err(el.missing("range", " (dexhand needs finite limits for a slide joint)"))
            }
        };
        // q = 0 of dexhand is q = 0 of MuJoCo: the body frame is at q = ref, so move back
        let shift = if axis.norm() > 0.0 {
            let unit = Unit::new_normalize(axis);
            if revolute {
                IsometryMatrix3::from_parts(
                    Translation3::identity(),
                    Rotation3::from_axis_angle(&unit, -reference),
                )
            } else {
                IsometryMatrix3::from_parts(
                    Translation3::from(-reference * unit.into_inner()),
                    Rotation3::identity(),
                )
            }
        } else {
            IsometryMatrix3::identity()
        };
        let placement = frame
            * IsometryMatrix3::from_parts(Translation3::from(anchor), Rotation3::identity())
            * shift;
        Ok((
            JointSpec {
                name: name.to_string(),
                parent: parent.map(|p| self.joints[p].name.clone()),
                placement,
                revolute,
                axis,
                lower,
                upper,
            },
            anchor,
        ))
    }

    /// `(name, parent joint, offset)` of every fingertip.
    #[allow(clippy::type_complexity)]
    fn tips(
        &self,
        options: &MjcfOptions,
    ) -> Result<Vec<(String, Option<usize>, IsometryMatrix3<f64>)>, ModelError> {
        if let Some(tips) = &options.tips {
            return tips
                .iter()
                .map(|t| {
                    let (joint, frame) =
                        if let Some(s) = self.sites.iter().find(|s| s.name == t.frame) {
                            (s.joint, s.frame)
                        } else if let Some(b) = self
                            .bodies
                            .iter()
                            .find(|b| b.name.as_deref() == Some(t.frame.as_str()))
                        {
                            (b.joint, b.frame)
                        } else {
                            return Err(ModelError::UnknownName {
                                what: "tip site or body",
                                name: t.frame.clone(),
                            });
                        };
                    let offset = frame * Translation3::from(t.offset);
                    Ok((t.name.clone(), joint, offset))
                })
                .collect();
        }
        let mut out = Vec::new();
        for j in 0..self.joints.len() {
            if self.has_moving_child[j] {
                continue;
            }
            let before = out.len();
            for s in self.sites.iter().filter(|s| s.joint == Some(j)) {
                out.push((s.name.clone(), Some(j), s.frame));
            }
            if out.len() == before {
                if let Some(b) = self.bodies.iter().rev().find(|b| b.joint == Some(j)) {
                    let name = b
                        .name
                        .clone()
                        .unwrap_or_else(|| format!("{}_end", self.joints[j].name));
                    out.push((name, Some(j), b.frame));
                }
            }
        }
        Ok(out)
    }
}

// ---------------------------------------------------------------------------------------
// couplings

fn read_couplings(
    root: &Element,
    walker: &Walker,
    mut builder: HandBuilder,
) -> Result<HandBuilder, ModelError> {
    let index = |name: &str, what: &'static str| -> Result<usize, ModelError> {
        walker
            .joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| ModelError::UnknownName {
                what,
                name: name.to_string(),
            })
    };
    for section in root.children.iter().filter(|c| c.name == "tendon") {
        for fixed in section.children.iter().filter(|c| c.name == "fixed") {
            let mut terms = Vec::new();
            for j in fixed.children.iter().filter(|c| c.name == "joint") {
                let name = j.attr("joint").ok_or_else(|| j.missing("joint", ""))?;
                let coef = j.attr("coef").ok_or_else(|| j.missing("coef", ""))?;
                let coef = numbers::<1>(j, "coef", coef)?[0];
                terms.push((index(name, "tendon joint")?, coef));
            }
            if let [(a, ca), (b, cb)] = terms[..] {
                let is_child_of = |child: usize, parent: usize| {
                    walker.joints[child].parent.as_deref()
                        == Some(walker.joints[parent].name.as_str())
                };
                let (distal, middle) = if is_child_of(a, b) {
                    (a, b)
                } else if is_child_of(b, a) {
                    (b, a)
                } else {
                    continue;
                };
                if ca == cb && ca > 0.0 {
                    builder = builder
                        .underactuated(&walker.joints[distal].name, &walker.joints[middle].name);
                }
            }
        }
    }
    for section in root.children.iter().filter(|c| c.name == "equality") {
        for eq in section.children.iter().filter(|c| c.name == "joint") {
            let j1 = eq.attr("joint1").ok_or_else(|| eq.missing("joint1", ""))?;
            let Some(j2) = eq.attr("joint2") else {
                continue;
            };
            let (i1, i2) = (index(j1, "equality joint")?, index(j2, "equality joint")?);
            let poly = match eq.attr("polycoef") {
                Some(v) => numbers::<5>(eq, "polycoef", v)?,
                None => [0.0, 1.0, 0.0, 0.0, 0.0],
            };
            if poly[2..].iter().all(|c| *c == 0.0) {
                builder = builder.mimic(
                    &walker.joints[i1].name,
                    &walker.joints[i2].name,
                    poly[1],
                    poly[0],
                );
            }
        }
    }
    Ok(builder)
}
