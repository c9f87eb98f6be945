//! MJCF visual geoms: the subset of MuJoCo's XML that robot hands use (written for the
//! MuJoCo Menagerie hands, kept general). Read:
//! - `<include file>` (relative to the main file's folder);
//! - `<compiler angle eulerseq meshdir assetdir>`;
//! - `<default>` classes, nested, with their `geom`, `mesh` and `joint` defaults (the
//!   top-level one is `main`); an element takes its own `class`, else the nearest enclosing
//!   `childclass`, else `main` (a `<mesh>` asset: its own `class`, else `main`);
//! - `<body>` and `<frame>` poses (`pos` and one of `quat`, `axisangle`, `euler`, `xyaxes`,
//!   `zaxis`);
//! - `<joint>` (hinge or slide: `axis`, `pos`, `ref`; at `q = 0` a body is moved by `-ref`
//!   from its written pose, as in `mj_kinematics`);
//! - `<geom>` of type `sphere`, `capsule`, `cylinder`, `ellipsoid`, `box` (`size` or
//!   `fromto`) or `mesh`, with `pos` and an orientation, `material`, `rgba` and `group`;
//! - `<mesh name file scale>` assets (the name defaults to the file's stem; files under
//!   `meshdir`, else `assetdir`, relative to the main file) and `<material name rgba>`.
//!
//! A geom is *visual* when its group is 0, 1 or 2, the groups MuJoCo's viewer shows by
//! default (the Menagerie puts its collision geoms in group 3). A mesh geom is drawn at its
//! written pose: MuJoCo re-centres mesh vertices but moves the geom frame by the same amount,
//! so the written pose places the file's vertices. Not read: `plane`, `hfield` and `sdf`
//! geoms, textures, `<replicate>`, `<attach>`, mesh `refpos`/`refquat`.
//!
//! The numbers, poses and default classes are read as [`crate::model::io::mjcf`] reads them
//! for the kinematics (that loader keeps its reader private; the two could share one).

