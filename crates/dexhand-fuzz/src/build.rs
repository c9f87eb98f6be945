//! From a [`Plan`] to a [`Case`]: the base input (a seed file of the corpus or of the shared
//! models, or one generated from the plan's seed), the edits applied in order, and how the
//! case is run.

use crate::case::{Case, CliOutput, Format, Run};
use crate::generate::{cli, models};
use crate::mutate::json::{self, Json, JsonEdit};
use crate::mutate::{size_of, text, xml, Edit, Plan, ATTR_VALUES, ELEMENT_NAMES, TOML_VALUES};
use crate::regressions::GOOD_TARGETS;
use crate::rng::Rng;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// A seed input: a file and the files beside it that it may include.
#[derive(Debug, Clone)]
pub struct Seed {
    /// Where it comes from (for reports).
    pub label: String,
    /// Its content.
    pub text: Vec<u8>,
    /// Other files of its folder, `(relative name, content)` (MJCF includes).
    pub siblings: Vec<(String, Vec<u8>)>,
}

/// The seed inputs of every format.
#[derive(Debug, Clone, Default)]
pub struct Seeds {
    /// URDF files.
    pub urdf: Vec<Seed>,
    /// MJCF files.
    pub mjcf: Vec<Seed>,
    /// DH table files.
    pub dh: Vec<Seed>,
    /// JSONL problem files.
    pub jsonl: Vec<Seed>,
    /// CSV matrices.
    pub csv: Vec<Seed>,
}

/// The crate's corpus folder (`corpus/`, with `seeds/` and `regressions/`).
pub fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus")
}

/// The shared folder of the official models (`$DEXHAND_SHARED`, else `../shared` beside the
/// checkout), if it holds `models/`.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("DEXHAND_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    dir.join("models").is_dir().then_some(dir)
}

impl Seeds {
    /// The corpus seeds (`corpus/seeds/FORMAT/`) and, with `shared`, the official models of
    /// `shared/models` (URDF, MJCF and the DH table).
    pub fn load(shared: Option<&Path>) -> Self {
        let seeds = corpus_dir().join("seeds");
        let mut s = Self {
            urdf: read_seeds(&seeds.join("urdf"), "urdf"),
            mjcf: read_seeds(&seeds.join("mjcf"), "xml"),
            dh: read_seeds(&seeds.join("dh"), "toml"),
            jsonl: read_seeds(&seeds.join("jsonl"), "jsonl"),
            csv: read_seeds(&seeds.join("csv"), "csv"),
        };
        if let Some(shared) = shared {
            let m = shared.join("models");
            for dir in [
                "dex-urdf/shadow_hand",
                "dex-urdf/allegro_hand",
                "dex-urdf/leap_hand",
                "dex-urdf/schunk_hand",
                "sr_common",
            ] {
                s.urdf.extend(
                    read_seeds(&m.join(dir), "urdf")
                        .into_iter()
                        .filter(|x| !x.label.contains("_glb") && !x.label.contains("left")),
                );
            }
            s.mjcf.extend(
                read_seeds(&m.join("mujoco_menagerie/shadow_hand"), "xml")
                    .into_iter()
                    .filter(|x| x.label.contains("right")),
            );
            if let Ok(text) = std::fs::read(m.join("shadow_hand_dh.toml")) {
                s.dh.push(Seed {
                    label: "shared shadow_hand_dh.toml".into(),
                    text,
                    siblings: Vec::new(),
                });
            }
        }
        s
    }

    /// The seeds of `format` (none for `args`).
    pub fn of(&self, format: Format) -> &[Seed] {
        match format {
            Format::Urdf => &self.urdf,
            Format::Mjcf => &self.mjcf,
            Format::Dh => &self.dh,
            Format::Jsonl => &self.jsonl,
            Format::Csv => &self.csv,
            Format::Args => &[],
        }
    }
}

