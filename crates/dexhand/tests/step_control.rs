//! The driver's step control: the adaptive trust region converges on reachable targets in
//! few iterations with every iterate inside the limits, never raises its merit on an accepted
//! step, stalls quickly on unreachable targets and allocates nothing; the thesis's fixed
//! clamps reproduce the iterates of the driver before the adaptive control, bit for bit.

use dexhand::ik::problems::reachable_problems;
use dexhand::ik::*;
use dexhand::kinematics::{forward_kinematics, within_limits};
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on parallel threads).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn adaptive_with_trace() -> IkSettings {
    IkSettings {
        record_trace: true,
        ..IkSettings::default()
    }
}

/// FNV-1a over the bits of every traced `q` and `max_error`, then the reported `q`.
fn trace_hash(r: &IkReport) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut add = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for rec in &r.trace {
        rec.q.iter().for_each(|&v| add(v));
        add(rec.max_error);
    }
    r.q.iter().for_each(|&v| add(v));
    h
}

/// `(method, problem, status, iterations, trace hash, bits of max_error)` of solves with
/// the default settings of the driver before the step control was added (which had the
/// fixed clamps only), on `reachable_problems(&model, 4, 2024)` from mid-range: the solves
/// that driver finished without a restart. (The restart policy is dexhand's, not the
/// thesis's, and has changed since: docs/DESIGN.md section 2.)
const THESIS_REFERENCE: [(&str, usize, &str, usize, u64, u64); 28] = [
    (
        "transpose",
        0,
        "max_iterations",
        500,
        0x3dc484652bfdb8f2,
        0x3f2051a26df04767,
    ),
    (
        "transpose",
        2,
        "max_iterations",
        500,
        0x1a71ce263da755db,
        0x3f29f2d94b506fc7,
    ),
    (
        "transpose",
        3,
        "converged",
        458,
        0x742046bffd42936b,
        0x3f19eabaa273e19b,
    ),
    (
        "pinv",
        0,
        "converged",
        29,
        0xf96a44ae87a38bdc,
        0x3eedf668a1a9aafe,
    ),
    (
        "pinv",
        2,
        "converged",
        27,
        0x8731363d17b9baee,
        0x3e9929343e635370,
    ),
    (
        "pinv",
        3,
        "converged",
        27,
        0xcdf5ceb06748ec24,
        0x3ef9874606dc3d24,
    ),
    (
        "dls",
        0,
        "converged",
        29,
        0x8b4df859499d7eff,
        0x3f1a1a78ed6853c4,
    ),
    (
        "dls",
        2,
        "converged",
        30,
        0x1f4d7c95352fa165,
        0x3f0d0d2a7f900ad5,
    ),
    (
        "dls",
        3,
        "converged",
        31,
        0x9ab32498ca94d9e6,
        0x3f0dc0c763652ea7,
    ),
    (
        "dls-values",
        0,
        "converged",
        29,
        0x53e12c989786bcac,
        0x3f06a62af945cae4,
    ),
    (
        "dls-values",
        1,
        "converged",
        37,
        0xdd55ec7aa4721f99,
        0x3eb1f2e95b81c88d,
    ),
    (
        "dls-values",
        2,
        "converged",
        28,
        0x94fbb707fdacf828,
        0x3ede61ac8716d5df,
    ),
    (
        "dls-values",
        3,
        "converged",
        27,
        0x935c8a3e3c012f80,
        0x3f018b76797cc073,
    ),
    (
        "sdls",
        0,
        "converged",
        29,
        0xdc390bd2b0568503,
        0x3eedf668a1a93c35,
    ),
    (
        "sdls",
        1,
        "converged",
        63,
        0x46c5b791e70abe9b,
        0x3f06db73e6821786,
    ),
    (
        "sdls",
        2,
        "converged",
        27,
        0xf9f08aa7b629a084,
        0x3e9fbe2cd577b341,
    ),
    (
        "sdls",
        3,
        "converged",
        27,
        0x815ebfa6676ba406,
        0x3ef3945bf3779e1c,
    ),
    (
        "reduced-sdls",
        0,
        "converged",
        29,
        0x13dfa43051745f1c,
        0x3eedf668a1e96e0a,
    ),
    (
        "reduced-sdls",
        1,
        "converged",
        63,
        0xe922047d623f615a,
        0x3f05b8a1aa5d3995,
    ),
    (
        "reduced-sdls",
        2,
        "converged",
        26,
        0xd9e46b9d5aa93743,
        0x3f15639021e7c96d,
    ),
    (
        "reduced-sdls",
        3,
        "converged",
        27,
        0xedd1b85e46a58c15,
        0x3ec8a6f8f736feed,
    ),
    (
        "reduced-sdls-exact",
        0,
        "converged",
        29,
        0x13dfa43051745f1c,
        0x3eedf668a1e96e0a,
    ),
    (
        "reduced-sdls-exact",
        1,
        "converged",
        63,
        0xf4dc9291c4564991,
        0x3f06db75077c32cd,
    ),
    (
        "reduced-sdls-exact",
        2,
        "converged",
        27,
        0xe9041ae9d4ec8093,
        0x3e9fbe2cf25c975d,
    ),
    (
        "reduced-sdls-exact",
        3,
        "converged",
        27,
        0x6849512cb22c1c54,
        0x3ef3945bf4f126d6,
    ),
    (
        "esdls",
        0,
        "converged",
        29,
        0xb2b7589e4bc66b0c,
        0x3f00f1284b9a95eb,
    ),
    (
        "esdls-estimate",
        0,
        "converged",
        27,
        0xc50dc5ebf1952bf1,
        0x3f19bb338fbc1adc,
    ),
    (
        "reduced-esdls",
        0,
        "converged",
        29,
        0xf1af27082826d936,
        0x3f124893e9ecbdb8,
    ),
];

