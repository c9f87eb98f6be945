"""``svd_estimate`` against numpy's SVD and the CLI's ``dexhand svd``; ``dexhand.control``
against the CLI's ``dexhand control run``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dexhand


def with_spectrum(m: int, n: int, s, seed: int) -> np.ndarray:
    """``U diag(s) V^T`` with seeded orthogonal factors."""
    rng = np.random.default_rng(seed)
    u, _ = np.linalg.qr(rng.standard_normal((m, m)))
    v, _ = np.linalg.qr(rng.standard_normal((n, n)))
    d = np.zeros((m, n))
    d[: len(s), : len(s)] = np.diag(s)
    return u @ d @ v.T


@pytest.mark.parametrize("shape", [(6, 9), (9, 6), (5, 5)])
def test_svd_estimate_recovers_a_known_spectrum(shape) -> None:
    m, n = shape
    spectrum = [3.0, 1.5, 1.0, 0.4, 0.1, 0.05][: min(m, n)]
    a = with_spectrum(m, n, spectrum, seed=m * 10 + n)
    s, u, v = dexhand.svd_estimate(a, k=60)
    k = min(m, n)
    assert s.shape == (k,) and u.shape == (m, k) and v.shape == (n, k)
    assert s.dtype == u.dtype == v.dtype == np.float64
    np.testing.assert_allclose(s, np.linalg.svd(a, compute_uv=False), atol=1e-8)
    for i in range(k):
        np.testing.assert_allclose(a @ v[:, i], s[i] * u[:, i], atol=1e-6)
    # the smallest few only, still descending
    s2, u2, v2 = dexhand.svd_estimate(a, k=60, count=2)
    assert s2.shape == (2,) and u2.shape == (m, 2) and v2.shape == (n, 2)
    np.testing.assert_allclose(s2, sorted(spectrum)[:2][::-1], atol=1e-8)


def test_few_iterations_estimate_less_accurately() -> None:
    a = with_spectrum(6, 6, [2.0, 1.9, 1.0, 0.9, 0.5, 0.45], seed=9)
    exact = np.linalg.svd(a, compute_uv=False)
    rough = np.abs(dexhand.svd_estimate(a, k=1)[0] - exact).max()
    fine = np.abs(dexhand.svd_estimate(a, k=50)[0] - exact).max()
    assert fine < rough


def test_svd_estimate_equals_the_cli(cli, tmp_path) -> None:
    a = with_spectrum(4, 7, [2.0, 1.0, 0.5, 0.05], seed=1)
    path = tmp_path / "m.csv"
    path.write_text("\n".join(",".join(repr(float(x)) for x in row) for row in a) + "\n")
    for k, count in ((3, None), (1, 2), (8, 1)):
        args = ["svd", "--matrix", str(path), "--method", "estimate", "--k", str(k)]
        if count:
            args += ["--count", str(count)]
        theirs = cli.json(*args)
        s, u, v = dexhand.svd_estimate(a, k=k, count=count)
        np.testing.assert_allclose(s, theirs["singular_values"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(u, np.array(theirs["u"]).T, rtol=0, atol=1e-14)
        np.testing.assert_allclose(v, np.array(theirs["v"]).T, rtol=0, atol=1e-14)
    # a list of lists and an int matrix are matrices too
    s_list = dexhand.svd_estimate(a.tolist())[0]
    np.testing.assert_array_equal(s_list, dexhand.svd_estimate(a)[0])
    np.testing.assert_allclose(dexhand.svd_estimate(np.diag([3, 2, 1]), k=30)[0], [3, 2, 1], atol=1e-9)


def test_control_list_keys_and_descriptions() -> None:
    names = dexhand.control.list()
    assert names[:3] == ["open-loop", "speed", "position"]
    assert "hybrid-force" in names and len(names) == 10
    d = dexhand.control.descriptions()
    assert list(d) == names and all(d.values())
    keys = dexhand.control.keys()
    assert {"dt", "duration", "lambda", "law"} <= set(keys)
    assert "s" in keys["dt"]


def test_control_run_equals_the_cli(cli, tmp_path) -> None:
    settings = {"duration": 0.3, "lambda": 40.0, "law": "sign"}
    trace, metrics = dexhand.control.run_with_metrics("position", **settings)
    cli.run(
        "control", "run", "position", "--out", str(tmp_path), "--no-plots",
        *[arg for k, v in settings.items() for arg in ("--set", f"{k}={v}")],
    )
    csv = tmp_path / "position" / "trace.csv"
    header = csv.read_text().splitlines()[0].split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert list(trace) == header
    for i, column in enumerate(header):
        assert trace[column].dtype == np.float64 and trace[column].shape == (len(data),)
        np.testing.assert_array_equal(trace[column], data[:, i])
    summary = json.loads((tmp_path / "position" / "summary.json").read_text())
    assert metrics.keys() == summary["metrics"].keys()
    for name, value in summary["metrics"].items():
        assert metrics[name] == (None if value is None else pytest.approx(value, rel=0, abs=0))


def test_control_settings_change_the_run() -> None:
    fast = dexhand.control.run("position", duration=0.4, **{"lambda": 80.0})
    slow = dexhand.control.run("position", duration=0.4, **{"lambda": 8.0})
    assert fast["t"][-1] == pytest.approx(0.4)
    # a steeper sliding surface reaches the reference sooner
    ref = fast["theta_ref"][-1]

    def reached(tr) -> float:
        near = np.nonzero(np.abs(tr["theta"] - ref) < 0.1)[0]
        return float(tr["t"][near[0]]) if len(near) else float("inf")

    assert reached(fast) < reached(slow)
    # bools and ints are settings too
    with_ff = dexhand.control.run("sine", duration=0.2, feedforward=True)
    without = dexhand.control.run("sine", duration=0.2, feedforward=False)
    assert not np.array_equal(with_ff["theta"], without["theta"])
    assert len(dexhand.control.run("position", duration=1, record_dt=0.01)["t"]) == 101
