//! Built-in hands: dexhand's own data for the Shadow Dexterous Hand E3M5 (right), and the
//! thesis's Appendix A table, kept once as printed, with the list of its misprints
//! ([`THESIS_MISPRINTS`]) from which the interpreted (repaired) table is derived.
//!
//! The official rows were written from the numbers of the DH table derived from the official
//! URDF (`sr_hand_e3m5_right.urdf`; docs/DESIGN.md section 1): they reproduce its fingertip frames.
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

/// Joint names of the Shadow Hand in the thesis order (docs/DESIGN.md section 0).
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

/// The Shadow Hand's joint velocity limits, rad/s, as the official URDF rates them (`<limit
/// velocity>` of `sr_hand_c6m2_right.urdf`): 4 rad/s for THJ5, THJ4, THJ3 and THJ1, 2 rad/s
/// for every other joint.
pub const SHADOW_FAST_JOINTS: [&str; 4] = ["THJ5", "THJ4", "THJ3", "THJ1"];

/// Inertia of the links about each motor's coordinate at the straight hand (all joints 0),
/// kg m², from the official URDF's `<inertial>` (`sr_hand_c6m2_right.urdf`): every link
/// distal to the joint, `sum m |v_c|^2 + w^T I w` per unit joint speed; a pair's coordinate
/// `J0 = J1 + J2` moves each of its joints by half (the free split). The joint side of the
/// closed loop's backlash (docs/DESIGN.md section 12).
pub const SHADOW_JOINT_SIDE_INERTIA: [(&str, f64); 20] = [
    ("WRJ2", 1.1702e-2),
    ("WRJ1", 6.3419e-3),
    ("FFJ4", 1.7536e-4),
    ("FFJ3", 1.7464e-4),
    ("FFJ0", 1.0939e-5),
    ("MFJ4", 1.7536e-4),
    ("MFJ3", 1.7464e-4),
    ("MFJ0", 1.0939e-5),
    ("RFJ4", 1.7536e-4),
    ("RFJ3", 1.7464e-4),
    ("RFJ0", 1.0939e-5),
    ("LFJ5", 2.9767e-4),
    ("LFJ4", 1.7536e-4),
    ("LFJ3", 1.7464e-4),
    ("LFJ0", 1.0939e-5),
    ("THJ5", 5.8000e-6),
    ("THJ4", 2.2361e-4),
    ("THJ3", 5.0449e-5),
    ("THJ2", 4.9349e-5),
    ("THJ1", 5.8812e-6),
];

/// Inertia of each distal pair along its split direction `(dJ1, dJ2) = (+1, -1)` at the
/// straight finger, kg m², from the same `<inertial>` data as [`SHADOW_JOINT_SIDE_INERTIA`]:
/// what resists the pair's split when a contact loads one of its joints more than the other.
pub const SHADOW_SPLIT_INERTIA: [(&str, f64); 4] = [
    ("FFJ0", 1.3381e-5),
    ("MFJ0", 1.3381e-5),
    ("RFJ0", 1.3381e-5),
    ("LFJ0", 1.3381e-5),
];

fn shadow_velocities() -> Vec<(String, f64)> {
    SHADOW_JOINTS
        .iter()
        .map(|j| {
            let v = if SHADOW_FAST_JOINTS.contains(j) {
                4.0
            } else {
                2.0
            };
            (j.to_string(), v)
        })
        .collect()
}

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
        velocities: shadow_velocities(),
    }
}