/// The `*.EXT` files of `dir`, sorted; MJCF files (`xml`) with the other `.xml` files of `dir`
/// and the files of `dir/include/` as siblings.
fn read_seeds(dir: &Path, ext: &str) -> Vec<Seed> {
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(d) => d
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == ext))
            .collect(),
        Err(_) => return Vec::new(),
    };
    paths.sort();
    let mut include: Vec<(String, Vec<u8>)> = Vec::new();
    if let Ok(d) = std::fs::read_dir(dir.join("include")) {
        let mut inc: Vec<PathBuf> = d.filter_map(|e| e.ok().map(|e| e.path())).collect();
        inc.sort();
        for p in inc {
            if let (Some(n), Ok(t)) = (p.file_name(), std::fs::read(&p)) {
                include.push((format!("include/{}", n.to_string_lossy()), t));
            }
        }
    }
    let all: Vec<(String, Vec<u8>)> = paths
        .iter()
        .filter_map(|p| {
            Some((
                p.file_name()?.to_string_lossy().into_owned(),
                std::fs::read(p).ok()?,
            ))
        })
        .collect();
    all.iter()
        .map(|(name, text)| Seed {
            label: format!("{}/{name}", dir.display()),
            text: text.clone(),
            // only MJCF files include others
            siblings: if ext == "xml" {
                all.iter()
                    .filter(|(n, _)| n != name)
                    .cloned()
                    .chain(include.iter().cloned())
                    .collect()
            } else {
                Vec::new()
            },
        })
        .collect()
}

/// The `load_model` selectors of MJCF cases (`{B}`: the first body name).
const MJCF_SUFFIXES: &[&str] = &[
    "",
    "",
    "",
    "#t1={B}",
    "#t1={B}@0,0,0.02",
    "#t1={B}@1e308,0,0",
    "#t1=nope",
    "#",
    "#t1={B};t1={B}",
    "#t1={B}@nan,0,0",
    "#t1={B}@1,2",
    "#={B}",
];

/// The `load_model` selectors of DH cases.
const DH_SUFFIXES: &[&str] = &[
    "",
    "",
    "#official",
    "#interpreted",
    "#printed",
    "#printed:FF",
    "#official:FF,TH",
    "#official:NOPE",
    "#bogus",
    "#official:",
    "#official:FF,FF",
];

/// IK methods of JSONL cases.
const METHODS: &[&str] = &[
    "sdls",
    "sdls",
    "dls",
    "pinv",
    "transpose",
    "reduced-sdls",
    "esdls",
];

