"""Mimic and continuous joints seen from Python: the independent joints, the followers with
their composed relations, the continuous joints, and a dict configuration of the leaders
alone, whose followers are derived."""

from __future__ import annotations

import math

import dexhand

#: A finger on a continuous base whose two last joints mimic its first in a chain.
FINGER = """<robot name="finger">
  <link name="base"/><link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="tip"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="l0"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.6" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.04"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="2" offset="-0.05"/></joint>
  <joint name="end" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.03"/></joint>
</robot>"""


def test_leaders_followers_and_continuous_joints(tmp_path):
    path = tmp_path / "finger.urdf"
    path.write_text(FINGER)
    hand = dexhand.Hand.load(str(path))
    assert hand.independent_joints == ["spin", "j1"]
    assert hand.continuous_joints == ["spin"]
    followers = hand.followers
    assert list(followers) == ["j2", "j3"]
    assert followers["j2"] == ("j1", 0.5, 0.1)
    leader, multiplier, offset = followers["j3"]
    assert leader == "j1" and math.isclose(multiplier, 1.0) and math.isclose(offset, 0.15)
    # the leaders alone: the followers are derived (j2 = 0.3, j3 = 0.55 at j1 = 0.4)
    tip = hand.fk({"j1": 0.4})["tip"]
    a1, a2, a3 = 0.4, 0.7, 1.25
    want = [
        0.05 * math.sin(a1) + 0.04 * math.sin(a2) + 0.03 * math.sin(a3),
        0.0,
        0.05 * math.cos(a1) + 0.04 * math.cos(a2) + 0.03 * math.cos(a3),
    ]
    assert max(abs(g - w) for g, w in zip(tip, want)) < 1e-15
