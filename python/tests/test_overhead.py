"""The binding's cost per solve, against the Rust solve of the same problems in the same run
(``scripts/python_overhead.py`` on fewer problems; the figure is printed, run pytest with
``-s`` to see it; the README quotes the full script)."""

from __future__ import annotations

import importlib.util
import math

from conftest import REPO


def load_script():
    spec = importlib.util.spec_from_file_location("python_overhead", REPO / "scripts" / "python_overhead.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_binding_overhead_is_measured_and_small(hand, cli) -> None:
    script = load_script()
    figures = script.measure(hand, cli.path, count=200, rounds=1)
    print("\n" + script.report(figures))
    for name, value in figures.items():
        assert math.isfinite(value), name
        if name.endswith(("_us", "_s")) and not name.startswith("overhead"):
            assert value > 0, name
    # a loose sanity bound (a solve is ~0.5 ms, the binding adds microseconds): it fails
    # only if the binding does far more per call than it should
    assert figures["solve_median_of_ratios"] < 3.0
    assert figures["overhead_per_call_us"] < 200.0
