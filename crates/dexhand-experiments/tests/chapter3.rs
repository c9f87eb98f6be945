//! Each chapter-3 scenario runs on a small budget and its figures are sane.

use dexhand_experiments::chapter3::*;

fn quiet() -> impl FnMut(f64) {
    |_| {}
}

#[test]
fn index_reach_converges_within_the_dx_max_bound() {
    let r = index::run_index(ModelSource::Thesis, true, &Budget::quick(), &mut quiet()).unwrap();
    let bound = r.task.min_iterations() + 3;
    assert!(r.task.distance > 0.02 && r.task.distance < 0.12);
    for t in &r.runs {
        assert!(t.finite && t.limits_ok, "{}", t.label);
        if ["SDLS", "ESDLS full SVD", "reduced ESDLS"].contains(&t.label.as_str()) {
            let it = t.iterations_to_tolerance.expect("converges");
            assert!(it <= bound, "{}: {it} > {bound}", t.label);
        }
    }
}

#[test]
fn index_unreachable_never_converges_and_runs_the_budget() {
    let b = Budget::quick();
    let r = index::run_index(ModelSource::Thesis, false, &b, &mut quiet()).unwrap();
    assert!(r.task.distance > 0.1);
    for t in &r.runs {
        assert!(t.iterations_to_tolerance.is_none() && t.finite && t.limits_ok);
        assert_eq!(t.iterations, b.max_iterations);
        assert!(t.oscillation.is_finite() && t.oscillation <= std::f64::consts::FRAC_PI_4 + 1e-12);
    }
}

#[test]
fn jla_norms_and_svd_k_study_are_sane() {
    let b = Budget::quick();
    let j = jla_norms::run_jla_norms(ModelSource::Thesis, &b, &mut quiet()).unwrap();
    assert_eq!(j.reachable.1.len(), 3);
    assert!(j
        .reachable
        .1
        .iter()
        .all(|t| t.iterations_to_tolerance.is_some() && t.limits_ok));
    let s = svd_k_study::run_svd_k_study(ModelSource::Thesis, &b, &mut quiet()).unwrap();
    assert_eq!(s.studies[0].matrix.shape(), (6, 6));
    assert_eq!(s.studies[1].matrix.shape(), (24, 24));
    for st in &s.studies {
        let first = &st.rows[0];
        let last = st.rows.last().unwrap();
        // more iterations give better estimates
        assert!(last.frobenius_of_difference < first.frobenius_of_difference);
        assert!(st
            .rows
            .iter()
            .all(|r| r.frobenius_norm_difference.is_finite()));
    }
}

