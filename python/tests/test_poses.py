"""Pose targets: ``ik`` / ``ik_batch`` take the CLI's target forms (position, position and
orientation, position and direction with an axis, weights) and give the CLI's results;
``fk(q, orientation=True)`` gives the CLI's ``fk --json`` quaternions; ``jacobian(q,
rows="pose")`` agrees with finite differences of ``fk``; bad targets are ``ValueError``s
that name the tip and the key."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import dexhand

from conftest import q_text

#: The configuration the targets are the FK of (in the limits, away from them).
SEED = 11


def reachable_q(hand: dexhand.Hand, seed: int = SEED) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return hand.lower + (hand.upper - hand.lower) * rng.uniform(0.2, 0.8, hand.dof)


def rotate(quaternion, v) -> np.ndarray:
    """``R(quaternion) v`` for a unit quaternion ``[w, x, y, z]``."""
    w, u = quaternion[0], np.asarray(quaternion[1:])
    v = np.asarray(v, dtype=float)
    return v + 2 * w * np.cross(u, v) + 2 * np.cross(u, np.cross(u, v))


def cases(hand: dexhand.Hand) -> dict:
    """Target dicts of every form, built on the FK of ``reachable_q`` (so they are
    reachable), and a conflict for the weights."""
    pose = hand.fk(reachable_q(hand), orientation=True)
    p = {tip: pose[tip]["position"] for tip in hand.tip_names}
    r = {tip: pose[tip]["orientation"] for tip in hand.tip_names}
    x_axis = [1.0, 0.0, 0.0]
    return {
        "position": {"fftip": p["fftip"], "thtip": p["thtip"].tolist()},
        "orientation": {
            "fftip": {"position": p["fftip"], "orientation": r["fftip"]},
            "thtip": {"position": p["thtip"], "orientation": (-r["thtip"]).tolist()},
            "mftip": p["mftip"],
        },
        "direction": {
            # the built-in hand's pad normal: a scaled direction of the tip's x axis
            "fftip": {"position": p["fftip"], "direction": 3 * rotate(r["fftip"], x_axis), "axis": x_axis},
            "rftip": {"position": p["rftip"], "direction": rotate(r["rftip"], [0.0, 0.0, 1.0])},
            "thtip": p["thtip"],
        },
        "weights": {
            "fftip": {"position": p["fftip"] + [0.0, 0.0, 0.03], "weight": 4.0},
            "lftip": {"position": p["lftip"], "weight": 0.25},
            "thtip": {"position": p["thtip"], "direction": rotate(r["thtip"], [0, 1, 0]), "weight": 2.0},
        },
        "everything": {
            "fftip": {"position": p["fftip"], "orientation": r["fftip"], "weight": 2.0},
            "mftip": {"position": p["mftip"], "direction": rotate(r["mftip"], [0, 1, 0]), "axis": [0, 1, 0]},
            "rftip": p["rftip"],
            "lftip": {"position": p["lftip"], "weight": 0.5},
            "thtip": {"position": p["thtip"]},
        },
    }


def plain(value):
    """A target (numpy arrays inside) as JSON values, every float's digits kept."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [float(c) for c in value]
    return float(value)


def cli_solves(cli, tmp_path: Path, problems: list, *flags: str) -> list:
    """The CLI's ``ik --batch`` on the problems, one line each."""
    path = tmp_path / "problems.jsonl"
    path.write_text("".join(json.dumps({"targets": plain(t)}) + "\n" for t in problems))
    return cli.jsonl("ik", "--batch", str(path), *flags)