use super::{
    finite, normalise, read, MeshResolver, Visual, VisualError, VisualJoint, VisualModel,
    VisualOptions, VisualShape,
};
use nalgebra::{
    IsometryMatrix3, Matrix3, Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// the element tree

/// One XML element, owned (includes splice several files into one tree).
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

fn element_from(tag: &BytesStart, reader: &quick_xml::Reader<&[u8]>) -> Result<Element, String> {
    let mut attrs = Vec::new();
    for a in tag.attributes() {
        let a = a.map_err(|e| e.to_string())?;
        let value = a
            .decode_and_unescape_value(reader.decoder())
            .map_err(|e| e.to_string())?;
        attrs.push((
            String::from_utf8_lossy(a.key.as_ref()).into_owned(),
            value.into_owned(),
        ));
    }
    Ok(Element {
        name: String::from_utf8_lossy(tag.name().as_ref()).into_owned(),
        attrs,
        children: Vec::new(),
    })
}

fn parse_xml(text: &str, path: &Path) -> Result<Element, VisualError> {
    let malformed = |message: String| VisualError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    let mut attach = |el: Element, stack: &mut Vec<Element>| match stack.last_mut() {
        Some(parent) => {
            parent.children.push(el);
            Ok(())
        }
        None if root.is_none() => {
            root = Some(el);
            Ok(())
        }
        None => Err(malformed(format!("a second root element <{}>", el.name))),
    };
    loop {
        let event = reader
            .read_event()
            .map_err(|e| malformed(format!("at byte {}: {e}", reader.error_position())))?;
        match event {
            Event::Start(tag) => stack.push(element_from(&tag, &reader).map_err(malformed)?),
            Event::Empty(tag) => {
                let el = element_from(&tag, &reader).map_err(malformed)?;
                attach(el, &mut stack)?;
            }
            Event::End(_) => {
                let el = stack.pop().expect("quick-xml checks end tags");
                attach(el, &mut stack)?;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(malformed(format!("<{}> is never closed", open.name)));
    }
    root.ok_or_else(|| malformed("no root element".into()))
}

/// Replaces each `<include file>` by the children of the included `<mujoco>`.
fn expand_includes(el: &mut Element, dir: &Path, depth: usize) -> Result<(), VisualError> {
    let children = std::mem::take(&mut el.children);
    for mut child in children {
        if child.name != "include" {
            expand_includes(&mut child, dir, depth)?;
            el.children.push(child);
            continue;
        }
        let path = dir.join(child.attr("file").unwrap_or_default());
        if depth > 16 {
            return Err(VisualError::Malformed {
                path,
                message: "includes nest more than 16 deep (does a file include itself?)".into(),
            });
        }
        let mut included = parse_xml(&read(&path)?, &path)?;
        if included.name != "mujoco" {
            return Err(VisualError::Malformed {
                path,
                message: format!("the root is <{}>, not <mujoco>", included.name),
            });
        }
        expand_includes(&mut included, dir, depth + 1)?;
        el.children.extend(included.children);
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// numbers, poses, classes

/// Reads MJCF attributes: an element's own value, else its default class's.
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

/// The MJCF reading context: angle units, Euler sequence, the default classes, materials and
/// mesh assets, and the file (for errors).
struct Mjcf<'p> {
    path: &'p Path,
    degrees: bool,
    eulerseq: [u8; 3],
    classes: HashMap<String, ClassDefaults>,
    materials: HashMap<String, [f64; 4]>,
    meshes: HashMap<String, Option<(PathBuf, [f64; 3])>>,
}

/// The merged defaults of one class.
#[derive(Debug, Clone, Default)]
struct ClassDefaults {
    geom: Vec<(String, String)>,
    mesh: Vec<(String, String)>,
    joint: Vec<(String, String)>,
}

fn merge(into: &mut Vec<(String, String)>, from: &[(String, String)]) {
    for (k, v) in from {
        match into.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.clone(),
            None => into.push((k.clone(), v.clone())),
        }
    }
}

const ORIENTATIONS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

impl Mjcf<'_> {
    fn bad(&self, el: &Element, key: &str, message: impl std::fmt::Display) -> VisualError {
        VisualError::Malformed {
            path: self.path.to_path_buf(),
            message: format!(
                "<{}{}> attribute `{key}`: {message}",
                el.name,
                el.attr("name")
                    .map(|n| format!(" name=\"{n}\""))
                    .unwrap_or_default()
            ),
        }
    }

    /// The finite numbers of attribute `key`, exactly `n` of them.
    fn numbers(&self, el: &Element, key: &str, v: &str, n: usize) -> Result<Vec<f64>, VisualError> {
        let out: Vec<f64> = v
            .split_whitespace()
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| self.bad(el, key, format!("`{v}` is not a list of numbers")))?;
        if out.len() != n || !finite(&out) {
            return Err(self.bad(el, key, format!("expected {n} finite numbers, got `{v}`")));
        }
        Ok(out)
    }

    fn vec3(&self, a: &Attrs, key: &str) -> Result<Option<Vector3<f64>>, VisualError> {
        a.get(key)
            .map(|v| {
                self.numbers(a.el, key, v, 3)
                    .map(|x| Vector3::new(x[0], x[1], x[2]))
            })
            .transpose()
    }

    fn angle(&self, x: f64) -> f64 {
        if self.degrees {
            x.to_radians()
        } else {
            x
        }
    }

    /// `pos` and the orientation (the element's own one wins over its class's).
    fn pose(&self, a: &Attrs) -> Result<IsometryMatrix3<f64>, VisualError> {
        let pos = self.vec3(a, "pos")?.unwrap_or_else(Vector3::zeros);
        let key = ORIENTATIONS
            .iter()
            .find(|k| a.el.attr(k).is_some())
            .or_else(|| ORIENTATIONS.iter().find(|k| a.get(k).is_some()));
        let rotation = match key {
            None => Rotation3::identity(),
            Some(key) => self.orientation(a.el, key, a.get(key).unwrap_or_default())?,
        };
        Ok(IsometryMatrix3::from_parts(
            Translation3::from(pos),
            rotation,
        ))
    }

    fn orientation(&self, el: &Element, key: &str, v: &str) -> Result<Rotation3<f64>, VisualError> {
        let unit = |x: Vector3<f64>, what: &str| {
            if x.norm() > 1e-12 {
                Ok(x.normalize())
            } else {
                Err(self.bad(el, key, format!("{what} is zero")))
            }
        };
        Ok(match key {
            "quat" => {
                let q = self.numbers(el, key, v, 4)?;
                let q = Quaternion::new(q[0], q[1], q[2], q[3]);
                if !(q.norm() > 1e-12) {
                    return Err(self.bad(el, key, "a zero quaternion"));
                }
                UnitQuaternion::from_quaternion(q).to_rotation_matrix()
            }
            "axisangle" => {
                let x = self.numbers(el, key, v, 4)?;
                let axis = unit(Vector3::new(x[0], x[1], x[2]), "the axis")?;
                Rotation3::from_axis_angle(&Unit::new_unchecked(axis), self.angle(x[3]))
            }
            "euler" => {
                let x = self.numbers(el, key, v, 3)?;
                let mut r = Rotation3::identity();
                for (k, c) in self.eulerseq.iter().enumerate() {
                    let axis = match c.to_ascii_lowercase() {
                        b'x' => Vector3::x_axis(),
                        b'y' => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    let step = Rotation3::from_axis_angle(&axis, self.angle(x[k]));
                    // lower case: about the moving axes; upper case: about the fixed ones
                    r = if c.is_ascii_lowercase() {
                        r * step
                    } else {
                        step * r
                    };
                }
                r
            }
            "xyaxes" => {
                let x = self.numbers(el, key, v, 6)?;
                let ex = unit(Vector3::new(x[0], x[1], x[2]), "the x axis")?;
                let y = Vector3::new(x[3], x[4], x[5]);
                let ey = unit(y - ex * ex.dot(&y), "the y axis (off x)")?;
                Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[ex, ey, ex.cross(&ey)]))
            }
            _ => {
                let x = self.numbers(el, key, v, 3)?;
                let z = unit(Vector3::new(x[0], x[1], x[2]), "the axis")?;
                Rotation3::rotation_between(&Vector3::z(), &z).unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                })
            }
        })
    }

    fn class(&self, el: &Element, childclass: Option<&str>) -> Result<&ClassDefaults, VisualError> {
        static EMPTY: ClassDefaults = ClassDefaults {
            geom: Vec::new(),
            mesh: Vec::new(),
            joint: Vec::new(),
        };
        match el.attr("class").or(childclass) {
            Some(name) => self
                .classes
                .get(name)
                .ok_or_else(|| self.bad(el, "class", format!("no default class `{name}`"))),
            None => Ok(self.classes.get("main").unwrap_or(&EMPTY)),
        }
    }
}