#[test]
fn grasp_sphere_contacts_lie_on_the_sphere_and_a_method_grasps() {
    let g = grasp_sphere::SphereGrasp::new(ModelSource::Official).unwrap();
    for c in &g.contacts {
        let d = (0..3)
            .map(|k| (c[k] - g.centre[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((d - grasp_sphere::SPHERE_RADIUS).abs() < 1e-9);
    }
    assert!((g.fitted_radius - 0.035).abs() < 0.01);
    let r =
        grasp_sphere::run_grasp_sphere(&[ModelSource::Official], &Budget::default(), &mut quiet())
            .unwrap();
    let runs = &r[0].runs;
    assert!(runs.iter().all(|t| t.finite && t.limits_ok));
    // The tips start 84-100 mm from their contacts. Whether one of the seven ESDLS variants
    // reaches 0.1 mm within the budget is a coin flip here: the whole-hand extended system
    // passes near its algorithmic singularities, and rounding-level changes of the step (such
    // as the summation order of J^T J) switch every variant between "converges" and "ends
    // some 20 mm away" (docs/BENCHMARKS.md). What holds whatever the rounding: the best
    // variant ends below 25 mm, a quarter of the start.
    let best = runs
        .iter()
        .map(|t| *t.max_error.last().unwrap())
        .fold(f64::INFINITY, f64::min);
    let start = g.start_distances.iter().cloned().fold(0.0, f64::max);
    assert!(
        best < 0.025 && best < 0.25 * start,
        "best final max tip error {best} m (start {start} m)"
    );
}

#[test]
fn knob_turn_tracks_the_path() {
    let r =
        knob_turn::run_knob_turn(ModelSource::Official, &Budget::quick(), &mut quiet()).unwrap();
    assert!(r.knob.radius > 0.005 && r.knob.radius < 0.05);
    let s = r.runs[0].summary(&r.model);
    assert_eq!(s["limits_ok"], true);
    assert_eq!(s["finite"], true);
    assert!(s["turn_max_error_mm"].as_f64().unwrap() < 1.0);
}

#[test]
fn flops_rows_are_consistent() {
    let r = flops::run_flops(ModelSource::Official, &Budget::quick(), &mut quiet()).unwrap();
    assert_eq!(r.tables[0].rows.len(), 4);
    assert_eq!(r.tables[1].rows.len(), 12);
    for t in &r.tables {
        let d0 = &t.rows[0];
        // nothing damped: the reduced method estimates one value and equals SDLS
        assert_eq!(d0.sdls_damped, 0);
        assert_eq!(d0.reduced_estimated, 1);
        assert!(d0.step_difference[0] < 1e-9);
        assert!(d0.gain_percent > 0.0);
        for row in &t.rows {
            assert!(row.sdls_flops > 0 && row.reduced_flops > 0);
            assert!(row.times.iter().all(|x| x.is_finite() && *x >= 0.0));
            assert!(row.sdls_damped.abs_diff(row.d) <= 1);
        }
    }
}

fn run_quick(e: Experiment) -> ExperimentOutput {
    run_experiment(e, None, &Budget::quick(), &mut quiet()).unwrap()
}

#[test]
fn run_experiment_dispatches_on_the_experiment_and_names_its_summary() {
    let o = run_quick(Experiment::IndexUnreachable);
    assert_eq!(o.experiment, Experiment::IndexUnreachable);
    assert_eq!(o.name(), "index-unreachable");
    let ExperimentResult::Index(r) = &o.result else {
        panic!("an index result")
    };
    assert!(!r.task.reachable);
    assert_eq!(r.task.model.dof(), 6);
    assert_eq!(r.runs.len(), index::index_methods().len());
    let s = o.summary();
    assert_eq!(s["scenario"], "index-unreachable");
    assert_eq!(s["wall_time_s"].as_f64(), Some(o.wall_time_s));
    assert!(o.wall_time_s > 0.0);
}

#[test]
fn every_trace_file_a_recording_names_is_written_with_its_time_column() {
    use dexhand::record::Recording;
    use dexhand_experiments::report::chapter3::write_experiment;
    let out = tempfile::tempdir().unwrap();
    for e in Experiment::ALL {
        let o = run_quick(e);
        let dir = write_experiment(out.path(), &o, false).unwrap();
        assert_eq!(dir, out.path().join(e.name()));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["scenario"], e.name());
        let rec = Recording::load(&dir).unwrap();
        assert!(!rec.runs.is_empty(), "{}", e.name());
        for run in &rec.runs {
            assert!(!run.traces.is_empty(), "{}: {}", e.name(), run.label);
            for t in &run.traces {
                let text = std::fs::read_to_string(dir.join(&t.file))
                    .unwrap_or_else(|err| panic!("{}: {}: {err}", e.name(), t.file));
                let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
                assert_eq!(header[0], t.time_column, "{}: {}", e.name(), t.file);
            }
        }
    }
}

#[test]
fn a_trace_csv_has_one_name_per_column_and_one_row_per_iterate() {
    use dexhand_experiments::report::chapter3::{knob_columns, trace_columns};
    let o = run_quick(Experiment::IndexReach);
    let ExperimentResult::Index(r) = &o.result else {
        panic!("an index result")
    };
    let joints = r.task.model.joint_names().to_vec();
    let tips = vec!["fftip".to_string()];
    for t in &r.runs {
        let (names, cols) = trace_columns(t, &tips, &joints);
        assert_eq!(names.len(), cols.len());
        assert_eq!(names.len(), 3 + tips.len() + joints.len() + 1);
        assert!(cols.iter().all(|c| c.len() == t.q.len()), "{}", t.label);
        // the final iterate of a converged solve takes no step
        assert_eq!(
            cols.last().unwrap().iter().filter(|f| f.is_nan()).count(),
            t.q.len() - t.flops.len()
        );
    }
    let k =
        knob_turn::run_knob_turn(ModelSource::Official, &Budget::quick(), &mut quiet()).unwrap();
    let joints = k.model.joint_names().to_vec();
    for run in &k.runs {
        let (names, cols) = knob_columns(run, &joints);
        assert_eq!(names.len(), cols.len());
        assert_eq!(
            names[names.len() - joints.len()],
            format!("{}_deg", joints[0])
        );
        assert!(cols.iter().all(|c| c.len() == run.waypoints.len()));
    }
}

#[test]
fn the_report_has_a_section_per_output_in_order_and_demotes_the_control_report() {
    use dexhand_experiments::report::chapter3::{report_markdown, summary_text};
    let outputs = vec![
        run_quick(Experiment::SvdKStudy),
        run_quick(Experiment::IndexReach),
    ];
    let control = tempfile::tempdir().unwrap();
    std::fs::write(
        control.path().join("control_report.md"),
        "# Control\n\ntext\n## Run\n",
    )
    .unwrap();
    let budget = Budget::quick();
    let with = report_markdown(&outputs, Some(control.path()), &budget);
    assert!(with.starts_with(
        "# dexhand against the thesis: chapter 3 (inverse kinematics) and chapter 4 (control)\n"
    ));
    let svd = with.find("## `svd-k-study`").unwrap();
    let index = with.find("## `index-reach`").unwrap();
    let ch4 = with.find("# Chapter 4: control").unwrap();
    assert!(svd < index && index < ch4);
    assert!(with.contains("\n## Control\n\ntext\n### Run\n"));
    assert!(with.contains(&format!("Budget: {} iterations", budget.max_iterations)));
    let without = report_markdown(&outputs, None, &budget);
    assert!(!without.contains("chapter 4") && !without.contains("Chapter 4"));
    // the control report only adds its section (and the title's mention)
    assert_eq!(
        with[..ch4].replacen(" and chapter 4 (control)", "", 1),
        without
    );
    for o in &outputs {
        let text = summary_text(o);
        assert!(text.starts_with(&format!("{} (", o.name())));
        assert!(text.ends_with('\n') && text.lines().count() > 1);
    }
}

#[test]
fn the_index_and_grasp_studies_compare_the_thesis_methods_by_their_legend_labels() {
    use dexhand::ik::{ExtendedSvd, IkMethod};
    let labels = |v: Vec<(String, IkMethod)>| v.into_iter().map(|(l, _)| l).collect::<Vec<_>>();
    assert_eq!(
        labels(index::index_methods()),
        [
            "SDLS",
            "ESDLS full SVD",
            "ESDLS Alg.3 k=1",
            "ESDLS Alg.3 k=2",
            "ESDLS Alg.3 k=3",
            "ESDLS Alg.3 k=10",
            "reduced ESDLS",
            "DLS"
        ]
    );
    let grasp = grasp_sphere::grasp_methods();
    assert_eq!(
        labels(grasp.clone()),
        [
            "ESDLS full SVD",
            "ESDLS Alg.3 k=3",
            "ESDLS Alg.3 k=5",
            "ESDLS Alg.3 k=7",
            "ESDLS Alg.3 k=10",
            "reduced ESDLS (thesis Alg. 4)",
            "reduced ESDLS (exact)"
        ]
    );
    // each label names its method: Alg. 3 with k iterations, the reduced methods with k = 3
    for (label, method) in &grasp {
        let IkMethod::ExtendedSdls { svd, .. } = method else {
            panic!("{label}: an ESDLS method")
        };
        match svd {
            ExtendedSvd::Full => assert_eq!(label, "ESDLS full SVD"),
            ExtendedSvd::Estimated { iterations } => {
                assert_eq!(*label, format!("ESDLS Alg.3 k={iterations}"))
            }
            ExtendedSvd::Reduced { iterations, .. } => {
                assert!(
                    label.starts_with("reduced ESDLS") && *iterations == 3,
                    "{label}"
                )
            }
        }
    }
}
