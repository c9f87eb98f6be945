//! Random valid models (URDF, MJCF, DH tables) and the large structures that edits graft
//! onto any model: long chains, deep nesting, include graphs.

use crate::rng::Rng;
use std::fmt::Write as _;

fn f(x: f64) -> String {
    format!("{x:.6}")
}

fn xyz(v: [f64; 3]) -> String {
    format!("{} {} {}", f(v[0]), f(v[1]), f(v[2]))
}

/// A random URDF hand: a tree of 1 to 12 joints (revolute, continuous, prismatic, fixed)
/// below a base link, with random origins and axes, and a mimic tag now and then.
pub fn random_urdf(rng: &mut Rng) -> String {
    let n = 1 + rng.below(12);
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"generated\">\n  <link name=\"base\"/>\n",
    );
    let mut links = vec!["base".to_string()];
    let mut moving: Vec<String> = Vec::new();
    for i in 0..n {
        // mostly chains (fingers), sometimes a new branch
        let parent = if rng.chance(0.7) {
            links.last().cloned().unwrap_or_default()
        } else {
            rng.pick(&links).clone()
        };
        let link = format!("l{i}");
        let kind = *rng.pick(&[
            "revolute",
            "revolute",
            "revolute",
            "continuous",
            "prismatic",
            "fixed",
        ]);
        let axis = if rng.chance(0.5) {
            *rng.pick(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        } else {
            rng.unit()
        };
        let origin = [
            rng.range(-0.03, 0.03),
            rng.range(-0.03, 0.03),
            rng.range(0.0, 0.05),
        ];
        let rpy = [
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        ];
        let lo = rng.range(-1.5, 0.0);
        let hi = rng.range(0.0, 1.5);
        let _ = writeln!(s, "  <link name=\"{link}\"><inertial><mass value=\"0.01\"/><inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial></link>");
        let _ = write!(
            s,
            "  <joint name=\"j{i}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{link}\"/><origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>",
            xyz(origin),
            xyz(rpy),
            xyz(axis)
        );
        if kind != "fixed" {
            let _ = write!(
                s,
                "<limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/>",
                f(lo),
                f(hi)
            );
            if !moving.is_empty() && rng.chance(0.1) {
                let _ = write!(
                    s,
                    "<mimic joint=\"{}\" multiplier=\"{}\" offset=\"0\"/>",
                    rng.pick(&moving),
                    f(rng.range(-2.0, 2.0))
                );
            }
            moving.push(format!("j{i}"));
        }
        s.push_str("</joint>\n");
        links.push(link);
    }
    s.push_str("</robot>\n");
    s
}

