//! The retargeting map: which human keypoint each robot fingertip follows, where the human
//! wrist sits on the robot, the rotation from the data's wrist frame into the model's base
//! frame, the scales and the held joints; its TOML form and its resolution against a model
//! (docs/DESIGN.md section 13).

use super::RetargetError;
use crate::data::HandData;
use crate::error::{check_range, Range};
use crate::kinematics::{derive_followers, forward_kinematics};
use crate::model::HandModel;
use nalgebra::{Matrix3, Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Keypoints per frame (MediaPipe hand landmarks).
pub const KEYPOINTS: usize = 21;
/// The wrist keypoint, the origin of the data's wrist frame.
pub const WRIST: usize = 0;
/// The thumb tip keypoint (the thumb is keypoints 1-4).
pub const THUMB_TIP: usize = 4;

/// A retargeting map, as written in TOML:
///
/// ```toml
/// vector_scale = 1.6                  # robot length per human length (vector mode)
/// [origin]                            # the robot point the human wrist maps to
/// offset = [0.0, 0.0, -0.095]         # m, in the base frame (or in `joint`'s frame)
/// [locked]                            # joints held (rad or m)
/// WRJ1 = 0.0
/// [[tips]]
/// tip = "link_3.0_tip"                # a fingertip of the model
/// keypoint = 8                        # the MediaPipe keypoint it follows
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetargetMap {
    /// One entry per robot fingertip that follows a keypoint (the model's other tips are
    /// free).
    pub tips: Vec<TipMap>,
    /// The robot point that the human wrist keypoint maps to.
    #[serde(default)]
    pub origin: OriginSpec,
    /// Rotation from the data's wrist frame into the model's base frame, by rows
    /// (`v_base = R v_data`); absent: derived from the model's open hand
    /// ([`ResolvedMap::resolve`]).
    #[serde(default)]
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Vector mode's scale (robot length per human length); absent: calibrated as position
    /// mode's.
    #[serde(default)]
    pub vector_scale: Option<f64>,
    /// Position mode's scale; absent: calibrated on the first frame, the robot's open-hand
    /// origin-to-tip lengths over the human's finger chain lengths.
    #[serde(default)]
    pub position_scale: Option<f64>,
    /// Joints held at a value (rad or m) for the whole run, e.g. a wrist, which wrist-frame
    /// data does not move.
    #[serde(default)]
    pub locked: BTreeMap<String, f64>,
    /// Pinch mode's settings.
    #[serde(default)]
    pub pinch: PinchSettings,
}

/// One robot fingertip and the keypoint it follows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipMap {
    /// The model's tip name.
    pub tip: String,
    /// The keypoint (0-20) the tip follows.
    pub keypoint: usize,
    /// The keypoint its vector starts from (vector and pinch modes). Default 0, the wrist.
    #[serde(default)]
    pub origin_keypoint: usize,
}

/// Where the human wrist sits on the robot: `offset` in the moving frame of `joint` at the
/// open configuration, or in the base frame when no joint is named.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// A joint whose moving frame carries the origin (e.g. the Shadow Hand's `WRJ1`, whose
    /// frame is the palm's).
    #[serde(default)]
    pub joint: Option<String>,
    /// m: the origin in that frame (or the base frame).
    #[serde(default)]
    pub offset: [f64; 3],
}

/// Pinch mode (DexPilot's idea): a thumb-finger pair whose human tips are closer than
/// `open_above` is pulled together on the robot, fully below `close_below`, to `gap`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PinchSettings {
    /// m (human): at or below this thumb-finger distance the robot pair closes to `gap`.
    /// Default 0.02.
    pub close_below: f64,
    /// m (human): at or above this distance the pair is left as vector mode places it.
    /// Default 0.05.
    pub open_above: f64,
    /// m (robot): the tip distance of a closed pinch. Default 0.01.
    pub gap: f64,
}

impl Default for PinchSettings {
    fn default() -> Self {
        Self {
            close_below: 0.02,
            open_above: 0.05,
            gap: 0.01,
        }
    }
}

impl RetargetMap {
    /// Reads a map from TOML text; `source_name` (a file) names it in errors.
    ///
    /// # Errors
    /// [`RetargetError::MapSyntax`] for malformed TOML, an unknown key or a wrong type (the
    /// message names the key).
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, RetargetError> {
        toml::from_str(text).map_err(|e| RetargetError::MapSyntax {
            source_name: source_name.to_string(),
            message: e.message().to_string(),
        })
    }

