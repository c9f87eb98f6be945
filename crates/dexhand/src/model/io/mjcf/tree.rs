//! The walk of the `<worldbody>` tree: body and frame poses accumulated into the moving
//! frame of the nearest joint, the bodies, joints and sites recorded for the tips and
//! couplings.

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

    /// Walks the children of `el` (the world body, a body or a frame); `acc` is the frame of
    /// `el` in the moving frame of `joint`. A body's own joints are read by the caller.
    pub(super) fn walk(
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
}
