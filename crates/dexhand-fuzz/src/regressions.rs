//! Regression cases: the inputs that crashed, hung or were accepted silently (the generated
//! large ones are built here; small ones are files of `corpus/regressions/`). Each must give a
//! clean error or a finite result, and some must also pass a check of their own (an error
//! where a silent acceptance was, a message that does not lie).

use crate::build::{corpus_dir, ik_quick, svd_estimate};
use crate::case::{Case, CliOutput, Format, Run};
use crate::exec::{Exit, Outcome};
use crate::finding::{Finding, Kind};
use crate::generate::models;
use crate::oracle::judge;
use std::ffi::OsString;
use std::path::Path;

/// A check of one regression case beyond the oracles: `Some(what is wrong)`.
pub type Check = fn(&Outcome) -> Option<String>;

/// One regression case.
#[derive(Debug, Clone)]
pub struct Regression {
    /// Its name (the known-findings list refers to it).
    pub name: String,
    /// The input and how it is run.
    pub case: Case,
    /// An extra check, with the kind of finding it reports.
    pub check: Option<(Kind, Check)>,
}

/// A minimal valid URDF: one revolute joint.
pub const URDF_ONE_JOINT: &str = r#"<robot name="r"><link name="base"/><link name="tip"/><joint name="j" type="revolute"><parent link="base"/><child link="tip"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>
"#;

/// A minimal valid MJCF: one hinge and a fingertip site.
pub const MJCF_ONE_JOINT: &str = r#"<mujoco><worldbody><body name="b"><joint name="j" axis="0 0 1" range="-1 1"/><site name="tip" pos="0 0 0.02"/></body></worldbody></mujoco>
"#;

/// A minimal valid DH table: one chain of two rows.
pub const DH_TWO_ROWS: &str = "[limits_official]\nFFJ2 = [0, 1.5]\nFFJ1 = [0, 1.5]\n\n[official.FF]\njoints = [\"FFJ2\", \"FFJ1\"]\nrows = [[45, 0, 0, 0], [25, 0, 0, 0]]\n";

/// Targets every fingertip of the built-in hand can reach.
pub const GOOD_TARGETS: &str = "fftip=0.033,-0.01,0.43;thtip=0.03,-0.06,0.36";

/// [`MJCF_ONE_JOINT`] with an include of `file` first.
fn mjcf_including(file: &str) -> String {
    MJCF_ONE_JOINT.replace("<mujoco>", &format!("<mujoco><include file=\"{file}\"/>"))
}

fn load(format: Format, files: Vec<(String, Vec<u8>)>, origin: &str) -> Case {
    Case {
        format,
        files,
        run: Run::Load {
            suffix: String::new(),
        },
        origin: origin.into(),
    }
}

/// Loads `text` as the main file of `format`, with `suffix` (a selector, `#...`) after its
/// path in the model specification.
fn load_selected(format: Format, text: &str, suffix: &str, origin: &str) -> Case {
    Case {
        run: Run::Load {
            suffix: suffix.into(),
        },
        ..load(format, main_file(format, text), origin)
    }
}

fn main_file(format: Format, text: impl Into<Vec<u8>>) -> Vec<(String, Vec<u8>)> {
    vec![(Case::main_name(format), text.into())]
}

fn cli(format: Format, files: Vec<(String, Vec<u8>)>, args: &[&str], output: CliOutput) -> Case {
    Case {
        format,
        files,
        run: Run::Cli {
            args: args.iter().map(OsString::from).collect(),
            output,
        },
        origin: format!("dexhand {}", args.join(" ")),
    }
}

/// A `dexhand` run of flags only, printing one JSON document.
fn flags(args: &[&str]) -> Case {
    cli(Format::Args, vec![], args, CliOutput::Json)
}

/// A `dexhand` run of flags only, printing JSON lines.
fn flags_lines(args: &[&str]) -> Case {
    cli(Format::Args, vec![], args, CliOutput::JsonLines)
}

/// Exit status 0 with nothing on stderr: a run that says nothing of what it did.
fn quiet_success(o: &Outcome) -> bool {
    o.exit == Exit::Code(0) && o.stderr_text().trim().is_empty()
}

fn reg(name: &str, case: Case) -> Regression {
    Regression {
        name: name.into(),
        case,
        check: None,
    }
}

/// A regression case that loads `text` as the main file of `format`.
fn reg_file(name: &str, format: Format, text: impl Into<Vec<u8>>, origin: &str) -> Regression {
    reg(name, load(format, main_file(format, text), origin))
}