fn read_defaults(
    el: &Element,
    parent: &ClassDefaults,
    top: bool,
    classes: &mut HashMap<String, ClassDefaults>,
) {
    let name = match el.attr("class") {
        Some(n) => n.to_string(),
        None if top => "main".to_string(),
        None => return,
    };
    let mut merged = parent.clone();
    for c in &el.children {
        match c.name.as_str() {
            "geom" => merge(&mut merged.geom, &c.attrs),
            "mesh" => merge(&mut merged.mesh, &c.attrs),
            "joint" => merge(&mut merged.joint, &c.attrs),
            _ => {}
        }
    }
    for c in el.children.iter().filter(|c| c.name == "default") {
        read_defaults(c, &merged, false, classes);
    }
    classes.insert(name, merged);
}

// ---------------------------------------------------------------------------------------
// the model

/// Reads the visuals of MJCF text; `path` names the file and locates includes and meshes.
///
/// # Errors
/// [`VisualError::Io`] for an include that cannot be read, [`VisualError::Malformed`] for
/// invalid XML, a root that is not `<mujoco>`, a bad number or an unknown class.
pub fn parse_mjcf_visuals(
    text: &str,
    path: &Path,
    options: &VisualOptions,
) -> Result<VisualModel, VisualError> {
    let mut root = parse_xml(text, path)?;
    if root.name != "mujoco" {
        return Err(VisualError::Malformed {
            path: path.to_path_buf(),
            message: format!("the root is <{}>, not <mujoco>", root.name),
        });
    }
    let mut resolver = MeshResolver::new(path, options);
    expand_includes(&mut root, &resolver.model_dir.clone(), 0)?;
    let mut m = Mjcf {
        path,
        degrees: true,
        eulerseq: *b"xyz",
        classes: HashMap::new(),
        materials: HashMap::new(),
        meshes: HashMap::new(),
    };
    let (mut meshdir, mut assetdir) = (None, None);
    for c in root.children.iter().filter(|c| c.name == "compiler") {
        match c.attr("angle") {
            Some("radian") => m.degrees = false,
            Some("degree") => m.degrees = true,
            Some(other) => return Err(m.bad(c, "angle", format!("`{other}`"))),
            None => {}
        }
        if let Some(seq) = c.attr("eulerseq") {
            let b = seq.as_bytes();
            if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                return Err(m.bad(c, "eulerseq", format!("`{seq}`")));
            }
            m.eulerseq = [b[0], b[1], b[2]];
        }
        meshdir = c.attr("meshdir").map(PathBuf::from).or(meshdir);
        assetdir = c.attr("assetdir").map(PathBuf::from).or(assetdir);
    }
    for d in root.children.iter().filter(|c| c.name == "default") {
        read_defaults(d, &ClassDefaults::default(), true, &mut m.classes);
    }
    let mesh_dir = normalise(
        &resolver
            .model_dir
            .join(meshdir.or(assetdir).unwrap_or_default()),
    );
    resolver.add_folder(mesh_dir.clone());
    for asset in root.children.iter().filter(|c| c.name == "asset") {
        for a in &asset.children {
            match a.name.as_str() {
                "material" => {
                    if let (Some(name), Some(v)) = (a.attr("name"), a.attr("rgba")) {
                        let x = m.numbers(a, "rgba", v, 4)?;
                        m.materials
                            .insert(name.to_string(), [x[0], x[1], x[2], x[3]]);
                    }
                }
                "mesh" => {
                    let class = &m.class(a, None)?.mesh;
                    let attrs = Attrs { el: a, class };
                    let Some(file) = attrs.get("file") else {
                        continue;
                    };
                    let name = a.attr("name").map(str::to_string).unwrap_or_else(|| {
                        Path::new(file)
                            .file_stem()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_default()
                    });
                    let scale = m.vec3(&attrs, "scale")?.map_or([1.0; 3], |s| s.into());
                    let resolved = resolver
                        .resolve(file, &mesh_dir, &format!("mesh `{name}`"))
                        .map(|f| (f, scale));
                    m.meshes.insert(name, resolved);
                }
                _ => {}
            }
        }
    }
    let mut walk = Walk {
        m: &m,
        joints: Vec::new(),
        visuals: Vec::new(),
        notes: Vec::new(),
    };
    for w in root.children.iter().filter(|c| c.name == "worldbody") {
        walk.children(w, "world", IsometryMatrix3::identity(), None, None)?;
    }
    let (joints, visuals, notes) = (walk.joints, walk.visuals, walk.notes);
    resolver.notes.extend(notes);
    Ok(resolver.into_model(joints, visuals))
}