/// Builds the case of `plan` for `format` from `seeds`; large structures have at most `big`
/// elements.
pub fn build_case(format: Format, plan: &Plan, seeds: &Seeds, big: usize) -> Case {
    let pool = seeds.of(format);
    let k = plan.base as usize % (pool.len() + 1);
    let mut rng = Rng::new(plan.seed);
    let main = Case::main_name(format);
    let (label, base, siblings) = if k == 0 {
        ("generated".to_string(), None, Vec::new())
    } else {
        let s = &pool[k - 1];
        (s.label.clone(), Some(s.text.clone()), s.siblings.clone())
    };
    let origin = format!(
        "base {label} (seed {}), variant {}, edits {:?}",
        plan.seed, plan.variant, plan.edits
    );
    match format {
        Format::Urdf | Format::Mjcf | Format::Dh => {
            let text = base.unwrap_or_else(|| match format {
                Format::Urdf => models::random_urdf(&mut rng).into_bytes(),
                Format::Mjcf => models::random_mjcf(&mut rng).into_bytes(),
                _ => models::random_dh(&mut rng).into_bytes(),
            });
            let mut files = vec![(main, text)];
            files.extend(siblings);
            for e in &plan.edits {
                apply_model_edit(format, e, &mut files, big);
            }
            let suffix = match format {
                Format::Mjcf => {
                    let body =
                        xml::first_value(&files[0].1, "body", "name").unwrap_or_else(|| "b".into());
                    MJCF_SUFFIXES[plan.variant as usize % MJCF_SUFFIXES.len()].replace("{B}", &body)
                }
                Format::Dh => DH_SUFFIXES[plan.variant as usize % DH_SUFFIXES.len()].to_string(),
                _ => String::new(),
            };
            Case {
                format,
                files,
                run: Run::Load { suffix },
                origin,
            }
        }
        Format::Jsonl => {
            let mut lines: Vec<Json> = match &base {
                None => cli::problems(&mut rng),
                Some(t) => String::from_utf8_lossy(t)
                    .lines()
                    .map(|l| match serde_json::from_str::<serde_json::Value>(l) {
                        Ok(v) => from_value(&v),
                        Err(_) => Json::Raw(l.to_string()),
                    })
                    .collect(),
            };
            for e in &plan.edits {
                apply_json_edit(e, &mut lines, &mut rng, big.min(2000));
            }
            let mut text: Vec<u8> = lines
                .iter()
                .map(Json::to_text)
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes();
            text.push(b'\n');
            for e in &plan.edits {
                text = apply_text_edit(e, &text);
            }
            let method = METHODS[plan.variant as usize % METHODS.len()];
            Case {
                format,
                files: vec![(main, text)],
                run: cli_run(
                    &[
                        "ik",
                        "--batch",
                        "{main}",
                        "--max-iter",
                        "30",
                        "--method",
                        method,
                    ],
                    CliOutput::JsonLines,
                ),
                origin,
            }
        }
        Format::Csv => {
            let mut cells: Vec<Vec<String>> = match &base {
                None => cli::matrix(&mut rng),
                Some(t) => String::from_utf8_lossy(t)
                    .lines()
                    .map(|l| l.split(',').map(str::to_string).collect())
                    .collect(),
            };
            for e in &plan.edits {
                apply_csv_edit(e, &mut cells, &mut rng, big.min(300));
            }
            let mut text = cli::csv_text(&cells);
            for e in &plan.edits {
                text = apply_text_edit(e, &text);
            }
            let args: &[&str] = match plan.variant % 4 {
                0 => &["svd", "--matrix", "{main}", "--json"],
                1 => &[
                    "svd", "--matrix", "{main}", "--method", "estimate", "--json",
                ],
                2 => &[
                    "svd", "--matrix", "{main}", "--method", "estimate", "--k", "1", "--count",
                    "1", "--json",
                ],
                _ => &[
                    "svd", "--matrix", "{main}", "--method", "estimate", "--k", "10", "--json",
                ],
            };
            Case {
                format,
                files: vec![(main, text)],
                run: cli_run(args, CliOutput::Json),
                origin,
            }
        }
        Format::Args => build_args_case(plan, &mut rng, origin),
    }
}

/// `ik --json --max-iter 30` (a short solve) and then `tail`.
pub fn ik_quick<'a>(tail: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["ik", "--json", "--max-iter", "30"];
    args.extend_from_slice(tail);
    args
}

/// `svd` of the case's main file by the estimate method, as JSON, and then `tail`.
pub fn svd_estimate<'a>(tail: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "svd", "--matrix", "{main}", "--method", "estimate", "--json",
    ];
    args.extend_from_slice(tail);
    args
}

fn cli_run(args: &[&str], output: CliOutput) -> Run {
    Run::Cli {
        args: args.iter().map(OsString::from).collect(),
        output,
    }
}

