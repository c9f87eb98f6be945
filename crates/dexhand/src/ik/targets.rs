//! Fingertip targets: a position (and weight) for any subset of the model's tips, and
//! optionally an orientation: the whole tip frame, or one tip axis (the contact normal).

use crate::error::{check_range, InputError, Range};
use crate::model::HandModel;
use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};

/// How far a given quaternion's norm may be from 1 before it is refused (it is then
/// normalised): a typed-in `0.7071` is accepted, a zero or a scaled quaternion is not.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// The tip-frame axis a direction target aims by default: `z`. What it is on the hand depends
/// on the model's tip frames. The Shadow Hand's URDF `*tip` links (and the Menagerie distal
/// bodies) have `z` out of the fingertip along the distal phalanx, the pad facing `-y`; the
/// built-in hand's tips are DH frames, with `x` along the distal phalanx, `z` the last
/// joint's axis and the pad facing `+y`, so on the built-in hand choose the axis with
/// [`Targets::set_direction_axis`] (the CLI's `--direction-axis`): `x` for the fingertip's
/// end, `y` for the pad's contact normal.
pub const DEFAULT_DIRECTION_AXIS: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);

/// What a targeted tip's orientation must do, besides reaching its position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationTarget {
    /// Position only (the thesis's task; 3 rows).
    Free,
    /// The whole tip frame: `R_tip = R_target` (world frame; 3 + 3 rows).
    Full(UnitQuaternion<f64>),
    /// One tip axis along a world direction: `R_tip axis = direction` (3 + 2 rows); the
    /// rotation about that axis is free.
    Direction {
        /// Target direction, world frame.
        direction: Unit<Vector3<f64>>,
        /// The axis in the tip frame (default [`DEFAULT_DIRECTION_AXIS`]).
        axis: Unit<Vector3<f64>>,
    },
}

impl OrientationTarget {
    /// Task rows of a tip with this target: 3, 6 or 5.
    pub fn rows(&self) -> usize {
        match self {
            Self::Free => 3,
            Self::Full(_) => 6,
            Self::Direction { .. } => 5,
        }
    }
}

/// Targets for a subset of the fingertips: a position each, optionally an orientation, and a
/// weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    /// `(n_tips)`: target position in the world frame (m); `None` leaves the tip free.
    positions: Vec<Option<Vector3<f64>>>,
    /// `(n_tips)`: the orientation part of each tip's target (default free).
    orientations: Vec<OrientationTarget>,
    /// `(n_tips)`: weight of each tip's rows (default 1).
    weights: Vec<f64>,
}

impl Targets {
    /// The largest target coordinate accepted (m, in absolute value): a hand's workspace is
    /// metres at most, and beyond about `1e150` the squared tip errors of a solve overflow.
    pub const MAX_COORDINATE: f64 = 1e3;

    /// The range of tip weights accepted: the ratio of two tips' weights stays within `1e12`,
    /// which the solvers' Gram matrices carry in `f64`; a weight of `1e300` overflows them.
    pub const WEIGHT_RANGE: std::ops::RangeInclusive<f64> = 1e-6..=1e6;

    /// No tip targeted.
    pub fn new(model: &HandModel) -> Self {
        Self {
            positions: vec![None; model.n_tips()],
            orientations: vec![OrientationTarget::Free; model.n_tips()],
            weights: vec![1.0; model.n_tips()],
        }
    }

    /// Targets tip `name` at `position` (m, world frame); its orientation target, if any, is
    /// kept.
    ///
    /// # Errors
    /// [`InputError::UnknownTip`] or [`InputError::NotFinite`].
    pub fn set(
        &mut self,
        model: &HandModel,
        name: &str,
        position: [f64; 3],
    ) -> Result<&mut Self, InputError> {
        let t = tip(model, name)?;
        if let Some(v) = position.iter().find(|v| !v.is_finite()) {
            return Err(InputError::NotFinite {
                name: format!("target of {name}"),
                value: *v,
            });
        }
        if let Some(v) = position.iter().find(|v| v.abs() > Self::MAX_COORDINATE) {
            return Err(InputError::Parse {
                what: "target",
                text: name.to_string(),
                reason: format!(
                    "coordinate {v:e} m is beyond the bound |x| <= {} m",
                    Self::MAX_COORDINATE
                ),
            });
        }
        self.positions[t] = Some(Vector3::from(position));
        Ok(self)
    }

