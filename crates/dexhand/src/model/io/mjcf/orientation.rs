//! Poses of bodies, frames and sites: `pos` and one of `quat`, `axisangle`, `euler`, `xyaxes`,
//! `zaxis`.

use super::attrs::{numbers, Attrs, Compiler};
use super::xml::Element;
use crate::error::ModelError;
use crate::model::io::MAX_LENGTH;
use nalgebra::{
    IsometryMatrix3, Matrix3, Quaternion, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

pub(super) const ORIENTATIONS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

/// The frame of a `<body>`, `<frame>`, `<site>` (`pos` and one orientation attribute).
pub(super) fn pose(a: &Attrs, c: &Compiler) -> Result<IsometryMatrix3<f64>, ModelError> {
    let el = a.el;
    let pos = match a.get("pos") {
        Some(v) => position(el, v)?,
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

/// A `pos` attribute: 3 finite numbers of magnitude at most [`MAX_LENGTH`] (m).
pub(super) fn position(el: &Element, v: &str) -> Result<Vector3<f64>, ModelError> {
    let p = numbers::<3>(el, "pos", v)?;
    match p.iter().find(|x| x.abs() > MAX_LENGTH) {
        Some(x) => Err(el.bad(
            "pos",
            v,
            format!("{x:e} exceeds the bound {MAX_LENGTH:e} m in magnitude"),
        )),
        None => Ok(Vector3::from(p)),
    }
}

pub(super) fn orientation(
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