/// The walk over the body tree at `q = 0`.
struct Walk<'a, 'p> {
    m: &'a Mjcf<'p>,
    joints: Vec<VisualJoint>,
    visuals: Vec<Visual>,
    notes: Vec<String>,
}

impl Walk<'_, '_> {
    /// Reads the children of `el` (the world body, a body or a frame) whose frame is `frame`.
    fn children(
        &mut self,
        el: &Element,
        body: &str,
        frame: IsometryMatrix3<f64>,
        joint: Option<usize>,
        childclass: Option<&str>,
    ) -> Result<(), VisualError> {
        for c in &el.children {
            match c.name.as_str() {
                "body" => {
                    let cc = c.attr("childclass").or(childclass);
                    let own = Attrs { el: c, class: &[] };
                    let mut f = frame * self.m.pose(&own)?;
                    let mut j = joint;
                    for jel in c.children.iter().filter(|x| x.name == "joint") {
                        let (spec, motion) = self.joint(jel, cc, j, &f)?;
                        self.joints.push(spec);
                        j = Some(self.joints.len() - 1);
                        f *= motion;
                    }
                    let name = c.attr("name").unwrap_or("(unnamed body)");
                    self.children(c, name, f, j, cc)?;
                }
                "frame" => {
                    let cc = c.attr("childclass").or(childclass);
                    let own = Attrs { el: c, class: &[] };
                    let f = frame * self.m.pose(&own)?;
                    self.children(c, body, f, joint, cc)?;
                }
                "geom" => self.geom(c, body, &frame, joint, childclass)?,
                _ => {}
            }
        }
        Ok(())
    }

