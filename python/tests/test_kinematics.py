"""Models, forward kinematics and Jacobians: shapes and dtypes, both forms of ``q``, and the
same numbers as the CLI."""

from __future__ import annotations

import numpy as np

import dexhand

from conftest import q_text

SHADOW_TIPS = ["fftip", "mftip", "rftip", "lftip", "thtip"]


def random_configurations(hand: dexhand.Hand, count: int, seed: int) -> np.ndarray:
    """``count`` configurations uniform inside the limits."""
    rng = np.random.default_rng(seed)
    return hand.lower + (hand.upper - hand.lower) * rng.random((count, hand.dof))


def test_shadow_hand_properties(hand: dexhand.Hand) -> None:
    assert hand.dof == 24
    assert hand.tip_names == SHADOW_TIPS
    assert len(hand.joint_names) == 24 and len(set(hand.joint_names)) == 24
    assert {"WRJ1", "WRJ2", "FFJ3", "THJ5"} <= set(hand.joint_names)
    for limits in (hand.lower, hand.upper):
        assert isinstance(limits, np.ndarray)
        assert limits.dtype == np.float64 and limits.shape == (24,)
    assert np.all(hand.lower <= hand.upper) and np.any(hand.lower < hand.upper)
    assert "Hand(" in repr(hand) and "dof=24" in repr(hand)


def test_model_info_matches_the_cli(hand: dexhand.Hand, cli) -> None:
    info = cli.json("model", "info")
    joints = info["joints"]
    assert [j["name"] for j in joints] == hand.joint_names
    np.testing.assert_array_equal([j["lower"] for j in joints], hand.lower)
    np.testing.assert_array_equal([j["upper"] for j in joints], hand.upper)
    np.testing.assert_array_equal([j["velocity"] for j in joints], hand.velocity_limits)
    assert [j["velocity_given"] for j in joints] == hand.velocity_limit_given
    tips = [t if isinstance(t, str) else t["name"] for t in info["tips"]]
    assert tips == hand.tip_names


def test_fk_shapes_dtypes_and_order(hand: dexhand.Hand) -> None:
    p = hand.fk(np.zeros(hand.dof))
    assert list(p) == hand.tip_names
    for v in p.values():
        assert isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (3,)
        assert np.all(np.isfinite(v))


def test_fk_equals_the_cli(hand: dexhand.Hand, cli) -> None:
    for q in random_configurations(hand, 6, seed=11):
        ours = hand.fk(q)
        theirs = cli.json("fk", "--q", q_text(hand.joint_names, q))
        assert [t["name"] for t in theirs["tips"]] == list(ours)
        for t in theirs["tips"]:
            np.testing.assert_allclose(ours[t["name"]], t["position"], rtol=0, atol=1e-12)


def test_q_as_array_list_tuple_int_array_or_dict_agree(hand: dexhand.Hand) -> None:
    q = np.zeros(hand.dof)
    q[hand.joint_names.index("FFJ3")] = 1.0
    q[hand.joint_names.index("THJ4")] = 1.0
    as_dict = hand.fk({"FFJ3": 1.0, "THJ4": 1})
    forms = [q, q.tolist(), tuple(q), q.astype(np.int64), q.astype(np.float32), q[::1]]
    # a strided (non-contiguous) view
    wide = np.zeros(2 * hand.dof)
    wide[::2] = q
    forms.append(wide[::2])
    for form in forms:
        p = hand.fk(form)
        for tip in hand.tip_names:
            np.testing.assert_array_equal(p[tip], as_dict[tip])
    # and the joints moved what they move
    zero = hand.fk(np.zeros(hand.dof))
    assert not np.allclose(as_dict["fftip"], zero["fftip"])
    assert not np.allclose(as_dict["thtip"], zero["thtip"])
    np.testing.assert_array_equal(as_dict["lftip"], zero["lftip"])


