//! Orientation errors of pose targets: the log map of `SO(3)` and the smallest rotation
//! between two directions (never Euler-angle differences).

use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3};

/// The rotation vector `w` (rad, world frame) with `exp([w]x) R_current = R_target`: the log
/// map of `R_target R_current^T`, `|w|` in `[0, pi]` (the angle of the relative rotation, a
/// metric on `SO(3)`), `w / |w|` its axis.
///
/// Computed from the quaternion `q = q_target q_current^-1` with `w >= 0` (so `q` and `-q`,
/// the same rotation, give the same error): `w = 2 atan2(|v|, w) v / |v|`, stable near 0 and
/// near `pi`.
pub fn rotation_error(target: &UnitQuaternion<f64>, current: &Rotation3<f64>) -> Vector3<f64> {
    let relative = target * UnitQuaternion::from_rotation_matrix(current).inverse();
    log_quaternion(&relative)
}

/// The log map of a unit quaternion (rad): the rotation vector of the shortest rotation it
/// represents (`q` and `-q` give the same vector).
pub fn log_quaternion(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// The rotation vector (rad, world frame) of the smallest rotation taking the unit direction
/// `current` onto the unit direction `target`: axis `current x target / |current x target|`,
/// angle `atan2(|current x target|, current . target)` in `[0, pi]`. It is orthogonal to
/// `current`. For opposite directions (angle `pi`, axis undefined) the axis is
/// [`orthonormal_complement`]`(current)[0]`.
pub fn direction_error(target: &Unit<Vector3<f64>>, current: &Unit<Vector3<f64>>) -> Vector3<f64> {
    let cross = current.cross(target);
    let s = cross.norm();
    let c = current.dot(target);
    let angle = s.atan2(c);
    if s > 1e-12 {
        cross * (angle / s)
    } else if c > 0.0 {
        Vector3::zeros()
    } else {
        orthonormal_complement(current)[0] * std::f64::consts::PI
    }
}

/// Two unit vectors `b1`, `b2` with `(d, b1, b2)` orthonormal: a basis of the rotations that
/// change the direction `d` (the rows of a direction target, docs/DESIGN.md's "3 + 2"). `b1` is
/// `d x e_k / |d x e_k|` for the coordinate axis `e_k` least aligned with `d`, `b2 = d x b1`.
pub fn orthonormal_complement(d: &Unit<Vector3<f64>>) -> [Vector3<f64>; 2] {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    let e = if ax <= ay && ax <= az {
        Vector3::x()
    } else if ay <= az {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let b1 = d.cross(&e).normalize();
    let b2 = d.cross(&b1);
    [b1, b2]
}
