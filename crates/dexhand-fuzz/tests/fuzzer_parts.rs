//! The fuzzer's own parts: the scanner and edits do what they say, plans build the same case
//! every time, generated bases are valid models, and the oracles tell a crash, a hang, a
//! panic, a non-finite result and a bad message from a clean outcome.

use dexhand_fuzz::build::{build_case, Seeds};
use dexhand_fuzz::case::{Case, CliOutput, Format, Run};
use dexhand_fuzz::child::load_and_check;
use dexhand_fuzz::exec::{Exit, Outcome};
use dexhand_fuzz::finding::{normalise, Finding, Kind, KnownFindings};
use dexhand_fuzz::generate::models;
use dexhand_fuzz::mutate::{plan_strategy, size_of, text, xml};
use dexhand_fuzz::oracle::{duplicate_key, judge, names_input, quoted, repeated_part};
use dexhand_fuzz::rng::Rng;
use proptest::prelude::*;
use std::path::Path;

#[test]
fn scanner_finds_every_element_and_attribute() {
    let t = br#"<?xml version="1.0"?><!-- <fake a="1"/> --><robot name="r"><link name="a"/><joint name="j" type='fixed'><parent link="a"/></joint><![CDATA[<no/>]]></robot>"#;
    let els = xml::scan(t);
    let names: Vec<&[u8]> = els.iter().map(|e| &t[e.name.clone()]).collect();
    assert_eq!(names, vec![&b"robot"[..], b"link", b"joint", b"parent"]);
    assert_eq!(els[0].depth, 0);
    assert_eq!(els[3].depth, 2);
    assert_eq!(&t[els[2].attrs[1].value.clone()], b"fixed");
    assert_eq!(&t[els[0].whole.clone()][..7], b"<robot ");
    assert!(t[els[0].whole.clone()].ends_with(b"</robot>"));
}

#[test]
fn element_edits_keep_the_rest_of_the_text() {
    let t = b"<r><a x=\"1\"/><b>t</b></r>";
    assert_eq!(xml::delete_element(t, 0), b"<r><b>t</b></r>");
    assert_eq!(
        xml::duplicate_element(t, 1, 1),
        b"<r><a x=\"1\"/><b>t</b><b>t</b></r>"
    );
    assert_eq!(xml::swap_elements(t, 0, 1), b"<r><b>t</b><a x=\"1\"/></r>");
    assert_eq!(
        xml::rename_element(t, 1, "c"),
        b"<r><a x=\"1\"/><c>t</c></r>"
    );
    assert_eq!(
        xml::set_attribute(t, 0, b"nan"),
        b"<r><a x=\"nan\"/><b>t</b></r>"
    );
    assert_eq!(
        xml::nest_element(t, 1, 2, "n", ""),
        b"<r><a x=\"1\"/><n><n><b>t</b></n></n></r>"
    );
    assert_eq!(xml::move_element(t, 0, 1), b"<r><b><a x=\"1\"/>t</b></r>");
}

#[test]
fn number_tokens_skip_names() {
    let t = b"FFJ3 = [1.5e-3, -2, .5] rh_ff2 x=\"0 0 1\"";
    let nums: Vec<&[u8]> = text::number_ranges(t).into_iter().map(|r| &t[r]).collect();
    assert_eq!(nums, vec![&b"1.5e-3"[..], b"-2", b".5", b"0", b"0", b"1"]);
    assert_eq!(
        text::replace_number(t, 1, "nan"),
        b"FFJ3 = [1.5e-3, nan, .5] rh_ff2 x=\"0 0 1\""
    );
    assert_eq!(text::scale_numbers(b"a 2 3e4", 300), b"a 2e300 3e304");
    // an exponent that is no i32 is left as it is
    assert_eq!(
        text::scale_numbers(b"1 2e99999999999 3", 2),
        b"1e2 2e99999999999 3e2"
    );
    assert_eq!(
        text::replace_numbers(b"[1, 2, 3, 4, 5]", 2, 1, "inf"),
        b"[1, inf, 3, inf, 5]"
    );
}

