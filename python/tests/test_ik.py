"""Inverse kinematics: the same solves as the CLI's ``dexhand ik`` (methods, options, q0),
result fields, traces, weights and couplings."""

from __future__ import annotations

import numpy as np
import pytest

import dexhand

from conftest import q_text, targets_text


def cli_q(hand: dexhand.Hand, result: dict) -> np.ndarray:
    """The CLI's ``q`` object in ``joint_names`` order."""
    return np.array([result["q"][n] for n in hand.joint_names])


def assert_same_solve(hand: dexhand.Hand, ours: dexhand.IkResult, theirs: dict) -> None:
    """One solve, two front ends: identical outcome."""
    assert ours.status == theirs["status"]
    assert ours.iterations == theirs["iterations"]
    assert ours.limits_ok == theirs["limits_ok"]
    np.testing.assert_allclose(ours.q, cli_q(hand, theirs), rtol=0, atol=1e-12)
    assert ours.max_error == pytest.approx(theirs["max_error"], rel=0, abs=1e-14)
    errors = {t["name"]: t["error"] for t in theirs["tips"] if "error" in t}
    assert list(ours.tip_errors) == list(errors)
    for tip, e in errors.items():
        assert ours.tip_errors[tip] == pytest.approx(e, rel=0, abs=1e-14)


CASES = [
    # (method, python options, CLI flags)
    ("sdls", {}, []),
    ("dls", {}, []),
    ("dls", {"damping": "smallest:0.1"}, ["--damping", "smallest:0.1"]),
    ("dls-values", {"damping": "nakamura:0.01,0.05", "k": 4}, ["--damping", "nakamura:0.01,0.05", "--k", "4"]),
    ("reduced-sdls", {"k": 5}, ["--k", "5"]),
    ("pinv", {}, []),
    ("transpose", {}, []),
    ("esdls-estimate", {"couplings": True}, ["--couplings"]),
]


@pytest.mark.parametrize("method,options,flags", CASES, ids=[c[0] + str(i) for i, c in enumerate(CASES)])
def test_ik_equals_the_cli(hand: dexhand.Hand, cli, method, options, flags) -> None:
    targets = hand.problems(1, seed=7)[0]
    ours = hand.ik(targets, method=method, max_iter=200, tol=1e-4, **options)
    theirs = cli.json(
        "ik", "--targets", targets_text(targets), "--method", method,
        "--max-iter", "200", "--tol", "1e-4", *flags,
    )
    assert_same_solve(hand, ours, theirs)


def test_ik_with_q0_and_a_subset_of_tips_equals_the_cli(hand: dexhand.Hand, cli) -> None:
    targets = {"fftip": [0.033, -0.06, 0.42], "thtip": hand.fk(hand.lower * 0.3 + hand.upper * 0.7)["thtip"]}
    q0 = np.clip(np.full(hand.dof, 0.2), hand.lower, hand.upper)
    ours = hand.ik(targets, q0=q0)
    theirs = cli.json("ik", "--targets", targets_text(targets), "--q0", q_text(hand.joint_names, q0))
    assert_same_solve(hand, ours, theirs)
    # q0 as a dict (joints not named are 0, as the CLI's NAME=VALUE)
    d = hand.ik(targets, q0={"FFJ3": 0.2})
    theirs = cli.json("ik", "--targets", targets_text(targets), "--q0", "FFJ3=0.2")
    assert_same_solve(hand, d, theirs)


def test_unreachable_target_stalls_inside_the_limits(hand: dexhand.Hand, cli) -> None:
    ours = hand.ik({"fftip": [0.5, 0.0, 0.0]})
    assert ours.status == "stalled" and not ours.converged
    assert ours.limits_ok
    assert np.all(ours.q >= hand.lower - 1e-12) and np.all(ours.q <= hand.upper + 1e-12)
    assert_same_solve(hand, ours, cli.json("ik", "--targets", "fftip=0.5,0.0,0.0"))


