//! The built-in retargeting maps, recognised from a model's tip and joint names: the Shadow
//! Hand (built-in, official URDF, dex-urdf URDF, Menagerie MJCF), Allegro, LEAP, and any
//! five-finger hand that names its tips as the Shadow Hand does (the Schunk SVH).
//!
//! The scales are dex-retargeting's (Shadow 1.2, Allegro and LEAP 1.6), so the two compare
//! on the same vectors (calibrated as position mode's for tips that are not fingertip frames); the rotation is read off each model's open hand
//! ([`super::ResolvedMap::resolve`]).

use super::map::{OriginSpec, PinchSettings, RetargetMap, TipMap};
use super::RetargetError;
use crate::model::HandModel;
use std::collections::BTreeMap;

/// Fingers as the Shadow Hand names them, with their MediaPipe tip keypoints.
const SHADOW_FINGERS: [(&str, usize); 5] =
    [("th", 4), ("ff", 8), ("mf", 12), ("rf", 16), ("lf", 20)];
/// The Allegro Hand's (dex-urdf) tips: thumb, index, middle, ring.
const ALLEGRO_TIPS: [(&str, usize); 4] = [
    ("link_15.0_tip", 4),
    ("link_3.0_tip", 8),
    ("link_7.0_tip", 12),
    ("link_11.0_tip", 16),
];
/// The LEAP Hand's (dex-urdf) tips.
const LEAP_TIPS: [(&str, usize); 4] = [
    ("thumb_tip_head", 4),
    ("index_tip_head", 8),
    ("middle_tip_head", 12),
    ("ring_tip_head", 16),
];
/// m, base frame: the Allegro URDF's `wrist` link (dex-retargeting's vector origin).
const ALLEGRO_WRIST: [f64; 3] = [0.0, 0.0, -0.095];

/// The built-in map that fits `model`.
///
/// # Errors
/// [`RetargetError::NoBuiltinMap`] naming the model and its tips.
pub fn builtin_map(model: &HandModel) -> Result<RetargetMap, RetargetError> {
    if let Some(tips) = named_tips(model, &ALLEGRO_TIPS) {
        return Ok(map(
            tips,
            OriginSpec {
                joint: None,
                offset: ALLEGRO_WRIST,
            },
            Some(1.6),
            BTreeMap::new(),
        ));
    }
    if let Some(tips) = named_tips(model, &LEAP_TIPS) {
        return Ok(map(tips, OriginSpec::default(), Some(1.6), BTreeMap::new()));
    }
    if let Some(tips) = shadow_style_tips(model) {
        // the Shadow Hand: the palm (WRJ1's frame) is the origin, the wrist is held
        let wrist = ["WRJ1", "WRJ2"].map(|j| model.joint_index(j));
        // dex-retargeting's scale is for fingertip frames; the Menagerie's tips are the
        // distal bodies' origins (at the last joint), so its scale is calibrated
        let at_fingertips = tips.iter().all(|t| t.tip.ends_with("tip"));
        let scale = at_fingertips.then_some(1.2);
        if let [Some(j1), Some(j2)] = wrist {
            let locked = [j1, j2]
                .into_iter()
                .map(|j| (model.joint_names()[j].clone(), 0.0))
                .collect();
            let origin = OriginSpec {
                joint: Some(model.joint_names()[j1].clone()),
                offset: [0.0; 3],
            };
            return Ok(map(tips, origin, scale, locked));
        }
        return Ok(map(tips, OriginSpec::default(), None, BTreeMap::new()));
    }
    Err(RetargetError::NoBuiltinMap {
        model: model.name().to_string(),
        tips: model.tip_names().join(", "),
    })
}

fn map(
    tips: Vec<TipMap>,
    origin: OriginSpec,
    vector_scale: Option<f64>,
    locked: BTreeMap<String, f64>,
) -> RetargetMap {
    RetargetMap {
        tips,
        origin,
        rotation: None,
        vector_scale,
        position_scale: None,
        locked,
        pinch: PinchSettings::default(),
    }
}

/// The map entries when the model has every tip of `names`.
fn named_tips(model: &HandModel, names: &[(&str, usize)]) -> Option<Vec<TipMap>> {
    names
        .iter()
        .map(|&(tip, keypoint)| {
            model.tip_index(tip)?;
            Some(TipMap {
                tip: tip.to_string(),
                keypoint,
                origin_keypoint: 0,
            })
        })
        .collect()
}

/// The five tips named `[prefix]{th,ff,mf,rf,lf}{tip,distal}` (one prefix), if present.
fn shadow_style_tips(model: &HandModel) -> Option<Vec<TipMap>> {
    SHADOW_FINGERS
        .iter()
        .map(|&(finger, keypoint)| {
            let tip = model.tip_names().iter().find(|name| {
                ["tip", "distal"]
                    .iter()
                    .any(|end| name.ends_with(&format!("{finger}{end}")))
            })?;
            Some(TipMap {
                tip: tip.clone(),
                keypoint,
                origin_keypoint: 0,
            })
        })
        .collect()
}