def assert_same_pose_solve(hand: dexhand.Hand, ours: dexhand.IkResult, theirs: dict) -> None:
    """One pose solve, two front ends: the same iterate, status and errors (the CLI prints
    orientation errors in degrees)."""
    assert theirs["status"] != "error", theirs
    assert (ours.status, ours.iterations, ours.limits_ok) == (
        theirs["status"], theirs["iterations"], theirs["limits_ok"])
    np.testing.assert_allclose(ours.q, [theirs["q"][n] for n in hand.joint_names], rtol=0, atol=1e-12)
    assert ours.max_error == pytest.approx(theirs["max_error"], rel=0, abs=1e-14)
    errors = {t["name"]: t["error"] for t in theirs["tips"] if "error" in t}
    assert ours.tip_errors == pytest.approx(errors, rel=0, abs=1e-14)
    assert list(ours.tip_errors) == list(errors)
    angles = {t["name"]: t["orientation_error_deg"] for t in theirs["tips"] if "orientation_error_deg" in t}
    assert list(ours.tip_orientation_errors) == list(angles)
    ours_deg = {tip: math.degrees(e) for tip, e in ours.tip_orientation_errors.items()}
    assert ours_deg == pytest.approx(angles, rel=1e-13, abs=1e-13)
    if angles:
        assert math.degrees(ours.max_orientation_error) == pytest.approx(
            theirs["max_orientation_error_deg"], rel=1e-13, abs=1e-13)
    else:
        assert ours.max_orientation_error == 0.0 and "max_orientation_error_deg" not in theirs
    assert all(math.isfinite(v) for v in [ours.max_error, ours.max_orientation_error, *ours.q])


@pytest.mark.parametrize("form", ["position", "orientation", "direction", "weights", "everything"])
def test_pose_targets_equal_the_cli(hand: dexhand.Hand, cli, tmp_path: Path, form: str) -> None:
    targets = cases(hand)[form]
    ours = hand.ik(targets, max_iter=300)
    (theirs,) = cli_solves(cli, tmp_path, [targets], "--max-iter", "300")
    assert_same_pose_solve(hand, ours, theirs)
    if form in ("orientation", "direction"):
        # reachable (the FK of one configuration): solved, orientations included
        assert ours.converged and ours.max_orientation_error < math.radians(0.1), ours


def test_ik_batch_of_pose_targets_equals_ik_and_the_cli(hand: dexhand.Hand, cli, tmp_path: Path) -> None:
    problems = list(cases(hand).values())
    batch = hand.ik_batch(problems, method="dls", threads=2)
    theirs = cli_solves(cli, tmp_path, problems, "--method", "dls")
    for targets, ours, cli_result in zip(problems, batch, theirs):
        assert_same_pose_solve(hand, ours, cli_result)
        single = hand.ik(targets, method="dls")
        np.testing.assert_array_equal(single.q, ours.q)


def test_targets_text_form_and_orientation_tol_equal_python(hand: dexhand.Hand, cli) -> None:
    """``--targets "TIP=x,y,z@qw,qx,qy,qz;TIP=x,y,z^nx,ny,nz" --direction-axis`` and
    ``--orientation-tol`` (deg) are the Python dict forms and ``orientation_tol`` (rad)."""
    pose = hand.fk(reachable_q(hand, seed=3), orientation=True)
    ff, th = pose["fftip"], pose["thtip"]
    normal = rotate(th["orientation"], [0.0, 1.0, 0.0])
    text = ";".join([
        "fftip=" + ",".join(map(repr, ff["position"].tolist())) + "@" + ",".join(map(repr, ff["orientation"].tolist())),
        "thtip=" + ",".join(map(repr, th["position"].tolist())) + "^" + ",".join(map(repr, normal.tolist())),
    ])
    targets = {
        "fftip": {"position": ff["position"], "orientation": ff["orientation"]},
        "thtip": {"position": th["position"], "direction": normal, "axis": (0, 1, 0)},
    }
    ours = hand.ik(targets, orientation_tol=math.radians(0.5))
    theirs = cli.json("ik", "--targets", text, "--direction-axis", "0,1,0", "--orientation-tol", "0.5")
    assert_same_pose_solve(hand, ours, theirs)
    # the weights option is the target's "weight"
    weighted = hand.ik({"fftip": ff["position"], "thtip": {"position": th["position"], "weight": 3.0}})
    option = hand.ik({"fftip": ff["position"], "thtip": th["position"]}, weights={"thtip": 3.0})
    np.testing.assert_array_equal(weighted.q, option.q)