/// The thesis's Appendix A table for some chains (`FF`, `MF`, `RF`, `LF`, `TH`; other names
/// are skipped): `interpreted = true` applies the repairs of [`THESIS_MISPRINTS`] to the print
/// (docs/DESIGN.md section 1), `false` keeps the print (then the LF and TH chains disagree with
/// the others about the wrist, and [`DhTable::build`] refuses to merge them). The thesis's
/// `theta` is the joint coordinate; limits are the printed ones, reordered to
/// `[lower, upper]`.
pub fn thesis_table(interpreted: bool, chains: &[&str]) -> DhTable {
    let chains = chains
        .iter()
        .filter_map(|c| {
            let rows = thesis_rows(interpreted, c)?;
            Some(DhChain {
                name: c.to_string(),
                tip: format!("{}tip", c.to_ascii_lowercase()),
                rows: rows.into_iter().map(ThesisRow::to_row).collect(),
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
        velocities: shadow_velocities(),
    }
}

/// The rows of one chain of Appendix A in the thesis's units (`None` for a chain it does not
/// have): as printed, or (`interpreted = true`) with [`THESIS_MISPRINTS`] repaired.
pub fn thesis_rows(interpreted: bool, chain: &str) -> Option<Vec<ThesisRow>> {
    let (_, printed) = THESIS_PRINTED.iter().find(|(c, _)| *c == chain)?;
    let mut rows = printed.to_vec();
    if interpreted {
        for fix in THESIS_MISPRINTS.iter().filter(|f| f.chain == chain) {
            let row = rows
                .iter_mut()
                .find(|r| r.number == fix.row)
                .expect("every misprint names a printed row of its chain");
            debug_assert_eq!(row.get(fix.column), fix.printed, "{fix:?}");
            row.set(fix.column, fix.repaired);
        }
    }
    Some(rows)
}

/// A row of the thesis's Appendix A, in its units (mm, degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisRow {
    /// The thesis's row (joint) number; the wrist rows 1 and 2 are printed in every chain.
    pub number: u32,
    /// Joint name.
    pub joint: &'static str,
    /// Link length `a` (mm).
    pub a_mm: f64,
    /// Link offset `d` (mm).
    pub d_mm: f64,
    /// Link twist `alpha` (deg).
    pub alpha_deg: f64,
    /// Constant added to the joint coordinate (deg).
    pub offset_deg: f64,
    /// Lower limit (deg).
    pub lower_deg: f64,
    /// Upper limit (deg).
    pub upper_deg: f64,
}

/// A column of Appendix A.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThesisColumn {
    /// The joint the row rotates (its name, from the row number).
    Joint,
    /// `a` (mm).
    A,
    /// `d` (mm).
    D,
    /// `alpha` (deg).
    Alpha,
    /// `theta` offset (deg).
    Offset,
    /// Lower limit (deg).
    Lower,
    /// Upper limit (deg).
    Upper,
}

impl ThesisColumn {
    /// Every column, in the order of [`ThesisRow`]'s fields.
    pub const ALL: [Self; 7] = [
        Self::Joint,
        Self::A,
        Self::D,
        Self::Alpha,
        Self::Offset,
        Self::Lower,
        Self::Upper,
    ];
}

/// One cell of Appendix A: a joint name or a number in the thesis's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThesisValue {
    /// A joint name ([`ThesisColumn::Joint`]).
    Joint(&'static str),
    /// A number (mm or deg, the other columns).
    Number(f64),
}

impl ThesisRow {
    /// The cell in `column`.
    pub fn get(&self, column: ThesisColumn) -> ThesisValue {
        match column {
            ThesisColumn::Joint => ThesisValue::Joint(self.joint),
            ThesisColumn::A => ThesisValue::Number(self.a_mm),
            ThesisColumn::D => ThesisValue::Number(self.d_mm),
            ThesisColumn::Alpha => ThesisValue::Number(self.alpha_deg),
            ThesisColumn::Offset => ThesisValue::Number(self.offset_deg),
            ThesisColumn::Lower => ThesisValue::Number(self.lower_deg),
            ThesisColumn::Upper => ThesisValue::Number(self.upper_deg),
        }
    }

    fn set(&mut self, column: ThesisColumn, value: ThesisValue) {
        use ThesisValue::{Joint, Number};
        match (column, value) {
            (ThesisColumn::Joint, Joint(name)) => self.joint = name,
            (ThesisColumn::A, Number(v)) => self.a_mm = v,
            (ThesisColumn::D, Number(v)) => self.d_mm = v,
            (ThesisColumn::Alpha, Number(v)) => self.alpha_deg = v,
            (ThesisColumn::Offset, Number(v)) => self.offset_deg = v,
            (ThesisColumn::Lower, Number(v)) => self.lower_deg = v,
            (ThesisColumn::Upper, Number(v)) => self.upper_deg = v,
            _ => panic!("a misprint's value {value:?} does not fit its column {column:?}"),
        }
    }

    fn to_row(self) -> DhRow {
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

/// One misprint of Appendix A and its repair: the cell of `chain`'s row `row` in `column` is
/// printed as `printed` and read as `repaired` (docs/DESIGN.md section 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Misprint {
    /// The chain (`FF`, `MF`, `RF`, `LF`, `TH`).
    pub chain: &'static str,
    /// The thesis's row number within that chain.
    pub row: u32,
    /// The column.
    pub column: ThesisColumn,
    /// The value as printed.
    pub printed: ThesisValue,
    /// The repaired value.
    pub repaired: ThesisValue,
    /// Why the print is wrong, in short.
    pub why: &'static str,
}

const WRIST_TWIST: &str = "the wrist row is shared by every chain: LF and TH print -90, as the \
    real hand's WRJ2 row; +90 turns all after it by 180 deg about the forearm's axis (the index \
    finger lands on the little finger's side and flexes towards the back of the hand)";
const THUMB_BASE: &str = "offset -90 puts the thumb base 8.5 mm from the wrist axes towards \
    the back of the hand; +90 puts it on the palm side, as the real hand's (8.6 mm); alpha \
    negated as well keeps the THJ5 axis, since Rz(180) Rx(-alpha) and Rx(alpha) turn z alike";
const THUMB_MIDDLE: &str = "rows 22 and 23 share one origin (a = d = 0 in row 22); at q = 0 \
    the row-22 axis is parallel to THJ1's and the row-23 axis to THJ4's, as the real hand's \
    THJ2 and THJ3 axes are: the names swap, and the limits with them";

/// The misprints of Appendix A that the interpreted table repairs ([`thesis_table`] with
/// `interpreted = true`): every cell not listed is read as printed.
pub const THESIS_MISPRINTS: &[Misprint] = &[
    wrist_twist("FF"),
    wrist_twist("MF"),
    wrist_twist("RF"),
    Misprint {
        chain: "LF",
        row: 15,
        column: ThesisColumn::Alpha,
        printed: ThesisValue::Number(-90.0),
        repaired: ThesisValue::Number(90.0),
        why: "with -90 the LFJ3-LFJ1 axes lie along the palm's length and the finger sticks out \
            sideways; +90, as the real hand's LFJ5 row, makes them parallel to the other \
            fingers' flexion axes",
    },
    Misprint {
        chain: "TH",
        row: 2,
        column: ThesisColumn::Alpha,
        printed: ThesisValue::Number(-45.0),
        repaired: ThesisValue::Number(45.0),
        why: THUMB_BASE,
    },
    Misprint {
        chain: "TH",
        row: 2,
        column: ThesisColumn::Offset,
        printed: ThesisValue::Number(-90.0),
        repaired: ThesisValue::Number(90.0),
        why: THUMB_BASE,
    },
    Misprint {
        chain: "TH",
        row: 21,
        column: ThesisColumn::Offset,
        printed: ThesisValue::Number(90.0),
        repaired: ThesisValue::Number(-90.0),
        why: "+90 points the 38 mm phalanx from THJ4 back at the wrist; -90, as the real hand's \
            THJ4 row, points it away",
    },
    thumb_middle(
        22,
        ThesisColumn::Joint,
        ThesisValue::Joint("THJ3"),
        ThesisValue::Joint("THJ2"),
    ),
    thumb_middle(
        22,
        ThesisColumn::Lower,
        ThesisValue::Number(-15.0),
        ThesisValue::Number(-30.0),
    ),
    thumb_middle(
        22,
        ThesisColumn::Upper,
        ThesisValue::Number(15.0),
        ThesisValue::Number(30.0),
    ),
    thumb_middle(
        23,
        ThesisColumn::Joint,
        ThesisValue::Joint("THJ2"),
        ThesisValue::Joint("THJ3"),
    ),
    thumb_middle(
        23,
        ThesisColumn::Lower,
        ThesisValue::Number(-30.0),
        ThesisValue::Number(-15.0),
    ),
    thumb_middle(
        23,
        ThesisColumn::Upper,
        ThesisValue::Number(30.0),
        ThesisValue::Number(15.0),
    ),
];

const fn wrist_twist(chain: &'static str) -> Misprint {
    Misprint {
        chain,
        row: 1,
        column: ThesisColumn::Alpha,
        printed: ThesisValue::Number(90.0),
        repaired: ThesisValue::Number(-90.0),
        why: WRIST_TWIST,
    }
}

const fn thumb_middle(
    row: u32,
    column: ThesisColumn,
    printed: ThesisValue,
    repaired: ThesisValue,
) -> Misprint {
    Misprint {
        chain: "TH",
        row,
        column,
        printed,
        repaired,
        why: THUMB_MIDDLE,
    }
}

/// A printed row: number, joint, `a` (mm), `d` (mm), `alpha` (deg), offset (deg),
/// `[lower, upper]` (deg).
const fn row(
    number: u32,
    joint: &'static str,
    a_mm: f64,
    d_mm: f64,
    alpha_deg: f64,
    offset_deg: f64,
    [lower_deg, upper_deg]: [f64; 2],
) -> ThesisRow {
    ThesisRow {
        number,
        joint,
        a_mm,
        d_mm,
        alpha_deg,
        offset_deg,
        lower_deg,
        upper_deg,
    }
}

/// Appendix A as printed, one table per chain; joint names from the row numbers, limits
/// reordered to `[lower, upper]`.
const THESIS_PRINTED: [(&str, &[ThesisRow]); 5] = [
    (
        "FF",
        &[
            row(1, "WRJ2", 20.0, 0.0, 90.0, 0.0, [-30.0, 10.0]),
            row(2, "WRJ1", 80.0, 33.0, 90.0, 0.0, [-45.0, 35.0]),
            row(3, "FFJ4", 0.0, 0.0, -90.0, 0.0, [-25.0, 25.0]),
            row(4, "FFJ3", 45.0, 0.0, 0.0, 0.0, [-10.0, 90.0]),
            row(5, "FFJ2", 25.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
            row(6, "FFJ1", 24.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
        ],
    ),
    (
        "MF",
        &[
            row(1, "WRJ2", 20.0, 0.0, 90.0, 0.0, [-30.0, 10.0]),
            row(2, "WRJ1", 90.0, 11.0, 90.0, 0.0, [-45.0, 35.0]),
            row(7, "MFJ4", 0.0, 0.0, -90.0, 0.0, [-25.0, 25.0]),
            row(8, "MFJ3", 45.0, 0.0, 0.0, 0.0, [-10.0, 90.0]),
            row(9, "MFJ2", 25.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
            row(10, "MFJ1", 24.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
        ],
    ),
    (
        "RF",
        &[
            row(1, "WRJ2", 20.0, 0.0, 90.0, 0.0, [-30.0, 10.0]),
            row(2, "WRJ1", 80.0, -11.0, 90.0, 0.0, [-45.0, 35.0]),
            row(11, "RFJ4", 0.0, 0.0, -90.0, 0.0, [-25.0, 25.0]),
            row(12, "RFJ3", 45.0, 0.0, 0.0, 0.0, [-10.0, 90.0]),
            row(13, "RFJ2", 25.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
            row(14, "RFJ1", 24.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
        ],
    ),
    (
        "LF",
        &[
            row(1, "WRJ2", 20.0, 0.0, -90.0, 0.0, [-30.0, 10.0]),
            row(2, "WRJ1", 0.0, -50.02, -55.0, -90.0, [-45.0, 35.0]),
            row(15, "LFJ5", 26.2, 67.1027, -90.0, 90.0, [0.0, 40.0]),
            row(16, "LFJ4", 0.0, 0.0, -90.0, 55.0, [-25.0, 25.0]),
            row(17, "LFJ3", 45.0, 0.0, 0.0, 0.0, [-10.0, 90.0]),
            row(18, "LFJ2", 25.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
            row(19, "LFJ1", 24.0, 0.0, 0.0, 0.0, [0.0, 90.0]),
        ],
    ),
    (
        "TH",
        &[
            row(1, "WRJ2", 20.0, 0.0, -90.0, 0.0, [-30.0, 10.0]),
            row(2, "WRJ1", 8.5, 20.88, -45.0, -90.0, [-45.0, 35.0]),
            row(20, "THJ5", 0.0, 41.35, -90.0, 0.0, [-60.0, 60.0]),
            row(21, "THJ4", 38.0, 0.0, 90.0, 90.0, [0.0, 75.0]),
            row(22, "THJ3", 0.0, 0.0, -90.0, 0.0, [-15.0, 15.0]),
            row(23, "THJ2", 32.0, 0.0, 90.0, 0.0, [-30.0, 30.0]),
            row(24, "THJ1", 25.0, 0.0, 0.0, 0.0, [-90.0, 10.0]),
        ],
    ),
];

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