/// The same for one pose problem (tips 0 full frame, 1 direction, 4 position with weight 2,
/// from problem 1's source configuration), without and with the coupling projection
/// (recorded with the fixed-clamp driver's direction targets normalized after scaling by
/// their largest component).
const THESIS_POSE_REFERENCE: [(&str, bool, &str, usize, u64, u64); 8] = [
    (
        "dls",
        false,
        "converged",
        133,
        0x45a87219442cff3f,
        0x3f10965e684c09cd,
    ),
    (
        "dls",
        true,
        "converged",
        130,
        0xfb85e38ff18af760,
        0x3f108c0397926ea1,
    ),
    (
        "sdls",
        false,
        "converged",
        39,
        0xbe0d5b57fcb16aab,
        0x3ef9ef6ed7fdb37f,
    ),
    (
        "sdls",
        true,
        "converged",
        39,
        0x8511d5c3b69a3e73,
        0x3ef584c1e254c8c3,
    ),
    (
        "reduced-sdls",
        false,
        "converged",
        42,
        0x2c74164b4c528ae4,
        0x3f10872585e6de0d,
    ),
    (
        "reduced-sdls",
        true,
        "converged",
        71,
        0xecc6d4d36658e8f6,
        0x3ed446a21756d127,
    ),
    (
        "esdls",
        false,
        "converged",
        73,
        0xa846d63f55393b57,
        0x3f108023a267ccea,
    ),
    (
        "esdls",
        true,
        "converged",
        205,
        0x7934d340686944db,
        0x3f10621bb48c6c71,
    ),
];

/// A solve's status, iteration count, [`trace_hash`] and the bits of its largest error.
fn fingerprint(r: &IkReport) -> (&'static str, usize, u64, u64) {
    (
        r.status.as_str(),
        r.iterations,
        trace_hash(r),
        r.max_error.to_bits(),
    )
}

/// The thesis's clamps ([`IkSettings::thesis`]) give the iterates of the driver before the
/// adaptive control, bit for bit: every method, position and pose targets, weights,
/// couplings (the reference was recorded with that driver).
#[test]
fn thesis_control_reproduces_the_iterates_of_the_fixed_clamp_driver_bit_for_bit() {
    let model = shadow_hand();
    let set = reachable_problems(&model, 4, 2024);
    // no restarts: the reference solves had none, and a restart would hide a difference
    let settings = IkSettings {
        record_trace: true,
        restarts: 0,
        ..IkSettings::thesis()
    };
    for &(name, k, status, iterations, hash, max_error) in &THESIS_REFERENCE {
        let mut ik = IkSolve::new(&model, IkMethod::from_name(name).unwrap(), settings).unwrap();
        let r = ik.solve(&model, &set[k].targets, None).unwrap();
        assert_eq!(
            fingerprint(&r),
            (status, iterations, hash, max_error),
            "{name}, problem {k}"
        );
        assert!(r.trace.iter().all(|rec| rec.clamp == settings.dx_max));
    }
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &set[1].q_source).unwrap();
    let mut t = Targets::new(&model);
    for (i, name) in ["fftip", "mftip", "thtip"].iter().enumerate() {
        let tip = model.tip_index(name).unwrap();
        let p = data.tip_position(tip);
        let rotation = data.tip_poses[tip].rotation;
        match i {
            0 => {
                let q = nalgebra::UnitQuaternion::from_rotation_matrix(&rotation);
                t.set_pose(&model, name, [p.x, p.y, p.z], [q.w, q.i, q.j, q.k])
                    .unwrap();
            }
            1 => {
                let d = rotation * nalgebra::Vector3::z();
                t.set_direction(&model, name, [p.x, p.y, p.z], [d.x, d.y, d.z])
                    .unwrap();
            }
            _ => {
                t.set(&model, name, [p.x, p.y, p.z]).unwrap();
                t.set_weight(&model, name, 2.0).unwrap();
            }
        }
    }
    for &(name, couplings, status, iterations, hash, max_error) in &THESIS_POSE_REFERENCE {
        let s = IkSettings {
            honour_couplings: couplings,
            ..settings
        };
        let mut ik = IkSolve::new(&model, IkMethod::from_name(name).unwrap(), s).unwrap();
        let r = ik.solve(&model, &t, None).unwrap();
        assert_eq!(
            fingerprint(&r),
            (status, iterations, hash, max_error),
            "{name}, couplings {couplings}"
        );
    }
}