def test_pose_targets_on_the_shadow_urdf_equal_the_cli(shared_models, cli, tmp_path: Path) -> None:
    """The URDF's tip frames (z out of the fingertip, the default direction axis): poses,
    directions with the default and a given axis, weights."""
    urdf = shared_models / "sr_common" / "sr_hand_e3m5_right.urdf"
    model = dexhand.Hand.load(str(urdf))
    pose = model.fk(reachable_q(model, seed=4), orientation=True)
    ff, mf, th = (pose[t] for t in ("rh_fftip", "rh_mftip", "rh_thtip"))
    problems = [
        {"rh_fftip": ff, "rh_thtip": th["position"]},
        {
            "rh_fftip": {"position": ff["position"], "direction": rotate(ff["orientation"], [0, 0, 1])},
            "rh_mftip": {"position": mf["position"], "direction": rotate(mf["orientation"], [0, -1, 0]),
                         "axis": [0, -1, 0], "weight": 0.5},
            "rh_thtip": {"position": th["position"], "orientation": th["orientation"], "weight": 2.0},
        },
    ]
    theirs = cli_solves(cli, tmp_path, problems, "--model", str(urdf))
    for targets, cli_result in zip(problems, theirs):
        ours = model.ik(targets)
        assert_same_pose_solve(model, ours, cli_result)
        assert ours.converged, ours


