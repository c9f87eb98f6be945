"""``Hand.ik_batch``: the same results as ``ik`` and as the CLI's ``ik --batch`` on 1000
problems, the GIL released while it solves, and the parallel speedup (reported)."""

from __future__ import annotations

import json
import os
import threading
import time

import numpy as np
import pytest

import dexhand


@pytest.fixture(scope="module")
def problems(hand: dexhand.Hand):
    """The 1000 seeded reachable problems of ``dexhand problems --seed 1``."""
    return hand.problems(1000, seed=1)


def test_problems_equal_the_cli(hand: dexhand.Hand, cli, problems) -> None:
    theirs = cli.jsonl("problems", "--count", "1000", "--seed", "1")
    assert len(theirs) == len(problems) == 1000
    for ours, line in zip(problems, theirs):
        assert sorted(ours) == sorted(line["targets"])  # the CLI writes keys sorted
        for tip, xyz in line["targets"].items():
            np.testing.assert_array_equal(ours[tip], xyz)
    # another seed, other problems
    other = hand.problems(3, seed=2)
    assert not np.array_equal(other[0]["fftip"], problems[0]["fftip"])


def test_batch_equals_single_solves_whatever_the_thread_count(hand: dexhand.Hand, problems) -> None:
    subset = problems[:40]
    singles = [hand.ik(t, method="dls") for t in subset]
    for threads in (1, 2, 3, None):
        batch = hand.ik_batch(subset, method="dls", threads=threads)
        assert len(batch) == len(subset)
        for a, b in zip(singles, batch):
            assert a.status == b.status and a.iterations == b.iterations
            np.testing.assert_array_equal(a.q, b.q)


def test_batch_of_1000_equals_the_cli_batch(hand: dexhand.Hand, cli, problems, tmp_path) -> None:
    path = tmp_path / "p.jsonl"
    path.write_text(
        "".join(json.dumps({"targets": {k: v.tolist() for k, v in p.items()}}) + "\n" for p in problems)
    )
    theirs = cli.jsonl("ik", "--batch", str(path))
    assert len(theirs) == 1000
    # the CLI read every target exactly as written (serde_json's float_roundtrip)
    read_back = [{t["name"]: t["target"] for t in line["tips"] if "target" in t} for line in theirs]
    for ours, back in zip(problems, read_back):
        for tip, xyz in ours.items():
            np.testing.assert_array_equal(back[tip], xyz)
    ours = hand.ik_batch(problems)
    assert len(ours) == 1000
    for k, (a, b) in enumerate(zip(ours, theirs)):
        assert a.status == b["status"], k
        assert a.iterations == b["iterations"], k
        np.testing.assert_allclose(a.q, [b["q"][n] for n in hand.joint_names], rtol=0, atol=1e-12)
        assert a.max_error == pytest.approx(b["max_error"], rel=0, abs=1e-14)
    converged = sum(r.converged for r in ours)
    assert converged >= 990, converged


def test_batch_releases_the_gil(hand: dexhand.Hand, problems) -> None:
    """A Python thread keeps running while the batch solves: if the GIL were held for the
    whole native call, the main thread could not take a single sample meanwhile, so the
    longest gap between its samples would span the whole batch."""
    result = {}

    def solve() -> None:
        start = time.perf_counter()
        result["results"] = hand.ik_batch(problems, threads=1)
        result["seconds"] = time.perf_counter() - start

    worker = threading.Thread(target=solve)
    samples = []
    worker.start()
    while worker.is_alive():
        samples.append(time.perf_counter())
    worker.join()
    assert len(result["results"]) == 1000
    gaps = np.diff(samples)
    longest = float(gaps.max()) if len(gaps) else float("inf")
    print(
        f"\nGIL check: batch {result['seconds']:.3f} s, {len(samples)} main-thread samples meanwhile, "
        f"longest gap {longest * 1e3:.1f} ms"
    )
    assert result["seconds"] > 0.05, "the batch is too short to tell"
    assert longest < 0.5 * result["seconds"]


def test_parallel_speedup_is_reported(hand: dexhand.Hand, problems) -> None:
    """The speedup of ``ik_batch`` on all cores over one thread, on the same 1000 problems
    in the same run (reported, not asserted: the machine is shared)."""
    walls, cpu = {}, {}
    for threads in (1, None, 1, None, 1, None):
        start, start_cpu = time.perf_counter(), time.process_time()
        hand.ik_batch(problems, threads=threads)
        walls.setdefault(threads, []).append(time.perf_counter() - start)
        cpu.setdefault(threads, []).append(time.process_time() - start_cpu)
    one, all_cores = np.median(walls[1]), np.median(walls[None])
    busy = np.median(np.array(cpu[None]) / np.array(walls[None]))
    cores = dexhand.default_threads()
    print(
        f"\nik_batch, 1000 problems: 1 thread {one * 1e3:.0f} ms, {cores} threads "
        f"{all_cores * 1e3:.0f} ms (medians of 3): speedup {one / all_cores:.2f}x; "
        f"CPU time / wall time with {cores} threads {busy:.2f} ({os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.1f})"
    )
    assert cores >= 1


def test_q0_forms_of_a_batch(hand: dexhand.Hand, problems) -> None:
    subset = problems[:6]
    rng = np.random.default_rng(0)
    starts = hand.lower + (hand.upper - hand.lower) * rng.random((len(subset), hand.dof))
    want = [hand.ik(t, q0=q) for t, q in zip(subset, starts)]
    for form in (starts, list(starts), [dict(zip(hand.joint_names, q)) for q in starts]):
        got = hand.ik_batch(subset, q0=form)
        for a, b in zip(want, got):
            np.testing.assert_array_equal(a.q, b.q)
    # one configuration for every problem
    shared = starts[0]
    got = hand.ik_batch(subset, q0=shared)
    for t, b in zip(subset, got):
        np.testing.assert_array_equal(hand.ik(t, q0=shared).q, b.q)
    got = hand.ik_batch(subset, q0={"FFJ3": 0.3})
    np.testing.assert_array_equal(got[1].q, hand.ik(subset[1], q0={"FFJ3": 0.3}).q)
    assert hand.ik_batch([]) == []


def test_single_solves_from_many_python_threads_agree(hand: dexhand.Hand, problems) -> None:
    """``ik`` releases the GIL and shares the immutable model: solving from several Python
    threads at once gives the sequential results."""
    from concurrent.futures import ThreadPoolExecutor

    subset = problems[:80]
    sequential = [hand.ik(t) for t in subset]
    with ThreadPoolExecutor(max_workers=4) as pool:
        concurrent = list(pool.map(hand.ik, subset))
    for a, b in zip(sequential, concurrent):
        assert a.status == b.status and a.iterations == b.iterations
        np.testing.assert_array_equal(a.q, b.q)