/// `(median, 95th percentile)` of `v` (nearest rank).
fn median_p95(v: &mut [usize]) -> (usize, usize) {
    v.sort_unstable();
    let at = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    (at(0.5), at(0.95))
}

/// Reachable problems (seeded, start mid-range): SDLS, DLS and reduced SDLS converge with
/// the adaptive control as often as with the thesis's clamps, in a third of the iterations
/// or fewer (median at most 8, 95th percentile at most 25; the thesis needs about 28 and
/// 45), every iterate of every solve inside the joint limits.
#[test]
fn adaptive_control_converges_in_few_iterations_inside_the_limits() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 300, 21);
    for name in ["sdls", "dls", "reduced-sdls"] {
        let method = IkMethod::from_name(name).unwrap();
        let mut counts = [Vec::new(), Vec::new()];
        let mut converged = [0, 0];
        for (c, settings) in [adaptive_with_trace(), IkSettings::thesis()]
            .iter()
            .enumerate()
        {
            let mut ik = IkSolve::new(&model, method, *settings).unwrap();
            for p in &problems {
                let r = ik.solve(&model, &p.targets, None).unwrap();
                assert!(r.limits_ok);
                for rec in &r.trace {
                    assert!(
                        within_limits(&model, &rec.q, 1e-12),
                        "{name}: an iterate left the limits"
                    );
                }
                converged[c] += usize::from(r.status == IkStatus::Converged && r.limits_ok);
                counts[c].push(r.iterations);
            }
        }
        let (median, p95) = median_p95(&mut counts[0]);
        let (thesis_median, thesis_p95) = median_p95(&mut counts[1]);
        eprintln!(
            "{name}: adaptive {}/300 converged, iterations median {median} p95 {p95}; thesis {}/300, median {thesis_median} p95 {thesis_p95}",
            converged[0], converged[1]
        );
        assert!(
            converged[0] >= 297 && converged[0] + 1 >= converged[1],
            "{name}: {converged:?}"
        );
        assert!(
            median <= 8 && 3 * median <= thesis_median,
            "{name}: median {median}"
        );
        assert!(p95 <= 25 && 2 * p95 <= thesis_p95, "{name}: p95 {p95}");
    }
}

/// Far targets take long steps: the radius grows past the thesis's 3.5 mm clamp, and targets
/// 80 mm or more away are reached in far fewer than the 23 steps the fixed clamp needs (the
/// median; a solve that restarts takes more).
#[test]
fn far_targets_take_a_few_long_steps() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 40, 4);
    let mid = model.mid_range();
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &mid).unwrap();
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, adaptive_with_trace()).unwrap();
    let mut counts = Vec::new();
    for p in &problems {
        let d = (0..5)
            .map(|t| (p.targets.position(t).unwrap() - data.tip_position(t)).norm())
            .fold(0.0, f64::max);
        let r = ik.solve(&model, &p.targets, None).unwrap();
        if d < 0.08 || r.status != IkStatus::Converged {
            continue;
        }
        let largest = r.trace.iter().fold(0.0f64, |a, rec| a.max(rec.clamp));
        assert!(largest >= 0.04, "{d} m: largest clamp {largest}");
        counts.push(r.iterations);
    }
    let far = counts.len();
    let (median, _) = median_p95(&mut counts);
    eprintln!("{far} targets 80 mm or more away: iterations {counts:?}");
    assert!(
        far >= 10 && median <= 8,
        "{far} far problems, median {median}"
    );
}

