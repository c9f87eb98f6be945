//! One `<joint>` (hinge or slide): its class defaults, axis, anchor, `ref` and range, and its
//! placement in the parent joint's moving frame.

use super::attrs::{boolean, numbers, Attrs};
use super::orientation::position;
use super::tree::Walker;
use super::xml::Element;
use crate::error::ModelError;
use crate::model::builder::JointSpec;
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Unit, Vector3};

impl Walker {
    /// One `<joint>` of a body whose frame (before this joint) is `frame` in the moving frame
    /// of `parent`: the joint spec and its anchor `pos` in the body frame.
    pub(super) fn joint(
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
        let anchor = match a.get("pos") {
            Some(v) => position(el, v)?,
            None => Vector3::zeros(),
        };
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
}
