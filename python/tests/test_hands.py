"""Mimic and continuous joints seen from Python: the independent joints, the followers with
their composed relations, the continuous joints, and a dict configuration of the leaders
alone, whose followers are derived."""

from __future__ import annotations

import math

import dexhand
from conftest import REPO

#: A finger on a continuous base whose two last joints mimic its first in a chain.
#: A finger on a continuous base whose two last joints mimic its first in a chain (the test
#: model the CLI tests use too).
FINGER = (REPO / "crates/dexhand/tests/data/mimic_finger.urdf").read_text()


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
