//! Built-in hands: dexhand's own data for the Shadow Dexterous Hand E3M5 (right), and the
//! thesis's Appendix A tables (as printed, and with the sign misprints repaired).
//!
//! The official rows were written from the numbers of the DH table derived from the official
//! URDF (`sr_hand_e3m5_right.urdf`; DESIGN.md section 1): they reproduce its fingertip frames.
//! Positions are in the URDF root frame (`world` = `rh_forearm`): DH frame 0 sits at the
//! WRJ2 origin `(0, -10, 213.01)` mm with `z0 = +y`, `x0 = +z`, `y0 = +x` of the forearm.
//! The thesis tables keep the thesis's lengths (21-33 mm off the real hand) and are only for
//! reproducing the thesis; they are never the real hand.

use super::io::dh::{DhChain, DhRow, DhTable};
use super::HandModel;
use crate::error::ModelError;
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// The built-in model names accepted by [`by_name`] and the CLI's `--model`.
pub const NAMES: [&str; 4] = ["shadow", "thesis", "thesis-ff", "thesis-printed-ff"];

/// Joint names of the Shadow Hand in the thesis order (DESIGN.md section 0).
pub const SHADOW_JOINTS: [&str; 24] = [
    "WRJ2", "WRJ1", "FFJ4", "FFJ3", "FFJ2", "FFJ1", "MFJ4", "MFJ3", "MFJ2", "MFJ1", "RFJ4", "RFJ3",
    "RFJ2", "RFJ1", "LFJ5", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "THJ5", "THJ4", "THJ3", "THJ2", "THJ1",
];

/// Fingertip names of the Shadow Hand.
pub const SHADOW_TIPS: [&str; 5] = ["fftip", "mftip", "rftip", "lftip", "thtip"];

/// The distal pairs `(J1, J2)` with `J1 <= J2`, one motor each (`J0 = J1 + J2`).
pub const SHADOW_UNDERACTUATED: [(&str, &str); 4] = [
    ("FFJ1", "FFJ2"),
    ("MFJ1", "MFJ2"),
    ("RFJ1", "RFJ2"),
    ("LFJ1", "LFJ2"),
];

/// A built-in model by name (`None` if the name is not built in).
pub fn by_name(name: &str) -> Option<Result<HandModel, ModelError>> {
    Some(match name {
        "shadow" | "shadow-e3m5-right" => Ok(shadow_hand()),
        "thesis" | "thesis-interpreted" => thesis_table(true, &CHAINS).build(),
        "thesis-ff" => thesis_table(true, &["FF"]).build(),
        "thesis-printed-ff" => thesis_table(false, &["FF"]).build(),
        _ => return None,
    })
}

/// The Shadow Dexterous Hand E3M5 (right): 24 joints, 5 fingertips, positions in metres in
/// the URDF root frame.
pub fn shadow_hand() -> HandModel {
    shadow_table()
        .build()
        .expect("the built-in Shadow Hand table is valid")
}

/// The built-in Shadow Hand as a DH table (the official rows).
pub fn shadow_table() -> DhTable {
    let chains = CHAINS
        .iter()
        .zip([
            OFFICIAL_FF,
            OFFICIAL_MF,
            OFFICIAL_RF,
            OFFICIAL_LF,
            OFFICIAL_TH,
        ])
        .map(|(name, rows)| DhChain {
            name: name.to_string(),
            tip: format!("{}tip", name.to_ascii_lowercase()),
            rows: rows
                .iter()
                .map(|&(joint, a, d, alpha, theta_offset)| {
                    let (_, lower_deg, upper_deg) = *OFFICIAL_LIMITS
                        .iter()
                        .find(|l| l.0 == joint)
                        .expect("every official joint has limits");
                    DhRow {
                        joint: joint.to_string(),
                        a,
                        d,
                        alpha,
                        theta_offset,
                        lower: lower_deg.to_radians(),
                        upper: upper_deg.to_radians(),
                    }
                })
                .collect(),
        })
        .collect();
    DhTable {
        name: "shadow-e3m5-right".to_string(),
        base: frame0(),
        chains,
        underactuated: underactuated(),
    }
}