/// `args` cases: a flag value generated for one of the templates, then edited.
fn build_args_case(plan: &Plan, rng: &mut Rng, origin: String) -> Case {
    use std::os::unix::ffi::OsStringExt;
    let template = plan.variant % 11;
    let value: String = match template {
        0 => cli::q_text(rng),
        1 => cli::targets_text(rng),
        2 => cli::q_text(rng),
        3 => rng.pick(&["0", "1", "7", "100", "1000"]).to_string(),
        4 | 5 => rng.pick(&["1", "3", "10", "0"]).to_string(),
        6 => rng.pick(&["1e-4", "0.1", "1"]).to_string(),
        7 => rng.pick(&["1", "10", "50", "0"]).to_string(),
        8 => rng.pick(&["0,0,1", "1,0,0", "0,1,0"]).to_string(),
        9 => rng
            .pick(&[
                "fixed:0.01",
                "condition:100",
                "joint-change:0.1",
                "smallest:0.1",
                "relative-error:0.5",
                "nakamura:0.01,0.1",
            ])
            .to_string(),
        _ => rng.pick(&["1", "2", "3"]).to_string(),
    };
    let mut v = value.into_bytes();
    for e in &plan.edits {
        v = apply_text_edit(e, &v);
    }
    // a NUL cannot be passed in an argument
    v.retain(|&b| b != 0);
    if template == 3 {
        // 10^4 to 10^12 problems are long legitimate runs (a million take seconds and 370 MB),
        // not attacks: the absurd counts (10^12, 2^64 - 1) stay
        let count = String::from_utf8_lossy(&v).trim().parse::<u64>();
        if count.is_ok_and(|c| c > 10_000 && c < 1_000_000_000_000) {
            v = b"10000".to_vec();
        }
    }
    let value = OsString::from_vec(v);
    let mut args: Vec<OsString> = Vec::new();
    let mut push = |xs: &[&str]| args.extend(xs.iter().map(OsString::from));
    let output = CliOutput::Json;
    let direction_target = "fftip=0.033,-0.01,0.43^0,0,1";
    match template {
        0 => push(&["fk", "--json", "--q"]),
        1 => push(&ik_quick(&["--targets"])),
        2 => push(&ik_quick(&["--targets", GOOD_TARGETS, "--q0"])),
        3 => push(&["problems", "--seed", "1", "--count"]),
        4 => push(&svd_estimate(&["--k"])),
        5 => push(&ik_quick(&[
            "--targets",
            GOOD_TARGETS,
            "--method",
            "reduced-sdls",
            "--k",
        ])),
        6 => push(&ik_quick(&["--targets", GOOD_TARGETS, "--tol"])),
        7 => push(&["ik", "--json", "--targets", GOOD_TARGETS, "--max-iter"]),
        8 => push(&ik_quick(&[
            "--targets",
            direction_target,
            "--direction-axis",
        ])),
        9 => push(&ik_quick(&[
            "--targets",
            GOOD_TARGETS,
            "--method",
            "dls",
            "--damping",
        ])),
        _ => push(&svd_estimate(&["--count"])),
    }
    args.push(value);
    let output = if template == 3 {
        CliOutput::JsonLines
    } else {
        output
    };
    let files = if matches!(template, 4 | 10) {
        vec![(
            Case::main_name(Format::Args),
            b"1,2,3\n4,5,6\n7,8,10\n0.5,0.25,1\n".to_vec(),
        )]
    } else {
        Vec::new()
    };
    Case {
        format: Format::Args,
        files,
        run: Run::Cli { args, output },
        origin,
    }
}

/// A `serde_json::Value` as a [`Json`] tree.
pub fn from_value(v: &serde_json::Value) -> Json {
    use serde_json::Value as V;
    match v {
        V::Null => Json::Raw("null".into()),
        V::Bool(b) => Json::Raw(b.to_string()),
        V::Number(n) => Json::Raw(n.to_string()),
        V::String(s) => Json::Str(s.clone()),
        V::Array(a) => Json::Arr(a.iter().map(from_value).collect()),
        V::Object(o) => Json::Obj(o.iter().map(|(k, v)| (k.clone(), from_value(v))).collect()),
    }
}

