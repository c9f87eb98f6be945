//! The IK driver on the whole hand: convergence on reachable targets, stalls on unreachable
//! ones, joint limits at every iterate, couplings, subsets, weights, determinism.

use dexhand::ik::problems::reachable_problems;
use dexhand::ik::*;
use dexhand::kinematics::within_limits;
use dexhand::model::builtin::shadow_hand;
use dexhand::model::Coupling;
use dexhand::random::SplitMix64;

fn settings_with_trace() -> IkSettings {
    IkSettings {
        record_trace: true,
        ..IkSettings::default()
    }
}

#[test]
fn reachable_targets_converge_inside_the_limits_for_every_method() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 60, 21);
    for name in [
        "pinv",
        "dls",
        "dls-values",
        "sdls",
        "reduced-sdls",
        "esdls",
        "reduced-esdls",
    ] {
        let mut ik = IkSolve::new(
            &model,
            IkMethod::from_name(name).unwrap(),
            settings_with_trace(),
        )
        .unwrap();
        let mut converged = 0;
        for p in &problems {
            let r = ik.solve(&model, &p.targets, None).unwrap();
            assert!(r.limits_ok, "{name}: best iterate outside the limits");
            for rec in &r.trace {
                assert!(
                    within_limits(&model, &rec.q, 1e-12),
                    "{name}: an iterate left the limits"
                );
                assert!(rec.q.iter().all(|v| v.is_finite()));
            }
            if r.status == IkStatus::Converged {
                assert!(r.max_error <= 1e-4);
                converged += 1;
            }
        }
        // ESDLS with the thesis's JLA gains (c = 0.3, K_max = 10, K not differentiated)
        // oscillates where joints enter the weight ramps: it converges on ~25 of 60 (see
        // `esdls_lowers_the_joint_limit_objective` for what it buys)
        let need = if name.contains("esdls") { 0.35 } else { 0.95 };
        assert!(
            converged as f64 >= need * problems.len() as f64,
            "{name}: {converged}/{} converged",
            problems.len()
        );
    }
}

#[test]
fn sdls_batch_success_rate_on_500_seeded_problems() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 500, 1);
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    let converged = problems
        .iter()
        .filter(|p| {
            let r = ik.solve(&model, &p.targets, None).unwrap();
            r.status == IkStatus::Converged && r.limits_ok
        })
        .count();
    eprintln!("sdls: {converged}/500 converged");
    assert!(converged >= 495, "{converged}/500");
}

#[test]
fn clamped_steps_need_at_least_distance_over_dx_max_iterations() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 20, 4);
    // the thesis's fixed clamps (the adaptive control's radius grows past dx_max)
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::thesis()).unwrap();
    let mid = model.mid_range();
    let mut data = dexhand::HandData::new(&model);
    dexhand::kinematics::forward_kinematics(&model, &mut data, &mid).unwrap();
    for p in &problems {
        let r = ik.solve(&model, &p.targets, None).unwrap();
        if r.status != IkStatus::Converged {
            continue;
        }
        let d = (0..5)
            .map(|t| (p.targets.position(t).unwrap() - data.tip_position(t)).norm())
            .fold(0.0, f64::max);
        // each step aims the clamped error at <= 3.5 mm per tip; the real (nonlinear) motion
        // can exceed the linear prediction slightly, so the bound holds to ~10 %
        let lower_bound = ((d - 1e-4) / 3.5e-3).ceil();
        assert!(
            r.iterations as f64 >= 0.9 * lower_bound,
            "{} iterations for {d} m",
            r.iterations
        );
    }
}

#[test]
fn subsets_weights_and_determinism() {
    let model = shadow_hand();
    let p = &reachable_problems(&model, 1, 99)[0];
    let target = *p.targets.position(0).unwrap();
    let mut t = Targets::new(&model);
    t.set(&model, "fftip", target.into()).unwrap();
    t.set_weight(&model, "fftip", 2.0).unwrap();
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    let a = ik.solve(&model, &t, None).unwrap();
    let b = ik.solve(&model, &t, None).unwrap();
    assert_eq!(a, b, "same input, same output");
    assert_eq!(a.status, IkStatus::Converged);
    assert!(a.tip_errors[0].unwrap() <= 1e-4);
    assert!(a.tip_errors[1..].iter().all(|e| e.is_none()));
    // a fresh solver gives the same answer too (no hidden state changes the result)
    let mut fresh = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    assert_eq!(fresh.solve(&model, &t, None).unwrap(), a);
    // a bad weight is refused
    assert!(t.clone().set_weight(&model, "fftip", f64::NAN).is_err());
    assert!(t.clone().set_weight(&model, "fftip", 0.0).is_err());
}