/// Editing every number of a large text is one pass over it, not one per number.
#[test]
fn editing_every_number_of_a_large_text_takes_linear_time() {
    let t = "0.5 ".repeat(200_000).into_bytes();
    let start = std::time::Instant::now();
    let scaled = text::scale_numbers(&t, 3);
    let replaced = text::replace_numbers(&t, 1, 0, "1e308");
    assert_eq!(scaled.len(), t.len() + 2 * 200_000);
    assert_eq!(replaced.len(), t.len() + 2 * 200_000);
    assert!(
        start.elapsed() < std::time::Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn sizes_span_one_to_big_log_uniformly() {
    assert_eq!(size_of(0, 20_000), 1);
    assert_eq!(size_of(1000, 20_000), 20_000);
    assert_eq!(size_of(500, 10_000), 100);
    let mut last = 0;
    for s in 0..=1000 {
        let v = size_of(s, 100_000);
        assert!(v >= last);
        last = v;
    }
}

#[test]
fn duplicate_keys_are_found_at_any_depth() {
    assert_eq!(
        duplicate_key(br#"{"targets": {"fftip": [0, 0, 0], "fftip": [1, 1, 1]}}"#),
        Some("fftip".into())
    );
    assert_eq!(
        duplicate_key(br#"{"a": [{"b": 1, "b": 2}]}"#),
        Some("b".into())
    );
    assert_eq!(
        duplicate_key(br#"{"targets": {"fftip": [0, 0, 0], "thtip": [1, 1, 1]}}"#),
        None
    );
    assert_eq!(duplicate_key(b"not json"), None);
}

#[test]
fn messages_are_judged_for_names_and_repeats() {
    let case = Case {
        format: Format::Urdf,
        files: vec![(
            "fzcase.urdf".into(),
            b"<robot><joint name=\"FFJ3\"/></robot>".to_vec(),
        )],
        run: Run::Load {
            suffix: String::new(),
        },
        origin: String::new(),
    };
    let dir = Path::new("/tmp/x");
    assert!(names_input(
        "cannot read model file /tmp/x/fzcase.urdf",
        &case,
        dir
    ));
    assert!(names_input("joint 'FFJ3' has a zero axis", &case, dir));
    assert!(!names_input("the model has no fingertip", &case, dir));
    assert!(!names_input("unknown joint 'NOPE'", &case, dir));
    assert!(names_input(
        "expected one root link, found 2 (FFJ3, b)",
        &case,
        dir
    ));
    assert!(!names_input(
        "expected one root link, found 0 ()",
        &case,
        dir
    ));
    assert_eq!(quoted("a 'b' \"c\" <d> `e`"), vec!["b", "c", "d", "e"]);
    assert_eq!(
        repeated_part(
            "malformed recording: EOF while parsing: malformed recording: EOF while parsing"
        ),
        Some("malformed recording".into())
    );
    assert_eq!(repeated_part("reading --q: cannot parse 'x'"), None);
    assert_eq!(
        normalise("joint 'FFJ3' at 1.5e-3 mm (a, b)"),
        "joint '_' at N mm (_)"
    );
}

fn outcome(exit: Exit, stdout: &str, stderr: &str) -> Outcome {
    Outcome {
        exit,
        stdout: stdout.as_bytes().to_vec(),
        stderr: stderr.as_bytes().to_vec(),
        seconds: 0.1,
        command: String::new(),
    }
}

#[test]
fn oracles_tell_each_kind_of_failure() {
    let lib = Case {
        format: Format::Mjcf,
        files: vec![("fzcase.xml".into(), b"<mujoco/>".to_vec())],
        run: Run::Load {
            suffix: String::new(),
        },
        origin: String::new(),
    };
    let dir = Path::new("/tmp/y");
    let kind = |o: &Outcome, c: &Case| judge(c, dir, o).map(|f| f.kind);
    assert_eq!(
        kind(
            &outcome(
                Exit::Signal(6),
                "",
                "thread 'main' has overflowed its stack"
            ),
            &lib
        ),
        Some(Kind::Crash)
    );
    assert_eq!(
        kind(&outcome(Exit::Timeout, "", ""), &lib),
        Some(Kind::Hang)
    );
    assert_eq!(
        kind(
            &outcome(
                Exit::Code(0),
                r#"{"result":"panic","message":"x"}"#,
                "thread 'main' panicked at src/a.rs:1:2:\nx"
            ),
            &lib
        ),
        Some(Kind::Panic)
    );
    assert_eq!(
        kind(
            &outcome(
                Exit::Code(0),
                r#"{"result":"ok","problems":["nonfinite: tip 't' frame at the zeros"]}"#,
                ""
            ),
            &lib
        ),
        Some(Kind::NonFinite)
    );
    assert_eq!(
        kind(
            &outcome(
                Exit::Code(0),
                r#"{"result":"error","message":"the model has no joint"}"#,
                ""
            ),
            &lib
        ),
        Some(Kind::UnnamedError)
    );
    assert_eq!(
        kind(
            &outcome(
                Exit::Code(0),
                r#"{"result":"error","message":"malformed model file /tmp/y/fzcase.xml: x"}"#,
                ""
            ),
            &lib
        ),
        None
    );
    assert_eq!(
        kind(
            &outcome(Exit::Code(0), r#"{"result":"ok","problems":[]}"#, ""),
            &lib
        ),
        None
    );
    let cli = Case {
        format: Format::Args,
        files: vec![],
        run: Run::Cli {
            args: vec![
                "ik".into(),
                "--json".into(),
                "--targets".into(),
                "fftip=1e300,0,0".into(),
            ],
            output: CliOutput::Json,
        },
        origin: String::new(),
    };
    assert_eq!(
        kind(
            &outcome(Exit::Code(0), r#"{"max_error": null, "q": {}}"#, ""),
            &cli
        ),
        Some(Kind::NonFinite)
    );
    assert_eq!(
        kind(
            &outcome(
                Exit::Code(0),
                r#"{"tips": [{"position": [1e300, 0, 0]}]}"#,
                ""
            ),
            &cli
        ),
        Some(Kind::Huge)
    );
    assert_eq!(
        kind(
            &outcome(Exit::Code(1), "", "error: reading --targets: bad"),
            &cli
        ),
        None
    );
    assert_eq!(
        kind(&outcome(Exit::Code(1), "", "error: "), &cli),
        Some(Kind::BadError)
    );
    let batch = Case {
        format: Format::Jsonl,
        files: vec![(
            "fzcase.jsonl".into(),
            b"{\"targets\": {}}\n{\"targets\": {}}\n".to_vec(),
        )],
        run: Run::Cli {
            args: vec!["ik".into(), "--batch".into(), "{main}".into()],
            output: CliOutput::JsonLines,
        },
        origin: String::new(),
    };
    let lines = "{\"status\": \"error\", \"line\": 1, \"error\": \"no tip targeted\"}\n{\"status\": \"converged\"}\n";
    assert_eq!(
        kind(&outcome(Exit::Code(0), lines, ""), &batch),
        Some(Kind::Silent)
    );
    assert_eq!(
        kind(
            &outcome(Exit::Code(1), lines, "error: 1 of 2 problems failed"),
            &batch
        ),
        None
    );
}

#[test]
fn known_findings_parse_and_match() {
    let k = KnownFindings::parse("# c\ncase a_b  # why\nfuzz urdf/crash\n").unwrap();
    assert!(k.has_case("a_b"));
    assert!(!k.has_case("a"));
    assert!(k.matches(&Finding::new(Format::Urdf, Kind::Crash, "stack overflow")));
    assert!(!k.matches(&Finding::new(Format::Mjcf, Kind::Crash, "stack overflow")));
    assert!(KnownFindings::parse("nonsense line").is_err());
    // the bundled list names only cases that exist
    let names: Vec<String> = dexhand_fuzz::regressions::all()
        .into_iter()
        .map(|r| r.name)
        .collect();
    for c in KnownFindings::bundled().cases {
        assert!(
            names.contains(&c),
            "known_findings.txt names no regression case '{c}'"
        );
    }
}

#[test]
fn generated_models_load_and_pass_the_checks() {
    let mut rng = Rng::new(3);
    let dir = tempfile::tempdir().unwrap();
    for k in 0..40 {
        for (ext, text) in [
            ("urdf", models::random_urdf(&mut rng)),
            ("xml", models::random_mjcf(&mut rng)),
            ("toml", models::random_dh(&mut rng)),
        ] {
            let p = dir.path().join(format!("g{k}.{ext}"));
            std::fs::write(&p, &text).unwrap();
            let v = load_and_check(p.to_str().unwrap());
            assert_eq!(v["result"], "ok", "{ext} model {k}: {v}\n{text}");
            assert_eq!(
                v["problems"].as_array().map(Vec::len),
                Some(0),
                "{v}\n{text}"
            );
        }
    }
}

#[test]
fn corpus_seeds_load_and_pass_the_checks() {
    let seeds = Seeds::load(None);
    let dir = tempfile::tempdir().unwrap();
    for (f, pool) in [
        (Format::Urdf, &seeds.urdf),
        (Format::Mjcf, &seeds.mjcf),
        (Format::Dh, &seeds.dh),
    ] {
        assert!(!pool.is_empty(), "no {} seeds", f.name());
        for s in pool.iter() {
            let case = Case {
                format: f,
                files: std::iter::once((Case::main_name(f), s.text.clone()))
                    .chain(s.siblings.clone())
                    .collect(),
                run: Run::Load {
                    suffix: String::new(),
                },
                origin: String::new(),
            };
            let d = dir.path().join(s.label.replace('/', "_"));
            std::fs::create_dir_all(&d).unwrap();
            case.write(&d).unwrap();
            let spec = case.load_spec(&d).unwrap();
            let v = load_and_check(spec.to_str().unwrap());
            assert_eq!(v["result"], "ok", "{}: {v}", s.label);
            assert_eq!(
                v["problems"].as_array().map(Vec::len),
                Some(0),
                "{}: {v}",
                s.label
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_plan_builds_the_same_case_every_time(plan in plan_strategy(Format::Mjcf), f in 0usize..6) {
        let seeds = Seeds::load(None);
        let format = Format::ALL[f];
        let a = build_case(format, &plan, &seeds, 200);
        let b = build_case(format, &plan, &seeds, 200);
        prop_assert_eq!(a, b);
    }

    #[test]
    fn scanning_an_edited_text_never_panics(plan in plan_strategy(Format::Urdf)) {
        let seeds = Seeds::load(None);
        let case = build_case(Format::Urdf, &plan, &seeds, 200);
        let els = xml::scan(case.main());
        for e in &els {
            prop_assert!(e.whole.start <= e.whole.end && e.whole.end <= case.main().len());
            prop_assert!(e.inner.start <= e.inner.end);
        }
    }
}
