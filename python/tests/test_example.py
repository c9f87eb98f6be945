"""The example script runs to the end on the installed package, with or without
matplotlib, and says which."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

from conftest import REPO


def test_grasp_example_runs(tmp_path) -> None:
    script = REPO / "examples" / "grasp_trajectories.py"
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "approach: 40 waypoints" in out and "40 converged" in out, out
    assert "limits kept: True" in out
    assert 'one jump from the relaxed hand: IkResult(status="converged"' in out
    assert "500 converged" in out
    png = tmp_path / "grasp_trajectories.png"
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed" in out
        assert not png.exists()
    else:
        assert png.stat().st_size > 10_000 and f"plot: {png}" in out