/// A text edit (structured edits of other formats leave the text as it is).
pub fn apply_text_edit(e: &Edit, t: &[u8]) -> Vec<u8> {
    let ext = |v: u8| text::EXTREMES[v as usize % text::EXTREMES.len()];
    match *e {
        Edit::Number { pick, value } => text::replace_number(t, pick, ext(value)),
        Edit::Numbers {
            every,
            offset,
            value,
        } => text::replace_numbers(t, u32::from(every), u32::from(offset), ext(value)),
        Edit::Scale { exp } => text::scale_numbers(t, i32::from(exp)),
        Edit::DeleteLine { pick } => text::delete_line(t, pick),
        Edit::DuplicateLine { pick, times } => text::duplicate_line(t, pick, u32::from(times)),
        Edit::SwapLines { a, b } => text::swap_lines(t, a, b),
        Edit::Truncate { pick } => text::truncate(t, pick),
        Edit::Insert { pick, snippet } => text::insert(
            t,
            pick,
            text::SNIPPETS[snippet as usize % text::SNIPPETS.len()],
        ),
        Edit::FlipBit { pick, bit } => text::flip_bit(t, pick, bit),
        Edit::DeleteBytes { pick, len } => text::delete_range(t, pick, u32::from(len)),
        Edit::RepeatBytes { pick, len, times } => {
            text::repeat_range(t, pick, u32::from(len), u32::from(times))
        }
        _ => t.to_vec(),
    }
}

/// Tags of [`Edit::Nest`]: `(name, attributes)`.
const NEST_TAGS: &[(&str, &str)] = &[
    ("a", ""),
    ("body", ""),
    ("frame", ""),
    ("body", " pos=\"0 0 0.001\""),
    ("x", " y=\"1\""),
    ("link", " name=\"n\""),
];

/// An edit of a model file (URDF, MJCF, DH); include edits add files.
fn apply_model_edit(format: Format, e: &Edit, files: &mut Vec<(String, Vec<u8>)>, big: usize) {
    let t = &files[0].1;
    let attr_value = |v: u8| -> Vec<u8> {
        let k = v as usize % (ATTR_VALUES.len() + text::EXTREMES.len());
        match ATTR_VALUES.get(k) {
            Some(s) => s.as_bytes().to_vec(),
            None => text::EXTREMES[k - ATTR_VALUES.len()].as_bytes().to_vec(),
        }
    };
    let out = match *e {
        Edit::DeleteElement { pick } => xml::delete_element(t, pick),
        Edit::DuplicateElement { pick, times } => xml::duplicate_element(t, pick, u32::from(times)),
        Edit::SwapElements { a, b } => xml::swap_elements(t, a, b),
        Edit::MoveElement { pick, into } => xml::move_element(t, pick, into),
        Edit::RenameElement { pick, name } => {
            xml::rename_element(t, pick, ELEMENT_NAMES[name as usize % ELEMENT_NAMES.len()])
        }
        Edit::DeleteAttribute { pick } => xml::delete_attribute(t, pick),
        Edit::DuplicateAttribute { pick } => xml::duplicate_attribute(t, pick),
        Edit::SetAttribute { pick, value } => xml::set_attribute(t, pick, &attr_value(value)),
        Edit::CopyAttribute { pick, from } => xml::copy_attribute(t, pick, from),
        Edit::Nest { pick, size, tag } => {
            let (name, attrs) = NEST_TAGS[tag as usize % NEST_TAGS.len()];
            xml::nest_element(t, pick, size_of(size, big) as u32, name, attrs)
        }
        Edit::Chain { size } => {
            let n = size_of(size, big);
            match format {
                Format::Urdf => {
                    let parent =
                        xml::first_value(t, "link", "name").unwrap_or_else(|| "base".into());
                    xml::insert_into(t, "robot", models::urdf_chain(&parent, n).as_bytes(), true)
                }
                Format::Mjcf => {
                    xml::insert_into(t, "worldbody", models::mjcf_chain(n).as_bytes(), true)
                }
                _ => models::dh_chain(t, n),
            }
        }
        Edit::Include { kind, size, pick } => {
            apply_include(files, kind, size, pick);
            return;
        }
        Edit::TomlValue { pick, value } => {
            toml_value(t, pick, TOML_VALUES[value as usize % TOML_VALUES.len()])
        }
        _ => apply_text_edit(e, t),
    };
    files[0].1 = out;
}