    /// Targets tip `name` at `position` with the whole frame at `orientation`
    /// (`[w, x, y, z]`, world frame; `q` and `-q` are the same target).
    ///
    /// # Errors
    /// [`InputError::UnknownTip`], [`InputError::NotFinite`], or [`InputError::NotUnit`] for a
    /// quaternion whose norm is not within [`QUATERNION_NORM_TOLERANCE`] of 1 (zero included).
    pub fn set_pose(
        &mut self,
        model: &HandModel,
        name: &str,
        position: [f64; 3],
        orientation: [f64; 4],
    ) -> Result<&mut Self, InputError> {
        let q = unit_quaternion(name, orientation)?;
        self.set(model, name, position)?;
        let t = tip(model, name)?;
        self.orientations[t] = OrientationTarget::Full(q);
        Ok(self)
    }

    /// Targets tip `name` at `position` with its direction axis (default
    /// [`DEFAULT_DIRECTION_AXIS`], see [`Targets::set_direction_axis`]) along `direction`
    /// (world frame, any non-zero length).
    ///
    /// # Errors
    /// [`InputError::UnknownTip`], [`InputError::NotFinite`], [`InputError::NotUnit`] for a
    /// zero direction.
    pub fn set_direction(
        &mut self,
        model: &HandModel,
        name: &str,
        position: [f64; 3],
        direction: [f64; 3],
    ) -> Result<&mut Self, InputError> {
        let d = unit_direction(&format!("direction of {name}"), direction)?;
        self.set(model, name, position)?;
        let t = tip(model, name)?;
        let axis = match self.orientations[t] {
            OrientationTarget::Direction { axis, .. } => axis,
            _ => Unit::new_unchecked(DEFAULT_DIRECTION_AXIS),
        };
        self.orientations[t] = OrientationTarget::Direction { direction: d, axis };
        Ok(self)
    }

    /// Sets which axis of tip `name`'s frame a direction target aims (any non-zero length;
    /// default [`DEFAULT_DIRECTION_AXIS`]). Call after [`Targets::set_direction`].
    ///
    /// # Errors
    /// [`InputError::UnknownTip`], [`InputError::NotFinite`], [`InputError::NotUnit`] for a
    /// zero axis, [`InputError::Parse`] if the tip has no direction target.
    pub fn set_direction_axis(
        &mut self,
        model: &HandModel,
        name: &str,
        axis: [f64; 3],
    ) -> Result<&mut Self, InputError> {
        let t = tip(model, name)?;
        let a = unit_direction(&format!("direction axis of {name}"), axis)?;
        match &mut self.orientations[t] {
            OrientationTarget::Direction { axis, .. } => *axis = a,
            _ => {
                return Err(InputError::Parse {
                    what: "direction axis",
                    text: name.to_string(),
                    reason: "the tip has no direction target".into(),
                })
            }
        }
        Ok(self)
    }

    /// Sets tip `name`'s weight (finite, `> 0`, in [`Targets::WEIGHT_RANGE`]).
    ///
    /// # Errors
    /// [`InputError::UnknownTip`], [`InputError::OutOfRange`], or [`InputError::Parse`] for a
    /// positive weight outside [`Targets::WEIGHT_RANGE`].
    pub fn set_weight(
        &mut self,
        model: &HandModel,
        name: &str,
        weight: f64,
    ) -> Result<&mut Self, InputError> {
        if weight.is_finite() && weight > 0.0 && !Self::WEIGHT_RANGE.contains(&weight) {
            return Err(InputError::Parse {
                what: "tip weight of",
                text: name.to_string(),
                reason: format!(
                    "weight {weight:e} is outside [{:e}, {:e}]",
                    Self::WEIGHT_RANGE.start(),
                    Self::WEIGHT_RANGE.end()
                ),
            });
        }
        let t = tip(model, name)?;
        check_range("tip weight", weight, Range::above(0.0))?;
        self.weights[t] = weight;
        Ok(self)
    }

