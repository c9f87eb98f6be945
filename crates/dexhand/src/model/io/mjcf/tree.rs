//! The walk of the `<worldbody>` tree: body and frame poses accumulated into the moving
//! frame of the nearest joint, the bodies, joints and sites recorded for the tips and
//! couplings. The walk keeps its own stack, so a chain of any depth is safe.

use super::attrs::{Attrs, Compiler};
use super::defaults::ClassDefaults;
use super::orientation::pose;
use super::xml::Element;
use crate::error::ModelError;
use crate::model::builder::JointSpec;
use nalgebra::{IsometryMatrix3, Rotation3, Translation3};
use std::collections::HashMap;

/// A `<body>`, for the tips.
pub(super) struct BodyRecord {
    pub(super) name: Option<String>,
    /// The nearest moving joint at or above the body.
    pub(super) joint: Option<usize>,
    /// The body frame in that joint's moving frame.
    pub(super) frame: IsometryMatrix3<f64>,
}

/// A named `<site>`, for the tips.
pub(super) struct SiteRecord {
    pub(super) name: String,
    pub(super) joint: Option<usize>,
    pub(super) frame: IsometryMatrix3<f64>,
}

/// The state of the walk: the settings it reads with and what it has recorded so far.
pub(super) struct Walker {
    pub(super) compiler: Compiler,
    pub(super) classes: HashMap<String, ClassDefaults>,
    pub(super) joints: Vec<JointSpec>,
    pub(super) has_moving_child: Vec<bool>,
    pub(super) bodies: Vec<BodyRecord>,
    pub(super) sites: Vec<SiteRecord>,
}

impl Walker {
    /// The defaults an element uses: its `class`, else the enclosing `childclass`, else main.
    pub(super) fn class_of(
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

    /// Walks the tree under `world` (a `<worldbody>`) in preorder, children in file order,
    /// with an explicit stack (any nesting depth). A body's joints act before its children.
    pub(super) fn walk(&mut self, world: &Element) -> Result<(), ModelError> {
        /// An element whose children are being walked: `acc` is its frame in the moving frame
        /// of `joint`; `next` is the next child to visit.
        struct Open<'e> {
            el: &'e Element,
            joint: Option<usize>,
            acc: IsometryMatrix3<f64>,
            childclass: Option<&'e str>,
            next: usize,
        }
        let mut stack = vec![Open {
            el: world,
            joint: None,
            acc: IsometryMatrix3::identity(),
            childclass: None,
            next: 0,
        }];
        while let Some(top) = stack.last_mut() {
            let Some(child) = top.el.children.get(top.next) else {
                stack.pop();
                continue;
            };
            top.next += 1;
            let (el, joint, acc, childclass) = (top.el, top.joint, top.acc, top.childclass);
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
                    let (parent, frame) = self.body(child, cc, joint, acc)?;
                    stack.push(Open {
                        el: child,
                        joint: parent,
                        acc: frame,
                        childclass: cc,
                        next: 0,
                    });
                }
                "frame" => {
                    let cc = child.attr("childclass").or(childclass);
                    let own = Attrs {
                        el: child,
                        class: &[],
                    };
                    let frame = acc * pose(&own, &self.compiler)?;
                    stack.push(Open {
                        el: child,
                        joint,
                        acc: frame,
                        childclass: cc,
                        next: 0,
                    });
                }
                "joint" | "freejoint" if el.name != "body" => {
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

    /// A `<body>` whose parent frame is `acc` in the moving frame of `joint`: records its
    /// joints and itself, and returns the nearest moving joint at or above it with the body
    /// frame in that joint's moving frame.
    fn body(
        &mut self,
        body: &Element,
        childclass: Option<&str>,
        joint: Option<usize>,
        acc: IsometryMatrix3<f64>,
    ) -> Result<(Option<usize>, IsometryMatrix3<f64>), ModelError> {
        let own = Attrs {
            el: body,
            class: &[],
        };
        let mut frame = acc * pose(&own, &self.compiler)?;
        let mut parent = joint;
        for j in &body.children {
            match j.name.as_str() {
                "joint" => {
                    let (spec, anchor) = self.joint(j, childclass, parent, frame)?;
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
            name: body.attr("name").map(str::to_string),
            joint: parent,
            frame,
        });
        Ok((parent, frame))
    }
}