    /// The map as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// A map resolved against one model: indices instead of names, the origin point and the
/// rotation in the base frame, the open configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedMap {
    /// `(n_map)`: the model tip index of each map entry.
    pub tip: Vec<usize>,
    /// `(n_map)`: the keypoint each entry follows.
    pub keypoint: Vec<usize>,
    /// `(n_map)`: the keypoint each entry's vector starts from.
    pub origin_keypoint: Vec<usize>,
    /// m, base frame: the point the wrist keypoint maps to.
    pub origin: Vector3<f64>,
    /// Rotation from the data's wrist frame into the base frame.
    pub rotation: Matrix3<f64>,
    /// The given vector scale, if any.
    pub vector_scale: Option<f64>,
    /// The given position scale, if any.
    pub position_scale: Option<f64>,
    /// `(joint, value)` of every held joint.
    pub locked: Vec<(usize, f64)>,
    /// `(n)`: the open configuration: every independent joint at 0 clamped into its range,
    /// the held joints at their values, the followers derived.
    pub open: Vec<f64>,
    /// `(n_map)` m: each entry's origin-to-tip distance at the open configuration.
    pub open_lengths: Vec<f64>,
    /// The map entry that follows the thumb tip, if any.
    pub thumb: Option<usize>,
    /// Pinch mode's settings.
    pub pinch: PinchSettings,
}

impl ResolvedMap {
    /// Resolves `map` against `model`.
    ///
    /// Without a `rotation`, it is read off the open hand: `z` from the origin towards the
    /// mean of the non-thumb tips, `y` from the last finger's tip towards the first's (the
    /// data's `y` runs from the little finger towards the thumb), made orthogonal to `z`,
    /// and `x = y x z`.
    ///
    /// # Errors
    /// [`RetargetError::BadEntry`] naming the entry: an unknown tip or joint, a keypoint
    /// outside 0-20, a repeated tip, a held joint that is a mimic follower or a value outside
    /// its range, a rotation that is not one, a scale or pinch setting out of range, or no
    /// rotation given when fewer than two fingers besides the thumb are mapped.
    pub fn resolve(map: &RetargetMap, model: &HandModel) -> Result<Self, RetargetError> {
        let bad = |entry: String, reason: String| RetargetError::BadEntry { entry, reason };
        if map.tips.is_empty() {
            return Err(bad("tips".into(), "no tip is mapped".into()));
        }
        let (mut tip, mut keypoint, mut origin_keypoint) = (vec![], vec![], vec![]);
        for (i, entry) in map.tips.iter().enumerate() {
            let t = model.tip_index(&entry.tip).ok_or_else(|| {
                bad(
                    format!("tips[{i}].tip = \"{}\"", entry.tip),
                    format!(
                        "the model has no such tip (its tips: {})",
                        model.tip_names().join(", ")
                    ),
                )
            })?;
            if tip.contains(&t) {
                return Err(bad(
                    format!("tips[{i}].tip = \"{}\"", entry.tip),
                    "mapped twice".into(),
                ));
            }
            for (field, k) in [
                ("keypoint", entry.keypoint),
                ("origin_keypoint", entry.origin_keypoint),
            ] {
                if k >= KEYPOINTS {
                    return Err(bad(
                        format!("tips[{i}].{field} = {k}"),
                        "expected a keypoint 0-20".into(),
                    ));
                }
            }
            if entry.keypoint == entry.origin_keypoint {
                return Err(bad(
                    format!("tips[{i}].origin_keypoint = {}", entry.origin_keypoint),
                    "the vector's start is its end".into(),
                ));
            }
            tip.push(t);
            keypoint.push(entry.keypoint);
            origin_keypoint.push(entry.origin_keypoint);
        }
        let mut locked = Vec::new();
        for (name, &value) in &map.locked {
            let entry = || format!("locked.{name}");
            let j = model
                .joint_index(name)
                .ok_or_else(|| bad(entry(), "the model has no such joint".into()))?;
            if model.follow(j).is_some() {
                return Err(bad(
                    entry(),
                    "a mimic follower moves with its leader; hold the leader".into(),
                ));
            }
            let (lo, hi) = (model.coupled_lower()[j], model.coupled_upper()[j]);
            if !(value >= lo && value <= hi) {
                return Err(bad(
                    entry(),
                    format!("{value} is outside the joint's range [{lo}, {hi}]"),
                ));
            }
            locked.push((j, value));
        }
        for (name, scale) in [
            ("vector_scale", map.vector_scale),
            ("position_scale", map.position_scale),
        ] {
            if let Some(s) = scale {
                check_range(name, s, Range::open_low(0.0, 100.0))?;
            }
        }
        let p = map.pinch;
        check_range(
            "pinch.close_below",
            p.close_below,
            Range::closed(0.0, 1.0).unit("m"),
        )?;
        check_range(
            "pinch.open_above",
            p.open_above,
            Range::open_low(p.close_below, 1.0).unit("m"),
        )?;
        check_range("pinch.gap", p.gap, Range::closed(0.0, 1.0).unit("m"))?;

        // the open hand
        let mut open = vec![0.0; model.dof()];
        for j in 0..model.dof() {
            open[j] = 0.0f64.clamp(model.coupled_lower()[j], model.coupled_upper()[j]);
        }
        for &(j, v) in &locked {
            open[j] = v;
        }
        derive_followers(model, &mut open);
        let mut data = HandData::new(model);
        forward_kinematics(model, &mut data, &open)?;
        let offset = Point3::from(Vector3::from(map.origin.offset));
        if let Some(v) = map
            .origin
            .offset
            .iter()
            .find(|v| !v.is_finite() || v.abs() > 10.0)
        {
            return Err(bad(
                "origin.offset".into(),
                format!("{v} is not a coordinate within 10 m"),
            ));
        }
        let origin = match &map.origin.joint {
            Some(name) => {
                let j = model.joint_index(name).ok_or_else(|| {
                    bad(
                        format!("origin.joint = \"{name}\""),
                        "the model has no such joint".into(),
                    )
                })?;
                (data.joint_poses[j] * offset).coords
            }
            None => offset.coords,
        };
        let tips_open: Vec<Vector3<f64>> = tip.iter().map(|&t| data.tip_position(t)).collect();
        let open_lengths = tips_open.iter().map(|p| (p - origin).norm()).collect();
        let rotation = match map.rotation {
            Some(rows) => {
                let r = Matrix3::from_fn(|i, j| rows[i][j]);
                let orthonormal = (r * r.transpose() - Matrix3::identity()).abs().max() <= 1e-6;
                if !orthonormal || (r.determinant() - 1.0).abs() > 1e-6 {
                    return Err(bad("rotation".into(), "not a rotation (orthonormal, determinant 1)".into()));
                }
                r
            }
            None => open_hand_rotation(&keypoint, &tips_open, &origin)
                .ok_or_else(|| bad("rotation".into(), "needed: the map has fewer than two fingers besides the thumb to read the hand's axes from".into()))?,
        };
        let thumb = keypoint.iter().position(|&k| k == THUMB_TIP);
        Ok(Self {
            tip,
            keypoint,
            origin_keypoint,
            origin,
            rotation,
            vector_scale: map.vector_scale,
            position_scale: map.position_scale,
            locked,
            open,
            open_lengths,
            thumb,
            pinch: map.pinch,
        })
    }