/// A random MJCF hand: nested bodies with hinge and slide joints, poses in each orientation
/// form, default classes, fingertip sites, and a tendon or equality coupling now and then.
pub fn random_mjcf(rng: &mut Rng) -> String {
    let degrees = rng.chance(0.5);
    let mut s = format!(
        "<mujoco model=\"generated\">\n  <compiler angle=\"{}\" autolimits=\"true\"/>\n  <default>\n    <joint damping=\"0.1\"/>\n    <default class=\"fin\"><joint range=\"{}\"/><site size=\"0.001\"/></default>\n  </default>\n  <worldbody>\n",
        if degrees { "degree" } else { "radian" },
        if degrees { "-30 60" } else { "-0.5 1.0" }
    );
    let fingers = 1 + rng.below(4);
    let mut joints: Vec<String> = Vec::new();
    let mut pairs: Vec<(String, String)> = Vec::new();
    s.push_str("    <body name=\"palm\" pos=\"0 0 0.1\">\n");
    for fi in 0..fingers {
        let segs = 1 + rng.below(4);
        let mut close = String::new();
        let mut prev: Option<String> = None;
        for k in 0..segs {
            let orient = match rng.below(5) {
                0 => String::new(),
                1 => format!(" quat=\"{}\"", {
                    let u = rng.unit();
                    format!("{} {}", f(rng.range(0.2, 1.0)), xyz(u))
                }),
                2 => format!(
                    " euler=\"{}\"",
                    xyz([
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0)
                    ])
                ),
                3 => format!(
                    " axisangle=\"{} {}\"",
                    xyz(rng.unit()),
                    f(rng.range(-1.0, 1.0))
                ),
                _ => " zaxis=\"0 1 0\"".to_string(),
            };
            let body = format!("f{fi}b{k}");
            let _ = writeln!(
                s,
                "{:indent$}<body name=\"{body}\" pos=\"{}\"{orient} childclass=\"fin\">",
                "",
                xyz([
                    rng.range(-0.02, 0.02),
                    rng.range(-0.02, 0.02),
                    rng.range(0.01, 0.04)
                ]),
                indent = 6 + 2 * k
            );
            let jname = format!("f{fi}j{k}");
            let kind = if rng.chance(0.1) { "slide" } else { "hinge" };
            let range = if kind == "slide" {
                " range=\"0 0.01\""
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "{:indent$}<joint name=\"{jname}\" type=\"{kind}\" axis=\"{}\"{range}/>",
                "",
                xyz(rng.unit()),
                indent = 8 + 2 * k
            );
            if let Some(p) = &prev {
                pairs.push((p.clone(), jname.clone()));
            }
            prev = Some(jname.clone());
            joints.push(jname);
            close.insert_str(0, &format!("{:indent$}</body>\n", "", indent = 6 + 2 * k));
        }
        let _ = writeln!(
            s,
            "{:indent$}<site name=\"tip{fi}\" pos=\"0 0 0.02\"/>",
            "",
            indent = 8 + 2 * segs
        );
        s.push_str(&close);
    }
    s.push_str("    </body>\n  </worldbody>\n");
    if !pairs.is_empty() && rng.chance(0.3) {
        let (a, b) = rng.pick(&pairs).clone();
        let _ = writeln!(
            s,
            "  <tendon><fixed name=\"t0\"><joint joint=\"{a}\" coef=\"1\"/><joint joint=\"{b}\" coef=\"1\"/></fixed></tendon>"
        );
    }
    if joints.len() > 1 && rng.chance(0.3) {
        let _ = writeln!(
            s,
            "  <equality><joint joint1=\"{}\" joint2=\"{}\" polycoef=\"0 {} 0 0 0\"/></equality>",
            joints[joints.len() - 1],
            joints[0],
            f(rng.range(-1.0, 1.0))
        );
    }
    s.push_str("</mujoco>\n");
    s
}