    /// A joint of the body at `frame`: its description and the body's motion at `q = 0`
    /// (`T(p) M(-ref) T(-p)`).
    fn joint(
        &self,
        el: &Element,
        childclass: Option<&str>,
        parent: Option<usize>,
        frame: &IsometryMatrix3<f64>,
    ) -> Result<(VisualJoint, IsometryMatrix3<f64>), VisualError> {
        let m = self.m;
        let class = &m.class(el, childclass)?.joint;
        let a = Attrs { el, class };
        let kind = a.get("type").unwrap_or("hinge");
        let axis = m.vec3(&a, "axis")?.unwrap_or_else(Vector3::z);
        if !(axis.norm() > 1e-12) {
            return Err(m.bad(el, "axis", "a zero axis"));
        }
        let axis = axis.normalize();
        let anchor = m.vec3(&a, "pos")?.unwrap_or_else(Vector3::zeros);
        let reference = match a.get("ref") {
            Some(v) => m.numbers(el, "ref", v, 1)?[0],
            None => 0.0,
        };
        let motion = match kind {
            "hinge" => {
                let r = Rotation3::from_axis_angle(&Unit::new_unchecked(axis), -m.angle(reference));
                IsometryMatrix3::from_parts(Translation3::from(anchor - r * anchor), r)
            }
            "slide" => IsometryMatrix3::from_parts(
                Translation3::from(-reference * axis),
                Rotation3::identity(),
            ),
            other => return Err(m.bad(el, "type", format!("`{other}` (hinge or slide)"))),
        };
        let spec = VisualJoint {
            name: el.attr("name").unwrap_or_default().to_string(),
            parent,
            origin: (frame * nalgebra::Point3::from(anchor)).coords,
            axis: frame.rotation * axis,
        };
        Ok((spec, motion))
    }

