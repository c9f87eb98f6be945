//! `dexhand scenario`: the chapter-3 IK experiments (list, run NAME|all, report.md).

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use dexhand_experiments::chapter3::flops::FlopsResult;
use dexhand_experiments::chapter3::grasp_sphere::GraspResult;
use dexhand_experiments::chapter3::index::IndexResult;
use dexhand_experiments::chapter3::jla_norms::JlaNormsResult;
use dexhand_experiments::chapter3::knob_turn::KnobResult;
use dexhand_experiments::chapter3::svd_k_study::SvdKStudyResult;
use dexhand_experiments::chapter3::*;
use dexhand_report::{write_csv, write_json, write_text, Figure, LinePlot, Series};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `dexhand scenario`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    #[command(subcommand)]
    command: ScenarioCommand,
}

#[derive(Debug, Subcommand)]
enum ScenarioCommand {
    /// List the scenarios.
    List,
    /// Run a scenario (or `all`, which also runs the chapter-4 control scenarios and writes
    /// DIR/report.md).
    Run {
        /// Scenario name or `all`.
        name: String,
        /// Output directory.
        #[arg(long, default_value = "out/scenarios")]
        out: PathBuf,
        /// Kinematic table: `shadow` (official) or `thesis` (Appendix A, interpreted). Default:
        /// the thesis table for the index studies, both for the sphere grasp, shadow otherwise.
        #[arg(long)]
        model: Option<String>,
        /// Small budget (for tests and quick looks).
        #[arg(long)]
        quick: bool,
        /// Do not render PNG/SVG plots.
        #[arg(long)]
        no_plots: bool,
    },
}

/// Runs `dexhand scenario`.
pub fn run(args: ScenarioArgs) -> Result<()> {
    match args.command {
        ScenarioCommand::List => {
            for s in Experiment::ALL {
                println!("{:<18} {}", s.name(), s.description());
            }
            println!(
                "{:<18} every scenario above plus the chapter-4 control runs, and report.md",
                "all"
            );
            Ok(())
        }
        ScenarioCommand::Run {
            name,
            out,
            model,
            quick,
            no_plots,
        } => {
            let budget = if quick {
                Budget::quick()
            } else {
                Budget::default()
            };
            let source = model.as_deref().map(ModelSource::from_name).transpose()?;
            let names: Vec<Experiment> = if name == "all" {
                Experiment::ALL.to_vec()
            } else {
                vec![Experiment::from_name(&name)?]
            };
            let mut outputs = Vec::new();
            for s in names {
                let o = run_one(s, source, &budget, &out, !no_plots)?;
                print_summary(&o);
                outputs.push(o);
            }
            if name == "all" {
                let control_dir = out.join("control");
                super::control::run_all(&control_dir, &control_overrides(quick), !no_plots)?;
                let report = report_markdown(&outputs, Some(&control_dir), &budget);
                let path = out.join("report.md");
                write_text(&path, &report)?;
                println!("report: {}", path.display());
            }
            Ok(())
        }
    }
}

/// Overrides of the chapter-4 runs under `--quick` (shorter simulations).
pub fn control_overrides(quick: bool) -> Vec<String> {
    if quick {
        vec!["duration=0.5".into()]
    } else {
        vec![]
    }
}

/// The result of one scenario (built once per run; the size difference does not matter).
#[allow(clippy::large_enum_variant)]
pub enum Output {
    /// index-reach / index-unreachable.
    Index(Experiment, IndexResult, f64),
    /// jla-norms.
    Jla(JlaNormsResult, f64),
    /// svd-k-study.
    Svd(SvdKStudyResult, f64),
    /// hand-grasp-sphere.
    Grasp(Vec<GraspResult>, f64),
    /// knob-turn.
    Knob(KnobResult, f64),
    /// flops.
    Flops(FlopsResult, f64),
}

impl Output {
    /// The scenario's CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            Output::Index(n, ..) => n.name(),
            Output::Jla(..) => "jla-norms",
            Output::Svd(..) => "svd-k-study",
            Output::Grasp(..) => "hand-grasp-sphere",
            Output::Knob(..) => "knob-turn",
            Output::Flops(..) => "flops",
        }
    }
    fn wall(&self) -> f64 {
        match self {
            Output::Index(_, _, w)
            | Output::Jla(_, w)
            | Output::Svd(_, w)
            | Output::Grasp(_, w)
            | Output::Knob(_, w)
            | Output::Flops(_, w) => *w,
        }
    }
    fn summary(&self) -> Value {
        let mut s = match self {
            Output::Index(_, r, _) => r.summary(),
            Output::Jla(r, _) => r.summary(),
            Output::Svd(r, _) => r.summary(),
            Output::Grasp(r, _) => {
                json!({"tables": r.iter().map(|g| g.summary()).collect::<Vec<_>>()})
            }
            Output::Knob(r, _) => r.summary(),
            Output::Flops(r, _) => r.summary(),
        };
        s["scenario"] = json!(self.name());
        s["wall_time_s"] = json!(self.wall());
        s
    }
}