#[test]
fn honoured_couplings_keep_j1_at_most_j2() {
    let model = shadow_hand();
    let settings = IkSettings {
        honour_couplings: true,
        record_trace: true,
        ..IkSettings::default()
    };
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, settings).unwrap();
    let mut converged = 0;
    for p in reachable_problems(&model, 20, 8) {
        let r = ik.solve(&model, &p.targets, None).unwrap();
        for rec in r.trace.iter().skip(1) {
            for c in model.couplings() {
                if let Coupling::Underactuated { distal, middle } = *c {
                    assert!(rec.q[distal] <= rec.q[middle] + 1e-12);
                }
            }
        }
        assert!(r.limits_ok);
        converged += usize::from(r.status == IkStatus::Converged);
    }
    // targets from uncoupled random configurations are often not reachable with J1 <= J2
    eprintln!("coupled: {converged}/20 converged");
}

#[test]
fn bad_input_is_a_typed_error() {
    let model = shadow_hand();
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    let empty = Targets::new(&model);
    assert!(ik.solve(&model, &empty, None).is_err());
    let mut t = Targets::new(&model);
    assert!(t.set(&model, "fftip", [f64::NAN, 0.0, 0.0]).is_err());
    assert!(t.set(&model, "nope", [0.0, 0.0, 0.0]).is_err());
    t.set(&model, "fftip", [0.0, 0.0, 0.4]).unwrap();
    assert!(ik.solve(&model, &t, Some(&[0.0; 3])).is_err());
    let mut q = model.mid_range();
    q[2] = f64::INFINITY;
    assert!(ik.solve(&model, &t, Some(&q)).is_err());
    assert!(Targets::parse(&model, "fftip=1,2").is_err());
    assert!(Targets::parse(&model, "fftip=1,2,x").is_err());
    assert!(Targets::parse(&model, "fftip=1,2,3;fftip=1,2,3").is_err());
    assert!(Targets::parse(&model, "").is_err());
    let bad = IkSettings {
        tolerance: -1.0,
        ..IkSettings::default()
    };
    assert!(IkSolve::new(&model, IkMethod::Sdls, bad).is_err());
    let bad = IkSettings {
        gamma_max: f64::NAN,
        ..IkSettings::default()
    };
    assert!(IkSolve::new(&model, IkMethod::Sdls, bad).is_err());
    assert!(IkMethod::Dls {
        rule: DampingRule::MaxCondition { kappa_max: 0.5 },
        iterations: 2
    }
    .build()
    .is_err());
    assert!(IkMethod::Pseudoinverse { truncation: 2.0 }.build().is_err());
    // a start outside the limits is clamped into them
    let mut q = model.mid_range();
    q[3] = 10.0;
    let r = ik.solve(&model, &t, Some(&q)).unwrap();
    assert!(r.limits_ok);
}

#[test]
fn random_starts_never_leave_the_limits() {
    let model = shadow_hand();
    let mut rng = SplitMix64::new(5);
    let problems = reachable_problems(&model, 10, 77);
    let mut ik = IkSolve::new(
        &model,
        IkMethod::ReducedSdls {
            variant: ReducedVariant::Thesis,
            iterations: 3,
        },
        settings_with_trace(),
    )
    .unwrap();
    for p in &problems {
        let q0 = rng.configuration(&model);
        let r = ik.solve(&model, &p.targets, Some(&q0)).unwrap();
        assert!(r
            .trace
            .iter()
            .all(|rec| within_limits(&model, &rec.q, 1e-12)));
    }
}

#[test]
fn esdls_lowers_the_joint_limit_objective() {
    // on targets both methods reach, ESDLS ends farther from the limits (lower psi, Eq. 3.85)
    let model = shadow_hand();
    let jla = JlaSettings::default();
    let problems = reachable_problems(&model, 40, 21);
    let mut sdls = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    let mut esdls = IkSolve::new(
        &model,
        IkMethod::from_name("esdls").unwrap(),
        IkSettings::default(),
    )
    .unwrap();
    let (mut psi_sdls, mut psi_esdls, mut both) = (0.0, 0.0, 0);
    for p in &problems {
        let a = sdls.solve(&model, &p.targets, None).unwrap();
        let b = esdls.solve(&model, &p.targets, None).unwrap();
        if a.status == IkStatus::Converged && b.status == IkStatus::Converged {
            both += 1;
            psi_sdls += jla.objective(&a.q, model.lower(), model.upper());
            psi_esdls += jla.objective(&b.q, model.lower(), model.upper());
        }
    }
    eprintln!("psi over {both} problems: sdls {psi_sdls:.4}, esdls {psi_esdls:.4}");
    assert!(both >= 10);
    assert!(
        psi_esdls < psi_sdls,
        "ESDLS psi {psi_esdls} vs SDLS {psi_sdls}"
    );
}