fn reg_check(name: &str, case: Case, kind: Kind, check: Check) -> Regression {
    Regression {
        name: name.into(),
        case,
        check: Some((kind, check)),
    }
}

/// The case runner's `message` (library cases), or stderr.
fn message(o: &Outcome) -> String {
    let out = o.stdout_text();
    out.lines()
        .rev()
        .find_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .and_then(|v| v["message"].as_str().map(str::to_string))
        .unwrap_or_else(|| o.stderr_text())
}

/// `Some("what: message")` when the error message says one of the `wrong` things.
fn wrong_message(o: &Outcome, wrong: &[&str], what: &str) -> Option<String> {
    let m = message(o);
    wrong
        .iter()
        .any(|w| m.contains(w))
        .then(|| format!("{what}: {m}"))
}

fn library_accepted(o: &Outcome) -> bool {
    o.stdout_text().contains("\"result\":\"ok\"")
}

/// The large and CLI regression cases, built in code.
pub fn generated() -> Vec<Regression> {
    let mut out = Vec::new();
    // crashes
    let mut deep = String::from("<mujoco><worldbody>");
    deep.push_str(&"<body>".repeat(10_000));
    deep.push_str(r#"<joint name="j" axis="0 0 1" range="-1 1"/><site name="tip"/>"#);
    deep.push_str(&"</body>".repeat(10_000));
    deep.push_str("</worldbody></mujoco>\n");
    out.push(reg_file(
        "mjcf_nested_bodies_10000",
        Format::Mjcf,
        deep,
        "10,000 nested <body>",
    ));
    let mut deep = String::from(r#"<robot name="r"><link name="base"/>"#);
    deep.push_str(&"<x>".repeat(20_000));
    deep.push_str(&"</x>".repeat(20_000));
    deep.push_str(&URDF_ONE_JOINT[URDF_ONE_JOINT.find("<link name=\"tip\"/>").unwrap_or(0)..]);
    out.push(reg_file(
        "urdf_nested_unknown_20000",
        Format::Urdf,
        deep,
        "20,000 nested unknown elements",
    ));
    // blow-ups
    let chain = format!(
        "<robot name=\"r\"><link name=\"base\"/>{}</robot>\n",
        models::urdf_chain("base", 100_000)
    );
    out.push(reg_file(
        "urdf_chain_100000",
        Format::Urdf,
        chain,
        "a chain of 100,000 joints",
    ));
    let mut files = main_file(Format::Mjcf, mjcf_including("zl0.xml"));
    files.extend(models::include_ladder("zl", 25, 2, "<default/>"));
    out.push(reg(
        "mjcf_include_bomb_25",
        load(
            Format::Mjcf,
            files,
            "each file includes the next twice, 25 levels",
        ),
    ));
    let mut files = main_file(Format::Mjcf, mjcf_including("zc0.xml"));
    files.extend(models::include_ladder("zc", 33, 1, ""));
    out.push(reg_check(
        "mjcf_include_chain_33",
        load(Format::Mjcf, files, "33 nested includes of distinct files"),
        Kind::BadError,
        |o| {
            wrong_message(
                o,
                &["includes itself"],
                "no file includes itself, but the error says so",
            )
        },
    ));
    out.push(reg_file(
        "mjcf_include_dev_zero",
        Format::Mjcf,
        mjcf_including("/dev/zero"),
        "an include of an endless file",
    ));
    out.push(reg(
        "cli_problems_count_1e12",
        flags_lines(&["problems", "--count", "1000000000000"]),
    ));
    out.push(reg(
        "cli_problems_count_u64_max",
        flags_lines(&["problems", "--count", "18446744073709551615"]),
    ));
    let matrix = b"1,2,3\n4,5,6\n7,8,10\n".to_vec();
    out.push(reg(
        "cli_svd_estimate_k_1e9",
        cli(
            Format::Args,
            main_file(Format::Csv, matrix),
            &[
                "svd",
                "--matrix",
                "{main}",
                "--method",
                "estimate",
                "--k",
                "1000000000",
                "--json",
            ],
            CliOutput::Json,
        ),
    ));
    out.push(reg(
        "cli_ik_reduced_sdls_k_1e9",
        flags(&[
            "ik",
            "--json",
            "--targets",
            GOOD_TARGETS,
            "--method",
            "reduced-sdls",
            "--k",
            "1000000000",
        ]),
    ));
    // accepted silently
    out.push(reg(
        "cli_ik_targets_1e300",
        flags(&["ik", "--json", "--targets", "fftip=1e300,0,0.4"]),
    ));
    out.push(reg(
        "cli_svd_1e308",
        cli(
            Format::Csv,
            main_file(Format::Csv, b"1e308,1e308\n1e308,1e308\n".to_vec()),
            &["svd", "--matrix", "{main}", "--json"],
            CliOutput::Json,
        ),
    ));
    out.push(reg(
        "dh_row_1e308",
        load(
            Format::Dh,
            main_file(
                Format::Dh,
                DH_TWO_ROWS.replace("[45, 0, 0, 0]", "[1e308, 0, 0, 0]"),
            ),
            "a DH row of 1e308 mm",
        ),
    ));
    out.push(reg_check(
        "dh_coupling_nope",
        load(
            Format::Dh,
            main_file(
                Format::Dh,
                format!("[coupling]\nFFJ1 = \"NOPE\"\n\n{DH_TWO_ROWS}"),
            ),
            "[coupling] FFJ1 = \"NOPE\"",
        ),
        Kind::Silent,
        |o| {
            library_accepted(o)
                .then(|| "a coupling to the unknown joint 'NOPE' is dropped without a word".into())
        },
    ));
    out.push(reg(
        "jsonl_fftip_twice",
        cli(
            Format::Jsonl,
            main_file(
                Format::Jsonl,
                b"{\"targets\": {\"fftip\": [0.033, -0.01, 0.43], \"fftip\": [0.03, -0.01, 0.42]}}\n".to_vec(),
            ),
            &["ik", "--batch", "{main}", "--max-iter", "30"],
            CliOutput::JsonLines,
        ),
    ));
    out.push(reg(
        "jsonl_non_utf8_line",
        cli(
            Format::Jsonl,
            main_file(
                Format::Jsonl,
                b"{\"targets\": {\"fftip\": [0.033, -0.01, 0.43]}}\n{\"targets\": {\"fftip\": [0.033, -0.01, 0.4\xff]}}\n{\"targets\": {\"thtip\": [0.03, -0.06, 0.36]}}\n".to_vec(),
            ),
            &["ik", "--batch", "{main}", "--max-iter", "30"],
            CliOutput::JsonLines,
        ),
    ));
    out.push(reg(
        "jsonl_errors_exit_status",
        cli(
            Format::Jsonl,
            main_file(
                Format::Jsonl,
                b"{\"targets\": {\"fftip\": [0.033, -0.01, 0.43]}}\n{\"targets\": {\"nope\": [0, 0, 0]}}\nnot json\n".to_vec(),
            ),
            &["ik", "--batch", "{main}", "--max-iter", "30"],
            CliOutput::JsonLines,
        ),
    ));
    out.push(reg_check(
        "cli_fk_q_out_of_limits",
        flags(&["fk", "--json", "--q", "FFJ3=5"]),
        Kind::Silent,
        |o| quiet_success(o).then(|| "FFJ3=5 is outside FFJ3's limits, and fk says nothing".into()),
    ));
    out.push(reg_check(
        "cli_fk_q_empty_item",
        flags(&["fk", "--json", "--q", "FFJ3=0.1,,FFJ2=0.2"]),
        Kind::Silent,
        |o| (o.exit == Exit::Code(0)).then(|| "an empty item in --q is accepted".into()),
    ));
    out.push(reg_check(
        "cli_bench_ik_problems_0",
        flags(&[
            "bench",
            "ik",
            "--problems",
            "0",
            "--methods",
            "sdls",
            "--json",
        ]),
        Kind::Silent,
        |o| quiet_success(o).then(|| "--problems 0 runs one problem without a word".into()),
    ));
    out.push(reg(
        "cli_ik_out_without_batch",
        flags(&[
            "ik",
            "--json",
            "--targets",
            GOOD_TARGETS,
            "--out",
            "{dir}/out.jsonl",
        ]),
    ));
    // messages that lie
    let cycle = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="ba" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#;
    out.push(reg_check(
        "urdf_cycle_message",
        load(
            Format::Urdf,
            main_file(Format::Urdf, cycle),
            "a cycle of two links",
        ),
        Kind::BadError,
        |o| {
            wrong_message(
                o,
                &["found 0 ()"],
                "a cycle is reported as an empty root list",
            )
        },
    ));
    out.push(reg_check(
        "dh_joint_twice_in_chain",
        load(
            Format::Dh,
            main_file(
                Format::Dh,
                "[limits_official]\nFFJ2 = [0, 1.5]\n\n[official.FF]\njoints = [\"FFJ2\", \"FFJ2\"]\nrows = [[45, 0, 0, 0], [25, 0, 0, 0]]\n",
            ),
            "one joint twice in one chain",
        ),
        Kind::BadError,
        |o| {
            wrong_message(
                o,
                &["'FF' and 'FF'", "difference inf"],
                "a joint repeated in one chain is reported as shared by two",
            )
        },
    ));
    // found by the fuzzer (the ones that need a selector or flags; the others are files of
    // corpus/regressions/)
    let tip_far = load_selected(
        Format::Mjcf,
        MJCF_ONE_JOINT,
        "#t1=b@1e308,0,0",
        "a fingertip offset of 1e308 m in the model selector",
    );
    out.push(reg("mjcf_tip_offset_1e308", tip_far));
    let tiny = b"1e-77,2e-77,3e-77\n4e-77,5e-77,6e-77\n7e-77,8e-77,10e-77\n".to_vec();
    out.push(reg(
        "csv_estimate_tiny_1e-77",
        cli(
            Format::Csv,
            main_file(Format::Csv, tiny),
            &svd_estimate(&[]),
            CliOutput::Json,
        ),
    ));
    let large = b"1e154,2e154,3e154\n4e154,5e154,6e154\n7e154,8e154,10e154\n".to_vec();
    out.push(reg(
        "csv_estimate_large_1e154",
        cli(
            Format::Csv,
            main_file(Format::Csv, large),
            &svd_estimate(&[]),
            CliOutput::Json,
        ),
    ));
    out.push(reg(
        "cli_direction_axis_1e308",
        flags(&ik_quick(&[
            "--targets",
            "fftip=0.033,-0.01,0.43^0,0,1",
            "--direction-axis",
            "1e308,0,0",
        ])),
    ));
    out.push(reg_check(
        "jsonl_direction_axis_1e308",
        cli(
            Format::Jsonl,
            main_file(
                Format::Jsonl,
                b"{\"targets\": {\"rftip\": {\"position\": [-0.017, -0.049, 0.384], \"direction\": [-0.3, -0.69, 0.65], \"axis\": [1e308, 0.55, 0.84]}}}\n".to_vec(),
            ),
            &["ik", "--batch", "{main}", "--max-iter", "30"],
            CliOutput::JsonLines,
        ),
        Kind::BadError,
        |o| {
            let out = o.stdout_text();
            out.contains("numerical failure").then(|| {
                "an axis of 1e308 is taken as valid input and fails as a numerical failure of the solver".into()
            })
        },
    ));
    out.push(reg(
        "cli_ik_tol_0",
        flags(&["ik", "--json", "--targets", GOOD_TARGETS, "--tol", "0"]),
    ));
    out.push(reg(
        "cli_problems_count_2_pow_32",
        flags_lines(&["problems", "--count", "4294967296"]),
    ));
    let mut bad_utf8 = flags(&["fk", "--json", "--q"]);
    if let Run::Cli { args, .. } = &mut bad_utf8.run {
        use std::os::unix::ffi::OsStringExt;
        args.push(OsString::from_vec(b"FFJ3=0.\xff".to_vec()));
    }
    out.push(reg("cli_fk_q_not_utf8", bad_utf8));
    // the CLI formats' leftovers: Alg. 3 on a matrix whose values span 1e100, a knob flag on
    // another scenario, a parameter out of range in a --params file
    out.push(reg_check(
        "cli_svd_estimate_wide_range",
        cli(
            Format::Csv,
            main_file(Format::Csv, b"1e100,0\n0,1\n".to_vec()),
            &[
                "svd", "--matrix", "{main}", "--method", "estimate", "--json",
            ],
            CliOutput::Json,
        ),
        Kind::NonFinite,
        |o| {
            (o.exit != Exit::Code(0)).then(|| {
                "Alg. 3 gives up on diag(1e100, 1) (its iterates left the f64 range)".into()
            })
        },
    ));
    // a short grasp run into the case folder, with `flags`
    let grasp = |flags: &[&'static str]| {
        let tail = ["--duration", "0.01", "--no-plots", "--out", "{dir}/out"];
        [&["run", "grasp-sphere-closed"][..], flags, &tail].concat()
    };
    out.push(reg_check(
        "cli_run_knob_angle_on_grasp",
        cli(
            Format::Args,
            vec![],
            &grasp(&["--knob-angle", "10"]),
            CliOutput::Text,
        ),
        Kind::Silent,
        |o| {
            (o.exit == Exit::Code(0))
                .then(|| "--knob-angle is accepted by a scenario without a knob".into())
        },
    ));
    out.push(reg(
        "cli_run_params_out_of_range",
        cli(
            Format::Args,
            vec![(
                "params.toml".into(),
                b"[coupling]\nreturn_stiffness = -1\n".to_vec(),
            )],
            &grasp(&["--params", "{main}"]),
            CliOutput::Text,
        ),
    ));
    out.extend(model_messages());
    out
}

/// Model errors that named nothing of the input, or lied (the small ones with no check of
/// their own are files of `corpus/regressions/`).
fn model_messages() -> Vec<Regression> {
    let no_chain = load_selected(
        Format::Dh,
        DH_TWO_ROWS,
        "#official:",
        "an empty chain list in the model selector",
    );
    let no_links = load(
        Format::Urdf,
        main_file(Format::Urdf, "<robot name=\"r\">\n</robot>\n"),
        "a URDF without links",
    );
    vec![
        reg_check("dh_empty_chain_list", no_chain, Kind::BadError, |o| {
            let m = message(o);
            (!m.contains("empty")).then(|| format!("an empty chain list is not called so: {m}"))
        }),
        reg_check("urdf_no_links", no_links, Kind::BadError, |o| {
            wrong_message(
                o,
                &["found 0"],
                "a URDF without links is reported as a graph without a root",
            )
        }),
    ]
}

/// The files and folders of `corpus/regressions/`: `NAME.urdf`, `NAME.xml`, `NAME.toml` are
/// loaded; `NAME.jsonl` is solved by `ik --batch`; `NAME.csv` decomposed by `svd`; a folder
/// `NAME/` is an MJCF case whose main file is `main.xml`, with the other files beside it.
pub fn corpus() -> Vec<Regression> {
    let dir = corpus_dir().join("regressions");
    let mut paths: Vec<_> = match std::fs::read_dir(&dir) {
        Ok(d) => d.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(_) => return Vec::new(),
    };
    paths.sort();
    let mut out = Vec::new();
    for p in paths {
        let name = p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if p.is_dir() {
            let Ok(main) = std::fs::read(p.join("main.xml")) else {
                continue;
            };
            let mut files = main_file(Format::Mjcf, main);
            if let Ok(d) = std::fs::read_dir(&p) {
                let mut others: Vec<_> = d.filter_map(|e| e.ok().map(|e| e.path())).collect();
                others.sort();
                for o in others {
                    let n = o.file_name().map(|s| s.to_string_lossy().into_owned());
                    if let (Some(n), Ok(t)) = (n, std::fs::read(&o)) {
                        if n != "main.xml" {
                            files.push((n, t));
                        }
                    }
                }
            }
            out.push(reg(
                &name,
                load(Format::Mjcf, files, &p.display().to_string()),
            ));
            continue;
        }
        let Ok(text) = std::fs::read(&p) else {
            continue;
        };
        let ext = p.extension().map(|e| e.to_string_lossy().into_owned());
        let origin = p.display().to_string();
        let case = match ext.as_deref() {
            Some("urdf") => load(Format::Urdf, main_file(Format::Urdf, text), &origin),
            Some("xml") => load(Format::Mjcf, main_file(Format::Mjcf, text), &origin),
            Some("toml") => load(Format::Dh, main_file(Format::Dh, text), &origin),
            Some("jsonl") => cli(
                Format::Jsonl,
                main_file(Format::Jsonl, text),
                &["ik", "--batch", "{main}", "--max-iter", "30"],
                CliOutput::JsonLines,
            ),
            Some("csv") => cli(
                Format::Csv,
                main_file(Format::Csv, text),
                &["svd", "--matrix", "{main}", "--json"],
                CliOutput::Json,
            ),
            _ => continue,
        };
        out.push(reg(&name, case));
    }
    out
}

/// Every regression case: [`generated`] then [`corpus`].
pub fn all() -> Vec<Regression> {
    let mut v = generated();
    v.extend(corpus());
    v
}

/// Judges a regression case's outcome: the oracles, then its own check.
pub fn judge_regression(r: &Regression, dir: &Path, outcome: &Outcome) -> Option<Finding> {
    if let Some(f) = judge(&r.case, dir, outcome) {
        return Some(f);
    }
    let (kind, check) = r.check?;
    check(outcome).map(|what| Finding::new(r.case.format, kind, what))
}