/// Runs one scenario and writes DIR/NAME/{summary.json, *.csv, *.png, *.svg}.
pub fn run_one(
    s: Experiment,
    source: Option<ModelSource>,
    budget: &Budget,
    out: &Path,
    plots: bool,
) -> Result<Output> {
    let start = Instant::now();
    let label = s.name();
    let mut last = -1i64;
    let mut progress = |f: f64| {
        let pct = (f * 100.0) as i64;
        if pct / 10 != last / 10 {
            last = pct;
            eprint!("\r{label}: {pct:3}%");
            let _ = std::io::stderr().flush();
        }
    };
    let thesis = source.unwrap_or(ModelSource::Thesis);
    let official = source.unwrap_or(ModelSource::Official);
    let o = match s {
        Experiment::IndexReach | Experiment::IndexUnreachable => {
            let r = index::run_index(thesis, s == Experiment::IndexReach, budget, &mut progress)?;
            Output::Index(s, r, 0.0)
        }
        Experiment::JlaNorms => Output::Jla(
            jla_norms::run_jla_norms(thesis, budget, &mut progress)?,
            0.0,
        ),
        Experiment::SvdKStudy => Output::Svd(
            svd_k_study::run_svd_k_study(thesis, budget, &mut progress)?,
            0.0,
        ),
        Experiment::HandGraspSphere => {
            let sources = match source {
                Some(x) => vec![x],
                None => vec![ModelSource::Official, ModelSource::Thesis],
            };
            Output::Grasp(
                grasp_sphere::run_grasp_sphere(&sources, budget, &mut progress)?,
                0.0,
            )
        }
        Experiment::KnobTurn => Output::Knob(
            knob_turn::run_knob_turn(official, budget, &mut progress)?,
            0.0,
        ),
        Experiment::Flops => Output::Flops(flops::run_flops(official, budget, &mut progress)?, 0.0),
    };
    eprintln!();
    let wall = start.elapsed().as_secs_f64();
    let o = match o {
        Output::Index(n, r, _) => Output::Index(n, r, wall),
        Output::Jla(r, _) => Output::Jla(r, wall),
        Output::Svd(r, _) => Output::Svd(r, wall),
        Output::Grasp(r, _) => Output::Grasp(r, wall),
        Output::Knob(r, _) => Output::Knob(r, wall),
        Output::Flops(r, _) => Output::Flops(r, wall),
    };
    let dir = out.join(s.name());
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    write_json(&dir.join("summary.json"), &o.summary())?;
    write_files(&o, &dir, plots)?;
    super::record::write_recording(&dir, &super::record::scenario_recording(&o)?)?;
    Ok(o)
}

/// A file-name stem of a label (lowercase ASCII alphanumerics, `_` between words).
pub(crate) fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

fn iters(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64).collect()
}

/// CSV of one solve: iteration, max error, per-tip errors (mm), centre error, joints (deg).
fn trace_csv(path: &Path, t: &SolveTrace, tips: &[String], joints: &[String]) -> Result<()> {
    let n = t.q.len();
    let mut names = vec![
        "iteration".to_string(),
        "max_error_mm".into(),
        "centre_error_rad".into(),
    ];
    let mut cols = vec![
        iters(n),
        t.max_error.iter().map(|e| e * 1e3).collect(),
        t.centre_error.clone(),
    ];
    for (k, tip) in tips.iter().enumerate() {
        names.push(format!("{tip}_error_mm"));
        cols.push(t.tip_errors.iter().map(|e| e[k] * 1e3).collect());
    }
    for (j, name) in joints.iter().enumerate() {
        names.push(format!("{name}_deg"));
        cols.push(t.q.iter().map(|q| q[j].to_degrees()).collect());
    }
    let flops: Vec<f64> = (0..n)
        .map(|i| t.flops.get(i).map_or(f64::NAN, |f| *f as f64))
        .collect();
    names.push("step_flops".into());
    cols.push(flops);
    write_csv(path, &names, &cols)?;
    Ok(())
}

fn joints_plot(title: &str, t: &SolveTrace, joints: &[String]) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "iteration".into(),
        y_label: "joint angle (deg)".into(),
        series: joints
            .iter()
            .enumerate()
            .map(|(j, name)| {
                Series::new(
                    name.clone(),
                    iters(t.q.len()),
                    t.q.iter().map(|q| q[j].to_degrees()).collect(),
                )
            })
            .collect(),
    }
}

fn error_plot(title: &str, runs: &[SolveTrace]) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "iteration".into(),
        y_label: "largest tip error (mm)".into(),
        series: runs
            .iter()
            .map(|t| {
                Series::new(
                    t.label.clone(),
                    iters(t.max_error.len()),
                    t.max_error.iter().map(|e| e * 1e3).collect(),
                )
            })
            .collect(),
    }
}

fn centre_plot(title: &str, runs: &[SolveTrace]) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "iteration".into(),
        y_label: "||q - centre|| (rad)".into(),
        series: runs
            .iter()
            .map(|t| {
                Series::new(
                    t.label.clone(),
                    iters(t.centre_error.len()),
                    t.centre_error.clone(),
                )
            })
            .collect(),
    }
}

fn write_runs(
    dir: &Path,
    prefix: &str,
    runs: &[SolveTrace],
    tips: &[String],
    joints: &[String],
    plots: bool,
) -> Result<()> {
    for t in runs {
        let stem = format!("{prefix}{}", slug(&t.label));
        trace_csv(&dir.join(format!("{stem}.csv")), t, tips, joints)?;
        if plots {
            let fig = Figure::new(
                format!("{prefix}{}", t.label),
                vec![
                    joints_plot("joint trajectories", t, joints),
                    LinePlot {
                        title: "tip errors".into(),
                        x_label: "iteration".into(),
                        y_label: "tip error (mm)".into(),
                        series: tips
                            .iter()
                            .enumerate()
                            .map(|(k, tip)| {
                                Series::new(
                                    tip.clone(),
                                    iters(t.tip_errors.len()),
                                    t.tip_errors.iter().map(|e| e[k] * 1e3).collect(),
                                )
                            })
                            .collect(),
                    },
                ],
            );
            fig.write_png_svg(&dir.join(&stem))?;
        }
    }
    Ok(())
}