/// The thesis's Appendix A table for some chains (`FF`, `MF`, `RF`, `LF`, `TH`):
/// `interpreted = true` repairs the sign misprints (DESIGN.md section 1), `false` keeps the
/// print (then the LF and TH chains disagree with the others about the wrist, and
/// [`DhTable::build`] refuses to merge them). The thesis's `theta` is the joint coordinate;
/// limits are the printed ones, reordered to `[lower, upper]`.
pub fn thesis_table(interpreted: bool, chains: &[&str]) -> DhTable {
    let chains = chains
        .iter()
        .filter_map(|c| {
            let rows = match (interpreted, *c) {
                (false, "FF") => THESIS_PRINTED_FF,
                (false, "MF") => THESIS_PRINTED_MF,
                (false, "RF") => THESIS_PRINTED_RF,
                (false, "LF") => THESIS_PRINTED_LF,
                (false, "TH") => THESIS_PRINTED_TH,
                (true, "FF") => THESIS_INTERPRETED_FF,
                (true, "MF") => THESIS_INTERPRETED_MF,
                (true, "RF") => THESIS_INTERPRETED_RF,
                (true, "LF") => THESIS_INTERPRETED_LF,
                (true, "TH") => THESIS_INTERPRETED_TH,
                _ => return None,
            };
            Some(DhChain {
                name: c.to_string(),
                tip: format!("{}tip", c.to_ascii_lowercase()),
                rows: rows.iter().map(ThesisRow::to_row).collect(),
            })
        })
        .collect();
    DhTable {
        name: if interpreted {
            "thesis-interpreted".into()
        } else {
            "thesis-printed".into()
        },
        base: frame0(),
        chains,
        underactuated: underactuated(),
    }
}

const CHAINS: [&str; 5] = ["FF", "MF", "RF", "LF", "TH"];

fn underactuated() -> Vec<(String, String)> {
    SHADOW_UNDERACTUATED
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

/// DH frame 0 in the forearm (URDF root) frame.
fn frame0() -> IsometryMatrix3<f64> {
    let r = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0);
    IsometryMatrix3::from_parts(
        Translation3::new(0.0, -0.010, 0.21301),
        Rotation3::from_matrix_unchecked(r),
    )
}

/// A row of the thesis's Appendix A, in its units (mm, degrees).
struct ThesisRow {
    #[allow(dead_code)]
    number: u32,
    joint: &'static str,
    a_mm: f64,
    d_mm: f64,
    alpha_deg: f64,
    offset_deg: f64,
    lower_deg: f64,
    upper_deg: f64,
}

impl ThesisRow {
    fn to_row(&self) -> DhRow {
        DhRow {
            joint: self.joint.to_string(),
            a: self.a_mm * 1e-3,
            d: self.d_mm * 1e-3,
            alpha: self.alpha_deg.to_radians(),
            theta_offset: self.offset_deg.to_radians(),
            lower: self.lower_deg.to_radians(),
            upper: self.upper_deg.to_radians(),
        }
    }
}