    /// Parses `"fftip=x,y,z;thtip=x,y,z"` (metres; `;` between tips, optional spaces). Each
    /// entry may add an orientation: `TIP=x,y,z@qw,qx,qy,qz` (the tip frame as a unit
    /// quaternion, world frame) or `TIP=x,y,z^nx,ny,nz` (the tip's direction axis, default
    /// `z`, along the world direction `n`, any non-zero length).
    ///
    /// # Errors
    /// [`InputError::Parse`] for a malformed entry or wrong arity, [`InputError::UnknownTip`],
    /// [`InputError::NotFinite`], [`InputError::NotUnit`], [`InputError::Repeated`].
    pub fn parse(model: &HandModel, text: &str) -> Result<Self, InputError> {
        let mut targets = Self::new(model);
        let mut any = false;
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item.split_once('=').ok_or_else(|| InputError::Parse {
                what: "target",
                text: item.to_string(),
                reason: "expected TIP=x,y,z[@qw,qx,qy,qz|^nx,ny,nz]".into(),
            })?;
            let name = name.trim();
            let (xyz, extra) = match value.find(['@', '^']) {
                Some(k) => (&value[..k], Some((value.as_bytes()[k], &value[k + 1..]))),
                None => (value, None),
            };
            let p: [f64; 3] = numbers(item, xyz, "coordinates")?;
            let t = tip(model, name)?;
            if targets.positions[t].is_some() {
                return Err(InputError::Repeated(name.to_string()));
            }
            match extra {
                None => {
                    targets.set(model, name, p)?;
                }
                Some((b'@', q)) => {
                    let q: [f64; 4] = numbers(item, q, "quaternion components (qw,qx,qy,qz)")?;
                    targets.set_pose(model, name, p, q)?;
                }
                Some((_, n)) => {
                    let n: [f64; 3] = numbers(item, n, "direction components (nx,ny,nz)")?;
                    targets.set_direction(model, name, p, n)?;
                }
            }
            any = true;
        }
        if !any {
            return Err(InputError::Parse {
                what: "targets",
                text: text.to_string(),
                reason: "no TIP=x,y,z entry".into(),
            });
        }
        Ok(targets)
    }

    /// Target of tip `t`, if any.
    pub fn position(&self, t: usize) -> Option<&Vector3<f64>> {
        self.positions[t].as_ref()
    }

    /// Orientation target of tip `t` ([`OrientationTarget::Free`] if none).
    pub fn orientation(&self, t: usize) -> &OrientationTarget {
        &self.orientations[t]
    }

    /// Whether any targeted tip has an orientation target.
    pub fn has_orientation(&self) -> bool {
        self.targeted()
            .any(|t| self.orientations[t] != OrientationTarget::Free)
    }

    /// Weight of tip `t`.
    pub fn weight(&self, t: usize) -> f64 {
        self.weights[t]
    }

    /// Indices of the targeted tips, ascending.
    pub fn targeted(&self) -> impl Iterator<Item = usize> + '_ {
        self.positions
            .iter()
            .enumerate()
            .filter_map(|(t, p)| p.map(|_| t))
    }

    /// Number of targeted tips.
    pub fn count(&self) -> usize {
        self.positions.iter().filter(|p| p.is_some()).count()
    }

    /// Number of tips of the model these targets were made for.
    pub fn n_tips(&self) -> usize {
        self.positions.len()
    }
}