fn write_files(o: &Output, dir: &Path, plots: bool) -> Result<()> {
    match o {
        Output::Index(n, r, _) => {
            let joints = r.task.model.joint_names().to_vec();
            let tips = vec!["fftip".to_string()];
            write_runs(dir, "", &r.runs, &tips, &joints, plots)?;
            if plots {
                Figure::new(
                    format!(
                        "{}: index finger + wrist, {:.1} mm to the target",
                        n.name(),
                        r.task.distance * 1e3
                    ),
                    vec![
                        error_plot("tip error", &r.runs),
                        centre_plot("joint-to-centre error norm", &r.runs),
                    ],
                )
                .write_png_svg(&dir.join("errors"))?;
            }
        }
        Output::Jla(r, _) => {
            let joints = r.reachable.0.model.joint_names().to_vec();
            let tips = vec!["fftip".to_string()];
            for (name, (_, runs)) in [
                ("reachable_", &r.reachable),
                ("unreachable_", &r.unreachable),
            ] {
                write_runs(dir, name, runs, &tips, &joints, plots)?;
                if plots {
                    let mut panels: Vec<LinePlot> = runs
                        .iter()
                        .map(|t| joints_plot(&t.label, t, &joints))
                        .collect();
                    panels.push(centre_plot("joint-to-centre error norm", runs));
                    panels.push(error_plot("tip error", runs));
                    Figure::new(
                        format!("ESDLS, p = 2, 4, 6, {}target", name.replace('_', " ")),
                        panels,
                    )
                    .write_png_svg(&dir.join(format!("{name}norms")))?;
                }
            }
        }
        Output::Svd(r, _) => {
            for s in &r.studies {
                let stem = format!("k_study_{}x{}", s.matrix.nrows(), s.matrix.ncols());
                let ks: Vec<f64> = s.rows.iter().map(|r| r.k as f64).collect();
                let names = [
                    "k",
                    "max_abs_sigma_error",
                    "max_rel_sigma_error",
                    "frobenius_norm_difference",
                    "frobenius_of_difference",
                    "flops",
                ];
                let cols = vec![
                    ks.clone(),
                    s.rows.iter().map(|r| r.max_abs_error).collect(),
                    s.rows.iter().map(|r| r.max_rel_error).collect(),
                    s.rows.iter().map(|r| r.frobenius_norm_difference).collect(),
                    s.rows.iter().map(|r| r.frobenius_of_difference).collect(),
                    s.rows.iter().map(|r| r.flops as f64).collect(),
                ];
                write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
                let mut snames = vec!["index".to_string(), "full_svd".to_string()];
                let mut scols = vec![iters(s.sigma.len()), s.sigma.clone()];
                for row in &s.rows {
                    snames.push(format!("k{}", row.k));
                    scols.push(row.sigma.clone());
                }
                write_csv(
                    &dir.join(format!(
                        "sigma_{}x{}.csv",
                        s.matrix.nrows(),
                        s.matrix.ncols()
                    )),
                    &snames,
                    &scols,
                )?;
                if plots {
                    let lg = |v: f64| v.max(1e-16).log10();
                    LinePlot {
                        title: s.label.clone(),
                        x_label: "k (inverse iterations per value)".into(),
                        y_label: "log10 error".into(),
                        series: vec![
                            Series::new(
                                "| ||J||F - ||J^||F | (thesis)",
                                ks.clone(),
                                s.rows
                                    .iter()
                                    .map(|r| lg(r.frobenius_norm_difference))
                                    .collect(),
                            ),
                            Series::new(
                                "||J - J^||F",
                                ks.clone(),
                                s.rows
                                    .iter()
                                    .map(|r| lg(r.frobenius_of_difference))
                                    .collect(),
                            ),
                            Series::new(
                                "max |sigma^ - sigma|",
                                ks.clone(),
                                s.rows.iter().map(|r| lg(r.max_abs_error)).collect(),
                            ),
                        ],
                    }
                    .write_png_svg(&dir.join(stem))?;
                }
            }
        }
        Output::Grasp(rs, _) => {
            for g in rs {
                let prefix = format!("{}_", g.task.source.name());
                let tips = g.task.model.tip_names().to_vec();
                let joints = g.task.model.joint_names().to_vec();
                write_runs(dir, &prefix, &g.runs, &tips, &joints, plots)?;
                if plots {
                    let panels = g
                        .runs
                        .iter()
                        .map(|t| LinePlot {
                            title: t.label.clone(),
                            x_label: "iteration".into(),
                            y_label: "tip error (mm)".into(),
                            series: tips
                                .iter()
                                .enumerate()
                                .map(|(k, tip)| {
                                    Series::new(
                                        tip.clone(),
                                        iters(t.tip_errors.len()),
                                        t.tip_errors.iter().map(|e| e[k] * 1e3).collect(),
                                    )
                                })
                                .collect(),
                        })
                        .collect();
                    Figure::new(
                        format!(
                            "sphere grasp, {} table: per-tip errors",
                            g.task.source.name()
                        ),
                        panels,
                    )
                    .write_png_svg(&dir.join(format!("{prefix}tip_errors")))?;
                }
            }
        }
        Output::Knob(r, _) => {
            let joints = r.model.joint_names().to_vec();
            for run in &r.runs {
                let w = &run.waypoints;
                let x = iters(w.len());
                let mut names = vec![
                    "waypoint".to_string(),
                    "phase".into(),
                    "cycle".into(),
                    "angle_deg".into(),
                    "fftip_error_mm".into(),
                    "thtip_error_mm".into(),
                    "iterations".into(),
                ];
                let phase_code = |p: knob_turn::Phase| match p {
                    knob_turn::Phase::Approach => 0.0,
                    knob_turn::Phase::Turn => 1.0,
                    knob_turn::Phase::Regrasp => 2.0,
                };
                let mut cols = vec![
                    x.clone(),
                    w.iter().map(|p| phase_code(p.phase)).collect(),
                    w.iter().map(|p| p.cycle as f64).collect(),
                    w.iter().map(|p| p.angle_deg).collect(),
                    w.iter().map(|p| p.errors[0] * 1e3).collect(),
                    w.iter().map(|p| p.errors[1] * 1e3).collect(),
                    w.iter().map(|p| p.iterations as f64).collect(),
                ];
                for (j, n) in joints.iter().enumerate() {
                    names.push(format!("{n}_deg"));
                    cols.push(w.iter().map(|p| p.q[j].to_degrees()).collect());
                }
                let stem = slug(&run.label);
                write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
                if plots {
                    Figure::new(
                        format!(
                            "knob turn ({}), phase 0 approach / 1 turn / 2 re-grasp",
                            run.label
                        ),
                        vec![
                            LinePlot {
                                title: "tracking error after each waypoint".into(),
                                x_label: "waypoint".into(),
                                y_label: "tip error (mm)".into(),
                                series: vec![
                                    Series::new("fftip", x.clone(), cols[4].clone()),
                                    Series::new("thtip", x.clone(), cols[5].clone()),
                                ],
                            },
                            LinePlot {
                                title: "finger angle on the knob".into(),
                                x_label: "waypoint".into(),
                                y_label: "angle (deg)".into(),
                                series: vec![
                                    Series::new("angle", x.clone(), cols[3].clone()),
                                    Series::new(
                                        "phase x 10",
                                        x.clone(),
                                        cols[1].iter().map(|v| v * 10.0).collect(),
                                    )
                                    .dashed(),
                                ],
                            },
                            LinePlot {
                                title: "joint trajectories".into(),
                                x_label: "waypoint".into(),
                                y_label: "joint angle (deg)".into(),
                                series: joints
                                    .iter()
                                    .enumerate()
                                    .map(|(j, n)| {
                                        Series::new(n.clone(), x.clone(), cols[7 + j].clone())
                                    })
                                    .collect(),
                            },
                        ],
                    )
                    .write_png_svg(&dir.join(stem))?;
                }
            }
        }
        Output::Flops(r, _) => {
            for t in &r.tables {
                let stem = format!("flops_{}x{}", t.size, t.size);
                let d: Vec<f64> = t.rows.iter().map(|r| r.d as f64).collect();
                let names = [
                    "d",
                    "sdls_damped",
                    "reduced_damped",
                    "reduced_estimated",
                    "exact_estimated",
                    "sdls_flops",
                    "reduced_flops",
                    "exact_flops",
                    "gain_percent",
                    "exact_gain_percent",
                    "thesis_gain_percent",
                    "sdls_time_s",
                    "reduced_time_s",
                    "exact_time_s",
                    "reduced_step_difference_rad",
                    "exact_step_difference_rad",
                ];
                let cols: Vec<Vec<f64>> = vec![
                    d.clone(),
                    t.rows.iter().map(|r| r.sdls_damped as f64).collect(),
                    t.rows.iter().map(|r| r.reduced_damped as f64).collect(),
                    t.rows.iter().map(|r| r.reduced_estimated as f64).collect(),
                    t.rows.iter().map(|r| r.exact_estimated as f64).collect(),
                    t.rows.iter().map(|r| r.sdls_flops as f64).collect(),
                    t.rows.iter().map(|r| r.reduced_flops as f64).collect(),
                    t.rows.iter().map(|r| r.exact_flops as f64).collect(),
                    t.rows.iter().map(|r| r.gain_percent).collect(),
                    t.rows.iter().map(|r| r.exact_gain_percent).collect(),
                    t.rows
                        .iter()
                        .map(|r| r.thesis_gain_percent.unwrap_or(f64::NAN))
                        .collect(),
                    t.rows.iter().map(|r| r.times[0]).collect(),
                    t.rows.iter().map(|r| r.times[1]).collect(),
                    t.rows.iter().map(|r| r.times[2]).collect(),
                    t.rows.iter().map(|r| r.step_difference[0]).collect(),
                    t.rows.iter().map(|r| r.step_difference[1]).collect(),
                ];
                write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
                if plots {
                    let th: Vec<(f64, f64)> = t
                        .rows
                        .iter()
                        .filter_map(|r| r.thesis_gain_percent.map(|g| (r.d as f64, g)))
                        .collect();
                    LinePlot {
                        title: t.label.clone(),
                        x_label: "damped singular values d".into(),
                        y_label: "gain over SDLS with full SVD (%)".into(),
                        series: vec![
                            Series::new(
                                "dexhand flops (thesis Alg. 4)",
                                d.clone(),
                                cols[8].clone(),
                            ),
                            Series::new(
                                "dexhand time (thesis Alg. 4)",
                                d.clone(),
                                t.rows
                                    .iter()
                                    .map(|r| 100.0 * (r.times[0] - r.times[1]) / r.times[0])
                                    .collect(),
                            ),
                            Series::new(
                                "thesis",
                                th.iter().map(|p| p.0).collect(),
                                th.iter().map(|p| p.1).collect(),
                            )
                            .dashed(),
                        ],
                    }
                    .write_png_svg(&dir.join(stem))?;
                }
            }
        }
    }
    Ok(())
}