    /// Entries in the map.
    pub fn len(&self) -> usize {
        self.tip.len()
    }

    /// Whether the map has no entry (never, once resolved).
    pub fn is_empty(&self) -> bool {
        self.tip.is_empty()
    }
}

/// The rotation data -> base read off the open hand (see [`ResolvedMap::resolve`]), `None`
/// with fewer than two distinct non-thumb fingers or a degenerate hand.
fn open_hand_rotation(
    keypoints: &[usize],
    tips: &[Vector3<f64>],
    origin: &Vector3<f64>,
) -> Option<Matrix3<f64>> {
    let fingers: Vec<usize> = (0..keypoints.len())
        .filter(|&i| keypoints[i] > THUMB_TIP)
        .collect();
    let first = *fingers.iter().min_by_key(|&&i| keypoints[i])?;
    let last = *fingers.iter().max_by_key(|&&i| keypoints[i])?;
    if (keypoints[first] - 1) / 4 == (keypoints[last] - 1) / 4 {
        return None;
    }
    let mean = fingers.iter().map(|&i| tips[i]).sum::<Vector3<f64>>() / fingers.len() as f64;
    let z = (mean - origin).try_normalize(1e-9)?;
    let across = tips[first] - tips[last];
    let y = (across - z * across.dot(&z)).try_normalize(1e-9)?;
    let x = y.cross(&z);
    Some(Matrix3::from_columns(&[x, y, z]))
}

/// The human finger chain length of keypoint `k` (m): the bone lengths from the wrist
/// through the finger's keypoints up to `k` (pose-invariant, unlike the wrist-to-tip
/// distance).
pub(crate) fn chain_length(keypoints: &[Vector3<f64>; KEYPOINTS], k: usize) -> f64 {
    if k == WRIST {
        return 0.0;
    }
    let first = 4 * ((k - 1) / 4) + 1;
    let mut length = (keypoints[first] - keypoints[WRIST]).norm();
    for i in first..k {
        length += (keypoints[i + 1] - keypoints[i]).norm();
    }
    length
}