def test_result_fields_and_types(hand: dexhand.Hand) -> None:
    targets = hand.problems(1, seed=2)[0]
    r = hand.ik(targets)
    assert r.status == "converged" and r.converged
    assert isinstance(r.q, np.ndarray) and r.q.dtype == np.float64 and r.q.shape == (24,)
    assert isinstance(r.iterations, int) and r.iterations > 0
    assert isinstance(r.max_error, float) and 0 <= r.max_error <= 1e-4
    assert list(r.tip_errors) == hand.tip_names
    assert max(r.tip_errors.values()) == r.max_error
    assert r.trace is None and r.trace_errors is None
    # the reported q reaches the targets
    p = hand.fk(r.q)
    for tip, xyz in targets.items():
        assert np.linalg.norm(p[tip] - xyz) == pytest.approx(r.tip_errors[tip], abs=1e-15)
    # a fresh array on each access: the result cannot be changed through it
    r.q[:] = 99.0
    assert np.all(r.q != 99.0)
    assert "converged" in repr(r)


def test_trace_records_every_step(hand: dexhand.Hand) -> None:
    targets = hand.problems(1, seed=4)[0]
    r = hand.ik(targets, trace=True)
    assert r.trace.shape == (r.iterations, hand.dof)
    assert r.trace_errors.shape == (r.iterations,)
    # the trace starts mid-range and its errors are those of FK of the traced q
    np.testing.assert_allclose(r.trace[0], 0.5 * (hand.lower + hand.upper), atol=1e-15)
    for row, e in zip(r.trace[::5], r.trace_errors[::5]):
        p = hand.fk(row)
        assert max(np.linalg.norm(p[t] - x) for t, x in targets.items()) == pytest.approx(e, abs=1e-15)
    assert r.trace_errors[-1] < r.trace_errors[0]
    # recording does not change the solve
    plain = hand.ik(targets)
    np.testing.assert_array_equal(plain.q, r.q)


def test_couplings_keep_j1_below_j2(hand: dexhand.Hand) -> None:
    names = hand.joint_names
    q = 0.5 * (hand.lower + hand.upper)
    q[names.index("FFJ1")] = hand.upper[names.index("FFJ1")]
    q[names.index("FFJ2")] = hand.lower[names.index("FFJ2")] + 0.1
    targets = {"fftip": hand.fk(q)["fftip"]}
    r = hand.ik(targets, couplings=True, q0=q)
    assert r.limits_ok
    assert r.q[names.index("FFJ1")] <= r.q[names.index("FFJ2")] + 1e-12


def test_weights_change_which_tip_wins_on_a_conflict(hand: dexhand.Hand) -> None:
    # fftip and lftip each reachable, not both: they need the wrist at opposite limits
    names = hand.joint_names
    mid = 0.5 * (hand.lower + hand.upper)
    a, b = mid.copy(), mid.copy()
    w = names.index("WRJ1")
    a[w], b[w] = hand.lower[w], hand.upper[w]
    targets = {"fftip": hand.fk(a)["fftip"], "lftip": hand.fk(b)["lftip"]}
    # no restarts: they keep the iterate with the smallest unweighted error, not the weighted
    # balance this test is about
    plain = hand.ik(targets, method="dls", restarts=0)
    assert plain.status == "stalled"
    # unit weights are no weights
    same = hand.ik(targets, method="dls", weights={"fftip": 1.0, "lftip": 1.0}, restarts=0)
    np.testing.assert_array_equal(same.q, plain.q)
    ff = hand.ik(targets, method="dls", weights={"fftip": 3.0, "lftip": 1 / 3}, restarts=0)
    lf = hand.ik(targets, method="dls", weights={"fftip": 1 / 3, "lftip": 3.0}, restarts=0)
    # the heavier tip ends closer to its target
    assert ff.tip_errors["fftip"] < lf.tip_errors["fftip"]
    assert lf.tip_errors["lftip"] < ff.tip_errors["lftip"]


def test_driver_options_take_effect(hand: dexhand.Hand) -> None:
    targets = hand.problems(1, seed=9)[0]
    capped = hand.ik(targets, max_iter=3)
    assert capped.status == "max_iterations" and capped.iterations == 3
    loose = hand.ik(targets, tol=1e-2)
    tight = hand.ik(targets, tol=1e-6)
    assert loose.iterations < tight.iterations and loose.max_error <= 1e-2
    # ignoring the limits lets q leave them on an unreachable target
    free = hand.ik({"fftip": [0.5, 0.0, 0.0]}, limits="ignore", max_iter=50)
    assert not free.limits_ok
    small_steps = hand.ik(targets, gamma_max=0.01, restarts=0, trace=True)
    assert np.max(np.abs(np.diff(small_steps.trace, axis=0))) <= 0.01 + 1e-12