fn opt(v: Option<usize>) -> String {
    v.map_or("not reached".into(), |x| x.to_string())
}

/// Terminal summary.
pub fn print_summary(o: &Output) {
    println!("{} ({:.2} s)", o.name(), o.wall());
    let runs = |runs: &[SolveTrace]| {
        for t in runs {
            println!(
                "  {:<30} {:<15} to 0.1 mm: {:>11}  final {:>9.3} mm  osc {:.4} rad  {:>8.0} flops/step",
                t.label, t.status, opt(t.iterations_to_tolerance), t.final_error() * 1e3, t.oscillation, t.mean_flops()
            );
        }
    };
    match o {
        Output::Index(_, r, _) => {
            println!(
                "  target {:.1} mm away, at least {} iterations",
                r.task.distance * 1e3,
                r.task.min_iterations()
            );
            runs(&r.runs)
        }
        Output::Jla(r, _) => {
            runs(&r.reachable.1);
            runs(&r.unreachable.1)
        }
        Output::Svd(r, _) => {
            for s in &r.studies {
                println!("  {}", s.label);
                for row in &s.rows {
                    println!("    k={:<3} | ||J||F-||J^||F | = {:.3e}  ||J-J^||F = {:.3e}  max|dsigma| = {:.3e}", row.k, row.frobenius_norm_difference, row.frobenius_of_difference, row.max_abs_error);
                }
            }
        }
        Output::Grasp(rs, _) => {
            for g in rs {
                println!(
                    "  {} table, sphere r = 35 mm, tips {:.0?} mm from their contacts",
                    g.task.source.name(),
                    g.task
                        .start_distances
                        .iter()
                        .map(|d| d * 1e3)
                        .collect::<Vec<_>>()
                );
                runs(&g.runs);
            }
        }
        Output::Knob(r, _) => {
            for run in &r.runs {
                let s = run.summary(&r.model);
                println!("  {:<16} approach {:.3} mm, turn max {:.3} mm, re-grasp max {:.3} mm, wrist range {:.1}/{:.1} deg, {} iterations", run.label, s["approach_error_mm"].as_f64().unwrap_or(f64::NAN), s["turn_max_error_mm"].as_f64().unwrap_or(f64::NAN), s["regrasp_max_error_mm"].as_f64().unwrap_or(f64::NAN), s["wrist_range_deg"]["WRJ2"].as_f64().unwrap_or(0.0), s["wrist_range_deg"]["WRJ1"].as_f64().unwrap_or(0.0), s["total_iterations"]);
            }
        }
        Output::Flops(r, _) => {
            for t in &r.tables {
                println!("  {}", t.label);
                for row in &t.rows {
                    println!("    d={:<2} damped {}/{}  flops {} vs {}  gain {:>6.1} % (thesis {})  time {:.2e} vs {:.2e} s", row.d, row.sdls_damped, row.reduced_damped, row.sdls_flops, row.reduced_flops, row.gain_percent, row.thesis_gain_percent.map_or("-".into(), |g| format!("{g:.2} %")), row.times[0], row.times[1]);
                }
            }
        }
    }
}