    fn geom(
        &mut self,
        el: &Element,
        body: &str,
        frame: &IsometryMatrix3<f64>,
        joint: Option<usize>,
        childclass: Option<&str>,
    ) -> Result<(), VisualError> {
        let m = self.m;
        let class = &m.class(el, childclass)?.geom;
        let a = Attrs { el, class };
        let group = match a.get("group") {
            Some(v) => m.numbers(el, "group", v, 1)?[0],
            None => 0.0,
        };
        if !(0.0..=2.0).contains(&group) {
            return Ok(());
        }
        let kind = a.get("type").unwrap_or("sphere");
        let size: Vec<f64> = match a.get("size") {
            Some(v) => {
                let n = v.split_whitespace().count().clamp(1, 3);
                m.numbers(el, "size", v, n)?
            }
            None => Vec::new(),
        };
        let s = |k: usize| size.get(k).copied().unwrap_or(0.0);
        let mut pose = m.pose(&a)?;
        let mut half_length = s(1);
        if let (Some(v), true) = (a.get("fromto"), kind != "mesh") {
            let x = m.numbers(el, "fromto", v, 6)?;
            let (p0, p1) = (
                Vector3::new(x[0], x[1], x[2]),
                Vector3::new(x[3], x[4], x[5]),
            );
            let d = p1 - p0;
            let r = Rotation3::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
                Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            pose = IsometryMatrix3::from_parts(Translation3::from((p0 + p1) / 2.0), r);
            half_length = d.norm() / 2.0;
        }
        let shape = match kind {
            "sphere" => VisualShape::Sphere { radius: s(0) },
            "capsule" => VisualShape::Capsule {
                radius: s(0),
                half_length,
            },
            "cylinder" => VisualShape::Cylinder {
                radius: s(0),
                half_length,
            },
            "ellipsoid" => VisualShape::Ellipsoid {
                radii: [s(0), s(1), s(2)],
            },
            "box" => VisualShape::Box {
                half_extents: [s(0), s(1), s(2)],
            },
            "mesh" => {
                let name = a.get("mesh").unwrap_or_default();
                match m.meshes.get(name) {
                    Some(Some((file, scale))) => VisualShape::Mesh {
                        file: file.clone(),
                        scale: *scale,
                    },
                    // the asset's file was not found (noted when the asset was read)
                    Some(None) => return Ok(()),
                    None => {
                        return Err(m.bad(el, "mesh", format!("no mesh asset `{name}`")));
                    }
                }
            }
            other => {
                self.notes
                    .push(format!("{body}: a `{other}` geom is not drawn"));
                return Ok(());
            }
        };
        let explicit = match a.get("rgba") {
            Some(v) => {
                let x = m.numbers(el, "rgba", v, 4)?;
                Some([x[0], x[1], x[2], x[3]])
            }
            None => None,
        };
        // MuJoCo: an rgba other than the default (0.5 0.5 0.5 1) wins over the material's
        let material = a.get("material").and_then(|n| m.materials.get(n).copied());
        let is_default = |c: &[f64; 4]| *c == [0.5, 0.5, 0.5, 1.0];
        let rgba = match (explicit, material) {
            (Some(c), Some(mat)) if is_default(&c) => Some(mat),
            (Some(c), _) => Some(c),
            (None, mat) => mat,
        };
        self.visuals.push(Visual {
            body: body.to_string(),
            joint,
            pose: frame * pose,
            shape,
            rgba,
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::visual::test_support::{folder_with_file, near};

    #[test]
    fn mjcf_classes_childclass_meshdir_and_groups() {
        let (tmp, _) = folder_with_file(Path::new("assets/palm.obj"), "v 0 0 0\n");
        let xml = r#"<mujoco>
          <compiler angle="radian" meshdir="assets"/>
          <default>
            <default class="hand">
              <mesh scale="0.001 0.001 0.001"/>
              <joint axis="1 0 0"/>
              <default class="visual"><geom type="mesh" material="black" group="2"/></default>
              <default class="collision"><geom group="3"/></default>
            </default>
          </default>
          <asset>
            <material name="black" rgba="0.1 0.1 0.1 1"/>
            <mesh class="hand" file="palm.obj"/>
          </asset>
          <worldbody>
            <body name="palm" childclass="hand" pos="0 0 0.1" quat="0.7071067811865476 0 0 0.7071067811865476">
              <geom class="visual" mesh="palm"/>
              <geom class="collision" type="box" size="0.01 0.01 0.01"/>
              <body name="finger" pos="0.02 0 0">
                <joint name="j" pos="0 0 0.01"/>
                <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.005" rgba="1 0 0 1"/>
              </body>
            </body>
          </worldbody>
        </mujoco>"#;
        let path = tmp.path().join("hand.xml");
        let vm = parse_mjcf_visuals(xml, &path, &VisualOptions::default()).unwrap();
        assert_eq!(vm.visuals.len(), 2, "the group-3 geom is not visual");
        let palm = &vm.visuals[0];
        assert_eq!(palm.rgba, Some([0.1, 0.1, 0.1, 1.0]));
        assert_eq!(palm.joint, None);
        match &palm.shape {
            VisualShape::Mesh { file, scale } => {
                assert!(file.ends_with("assets/palm.obj"));
                assert_eq!(scale, &[0.001; 3], "the mesh class's scale");
            }
            s => panic!("{s:?}"),
        }
        // the finger body: 0.02 along the palm's x, which is world y
        let j = &vm.joints[0];
        assert!(near(&j.origin, [0.0, 0.02, 0.11]));
        assert!(
            near(&j.axis, [0.0, 1.0, 0.0]),
            "the childclass's joint axis, turned"
        );
        let c = &vm.visuals[1];
        assert_eq!(c.joint, Some(0));
        assert_eq!(
            c.shape,
            VisualShape::Capsule {
                radius: 0.005,
                half_length: 0.02
            }
        );
        assert!(near(&c.pose.translation.vector, [0.0, 0.02, 0.12]));
        assert_eq!(c.rgba, Some([1.0, 0.0, 0.0, 1.0]));
    }

    #[test]
    fn mjcf_errors_name_what_is_wrong() {
        let p = Path::new("x.xml");
        let o = VisualOptions::default();
        let e = parse_mjcf_visuals("<robot/>", p, &o).unwrap_err();
        assert!(e.to_string().contains("not <mujoco>"), "{e}");
        let e = parse_mjcf_visuals(
            "<mujoco><worldbody><geom class='nope'/></worldbody></mujoco>",
            p,
            &o,
        )
        .unwrap_err();
        assert!(e.to_string().contains("no default class `nope`"), "{e}");
        let e = parse_mjcf_visuals(
            "<mujoco><worldbody><geom type='box' size='1 x 1'/></worldbody></mujoco>",
            p,
            &o,
        )
        .unwrap_err();
        assert!(e.to_string().contains("size"), "{e}");
        let e = parse_mjcf_visuals("<mujoco><worldbody>", p, &o).unwrap_err();
        assert!(e.to_string().contains("x.xml"), "{e}");
    }
}
