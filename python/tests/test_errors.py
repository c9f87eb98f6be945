"""Every error path raises the documented exception with a message that names the problem:
``ValueError`` for bad input, ``dexhand.DexhandError`` for what dexhand cannot do with valid
arguments (unreadable or malformed model files, internal errors). The interpreter survives
all of them."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import dexhand

GOOD = {"fftip": [0.033, -0.06, 0.42]}


def bad_input(call, *fragments: str) -> None:
    """``call()`` raises ValueError whose message contains every fragment."""
    with pytest.raises(ValueError) as info:
        call()
    assert not isinstance(info.value, dexhand.DexhandError)
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)


def cannot(call, *fragments: str) -> None:
    """``call()`` raises DexhandError whose message contains every fragment."""
    with pytest.raises(dexhand.DexhandError) as info:
        call()
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)


def test_bad_configurations(hand: dexhand.Hand) -> None:
    z = np.zeros(hand.dof)
    for call in (hand.fk, hand.jacobian):
        bad_input(lambda: call(z[:5]), "expected 24 values, got 5")
        bad_input(lambda: call(np.append(z, 0.0)), "expected 24 values, got 25")
        bad_input(lambda: call(np.where(np.arange(24) == 3, np.nan, 0.0)), "q: " + hand.joint_names[3], "not finite")
        bad_input(lambda: call(np.where(np.arange(24) == 0, np.inf, 0.0)), "not finite")
        bad_input(lambda: call({"FFJ9": 0.1}), "unknown joint 'FFJ9'")
        bad_input(lambda: call({"FFJ3": math.nan}), "FFJ3", "not finite")
        bad_input(lambda: call({"FFJ3": "a"}), "expected a number")
        bad_input(lambda: call({3: 0.1}), "joint names must be str")
        bad_input(lambda: call(np.zeros((2, 12))), "1-D")
        bad_input(lambda: call("0,0,0"), "sequence of numbers")
        bad_input(lambda: call(None), "sequence of numbers")
        bad_input(lambda: call([0.0] * 23 + ["x"]), "sequence of numbers")


def test_bad_jacobian_tips(hand: dexhand.Hand) -> None:
    z = np.zeros(hand.dof)
    bad_input(lambda: hand.jacobian(z, tips=["xxtip"]), "unknown fingertip 'xxtip'")
    bad_input(lambda: hand.jacobian(z, tips=["fftip", "fftip"]), "more than once")
    bad_input(lambda: hand.jacobian(z, tips="fftip"), "single str")
    bad_input(lambda: hand.jacobian(z, tips=[]), "no tip")


def test_bad_targets(hand: dexhand.Hand) -> None:
    bad_input(lambda: hand.ik({"xxtip": [0, 0, 0]}), "unknown fingertip 'xxtip'", "fftip")
    bad_input(lambda: hand.ik({"fftip": [math.nan, 0, 0]}), "fftip", "not finite")
    bad_input(lambda: hand.ik({"fftip": [0, math.inf, 0]}), "not finite")
    bad_input(lambda: hand.ik({"fftip": [0, 0]}), "expected 3 coordinates, got 2")
    bad_input(lambda: hand.ik({"fftip": "abc"}), "sequence of numbers")
    bad_input(lambda: hand.ik({}), "no tip is targeted")
    bad_input(lambda: hand.ik([0.0, 0.0, 0.0]), "expected a dict")
    bad_input(lambda: hand.ik({1: [0, 0, 0]}), "tip names must be str")


def test_bad_methods_and_options(hand: dexhand.Hand) -> None:
    bad_input(lambda: hand.ik(GOOD, method="magic"), "unknown method 'magic'", "sdls")
    bad_input(lambda: hand.ik(GOOD, method=3), "method", "expected a str")
    bad_input(lambda: hand.ik(GOOD, colour="red"), "unknown option 'colour'", "damping")
    bad_input(lambda: hand.ik(GOOD, damping="fixed:0.1"), "'damping' does not apply", "sdls")
    bad_input(lambda: hand.ik(GOOD, method="dls", damping="magic:1"), "unknown rule 'magic'")
    bad_input(lambda: hand.ik(GOOD, method="dls", damping="condition:0.5"), "kappa_max")
    bad_input(lambda: hand.ik(GOOD, method="dls", damping=0.1), "expected a str")
    bad_input(lambda: hand.ik(GOOD, k=3), "'k' does not apply")
    bad_input(lambda: hand.ik(GOOD, method="reduced-sdls", k=0), "k (inverse iterations)")
    bad_input(lambda: hand.ik(GOOD, method="reduced-sdls", k=2.5), "k: expected an int")
    bad_input(lambda: hand.ik(GOOD, max_iter=0), "max_iterations")
    bad_input(lambda: hand.ik(GOOD, max_iter=-1), "max_iter", ">= 0")
    bad_input(lambda: hand.ik(GOOD, max_iter=True), "max_iter", "expected an int")
    bad_input(lambda: hand.ik(GOOD, max_iter=10**40), "max_iter", "too large")
    bad_input(lambda: hand.ik(GOOD, tol=-1.0), "tolerance")
    bad_input(lambda: hand.ik(GOOD, tol=math.nan), "tolerance")
    bad_input(lambda: hand.ik(GOOD, tol="small"), "tol", "expected a number")
    bad_input(lambda: hand.ik(GOOD, couplings=1), "couplings", "expected a bool")
    bad_input(lambda: hand.ik(GOOD, limits="maybe"), "limits")
    bad_input(lambda: hand.ik(GOOD, gamma_max=0.0), "gamma_max")
    bad_input(lambda: hand.ik(GOOD, dx_max=math.nan), "dx_max")
    bad_input(lambda: hand.ik(GOOD, stall_ratio=2.0), "stall_ratio")
    bad_input(lambda: hand.ik(GOOD, restart_below=-1.0), "restart_below")
    bad_input(lambda: hand.ik(GOOD, weights={"xxtip": 1.0}), "unknown fingertip 'xxtip'")
    bad_input(lambda: hand.ik(GOOD, weights={"fftip": 0.0}), "tip weight")
    bad_input(lambda: hand.ik(GOOD, weights={"fftip": math.nan}), "not finite")
    bad_input(lambda: hand.ik(GOOD, weights=[1.0]), "weights", "expected a dict")
    bad_input(lambda: hand.ik(GOOD, q0=np.full(hand.dof, math.nan)), "not finite")
    bad_input(lambda: hand.ik(GOOD, q0=[0.0]), "expected 24 values")


def test_bad_batches(hand: dexhand.Hand) -> None:
    bad_input(lambda: hand.ik_batch(GOOD), "one dict")
    bad_input(lambda: hand.ik_batch(5), "sequence of target dicts")
    bad_input(lambda: hand.ik_batch([GOOD, {"fftip": [0, 0, math.nan]}]), "targets_list[1]", "not finite")
    bad_input(lambda: hand.ik_batch([GOOD, {}]), "targets_list[1]", "no tip is targeted")
    bad_input(lambda: hand.ik_batch([GOOD], threads=0), "threads")
    bad_input(lambda: hand.ik_batch([GOOD], threads=-2), "threads")
    bad_input(lambda: hand.ik_batch([GOOD], threads=10**6), "threads", "1..=1024")
    bad_input(lambda: hand.ik_batch([GOOD], method="magic"), "unknown method")
    bad_input(lambda: hand.ik_batch([GOOD, GOOD], q0=np.zeros((3, hand.dof))), "3 configurations for 2")
    bad_input(lambda: hand.ik_batch([GOOD], q0=[{"FFJ9": 0.0}]), "q0[0]", "FFJ9")


def test_bad_problem_requests(hand: dexhand.Hand) -> None:
    bad_input(lambda: hand.problems(-1), "count", ">= 0")
    bad_input(lambda: hand.problems(10**9), "at most 1000000 problems")
    bad_input(lambda: hand.problems(3, seed=-5), "seed")
    bad_input(lambda: hand.problems(2.0), "count", "expected an int")
    assert hand.problems(0) == []


def test_a_problem_count_beyond_memory_is_refused_before_any_work(hand: dexhand.Hand) -> None:
    # all problems are returned at once (about 1 kB each): two million would take gigabytes
    start = time.perf_counter()
    bad_input(lambda: hand.problems(2_000_000), "count = 2000000", "at most 1000000", "dexhand problems")
    assert time.perf_counter() - start < 1.0


def test_a_numerical_ik_failure_says_its_cause() -> None:
    with pytest.raises(dexhand.DexhandError) as info:
        dexhand._dexhand._raise_ik_numerical_error()
    message = str(info.value)
    assert message.startswith("numerical failure in sdls: "), message
    assert "not positive definite (pivot 2" in message, message


def test_model_files_that_cannot_be_loaded(tmp_path) -> None:
    missing = tmp_path / "missing.urdf"
    cannot(lambda: dexhand.Hand.from_urdf(missing), "missing.urdf", "No such file")
    malformed = tmp_path / "bad.urdf"
    malformed.write_text("<robot name='x'><link name=")
    cannot(lambda: dexhand.Hand.from_urdf(malformed), "malformed model file", "bad.urdf")
    no_tree = tmp_path / "empty.urdf"
    no_tree.write_text("<robot name='x'></robot>")
    cannot(lambda: dexhand.Hand.from_urdf(no_tree))
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[official.FF\nrows = 3")
    cannot(lambda: dexhand.Hand.from_dh(bad_toml), "malformed model file", "bad.toml")
    cannot(lambda: dexhand.Hand.from_dh(tmp_path / "none.toml"), "none.toml")
    cannot(lambda: dexhand.Hand.load("no-such-hand"), "unknown model format")
    cannot(lambda: dexhand.Hand.load(str(malformed)), "malformed")
    bad_input(lambda: dexhand.Hand.from_dh(bad_toml, table="secret"), "unknown DH table 'secret'")
    bad_input(lambda: dexhand.Hand.from_urdf(3), "path")
    bad_input(lambda: dexhand.Hand.from_urdf(missing, tips="tip"), "single str")
    bad_input(lambda: dexhand.Hand.load(None), "spec", "expected a str")


def test_unknown_tip_link_in_a_urdf(tmp_path) -> None:
    from test_kinematics import URDF

    path = tmp_path / "arm.urdf"
    path.write_text(URDF)
    cannot(lambda: dexhand.Hand.from_urdf(path, tips=["nope"]), "nope")


def test_bad_svd_input() -> None:
    bad_input(lambda: dexhand.svd_estimate(np.zeros((0, 3))), "empty")
    bad_input(lambda: dexhand.svd_estimate(np.array([[1.0, math.nan]])), "[0, 1]", "not finite")
    bad_input(lambda: dexhand.svd_estimate([[1.0, 2.0], [3.0]]), "row 1 has 1 values")
    bad_input(lambda: dexhand.svd_estimate(np.zeros(3)), "2-D")
    bad_input(lambda: dexhand.svd_estimate("abc"), "2-D matrix")
    bad_input(lambda: dexhand.svd_estimate(np.eye(3), k=0), "k")
    bad_input(lambda: dexhand.svd_estimate(np.eye(3), count=0), "count = 0", "1..=3")
    bad_input(lambda: dexhand.svd_estimate(np.eye(3), count=4), "count = 4")
    bad_input(lambda: dexhand.svd_estimate(np.eye(3), count=1.5), "count", "expected an int")


def test_bad_control_settings() -> None:
    bad_input(lambda: dexhand.control.run("nope"), "unknown scenario `nope`", "position")
    bad_input(lambda: dexhand.control.run("position", colour=1), "unknown setting `colour`")
    bad_input(lambda: dexhand.control.run("position", dt=-1.0), "`dt`", "out of range")
    bad_input(lambda: dexhand.control.run("position", dt=math.nan), "`dt`")
    bad_input(lambda: dexhand.control.run("position", law="cubic"), "`law`", "tanh|sign")
    bad_input(lambda: dexhand.control.run("position", duration=[1.0]), "duration", "expected a number")
    bad_input(lambda: dexhand.control.run("position", feedforward="perhaps"), "feedforward")
    bad_input(lambda: dexhand.control.run_with_metrics(3), "name", "expected a str")


def test_a_rust_panic_becomes_a_dexhand_error_and_the_interpreter_goes_on(hand) -> None:
    cannot(lambda: dexhand._dexhand._raise_internal_panic(), "internal error", "deliberate panic")
    # still alive and working
    assert hand.ik(GOOD).status in ("converged", "stalled", "max_iterations")


def test_dexhand_error_is_an_exception_not_a_value_error() -> None:
    assert issubclass(dexhand.DexhandError, Exception)
    assert not issubclass(dexhand.DexhandError, ValueError)
    assert dexhand.DexhandError.__module__ == "dexhand"