/// `rho_r(x)`: `x^2 / 2` up to `r`, linear beyond (its slope is the clamp).
fn huber(x: f64, r: f64) -> f64 {
    if x <= r {
        0.5 * x * x
    } else {
        r * (x - 0.5 * r)
    }
}

/// Every accepted step (the next record's `q` differs) lowers the trust region's merit, the
/// Huber function of the tip errors for the step's clamp, computed here from the traced tip
/// errors; rejected trial steps occur (a record repeats the previous `q`, with a smaller
/// clamp), and the largest tip error may rise on an accepted step (a blocked tip traded
/// against the others) without the merit rising. No restarts, so every step is the
/// adaptive control's.
#[test]
fn accepted_steps_never_raise_the_merit_and_rejected_ones_shrink_the_radius() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 200, 8);
    let settings = IkSettings {
        restarts: 0,
        ..adaptive_with_trace()
    };
    for name in ["sdls", "dls", "pinv", "reduced-sdls"] {
        let mut ik = IkSolve::new(&model, IkMethod::from_name(name).unwrap(), settings).unwrap();
        let (mut accepted, mut rejected) = (0, 0);
        for p in &problems {
            let r = ik.solve(&model, &p.targets, None).unwrap();
            for pair in r.trace.windows(2) {
                let (a, b) = (&pair[0], &pair[1]);
                let merit = |rec: &IterationRecord| {
                    rec.tip_errors
                        .iter()
                        .map(|&e| huber(e, a.clamp))
                        .sum::<f64>()
                };
                if a.q == b.q {
                    // a rejected trial (the radius shrank) or a null step (every joint
                    // blocked)
                    rejected += usize::from(b.clamp < a.clamp);
                } else {
                    accepted += 1;
                    assert!(
                        merit(b) <= merit(a),
                        "{name}: an accepted step raised the merit {} -> {}",
                        merit(a),
                        merit(b)
                    );
                }
            }
        }
        eprintln!("{name}: {accepted} accepted, {rejected} rejected steps");
        assert!(accepted > 0 && rejected > 0, "{name}");
    }
}

/// Unreachable targets stall inside the limits: with the adaptive control within 50
/// iterations for every method, with the thesis's clamps within 100 for the main methods.
#[test]
fn unreachable_targets_stall_within_50_iterations() {
    let model = shadow_hand();
    let far = [
        [0.5, 0.0, 0.0],
        [0.0, 0.3, 0.3],
        [0.0, -0.01, 0.7],
        [0.2, -0.2, 0.1],
    ];
    let thesis = IkSettings {
        record_trace: true,
        ..IkSettings::thesis()
    };
    let main_methods = ["sdls", "dls", "reduced-sdls", "pinv", "esdls"];
    for (settings, cap, names) in [
        (adaptive_with_trace(), 50, &IkMethod::NAMES[..]),
        (thesis, 100, &main_methods[..]),
    ] {
        for name in names {
            let method = IkMethod::from_name(name).unwrap();
            let mut ik = IkSolve::new(&model, method, settings).unwrap();
            for p in far {
                let mut t = Targets::new(&model);
                t.set(&model, "fftip", p).unwrap();
                t.set(&model, "thtip", [p[0], p[1] - 0.05, p[2]]).unwrap();
                let r = ik.solve(&model, &t, None).unwrap();
                let control = settings.step_control;
                assert_eq!(r.status, IkStatus::Stalled, "{name} {control} {p:?}");
                assert!(
                    r.iterations <= cap,
                    "{name} {control} {p:?}: {} iterations",
                    r.iterations
                );
                assert!(r.limits_ok && r.q.iter().all(|v| v.is_finite()));
                assert!(r
                    .trace
                    .iter()
                    .all(|rec| within_limits(&model, &rec.q, 1e-12)));
            }
        }
    }
}