/// Sets the value of the `pick`-th `key = value` line.
fn toml_value(t: &[u8], pick: u32, value: &str) -> Vec<u8> {
    let lines = text::line_ranges(t);
    let assigns: Vec<(usize, usize)> = lines
        .iter()
        .filter_map(|r| {
            let line = &t[r.clone()];
            let eq = line.iter().position(|&b| b == b'=')?;
            (!line.starts_with(b"#") && !line.starts_with(b"["))
                .then_some((r.start + eq + 1, r.end))
        })
        .collect();
    if assigns.is_empty() {
        return t.to_vec();
    }
    let (start, end) = assigns[pick as usize % assigns.len()];
    text::splice(t, start..end, format!(" {value}").as_bytes())
}

/// Paths of the "special" include kind.
const SPECIAL_INCLUDES: &[&str] = &[
    "/dev/zero",
    "/dev/null",
    "/",
    ".",
    "",
    "fzcase.xml/x",
    "../fzcase.xml",
    "/proc/self/status",
    "include",
    "\u{0}",
];

/// Include graphs of MJCF: 0 a cycle of two files, 1 the file itself, 2 a bomb (each level
/// includes the next twice, 1 to 25 levels), 3 a chain of 1 to 200 distinct files,
/// 4 a missing file, 5 a special path, 6 a file whose root is not `<mujoco>`, 7 an element
/// moved into an included file (a valid split), 8 an include without `file`, 9 an included
/// file that is not UTF-8.
fn apply_include(files: &mut Vec<(String, Vec<u8>)>, kind: u8, size: u16, pick: u32) {
    let main = files[0].0.clone();
    let inc = |f: &str| format!("<include file=\"{f}\"/>");
    let add = |files: &mut Vec<(String, Vec<u8>)>, name: String, text: Vec<u8>| {
        files.retain(|(n, _)| *n != name);
        files.push((name, text));
    };
    let into_root = |files: &mut Vec<(String, Vec<u8>)>, piece: String| {
        files[0].1 = xml::insert_into(&files[0].1, "mujoco", piece.as_bytes(), false);
    };
    match kind % 10 {
        0 => {
            add(files, "za.xml".into(), models::mjcf_wrapper(&inc("zb.xml")));
            add(files, "zb.xml".into(), models::mjcf_wrapper(&inc("za.xml")));
            into_root(files, inc("za.xml"));
        }
        1 => into_root(files, inc(&main)),
        2 | 3 => {
            let (prefix, levels, fanout, last) = if kind % 10 == 2 {
                ("zl", size_of(size, 25), 2, "<default/>")
            } else {
                ("zc", size_of(size, 200), 1, "")
            };
            for (name, text) in models::include_ladder(prefix, levels, fanout, last) {
                add(files, name, text);
            }
            into_root(files, inc(&format!("{prefix}0.xml")));
        }
        4 => into_root(files, inc("nope.xml")),
        5 => into_root(
            files,
            inc(SPECIAL_INCLUDES[pick as usize % SPECIAL_INCLUDES.len()]),
        ),
        6 => {
            add(files, "zr.xml".into(), b"<robot name=\"r\"/>\n".to_vec());
            into_root(files, inc("zr.xml"));
        }
        7 => {
            let t = files[0].1.clone();
            let els = xml::scan(&t);
            let tops: Vec<&xml::Element> = els.iter().filter(|e| e.depth == 1).collect();
            if let Some(e) = tops.get(pick as usize % tops.len().max(1)) {
                let piece = t[e.whole.clone()].to_vec();
                files[0].1 = text::splice(&t, e.whole.clone(), inc("zs.xml").as_bytes());
                let mut body = b"<mujoco>".to_vec();
                body.extend_from_slice(&piece);
                body.extend_from_slice(b"</mujoco>\n");
                add(files, "zs.xml".into(), body);
            }
        }
        8 => into_root(files, "<include/>".into()),
        _ => {
            add(
                files,
                "zu.xml".into(),
                b"<mujoco><default \xff/></mujoco>".to_vec(),
            );
            into_root(files, inc("zu.xml"));
        }
    }
}