/// A tracking loop's configuration (from `knob-turn-closed`): two fingertips on a knob, the
/// other three tips held far from where they are. The first ESDLS steps raise the largest
/// tip error, so the best iterate of a short solve is the seed.
fn knob_tracking_case(model: &dexhand::HandModel) -> (Vec<f64>, Targets) {
    let q: [(&str, f64); 24] = [
        ("WRJ2", -0.05317317785603031),
        ("WRJ1", -0.02390637263475679),
        ("FFJ4", -0.14805335795233718),
        ("FFJ3", 0.44064196307052933),
        ("FFJ2", 0.26298666733536946),
        ("FFJ1", 0.26298666733536946),
        ("MFJ4", -0.1525671329229353),
        ("MFJ3", 0.42061062613462674),
        ("MFJ2", 0.2970597525691225),
        ("MFJ1", 0.2970597525691225),
        ("RFJ4", 0.1295332291276566),
        ("RFJ3", 0.2406248492158282),
        ("RFJ2", 0.15159378170094043),
        ("RFJ1", 0.15159378170094043),
        ("LFJ5", 0.02084085674407127),
        ("LFJ4", 0.11513124423570943),
        ("LFJ3", 0.48269998647249934),
        ("LFJ2", 0.015166473429093255),
        ("LFJ1", 0.015166473429093255),
        ("THJ5", 0.07984384959327806),
        ("THJ4", 0.6036280590411829),
        ("THJ3", -0.00013276734616523124),
        ("THJ2", 0.0022308480612271853),
        ("THJ1", 0.001122544455631553),
    ];
    let mut q0 = vec![0.0; model.dof()];
    for (name, v) in q {
        q0[model.joint_index(name).unwrap()] = v;
    }
    let mut targets = Targets::new(model);
    for (tip, p) in [
        ("fftip", [0.033, -0.06773923316278348, 0.4151472951606966]),
        ("mftip", [0.011, -0.06773923316278348, 0.41556135766069663]),
        ("rftip", [-0.011, -0.039977629075873315, 0.4324144604331901]),
        ("lftip", [-0.033, -0.03997762907587332, 0.42401445815211053]),
        (
            "thtip",
            [
                0.08119533307323835,
                -0.07191379571733895,
                0.3424563904723777,
            ],
        ),
    ] {
        targets.set(model, tip, p).unwrap();
    }
    (q0, targets)
}

#[test]
fn report_last_iterate_moves_a_tracking_loop_that_the_best_iterate_would_freeze() {
    let model = shadow_hand();
    let (q0, targets) = knob_tracking_case(&model);
    let method = IkMethod::from_name("reduced-esdls").unwrap();
    // the closed loop's tracking runs the thesis's fixed clamps (with the adaptive control a
    // solve's trust radius is its own, so chained solves are not one longer solve)
    let short = |last: bool, iterations: usize| IkSettings {
        max_iterations: iterations,
        report_last_iterate: last,
        ..IkSettings::thesis()
    };
    // the best iterate of a one-step solve is the seed (the step raised the largest error)
    let mut best = IkSolve::new(&model, method, short(false, 1)).unwrap();
    let r = best.solve(&model, &targets, Some(&q0)).unwrap();
    assert_eq!(r.status, IkStatus::MaxIterations);
    assert_eq!(r.q, q0);
    // the last iterate moves, stays inside the limits, and chaining two one-step solves is
    // the same as one two-step solve
    let mut last = IkSolve::new(&model, method, short(true, 1)).unwrap();
    let a = last.solve(&model, &targets, Some(&q0)).unwrap();
    assert!(a.limits_ok);
    assert!(a.q.iter().zip(&q0).any(|(x, y)| (x - y).abs() > 1e-6));
    let b = last.solve(&model, &targets, Some(&a.q)).unwrap();
    let mut two = IkSolve::new(&model, method, short(true, 2)).unwrap();
    let c = two.solve(&model, &targets, Some(&q0)).unwrap();
    for (x, y) in b.q.iter().zip(&c.q) {
        assert!((x - y).abs() < 1e-12, "{x} {y}");
    }
    // run on, one step at a time, it converges like a full solve
    let mut q = q0.clone();
    let mut done = false;
    for _ in 0..200 {
        let r = last.solve(&model, &targets, Some(&q)).unwrap();
        q = r.q.clone();
        if r.max_error < 1e-4 {
            done = true;
            break;
        }
    }
    assert!(done, "one-step tracking converges");
}