/// A random DH table file: 1 to 5 chains of 1 to 5 rows in the `[official.*]` form, with
/// limits, a base frame and couplings of the J1/J2 pairs.
pub fn random_dh(rng: &mut Rng) -> String {
    let chains = ["FF", "MF", "RF", "LF", "TH"];
    let n = 1 + rng.below(chains.len());
    let mut s = String::from("[frame0]\nbase_in_forearm = [\n  [0, 1, 0, 0],\n  [0, 0, 1, -10],\n  [1, 0, 0, 213.01],\n  [0, 0, 0, 1],\n]\n\n");
    let mut limits = String::from("[limits_official]\n");
    let mut coupling = String::from("[coupling]\n");
    let mut body = String::new();
    for c in &chains[..n] {
        let rows = 1 + rng.below(5);
        let names: Vec<String> = (0..rows).map(|k| format!("{c}J{}", rows - k)).collect();
        let _ = writeln!(body, "[official.{c}]");
        let _ = writeln!(
            body,
            "joints = [{}]",
            names
                .iter()
                .map(|j| format!("\"{j}\""))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(body, "tip_frame = \"rh_{}tip\"", c.to_ascii_lowercase());
        body.push_str("rows = [\n");
        for _ in 0..rows {
            let _ = writeln!(
                body,
                "  [{}, {}, {}, {}],",
                f(rng.range(0.0, 50.0)),
                f(rng.range(-10.0, 10.0)),
                f(rng.range(-1.6, 1.6)),
                f(rng.range(-1.6, 1.6))
            );
        }
        body.push_str("]\n\n");
        for j in &names {
            let _ = writeln!(
                limits,
                "{j} = [{}, {}]",
                f(rng.range(-1.0, 0.0)),
                f(rng.range(0.0, 1.5))
            );
        }
        if rows >= 2 {
            let _ = writeln!(coupling, "{c}J1 = \"{c}J2\"");
        }
    }
    s.push_str(&coupling);
    s.push('\n');
    s.push_str(&limits);
    s.push('\n');
    s.push_str(&body);
    s
}

/// `len` links and revolute joints chained below link `parent` (URDF text to insert into
/// `<robot>`).
pub fn urdf_chain(parent: &str, len: usize) -> String {
    let mut s = String::with_capacity(len * 260);
    let mut prev = parent.to_string();
    for i in 0..len {
        let link = format!("zc{i}");
        let _ = writeln!(
            s,
            "<link name=\"{link}\"/><joint name=\"zj{i}\" type=\"revolute\"><parent link=\"{prev}\"/><child link=\"{link}\"/><origin xyz=\"0 0 0.001\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
        );
        prev = link;
    }
    s
}

/// `len` nested bodies, each with a hinge (MJCF text to insert into `<worldbody>`).
pub fn mjcf_chain(len: usize) -> String {
    let mut s = String::with_capacity(len * 110);
    for i in 0..len {
        let _ = write!(
            s,
            "<body name=\"zb{i}\" pos=\"0 0 0.001\"><joint name=\"zj{i}\" axis=\"0 0 1\" range=\"-1 1\"/>"
        );
    }
    s.push_str("<site name=\"ztip\"/>");
    for _ in 0..len {
        s.push_str("</body>");
    }
    s
}

/// A DH chain `ZZ` of `len` rows added to a DH table text: the chain table at the end and
/// its limits under `[limits_official]` (a new table if there is none).
pub fn dh_chain(text: &[u8], len: usize) -> Vec<u8> {
    let mut limits = String::with_capacity(len * 24);
    let mut table = String::with_capacity(len * 40);
    table.push_str("\n[official.ZZ]\ntip_frame = \"zztip\"\njoints = [");
    for i in 0..len {
        if i > 0 {
            table.push_str(", ");
        }
        let _ = write!(table, "\"ZZJ{i}\"");
        let _ = writeln!(limits, "ZZJ{i} = [-1, 1]");
    }
    table.push_str("]\nrows = [\n");
    for _ in 0..len {
        table.push_str("  [1, 0.5, 0.1, 0],\n");
    }
    table.push_str("]\n");
    let header = b"[limits_official]";
    let mut out = match text.windows(header.len()).position(|w| w == header) {
        Some(p) => {
            let at = p + header.len();
            let at = text[at..]
                .iter()
                .position(|&b| b == b'\n')
                .map(|k| at + k + 1)
                .unwrap_or(text.len());
            [&text[..at], limits.as_bytes(), &text[at..]].concat()
        }
        None => [text, b"\n[limits_official]\n", limits.as_bytes()].concat(),
    };
    out.extend_from_slice(table.as_bytes());
    out
}

/// An MJCF file that holds only `inner` in `<mujoco>`.
pub fn mjcf_wrapper(inner: &str) -> Vec<u8> {
    format!("<mujoco>{inner}</mujoco>\n").into_bytes()
}

/// MJCF files `{prefix}0.xml` to `{prefix}{levels - 1}.xml`, each including the next `fanout`
/// times, the last holding only `last`: a chain of includes (`fanout` 1) or a bomb (2).
pub fn include_ladder(
    prefix: &str,
    levels: usize,
    fanout: usize,
    last: &str,
) -> Vec<(String, Vec<u8>)> {
    (0..levels)
        .map(|l| {
            let inner = if l + 1 < levels {
                format!("<include file=\"{prefix}{}.xml\"/>", l + 1).repeat(fanout)
            } else {
                last.to_string()
            };
            (format!("{prefix}{l}.xml"), mjcf_wrapper(&inner))
        })
        .collect()
}