/// A structured edit of JSONL problems.
fn apply_json_edit(e: &Edit, lines: &mut Vec<Json>, rng: &mut Rng, big: usize) {
    let value = |v: u8| -> &'static str {
        let k = v as usize % (json::VALUES.len() + text::EXTREMES.len());
        json::VALUES
            .get(k)
            .copied()
            .unwrap_or_else(|| text::EXTREMES[k - json::VALUES.len()])
    };
    if let Edit::JsonLines { size } = *e {
        for _ in 0..size_of(size, big) {
            lines.push(cli::problem(rng));
        }
        return;
    }
    if lines.is_empty() {
        return;
    }
    let n = lines.len();
    let (line, pick, edit) = match *e {
        Edit::JsonSet {
            line,
            pick,
            value: v,
        } => (line, pick, JsonEdit::Set(value(v))),
        Edit::JsonDelete { line, pick } => (line, pick, JsonEdit::Delete),
        Edit::JsonDuplicate { line, pick } => (line, pick, JsonEdit::Duplicate),
        Edit::JsonRename { line, pick, name } => (
            line,
            pick,
            JsonEdit::Rename(json::KEYS[name as usize % json::KEYS.len()]),
        ),
        Edit::JsonNest { line, pick, size } => (line, pick, JsonEdit::Nest(size_of(size, 100_000))),
        _ => return,
    };
    json::apply(&mut lines[line as usize % n], pick, edit);
}

/// A structured edit of CSV cells.
fn apply_csv_edit(e: &Edit, cells: &mut Vec<Vec<String>>, rng: &mut Rng, big: usize) {
    let ext = |v: u8| text::EXTREMES[v as usize % text::EXTREMES.len()].to_string();
    let locate = |cells: &Vec<Vec<String>>, pick: u32| -> Option<(usize, usize)> {
        let total: usize = cells.iter().map(Vec::len).sum();
        if total == 0 {
            return None;
        }
        let mut k = pick as usize % total;
        for (r, row) in cells.iter().enumerate() {
            if k < row.len() {
                return Some((r, k));
            }
            k -= row.len();
        }
        None
    };
    match *e {
        Edit::CsvCell { pick, value } => {
            if let Some((r, c)) = locate(cells, pick) {
                cells[r][c] = ext(value);
            }
        }
        Edit::CsvDeleteCell { pick } => {
            if let Some((r, c)) = locate(cells, pick) {
                cells[r].remove(c);
            }
        }
        Edit::CsvInsertCell { pick, value } => match locate(cells, pick) {
            Some((r, c)) => cells[r].insert(c, ext(value)),
            None => cells.push(vec![ext(value)]),
        },
        Edit::CsvDeleteRow { pick } if !cells.is_empty() => {
            let n = cells.len();
            cells.remove(pick as usize % n);
        }
        Edit::CsvDuplicateRow { pick, times } if !cells.is_empty() => {
            let n = cells.len();
            let row = cells[pick as usize % n].clone();
            for _ in 0..times {
                cells.insert(pick as usize % n, row.clone());
            }
        }
        Edit::CsvBig { size } => {
            let d = size_of(size, big);
            *cells = (0..d)
                .map(|_| {
                    (0..d)
                        .map(|_| format!("{}", rng.range(-1.0, 1.0)))
                        .collect()
                })
                .collect();
        }
        _ => {}
    }
}