/// A solve whose adaptive run ends in a local minimum near the target restarts from the start
/// with the thesis's clamps: the problem below stalls without restarts and converges with them.
#[test]
fn a_stalled_adaptive_run_restarts_with_the_thesis_clamps() {
    let model = shadow_hand();
    let p = &reachable_problems(&model, 54, 1)[53];
    let method = IkMethod::from_name("dls").unwrap();
    let none = IkSettings {
        restarts: 0,
        ..adaptive_with_trace()
    };
    let r = IkSolve::new(&model, method, none)
        .unwrap()
        .solve(&model, &p.targets, None)
        .unwrap();
    assert_eq!(r.status, IkStatus::Stalled);
    assert!(r.max_error <= none.restart_below);
    let r = IkSolve::new(&model, method, adaptive_with_trace())
        .unwrap()
        .solve(&model, &p.targets, None)
        .unwrap();
    assert_eq!(r.status, IkStatus::Converged);
    // the restart's steps carry the fixed clamp, and it starts from mid-range
    let first = r
        .trace
        .iter()
        .position(|rec| rec.clamp == none.dx_max)
        .unwrap();
    assert!(r.trace[..first].iter().all(|rec| rec.clamp != none.dx_max));
    assert_eq!(r.trace[first].q, model.mid_range());
    assert!(r.trace[first..].iter().all(|rec| rec.clamp == none.dx_max));
}

/// `iterate` takes one step with the fixed clamps whatever the step control.
#[test]
fn iterate_takes_the_fixed_clamps() {
    let model = shadow_hand();
    let p = &reachable_problems(&model, 1, 3)[0];
    let mut adaptive = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
    let mut thesis = IkSolve::new(&model, IkMethod::Sdls, IkSettings::thesis()).unwrap();
    let (mut a, mut b) = (model.mid_range(), model.mid_range());
    for _ in 0..5 {
        adaptive.iterate(&model, &p.targets, &mut a).unwrap();
        thesis.iterate(&model, &p.targets, &mut b).unwrap();
    }
    assert_eq!(a, b);
}

/// The default control is the adaptive one, `IkSettings::thesis` the fixed clamps; the
/// names round-trip; bad trust-region parameters are refused by the driver.
#[test]
fn step_control_settings() {
    assert!(matches!(
        IkSettings::default().step_control,
        StepControl::Adaptive(_)
    ));
    assert_eq!(IkSettings::thesis().step_control, StepControl::Thesis);
    assert_eq!(
        IkSettings {
            step_control: StepControl::Thesis,
            ..IkSettings::default()
        },
        IkSettings::thesis()
    );
    for name in StepControl::NAMES {
        assert_eq!(name.parse::<StepControl>().unwrap().to_string(), name);
    }
    let e = "fixed".parse::<StepControl>().unwrap_err().to_string();
    assert!(e.contains("thesis") && e.contains("adaptive"), "{e}");
    let model = shadow_hand();
    let bad = IkSettings {
        step_control: StepControl::Adaptive(TrustRegion {
            shrink: 1.5,
            ..TrustRegion::default()
        }),
        ..IkSettings::default()
    };
    assert!(IkSolve::new(&model, IkMethod::Sdls, bad).is_err());
}

fn warm(model: &HandModel, ik: &mut IkSolve, targets: &Targets, report: &mut IkReport) {
    for _ in 0..2 {
        ik.solve_into(model, targets, None, report).unwrap();
    }
}

/// A whole adaptive solve allocates nothing once warm (rejections swap the saved iterate,
/// they do not copy it).
#[test]
fn adaptive_solves_allocate_nothing() {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 20, 5);
    for name in ["sdls", "dls", "reduced-sdls"] {
        let mut ik = IkSolve::new(
            &model,
            IkMethod::from_name(name).unwrap(),
            IkSettings::default(),
        )
        .unwrap();
        let mut report = IkReport::empty();
        warm(&model, &mut ik, &problems[0].targets, &mut report);
        let before = allocations();
        for p in &problems {
            ik.solve_into(&model, &p.targets, None, &mut report)
                .unwrap();
        }
        assert_eq!(allocations() - before, 0, "{name}: a solve allocated");
    }
}

/// With the adaptive control too, a tracking loop that reports the last iterate of one-step
/// solves moves (the last step allowed is not judged, so it is not undone) and converges.
#[test]
fn one_step_solves_reporting_the_last_iterate_move_with_the_adaptive_control() {
    let model = shadow_hand();
    let p = &reachable_problems(&model, 1, 6)[0];
    let settings = IkSettings {
        max_iterations: 1,
        report_last_iterate: true,
        ..IkSettings::default()
    };
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, settings).unwrap();
    let mut q = model.mid_range();
    let mut done = false;
    for _ in 0..100 {
        let r = ik.solve(&model, &p.targets, Some(&q)).unwrap();
        assert!(r.limits_ok);
        assert_ne!(r.q, q, "a one-step solve froze");
        q = r.q;
        if r.max_error <= settings.tolerance {
            done = true;
            break;
        }
    }
    assert!(done);
}