def test_fk_orientation_equals_the_cli(hand: dexhand.Hand, cli) -> None:
    q = reachable_q(hand, seed=5)
    ours = hand.fk(q, orientation=True)
    theirs = cli.json("fk", "--q", q_text(hand.joint_names, q))["tips"]
    positions = hand.fk(q)
    assert list(ours) == [t["name"] for t in theirs] == hand.tip_names
    for t in theirs:
        pose = ours[t["name"]]
        assert set(pose) == {"position", "orientation"} and pose["orientation"].shape == (4,)
        np.testing.assert_array_equal(pose["position"], positions[t["name"]])
        np.testing.assert_allclose(pose["position"], t["position"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(pose["orientation"], t["orientation"], rtol=0, atol=1e-15)
        assert np.linalg.norm(pose["orientation"]) == pytest.approx(1.0, abs=1e-14)
    assert hand.fk(q, orientation=False).keys() == positions.keys()


def quaternion_product(a, b) -> np.ndarray:
    aw, av, bw, bv = a[0], np.asarray(a[1:]), b[0], np.asarray(b[1:])
    return np.concatenate([[aw * bw - av @ bv], aw * bv + bw * av + np.cross(av, bv)])


def test_pose_jacobian_equals_finite_differences_of_fk(hand: dexhand.Hand) -> None:
    """Linear rows: central differences of the positions; angular rows: the rotation
    ``R(q + h e_j) R(q - h e_j)^T`` as a quaternion, whose vector part is ``h w`` to O(h^3)."""
    q = reachable_q(hand, seed=9)
    tips = ["thtip", "fftip", "lftip"]
    jac = hand.jacobian(q, tips=tips, rows="pose")
    assert jac.shape == (6 * len(tips), hand.dof)
    position_rows = hand.jacobian(q, tips=tips)
    np.testing.assert_array_equal(jac.reshape(len(tips), 2, 3, hand.dof)[:, 0].reshape(-1, hand.dof), position_rows)
    np.testing.assert_array_equal(hand.jacobian(q, tips=tips, rows="position"), position_rows)
    h = 1e-6
    for j in range(hand.dof):
        step = np.zeros(hand.dof)
        step[j] = h
        plus, minus = hand.fk(q + step, orientation=True), hand.fk(q - step, orientation=True)
        for i, tip in enumerate(tips):
            linear = (plus[tip]["position"] - minus[tip]["position"]) / (2 * h)
            np.testing.assert_allclose(jac[6 * i:6 * i + 3, j], linear, rtol=0, atol=1e-8)
            conjugate = minus[tip]["orientation"] * [1, -1, -1, -1]
            turn = quaternion_product(plus[tip]["orientation"], conjugate)
            turn *= np.sign(turn[0])
            np.testing.assert_allclose(jac[6 * i + 3:6 * i + 6, j], turn[1:] / h, rtol=0, atol=1e-8)
    # a joint a tip does not depend on has a zero column in that tip's angular rows
    ff3 = hand.joint_names.index("FFJ3")
    assert np.all(jac[3:6, ff3] == 0) and np.any(jac[9:12, ff3] != 0)


def test_fk_output_is_a_pose_target_ik_reaches(hand: dexhand.Hand) -> None:
    pose = hand.fk(reachable_q(hand, seed=2), orientation=True)
    result = hand.ik({"fftip": pose["fftip"], "mftip": pose["mftip"]})
    assert result.converged, result
    assert set(result.tip_orientation_errors) == {"fftip", "mftip"}
    assert result.max_orientation_error < math.radians(0.1)
    reached = hand.fk(result.q, orientation=True)["fftip"]
    assert np.linalg.norm(reached["position"] - pose["fftip"]["position"]) < 1e-4
    assert abs(reached["orientation"] @ pose["fftip"]["orientation"]) > math.cos(math.radians(0.1) / 2)


P = [0.033, -0.06, 0.42]

BAD_TARGETS = [
    # (fftip's target, fragments of the ValueError)
    ({"position": P, "orientation": [1, 0, 0]}, ['targets["fftip"]["orientation"]', "expected 4 quaternion components [w, x, y, z], got 3"]),
    ({"position": P, "orientation": [2, 0, 0, 0]}, ["orientation quaternion of fftip", "norm 2"]),
    ({"position": P, "orientation": [0, 0, 0, 0]}, ["orientation quaternion of fftip", "norm 0"]),
    ({"position": P, "orientation": [math.nan, 0, 0, 1]}, ["orientation of fftip", "not finite"]),
    ({"position": P, "orientation": "1,0,0,0"}, ['targets["fftip"]["orientation"]', "got str"]),
    ({"position": P, "direction": [0, 0, 0]}, ["direction of fftip", "non-zero"]),
    ({"position": P, "direction": [math.inf, 0, 0]}, ["direction of fftip", "not finite"]),
    ({"position": P, "direction": [0, 0, 1], "axis": [0, 0, 0]}, ["direction axis of fftip", "non-zero"]),
    ({"position": P, "direction": [0, 0, 1], "axis": [1, 0]}, ['targets["fftip"]["axis"]', "expected 3 components, got 2"]),
    ({"position": P, "axis": [1, 0, 0]}, ['targets["fftip"]["axis"]', 'needs a "direction"']),
    ({"position": P, "orientation": [1, 0, 0, 0], "direction": [0, 0, 1]}, ['targets["fftip"]', "not both"]),
    ({"position": P, "orient": [1, 0, 0, 0]}, ['targets["fftip"]', 'unknown key "orient"', "orientation"]),
    ({"orientation": [1, 0, 0, 0]}, ['targets["fftip"]', 'needs "position"']),
    ({"position": [0.0, 0.4]}, ['targets["fftip"]["position"]', "expected 3 coordinates, got 2"]),
    ({"position": [0.0, math.nan, 0.4]}, ["target of fftip", "not finite"]),
    ({"position": [0.0, 1e300, 0.4]}, ["fftip", "1e300"]),
    ({"position": P, "weight": 0.0}, ['targets["fftip"]["weight"]', "tip weight 0"]),
    ({"position": P, "weight": -2}, ['targets["fftip"]["weight"]', "tip weight -2"]),
    ({"position": P, "weight": math.nan}, ['targets["fftip"]["weight"]', "not finite"]),
    ({"position": P, "weight": True}, ['targets["fftip"]["weight"]', "got bool"]),
    ({"position": P, "weight": 1e300}, ["tip weight of 'fftip'", "outside"]),
    ({1: P}, ['targets["fftip"]', "keys must be str"]),
    (None, ['targets["fftip"]', "got NoneType", "[x, y, z] or a dict with the keys position, orientation"]),
    ([P], ['targets["fftip"]', "sequence of numbers"]),
]


@pytest.mark.parametrize("target,fragments", BAD_TARGETS, ids=[str(i) for i in range(len(BAD_TARGETS))])
def test_bad_pose_targets_are_value_errors_naming_tip_and_key(hand: dexhand.Hand, target, fragments) -> None:
    calls = [
        ("targets", lambda: hand.ik({"fftip": target})),
        ("targets_list[1]", lambda: hand.ik_batch([{"thtip": P}, {"fftip": target}])),
    ]
    for argument, call in calls:
        with pytest.raises(ValueError) as info:
            call()
        assert not isinstance(info.value, dexhand.DexhandError)
        message = str(info.value)
        # the argument (in a batch, the problem) first
        assert message.startswith(argument), message
        for fragment in fragments:
            assert fragment.replace("targets[", argument + "[") in message, message
        assert "nan" not in message.split(":")[0] and "panic" not in message


def test_other_bad_pose_arguments(hand: dexhand.Hand) -> None:
    with pytest.raises(ValueError, match=r'targets\["fftip"\]\["weight"\].*weights option too'):
        hand.ik({"fftip": {"position": P, "weight": 2.0}}, weights={"fftip": 2.0})
    with pytest.raises(ValueError, match="unknown fingertip 'xxtip'"):
        hand.ik({"xxtip": {"position": P, "orientation": [1, 0, 0, 0]}})
    with pytest.raises(ValueError, match="orientation_tol"):
        hand.ik({"fftip": P}, orientation_tol=0.0)
    with pytest.raises(ValueError, match="orientation: expected a bool, got str"):
        hand.fk(np.zeros(hand.dof), orientation="yes")
    with pytest.raises(ValueError, match="rows: 'angular' is neither 'position' nor 'pose'"):
        hand.jacobian(np.zeros(hand.dof), rows="angular")
    with pytest.raises(ValueError, match="rows: expected a str"):
        hand.jacobian(np.zeros(hand.dof), rows=6)


SLIDES = """<robot name="slides"><link name="base"/><link name="a"/><link name="tip"/>
<joint name="s1" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="1 0 0"/>
<limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
<joint name="s2" type="prismatic"><parent link="a"/><child link="tip"/><axis xyz="1 0 0"/>
<limit lower="0" upper="0.1" effort="1" velocity="1"/></joint></robot>"""


def test_fk_and_jacobian_refuse_a_tip_beyond_the_float_range(tmp_path: Path) -> None:
    """Two finite prismatic values whose sum overflows: a ValueError naming the tip, not an
    inf in the output (as the CLI's ``fk``)."""
    path = tmp_path / "slides.urdf"
    path.write_text(SLIDES)
    model = dexhand.Hand.load(str(path))
    for call in (lambda: model.fk([1e308, 1e308], orientation=True), lambda: model.jacobian([1e308, 1e308], rows="pose")):
        with pytest.raises(ValueError, match="q: the position of tip is not finite"):
            call()
    pose = model.fk([1e307, 1e307], orientation=True)["tip"]
    np.testing.assert_array_equal(pose["position"], [2e307, 0, 0])
    np.testing.assert_array_equal(pose["orientation"], [1, 0, 0, 0])