def test_jacobian_matches_finite_differences_of_fk(hand: dexhand.Hand) -> None:
    q = random_configurations(hand, 1, seed=5)[0]
    J = hand.jacobian(q)
    assert J.shape == (15, 24) and J.dtype == np.float64
    h = 1e-6
    for j in range(hand.dof):
        dq = np.zeros(hand.dof)
        dq[j] = h
        plus, minus = hand.fk(q + dq), hand.fk(q - dq)
        column = np.concatenate([(plus[t] - minus[t]) / (2 * h) for t in hand.tip_names])
        np.testing.assert_allclose(J[:, j], column, atol=1e-8)


def test_jacobian_rows_follow_the_tips_asked_for(hand: dexhand.Hand) -> None:
    q = random_configurations(hand, 1, seed=6)[0]
    full = hand.jacobian(q)
    sub = hand.jacobian(q, tips=["thtip", "fftip"])
    assert sub.shape == (6, 24)
    np.testing.assert_array_equal(sub[:3], full[12:15])
    np.testing.assert_array_equal(sub[3:], full[0:3])
    # the first finger's rows do not depend on the other fingers' joints
    mf = hand.joint_names.index("MFJ3")
    assert np.all(sub[3:, mf] == 0.0)
    np.testing.assert_array_equal(hand.jacobian(dict(zip(hand.joint_names, q))), full)


def test_load_builtins_and_the_thesis_models(hand: dexhand.Hand) -> None:
    again = dexhand.Hand.load("shadow")
    assert again.joint_names == hand.joint_names
    ff = dexhand.Hand.load("thesis-ff")
    assert ff.tip_names == ["fftip"] and ff.dof < hand.dof


URDF = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="l1"/>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_from_urdf_builds_a_planar_arm_with_known_kinematics(tmp_path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(URDF)
    for arm in (dexhand.Hand.from_urdf(path), dexhand.Hand.from_urdf(str(path), tips=["tip"])):
        assert arm.joint_names == ["j1", "j2"]
        assert arm.tip_names == ["tip"]
        np.testing.assert_array_equal(arm.lower, [-1.5, -2.0])
        # the tip sits 0.1 m along x of link 1 (the second joint's origin)
        p = arm.fk([np.pi / 2, 0.3])["tip"]
        np.testing.assert_allclose(p, [0.0, 0.1, 0.0], atol=1e-12)


def test_official_urdf_and_dh_table_equal_the_cli(shared_models, cli) -> None:
    urdf = shared_models / "sr_common" / "sr_hand_e3m5_right.urdf"
    dh = shared_models / "shadow_hand_dh.toml"
    cases = [
        (dexhand.Hand.from_urdf(urdf), str(urdf)),
        (dexhand.Hand.from_dh(dh), str(dh)),
        (dexhand.Hand.from_dh(dh, table="official", chains=["FF", "TH"]), f"{dh}#official:FF,TH"),
        (dexhand.Hand.load(f"{dh}#official:FF,TH"), f"{dh}#official:FF,TH"),
    ]
    for model, spec in cases:
        q = random_configurations(model, 1, seed=3)[0]
        theirs = cli.json("fk", "--model", spec, "--q", q_text(model.joint_names, q))
        ours = model.fk(q)
        assert [t["name"] for t in theirs["tips"]] == model.tip_names
        for t in theirs["tips"]:
            np.testing.assert_allclose(ours[t["name"]], t["position"], rtol=0, atol=1e-12)
    assert cases[2][0].tip_names == ["fftip", "thtip"]


def test_velocity_limits_are_the_official_ratings(hand: dexhand.Hand) -> None:
    fast = {"THJ5", "THJ4", "THJ3", "THJ1"}
    expected = [4.0 if name in fast else 2.0 for name in hand.joint_names]
    np.testing.assert_array_equal(hand.velocity_limits, expected)
    assert hand.velocity_limits.dtype == np.float64
    assert all(hand.velocity_limit_given)