// Official rows: (joint, a [m], d [m], alpha [rad], theta_offset [rad]).
const OFFICIAL_FF: &[(&str, f64, f64, f64, f64)] = &[
    ("WRJ2", 0.034, 0.0, -FRAC_PI_2, 0.0),
    ("WRJ1", 0.095, 0.033, -FRAC_PI_2, 0.0),
    ("FFJ4", 0.0, 0.0, FRAC_PI_2, 0.0),
    ("FFJ3", 0.045, 0.0, 0.0, 0.0),
    ("FFJ2", 0.025, 0.0, 0.0, 0.0),
    ("FFJ1", 0.026, 0.0, 0.0, 0.0),
];
const OFFICIAL_MF: &[(&str, f64, f64, f64, f64)] = &[
    ("WRJ2", 0.034, 0.0, -FRAC_PI_2, 0.0),
    ("WRJ1", 0.099, 0.011, -FRAC_PI_2, 0.0),
    ("MFJ4", 0.0, 0.0, FRAC_PI_2, 0.0),
    ("MFJ3", 0.045, 0.0, 0.0, 0.0),
    ("MFJ2", 0.025, 0.0, 0.0, 0.0),
    ("MFJ1", 0.026, 0.0, 0.0, 0.0),
];
const OFFICIAL_RF: &[(&str, f64, f64, f64, f64)] = &[
    ("WRJ2", 0.034, 0.0, -FRAC_PI_2, 0.0),
    ("WRJ1", 0.095, -0.011, FRAC_PI_2, 0.0),
    ("RFJ4", 0.0, 0.0, -FRAC_PI_2, 0.0),
    ("RFJ3", 0.045, 0.0, 0.0, 0.0),
    ("RFJ2", 0.025, 0.0, 0.0, 0.0),
    ("RFJ1", 0.026, 0.0, 0.0, 0.0),
];
const OFFICIAL_LF: &[(&str, f64, f64, f64, f64)] = &[
    ("WRJ2", 0.034, 0.0, -FRAC_PI_2, 0.0),
    ("WRJ1", 0.0, -0.047502257653124, 0.9599, FRAC_PI_2),
    (
        "LFJ5",
        0.037794629999999996,
        0.079255542113166,
        FRAC_PI_2,
        -FRAC_PI_2,
    ),
    ("LFJ4", 0.0, 0.0, -FRAC_PI_2, 0.9599),
    ("LFJ3", 0.045, 0.0, 0.0, 0.0),
    ("LFJ2", 0.025, 0.0, 0.0, 0.0),
    ("LFJ1", 0.026, 0.0, 0.0, 0.0),
];
const OFFICIAL_TH: &[(&str, f64, f64, f64, f64)] = &[
    ("WRJ2", 0.034, 0.0, -FRAC_PI_2, 0.0),
    ("WRJ1", 0.00858, 0.005, -3.0 * FRAC_PI_4, FRAC_PI_2),
    ("THJ5", 0.0, -0.04101219330882, FRAC_PI_2, 0.0),
    ("THJ4", 0.038, 0.0, 0.0, -FRAC_PI_2),
    ("THJ3", 0.0, 0.0, -FRAC_PI_2, 0.0),
    ("THJ2", 0.032, 0.0, 0.0, 0.0),
    ("THJ1", 0.0275, 0.0, 0.0, 0.0),
];
// Official limits [lower, upper] in degrees (whole degrees in the URDF), thesis joint order.
const OFFICIAL_LIMITS: &[(&str, f64, f64)] = &[
    ("WRJ2", -30.0, 10.0),
    ("WRJ1", -40.0, 28.0),
    ("FFJ4", -20.0, 20.0),
    ("FFJ3", -15.0, 90.0),
    ("FFJ2", 0.0, 90.0),
    ("FFJ1", 0.0, 90.0),
    ("MFJ4", -20.0, 20.0),
    ("MFJ3", -15.0, 90.0),
    ("MFJ2", 0.0, 90.0),
    ("MFJ1", 0.0, 90.0),
    ("RFJ4", -20.0, 20.0),
    ("RFJ3", -15.0, 90.0),
    ("RFJ2", 0.0, 90.0),
    ("RFJ1", 0.0, 90.0),
    ("LFJ5", 0.0, 45.0),
    ("LFJ4", -20.0, 20.0),
    ("LFJ3", -15.0, 90.0),
    ("LFJ2", 0.0, 90.0),
    ("LFJ1", 0.0, 90.0),
    ("THJ5", -60.0, 60.0),
    ("THJ4", 0.0, 70.0),
    ("THJ3", -12.0, 12.0),
    ("THJ2", -40.0, 40.0),
    ("THJ1", -15.0, 90.0),
];
const THESIS_PRINTED_FF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 80.0,
        d_mm: 33.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 3,
        joint: "FFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 4,
        joint: "FFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 5,
        joint: "FFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 6,
        joint: "FFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_PRINTED_MF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 90.0,
        d_mm: 11.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 7,
        joint: "MFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 8,
        joint: "MFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 9,
        joint: "MFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 10,
        joint: "MFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_PRINTED_RF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 80.0,
        d_mm: -11.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 11,
        joint: "RFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 12,
        joint: "RFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 13,
        joint: "RFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 14,
        joint: "RFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_PRINTED_LF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 0.0,
        d_mm: -50.02,
        alpha_deg: -55.0,
        offset_deg: -90.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 15,
        joint: "LFJ5",
        a_mm: 26.2,
        d_mm: 67.1027,
        alpha_deg: -90.0,
        offset_deg: 90.0,
        lower_deg: 0.0,
        upper_deg: 40.0,
    },
    ThesisRow {
        number: 16,
        joint: "LFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 55.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 17,
        joint: "LFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 18,
        joint: "LFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 19,
        joint: "LFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_PRINTED_TH: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 8.5,
        d_mm: 20.88,
        alpha_deg: -45.0,
        offset_deg: -90.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 20,
        joint: "THJ5",
        a_mm: 0.0,
        d_mm: 41.35,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -60.0,
        upper_deg: 60.0,
    },
    ThesisRow {
        number: 21,
        joint: "THJ4",
        a_mm: 38.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 90.0,
        lower_deg: 0.0,
        upper_deg: 75.0,
    },
    ThesisRow {
        number: 22,
        joint: "THJ3",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -15.0,
        upper_deg: 15.0,
    },
    ThesisRow {
        number: 23,
        joint: "THJ2",
        a_mm: 32.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 30.0,
    },
    ThesisRow {
        number: 24,
        joint: "THJ1",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -90.0,
        upper_deg: 10.0,
    },
];
const THESIS_INTERPRETED_FF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 80.0,
        d_mm: 33.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 3,
        joint: "FFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 4,
        joint: "FFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 5,
        joint: "FFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 6,
        joint: "FFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_INTERPRETED_MF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 90.0,
        d_mm: 11.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 7,
        joint: "MFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 8,
        joint: "MFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 9,
        joint: "MFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 10,
        joint: "MFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_INTERPRETED_RF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 80.0,
        d_mm: -11.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 11,
        joint: "RFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 12,
        joint: "RFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 13,
        joint: "RFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 14,
        joint: "RFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_INTERPRETED_LF: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 0.0,
        d_mm: -50.02,
        alpha_deg: -55.0,
        offset_deg: -90.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 15,
        joint: "LFJ5",
        a_mm: 26.2,
        d_mm: 67.1027,
        alpha_deg: 90.0,
        offset_deg: 90.0,
        lower_deg: 0.0,
        upper_deg: 40.0,
    },
    ThesisRow {
        number: 16,
        joint: "LFJ4",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 55.0,
        lower_deg: -25.0,
        upper_deg: 25.0,
    },
    ThesisRow {
        number: 17,
        joint: "LFJ3",
        a_mm: 45.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -10.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 18,
        joint: "LFJ2",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
    ThesisRow {
        number: 19,
        joint: "LFJ1",
        a_mm: 24.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: 0.0,
        upper_deg: 90.0,
    },
];
const THESIS_INTERPRETED_TH: &[ThesisRow] = &[
    ThesisRow {
        number: 1,
        joint: "WRJ2",
        a_mm: 20.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 10.0,
    },
    ThesisRow {
        number: 2,
        joint: "WRJ1",
        a_mm: 8.5,
        d_mm: 20.88,
        alpha_deg: 45.0,
        offset_deg: 90.0,
        lower_deg: -45.0,
        upper_deg: 35.0,
    },
    ThesisRow {
        number: 20,
        joint: "THJ5",
        a_mm: 0.0,
        d_mm: 41.35,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -60.0,
        upper_deg: 60.0,
    },
    ThesisRow {
        number: 21,
        joint: "THJ4",
        a_mm: 38.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: -90.0,
        lower_deg: 0.0,
        upper_deg: 75.0,
    },
    ThesisRow {
        number: 22,
        joint: "THJ2",
        a_mm: 0.0,
        d_mm: 0.0,
        alpha_deg: -90.0,
        offset_deg: 0.0,
        lower_deg: -30.0,
        upper_deg: 30.0,
    },
    ThesisRow {
        number: 23,
        joint: "THJ3",
        a_mm: 32.0,
        d_mm: 0.0,
        alpha_deg: 90.0,
        offset_deg: 0.0,
        lower_deg: -15.0,
        upper_deg: 15.0,
    },
    ThesisRow {
        number: 24,
        joint: "THJ1",
        a_mm: 25.0,
        d_mm: 0.0,
        alpha_deg: 0.0,
        offset_deg: 0.0,
        lower_deg: -90.0,
        upper_deg: 10.0,
    },
];
