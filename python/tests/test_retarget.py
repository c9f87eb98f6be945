"""``dexhand.Retargeter``: human hand keypoints to joint motion, numpy in and out; the same
frames through ``step``, ``run`` and the CLI give the same configurations; every output within
the joint limits and the velocity bound; bad frames and maps raise ``ValueError`` naming them."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dexhand
from conftest import REPO

#: The knuckles (MCP; the thumb's CMC) of a human right hand in the data's wrist frame (m):
#: x the palm normal, y from the little finger towards the thumb, z towards the fingers.
BASES = np.array(
    [[0.010, 0.031, 0.020], [0.0, 0.025, 0.088], [0.0, 0.0, 0.092], [0.0, -0.022, 0.086], [0.0, -0.039, 0.070]]
)
DIRECTIONS = np.array([[-0.1, 0.7, 0.7], [0.0, 0.12, 1.0], [0.0, 0.0, 1.0], [0.0, -0.12, 1.0], [0.0, -0.25, 1.0]])
LENGTHS = np.array([[0.034, 0.032, 0.027], [0.040, 0.024, 0.022], [0.043, 0.027, 0.024], [0.040, 0.025, 0.023], [0.032, 0.019, 0.020]])


def hand_keypoints(flexion: float) -> np.ndarray:
    """The 21 keypoints with every finger joint flexed by ``flexion`` (rad) towards the palm."""
    k = np.zeros((21, 3))
    for f in range(5):
        d0 = DIRECTIONS[f] / np.linalg.norm(DIRECTIONS[f])
        towards = np.array([1.0, 0.0, 0.0]) - d0 * d0[0]
        towards /= np.linalg.norm(towards)
        p = BASES[f].copy()
        k[4 * f + 1] = p
        angle = 0.0
        for j in range(3):
            angle += flexion * (0.5 if f == 0 else 1.0)
            p = p + LENGTHS[f, j] * (np.cos(angle) * d0 + np.sin(angle) * towards)
            k[4 * f + 2 + j] = p
    return k


def trajectory(frames: int = 60) -> np.ndarray:
    """Open -> half closed -> open, ``frames`` frames (30 fps, 2 s)."""
    s = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(frames) / frames)
    return np.stack([hand_keypoints(0.8 * x) for x in s])


def test_step_run_and_the_cli_agree_and_keep_every_bound(cli, tmp_path):
    hand = dexhand.Hand.shadow()
    kp = trajectory()
    r = dexhand.Retargeter(hand, mode="vector")
    q_run = r.run(kp, offline=False)
    assert q_run.shape == (len(kp), hand.dof)
    q_step = np.stack([r.step(k) for k in kp])
    np.testing.assert_array_equal(q_step, q_run)
    assert r.frames == len(kp) and r.tips().shape == (5, 3) and r.targets().shape == (5, 3)
    assert np.all(q_run >= hand.lower) and np.all(q_run <= hand.upper)
    step = np.abs(np.diff(q_run, axis=0))
    assert np.all(step <= np.minimum(hand.velocity_limits / 30.0, 0.3) * (1 + 1e-12))
    assert np.abs(q_run - q_run[0]).max() > 0.3, "the hand closes"
    # the CLI on the same frames
    path = tmp_path / "in.jsonl"
    path.write_text("".join(json.dumps({"t": i / 30.0, "keypoints": k.tolist()}) + "\n" for i, k in enumerate(kp)))
    rows = cli.jsonl("retarget", "--model", "shadow", "--input", str(path), "--out", "-", "--causal")
    q_cli = np.array([[row["q"][name] for name in hand.joint_names] for row in rows])
    np.testing.assert_allclose(q_cli, q_run, rtol=0, atol=1e-12)
    # offline (the default of both): the same bounds, and the CLI agrees
    q_offline = r.run(kp)
    assert np.all(q_offline >= hand.lower) and np.all(q_offline <= hand.upper)
    step = np.abs(np.diff(q_offline, axis=0))
    assert np.all(step <= np.minimum(hand.velocity_limits / 30.0, 0.3) * (1 + 1e-12))
    rows = cli.jsonl("retarget", "--model", "shadow", "--input", str(path), "--out", "-")
    q_cli = np.array([[row["q"][name] for name in hand.joint_names] for row in rows])
    np.testing.assert_allclose(q_cli, q_offline, rtol=0, atol=1e-12)


def test_position_mode_fits_its_scale_and_times_may_be_given():
    hand = dexhand.Hand.shadow()
    kp = trajectory()
    r = dexhand.Retargeter(hand, mode="position")
    assert r.scale is None
    times = np.arange(len(kp)) / 60.0
    q = r.run(kp, times=list(times))
    assert q.shape == (len(kp), hand.dof)
    assert np.all(np.abs(np.diff(q, axis=0)) <= np.minimum(hand.velocity_limits / 60.0, 0.3) * (1 + 1e-12))
    r.step(kp[0])
    assert 0.5 < r.scale < 2.0


def test_bad_frames_and_maps_raise_value_errors_naming_them(tmp_path):
    hand = dexhand.Hand.shadow()
    kp = trajectory(10)
    r = dexhand.Retargeter(hand)
    with pytest.raises(ValueError, match=r"shape \(21, 3\)"):
        r.step(kp[0][:20])
    bad = kp.copy()
    bad[3, 7, 1] = np.nan
    with pytest.raises(ValueError, match=r"frame 3: field `keypoints\[7\]\[1\]`"):
        r.run(bad)
    r.step(kp[0], t=1.0)
    with pytest.raises(ValueError, match="field `t`"):
        r.step(kp[1], t=0.5)
    with pytest.raises(ValueError, match="unknown retargeting mode 'fly'"):
        dexhand.Retargeter(hand, mode="fly")
    m = tmp_path / "map.toml"
    m.write_text('[[tips]]\ntip = "nosuch"\nkeypoint = 8\n')
    with pytest.raises(ValueError, match='tips\\[0\\].tip = "nosuch"'):
        dexhand.Retargeter(hand, map=m)


def test_a_mimic_finger_from_a_toml_map(tmp_path):
    hand = dexhand.Hand.load(str(REPO / "crates/dexhand/tests/data/mimic_finger.urdf"))
    m = tmp_path / "finger.toml"
    m.write_text('vector_scale = 0.7\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n[[tips]]\ntip = "tip"\nkeypoint = 8\n')
    q = dexhand.Retargeter(hand, map=str(m)).run(trajectory())
    names = hand.joint_names
    j1, j2, j3 = (q[:, names.index(n)] for n in ("j1", "j2", "j3"))
    np.testing.assert_allclose(j2, 0.5 * j1 + 0.1, atol=1e-9)
    np.testing.assert_allclose(j3, 2 * j2 - 0.05, atol=1e-9)
