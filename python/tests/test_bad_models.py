"""Hostile model files loaded through ``dexhand.Hand.load``: a deep or huge file is a model or a
``DexhandError`` naming the file, never a crash of the interpreter. Each load that once
crashed runs in a fresh interpreter, so a crash fails this test instead of ending the session."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import dexhand


def nested(tag: str, depth: int, inner: str = "") -> str:
    return f"<{tag}>" * depth + inner + f"</{tag}>" * depth


def mjcf_chain(n: int) -> str:
    bodies = "".join(
        f'<body name="b{i}" pos="0 0 0.01"><joint name="j{i}" axis="0 1 0" range="-45 45"/>'
        for i in range(1, n + 1)
    )
    return f"<mujoco><worldbody>{bodies}{'</body>' * n}</worldbody></mujoco>"


def load_in_child(path: Path) -> subprocess.CompletedProcess:
    """Runs ``Hand.load(path)`` in a new interpreter; prints the dof or the error."""
    code = textwrap.dedent(
        f"""
        import dexhand
        try:
            hand = dexhand.Hand.load({str(path)!r})
            print("dof", hand.dof)
        except dexhand.DexhandError as e:
            print("error", e)
        """
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300
    )


def test_ten_thousand_nested_mjcf_bodies_load(tmp_path: Path) -> None:
    path = tmp_path / "deep.xml"
    path.write_text(mjcf_chain(10_000))
    done = load_in_child(path)
    assert done.returncode == 0, f"the interpreter died ({done.returncode}): {done.stderr}"
    assert done.stdout.strip() == "dof 10000", done.stdout


def test_twenty_thousand_nested_urdf_elements_are_a_named_error(tmp_path: Path) -> None:
    path = tmp_path / "deep.urdf"
    path.write_text(f'<robot name="r"><link name="a">{nested("unknown", 20_000)}</link></robot>')
    done = load_in_child(path)
    assert done.returncode == 0, f"the interpreter died ({done.returncode}): {done.stderr}"
    out = done.stdout.strip()
    assert out.startswith("error") and "XML nesting depth" in out and "deep.urdf" in out, out


BAD_MODELS = [
    # (file name, text, what the DexhandError says)
    (
        "no_limit.urdf",
        '<robot name="r"><link name="a"/><link name="b"/>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>',
        r"revolute joint 'j' has no <limit>",
    ),
    (
        "cycle.urdf",
        '<robot name="r"><link name="a"/><link name="b"/>'
        '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
        "cycle",
    ),
    (
        "far.xml",
        '<mujoco><worldbody><body name="b" pos="0 0 1e308"><joint name="j" range="0 1"/>'
        "</body></worldbody></mujoco>",
        "exceeds the bound",
    ),
    (
        "coupling.toml",
        '[official.FF]\njoints = ["FFJ2", "FFJ1"]\nrows = [[1, 0, 0, 0], [1, 0, 0, 0]]\n'
        "[limits_official]\nFFJ2 = [0, 1]\nFFJ1 = [0, 1]\n"
        '[coupling]\nFFJ1 = "NOPE"\n',
        "NOPE",
    ),
]


@pytest.mark.parametrize("name,text,message", BAD_MODELS, ids=[m[0] for m in BAD_MODELS])
def test_bad_models_raise_dexhand_error_naming_the_problem(
    tmp_path: Path, name: str, text: str, message: str
) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(dexhand.DexhandError, match=message):
        dexhand.Hand.load(str(path))