fn tip(model: &HandModel, name: &str) -> Result<usize, InputError> {
    model.find_tip(name)
}

/// `N` comma-separated numbers of `text` (an entry of `item`).
fn numbers<const N: usize>(
    item: &str,
    text: &str,
    what: &'static str,
) -> Result<[f64; N], InputError> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != N {
        return Err(InputError::Parse {
            what: "target",
            text: item.to_string(),
            reason: format!("expected {N} {what}, got {}", values.len()),
        });
    }
    let mut out = [0.0; N];
    for (k, v) in values.iter().enumerate() {
        out[k] = v.parse::<f64>().map_err(|e| InputError::Parse {
            what: "target coordinate",
            text: v.to_string(),
            reason: e.to_string(),
        })?;
    }
    Ok(out)
}

/// A finite quaternion `[w, x, y, z]` of norm within [`QUATERNION_NORM_TOLERANCE`] of 1,
/// normalised.
pub(crate) fn unit_quaternion(name: &str, q: [f64; 4]) -> Result<UnitQuaternion<f64>, InputError> {
    if let Some(v) = q.iter().find(|v| !v.is_finite()) {
        return Err(InputError::NotFinite {
            name: format!("orientation of {name}"),
            value: *v,
        });
    }
    let quat = Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = quat.norm();
    if !((norm - 1.0).abs() <= QUATERNION_NORM_TOLERANCE) {
        return Err(InputError::NotUnit {
            name: format!("orientation quaternion of {name}"),
            norm,
            need: "a unit quaternion [w, x, y, z], norm within 1e-3 of 1",
        });
    }
    Ok(UnitQuaternion::from_quaternion(quat))
}

/// A finite, non-zero vector, normalised.
fn unit_direction(what: &str, v: [f64; 3]) -> Result<Unit<Vector3<f64>>, InputError> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(InputError::NotFinite {
            name: what.to_string(),
            value: *x,
        });
    }
    // scaled by the largest component first, so a long direction's norm cannot overflow
    let v = Vector3::from(v);
    let scale = v.amax();
    let norm = if scale > 0.0 {
        scale * (v / scale).norm()
    } else {
        0.0
    };
    if !(norm > 1e-12) {
        return Err(InputError::NotUnit {
            name: what.to_string(),
            norm,
            need: "a non-zero direction",
        });
    }
    Ok(Unit::new_normalize(v / scale))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_weights_and_directions_out_of_range_are_refused_by_name() {
        let m = crate::model::builtin::shadow_hand();
        let mut t = Targets::new(&m);
        let e = t.set(&m, "fftip", [1e300, 0.0, 0.4]).unwrap_err();
        assert!(
            e.to_string().contains("fftip") && e.to_string().contains("1e300"),
            "{e}"
        );
        t.set(&m, "fftip", [Targets::MAX_COORDINATE, 0.0, 0.4])
            .unwrap();
        let e = t.set_weight(&m, "fftip", 1e300).unwrap_err();
        assert!(
            e.to_string().contains("fftip") && e.to_string().contains("1e300"),
            "{e}"
        );
        t.set_weight(&m, "fftip", 1e6).unwrap();
        // a long direction is the same direction as a short one
        let d = [1e300, 1e300, 0.0];
        t.set_direction(&m, "thtip", [0.0, 0.0, 0.4], d).unwrap();
        let OrientationTarget::Direction { direction, .. } = *t.orientation(4) else {
            panic!("a direction target");
        };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((direction.into_inner() - Vector3::new(h, h, 0.0)).norm() < 1e-15);
        let e = t
            .set_direction(&m, "thtip", [0.0, 0.0, 0.4], [0.0; 3])
            .unwrap_err();
        assert!(e.to_string().contains("norm 0"), "{e}");
        let e = Targets::parse(&m, "fftip=1e300,0,0.4").unwrap_err();
        assert!(e.to_string().contains("fftip"), "{e}");
    }
}