fn verdict(ok: Option<bool>) -> &'static str {
    match ok {
        Some(true) => "**holds**",
        Some(false) => "**does not hold**",
        None => "cannot be decided",
    }
}

fn find<'a>(runs: &'a [SolveTrace], label: &str) -> Option<&'a SolveTrace> {
    runs.iter().find(|t| t.label == label)
}

fn runs_table(runs: &[SolveTrace]) -> String {
    let mut s = String::from("| method | status | iterations to 0.1 mm | final error (mm) | oscillation, last 30 (rad) | mean centre error (rad) | flops/step | limits respected |\n|---|---|---|---|---|---|---|---|\n");
    for t in runs {
        s.push_str(&format!(
            "| {} | {} | {} | {:.4} | {:.4} | {:.3} | {:.0} | {} |\n",
            t.label,
            t.status,
            opt(t.iterations_to_tolerance),
            t.final_error() * 1e3,
            t.oscillation,
            t.centre_error.iter().sum::<f64>() / t.centre_error.len().max(1) as f64,
            t.mean_flops(),
            t.limits_ok
        ));
    }
    s
}

/// The generated report: each thesis claim beside what dexhand measured.
pub fn report_markdown(outputs: &[Output], control_dir: Option<&Path>, budget: &Budget) -> String {
    let mut r = String::from("# dexhand against the thesis: chapter 3 (inverse kinematics)");
    if control_dir.is_some() {
        r.push_str(" and chapter 4 (control)");
    }
    r.push_str("\n\nGenerated by dexhand from the runs in this folder (one sub-folder per scenario with `summary.json`, CSV traces and PNG/SVG plots); nothing here is typed by hand. ");
    r.push_str(&format!("Budget: {} iterations per solve, {} knob cycles of {} waypoints. Solver parameters as in the thesis: dx_max = 3.5 mm, gamma_max = 45 deg, tolerance 0.1 mm, tau = 6 deg, K_max = 10, p = 2 unless stated; joint limits enforced by the driver. Flops: one + - x / sqrt = 1 flop.\n\n", budget.max_iterations, budget.knob_cycles, budget.knob_steps));
    for o in outputs {
        match o {
            Output::Index(n, x, _) => {
                r.push_str(&format!("## `{}` (Fig. 3.6, 3.9, 3.10)\n\nIndex finger with the wrist ({}), start (0, 0, 0, 20, 20, 20) deg, target {:.1} mm away ({}). ![errors]({}/errors.png)\n\n", n.name(), x.task.model.name(), x.task.distance * 1e3, if x.task.reachable { "reachable: the fingertip of a configuration inside the limits" } else { "the thesis's (250, -33, 60) mm in its frame 0" }, n.name()));
                r.push_str(&runs_table(&x.runs));
                let it = |l: &str| find(&x.runs, l).and_then(|t| t.iterations_to_tolerance);
                if x.task.reachable {
                    let bound = x.task.min_iterations() + 3;
                    let all = x
                        .runs
                        .iter()
                        .all(|t| t.iterations_to_tolerance.is_some_and(|i| i <= bound));
                    r.push_str(&format!("\n- Every method converges within ceil(d / 3.5 mm) + 3 = {bound} iterations: {}.\n", verdict(Some(all))));
                    r.push_str(&format!("- Thesis (Fig. 3.10a): \"For k = 1, the convergence toward the desired position requires too much time\" (more iterations than the full SVD): {} (k = 1: {}, full SVD: {}).\n", verdict(it("ESDLS Alg.3 k=1").zip(it("ESDLS full SVD")).map(|(a, b)| a > b)), opt(it("ESDLS Alg.3 k=1")), opt(it("ESDLS full SVD"))));
                    r.push_str(&format!("- Thesis (Fig. 3.10c): with k = 3 \"the fingertip reaches the desired point at the same time as the case of the ordinary SVD\" (within one iteration): {} (k = 3: {}).\n", verdict(it("ESDLS Alg.3 k=3").zip(it("ESDLS full SVD")).map(|(a, b)| a.abs_diff(b) <= 1)), opt(it("ESDLS Alg.3 k=3"))));
                } else {
                    let osc = |l: &str| find(&x.runs, l).map(|t| t.oscillation);
                    r.push_str(&format!(
                        "\n- No method reaches the target (it is out of the workspace): {}.\n",
                        verdict(Some(
                            x.runs.iter().all(|t| t.iterations_to_tolerance.is_none())
                        ))
                    ));
                    r.push_str(&format!("- Thesis (Fig. 3.10b): with k = 2 \"the finger exhibits some oscillation when coming close to the singularity\" (k = 2 oscillates more than the full SVD over the last 30 iterations): {} (k = 2: {:.4} rad, full SVD: {:.4} rad).\n", verdict(osc("ESDLS Alg.3 k=2").zip(osc("ESDLS full SVD")).map(|(a, b)| a > b)), osc("ESDLS Alg.3 k=2").unwrap_or(f64::NAN), osc("ESDLS full SVD").unwrap_or(f64::NAN)));
                    r.push_str(&format!("- SDLS and DLS at the unreachable target: oscillation {:.4} and {:.4} rad; the JLA task of ESDLS keeps moving the joints (its extra rows are one more SDLS block whose target -c g changes every step).\n", osc("SDLS").unwrap_or(f64::NAN), osc("DLS").unwrap_or(f64::NAN)));
                }
                r.push('\n');
            }
            Output::Jla(x, _) => {
                r.push_str("## `jla-norms` (Fig. 3.7, 3.8)\n\nESDLS (full SVD) with p = 2, 4, 6 on the index task. ![reachable](jla-norms/reachable_norms.png) ![unreachable](jla-norms/unreachable_norms.png)\n\nReachable:\n\n");
                r.push_str(&runs_table(&x.reachable.1));
                r.push_str("\nUnreachable:\n\n");
                r.push_str(&runs_table(&x.unreachable.1));
                let its: Vec<Option<usize>> = x
                    .reachable
                    .1
                    .iter()
                    .map(|t| t.iterations_to_tolerance)
                    .collect();
                r.push_str(&format!("\n- Thesis: \"the tracking time is the same for all p\": {} (iterations {:?}).\n", verdict(Some(its.windows(2).all(|w| w[0] == w[1]) && its[0].is_some())), its));
                let lim = x
                    .reachable
                    .1
                    .iter()
                    .chain(&x.unreachable.1)
                    .all(|t| t.limits_ok);
                let margin = x
                    .reachable
                    .1
                    .iter()
                    .map(|t| jla_norms::min_margin(&x.reachable.0, t))
                    .fold(f64::INFINITY, f64::min);
                r.push_str(&format!("- Thesis: \"none of the joint variables violate their limits and all perform far from them\": limits respected {} (the driver enforces them); smallest margin on the reachable runs {:.2} deg.\n", verdict(Some(lim)), margin.to_degrees()));
                let mc: Vec<f64> = x
                    .reachable
                    .1
                    .iter()
                    .map(|t| {
                        t.centre_error.iter().sum::<f64>() / t.centre_error.len().max(1) as f64
                    })
                    .collect();
                r.push_str(&format!("- Thesis: \"the motion of the joint variables for p = 2 is closer to their centres\" (smallest mean centre error, strictly): {} (mean ||q - centre|| {:.4}, {:.4}, {:.4} rad). Note: K_i of Eq. 3.86 is 0 farther than tau from a limit, so psi and its gradient vanish in the middle of the ranges; the norms can differ only near limits.\n", verdict(Some(mc[0] < mc[1] && mc[0] < mc[2])), mc[0], mc[1], mc[2]));
                let osc: Vec<f64> = x.unreachable.1.iter().map(|t| t.oscillation).collect();
                r.push_str(&format!("- Thesis (Fig. 3.8): \"except for p = 2, the rest of orders exhibit oscillations at the singularity\" (p = 4 and 6 oscillate more than p = 2): {} (max joint change over the last 30 iterations {:.4}, {:.4}, {:.4} rad for p = 2, 4, 6).\n\n", verdict(Some(osc[1] > osc[0] && osc[2] > osc[0])), osc[0], osc[1], osc[2]));
            }
            Output::Svd(x, _) => {
                r.push_str("## `svd-k-study` (Table 3.1)\n\nAlg. 3 with k inverse iterations per value against nalgebra's SVD, on the extended Jacobian `[J; J_add]`. The thesis's measure is a difference of Frobenius norms `||J||_F - ||J^||_F`, which can be small while the matrices differ; the Frobenius norm of the difference `||J - J^||_F` is given too.\n\n");
                let first_k = |s: &svd_k_study::MatrixStudy| {
                    s.rows
                        .iter()
                        .find(|r| r.frobenius_norm_difference < 1e-3)
                        .map(|r| r.k)
                };
                for s in &x.studies {
                    r.push_str(&format!("{} (singular values {:.4?}). ![k](svd-k-study/k_study_{}x{}.png)\n\n| k | abs(norm difference) (thesis) | norm of difference | max abs sigma error | max rel sigma error | flops |\n|---|---|---|---|---|---|\n", s.label, s.sigma, s.matrix.nrows(), s.matrix.ncols()));
                    for row in &s.rows {
                        r.push_str(&format!(
                            "| {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {} |\n",
                            row.k,
                            row.frobenius_norm_difference,
                            row.frobenius_of_difference,
                            row.max_abs_error,
                            row.max_rel_error,
                            row.flops
                        ));
                    }
                    r.push('\n');
                }
                if let Some(s6) = x.studies.first() {
                    let k3 = s6
                        .rows
                        .iter()
                        .find(|r| r.k == 3)
                        .map(|r| r.frobenius_norm_difference);
                    r.push_str(&format!("- Thesis (6 x 6): \"from k = 3 the error norm becomes quite small and it is of the order of 1e-4\" (below 1e-3 at k = 3): {} (k = 3: {:.3e}; first k below 1e-3: {}).\n", verdict(k3.map(|v| v < 1e-3)), k3.unwrap_or(f64::NAN), opt(first_k(s6))));
                }
                if let (Some(a), Some(b)) = (x.studies.first(), x.studies.get(1)) {
                    r.push_str(&format!("- Thesis: \"whenever the matrix has a high dimension, the estimation algorithm should be iterated more times\" (the first k below 1e-3 is larger for 24 x 24): {} ({} for 6 x 6, {} for 24 x 24).\n\n", verdict(first_k(a).zip(first_k(b)).map(|(p, q)| q > p).or(first_k(a).map(|_| first_k(b).is_none()))), opt(first_k(a)), opt(first_k(b))));
                }
            }
            Output::Grasp(gs, _) => {
                r.push_str("## `hand-grasp-sphere` (Fig. 3.11-3.13)\n\nThe whole hand closes five fingertips on contact points of a 35 mm sphere, from the open hand. Contact points: the fingertips of a plausible grasp configuration, pushed radially onto the sphere around their least-squares centre (see `summary.json`).\n\n");
                for g in gs {
                    r.push_str(&format!("### {} table (fitted radius {:.1} mm; start distances {:.0?} mm) ![tips](hand-grasp-sphere/{}_tip_errors.png)\n\n", g.task.source.name(), g.task.fitted_radius * 1e3, g.task.start_distances.iter().map(|d| d * 1e3).collect::<Vec<_>>(), g.task.source.name()));
                    r.push_str(&runs_table(&g.runs));
                    let it = |l: &str| find(&g.runs, l).and_then(|t| t.iterations_to_tolerance);
                    let full = it("ESDLS full SVD");
                    r.push_str(&format!(
                        "\n- ESDLS with the full SVD reaches all five contacts: {} ({}).\n",
                        verdict(Some(full.is_some())),
                        opt(full)
                    ));
                    r.push_str(&format!("- Thesis (Fig. 3.13a): \"for k = 3, the estimation algorithm costs more iterations to converge compared with the ordinary case\": {} (k = 3: {}).\n", verdict(match (it("ESDLS Alg.3 k=3"), full) { (Some(a), Some(b)) => Some(a > b), (None, Some(_)) => Some(true), _ => None }), opt(it("ESDLS Alg.3 k=3"))));
                    r.push_str(&format!("- Thesis (Fig. 3.13c-d): \"from k = 7, the obtained results are quite similar to the case of the ordinary SVD\" (k = 7 and 10 within 2 iterations of the full SVD): {} (k = 7: {}, k = 10: {}).\n", verdict(full.map(|f| [it("ESDLS Alg.3 k=7"), it("ESDLS Alg.3 k=10")].iter().all(|k| k.is_some_and(|k| k.abs_diff(f) <= 2)))), opt(it("ESDLS Alg.3 k=7")), opt(it("ESDLS Alg.3 k=10"))));
                    r.push_str(&format!("- Reduced ESDLS (the thesis's Alg. 4): {}; the exact variant: {}. The thesis's reduced method is not the same step as SDLS on the whole hand (see `flops`).\n\n", opt(it("reduced ESDLS (thesis Alg. 4)")), opt(it("reduced ESDLS (exact)"))));
                }
            }
            Output::Knob(x, _) => {
                r.push_str(&format!("## `knob-turn` (Fig. 3.15-3.17)\n\nThumb and index with the wrist ({} joints) grasp a knob (contact circle radius {:.1} mm, centre {:.1?} mm, axis {:.3?}), turn it by {} deg, re-grasp (lift 8 mm, turn back, move in) and turn again, {} cycles. ![knob](knob-turn/reduced_esdls.png)\n\n| method | approach error (mm) | turn: max / mean error (mm) | re-grasp max error (mm) | wrist range WRJ2 / WRJ1 (deg) | iterations | limits |\n|---|---|---|---|---|---|---|\n", x.model.dof(), x.knob.radius * 1e3, x.knob.centre.map(|v| v * 1e3), x.knob.axis, knob_turn::TURN_DEG, x.cycles));
                for run in &x.runs {
                    let s = run.summary(&x.model);
                    let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
                    r.push_str(&format!(
                        "| {} | {:.4} | {:.4} / {:.4} | {:.4} | {:.1} / {:.1} | {} | {} |\n",
                        run.label,
                        f("approach_error_mm"),
                        f("turn_max_error_mm"),
                        f("turn_mean_error_mm"),
                        f("regrasp_max_error_mm"),
                        s["wrist_range_deg"]["WRJ2"].as_f64().unwrap_or(0.0),
                        s["wrist_range_deg"]["WRJ1"].as_f64().unwrap_or(0.0),
                        s["total_iterations"],
                        s["limits_ok"]
                    ));
                }
                if let Some(run) = x.runs.first() {
                    let s = run.summary(&x.model);
                    let w = s["wrist_range_deg"]["WRJ2"]
                        .as_f64()
                        .unwrap_or(0.0)
                        .max(s["wrist_range_deg"]["WRJ1"].as_f64().unwrap_or(0.0));
                    r.push_str(&format!("\n- Thesis: \"the two joints of the wrist are involved in the performing of the task\" (a wrist joint moves by more than 1 deg with reduced ESDLS): {} ({w:.1} deg).\n", verdict(Some(w > 1.0))));
                    r.push_str(&format!("- The turns are tracked within 0.1 mm at every waypoint with reduced ESDLS: {}.\n\n", verdict(Some(s["turn_max_error_mm"].as_f64().is_some_and(|e| e <= 0.1 + 1e-9)))));
                }
            }
            Output::Flops(x, _) => {
                r.push_str("## `flops` (Tables 3.2, 3.3)\n\nOne step of SDLS with a full SVD against the reduced method (thesis Alg. 4 and dexhand's exact variant) on a square extended system with d damped values (see `summary.json` for the construction). Times are medians of repeated calls (noisy).\n\n");
                for t in &x.tables {
                    r.push_str(&format!("{} (k = {}). ![flops](flops/flops_{}x{}.png)\n\n| d | damped SDLS / Alg. 4 | estimated Alg. 4 / exact | flops SDLS | flops Alg. 4 | gain (%) | thesis gain (%) | flops exact | time SDLS (us) | time Alg. 4 (us) | time gain (%) | max step difference Alg. 4 / exact (rad) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", t.label, t.k, t.size, t.size));
                    for row in &t.rows {
                        r.push_str(&format!("| {} | {} / {} | {} / {} | {} | {} | {:.2} | {} | {} | {:.2} | {:.2} | {:.1} | {:.2e} / {:.2e} |\n", row.d, row.sdls_damped, row.reduced_damped, row.reduced_estimated, row.exact_estimated, row.sdls_flops, row.reduced_flops, row.gain_percent, row.thesis_gain_percent.map_or("-".into(), |g| format!("{g:.2}")), row.exact_flops, row.times[0] * 1e6, row.times[1] * 1e6, 100.0 * (row.times[0] - row.times[1]) / row.times[0], row.step_difference[0], row.step_difference[1]));
                    }
                    let g: Vec<f64> = t.rows.iter().map(|r| r.gain_percent).collect();
                    let within = t
                        .rows
                        .iter()
                        .filter(|r| {
                            r.thesis_gain_percent
                                .is_some_and(|th| (th - r.gain_percent).abs() <= 10.0)
                        })
                        .count();
                    let printed = t
                        .rows
                        .iter()
                        .filter(|r| r.thesis_gain_percent.is_some())
                        .count();
                    let equal = t
                        .rows
                        .iter()
                        .filter(|r| r.step_difference[0] <= 1e-9)
                        .count();
                    r.push_str(&format!("\n- Thesis: the gain \"decreases when this number increases\" (non-increasing in d): {}.\n", verdict(Some(g.windows(2).all(|w| w[1] <= w[0] + 1e-9)))));
                    r.push_str(&format!("- The thesis's percentages are matched within 10 points for {within} of {printed} printed values: {}.\n", verdict(Some(within == printed))));
                    r.push_str(&format!("- The thesis's reduced step equals SDLS's step (within 1e-9 rad) in {equal} of {} tasks; it stops at the first undamped value, while SDLS's clamped components are not always the smallest. The exact variant equals SDLS but costs more than the full SVD here (it iterates each estimate to convergence).\n", t.rows.len()));
                    r.push_str("- The requested d and the damped count reported by SDLS can differ by one where two singular values are close (the constructed margins are 3x and 0.3x of each gamma_i on the exact SVD).\n\n");
                }
            }
        }
    }
    if let Some(dir) = control_dir {
        r.push_str("# Chapter 4: control\n\nThe chapter-4 runs are in `control/`; their generated report follows.\n\n");
        match std::fs::read_to_string(dir.join("control_report.md")) {
            Ok(text) => {
                for line in text.lines() {
                    if line.starts_with('#') {
                        r.push('#');
                    }
                    r.push_str(line);
                    r.push('\n');
                }
            }
            Err(e) => r.push_str(&format!("(control report missing: {e})\n")),
        }
    }
    r
}
