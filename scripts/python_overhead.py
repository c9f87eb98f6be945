"""The cost of the Python bindings, measured in one run against the Rust CLI on the same
problems (medians; the machine is shared, so compare ratios).

1. Whole solves: the 1000 seeded reachable problems of ``dexhand problems --seed 1`` (every
   tip targeted, start mid-range, SDLS, 0.1 mm), each timed around ``hand.ik(targets)`` in
   Python and around the library's solve in ``dexhand ik --batch`` on one thread (its
   ``time_us``), the fastest of 3 consecutive solves on each side, in chunks of 50 problems
   measured alternately (Rust first, then Python first), so that the load of a shared machine
   hits both sides alike. Per problem: Python time / Rust time; reported: the median of those
   ratios and the ratio of the medians.
2. Trivial solves: the targets are the FK of a random configuration that is also ``q0``, so
   the solve stops at once (0 iterations): what remains is the binding's fixed cost per call
   (argument conversion, result object) plus FK; reported as the difference of the medians.
3. ``ik_batch`` on the 1000 problems: 1 thread and all threads (wall time, speedup, and the
   cores the process really had: CPU time / wall time, which a busy machine lowers).

Usage (after ``pip install .`` and ``cargo build --release``)::

    python scripts/python_overhead.py [--count 1000] [--rounds 3] [--cli target/release/dexhand]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

import dexhand

REPO = Path(__file__).resolve().parents[1]


def rust_times(cli: Path, problems: List[dict], q0s=None, repeats: int = 3) -> List[float]:
    """Per-problem solve time (s) of ``dexhand ik --batch`` on one thread: the fastest of
    ``repeats`` consecutive solves of the same problem (filters out preemptions)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "p.jsonl"
        lines = []
        for k, p in enumerate(problems):
            line = {"targets": {tip: np.asarray(v).tolist() for tip, v in p.items()}}
            if q0s is not None:
                line["q0"] = q0s[k]
            lines.extend([json.dumps(line)] * repeats)
        path.write_text("\n".join(lines) + "\n")
        env = dict(os.environ, RAYON_NUM_THREADS="1")
        out = subprocess.run(
            [str(cli), "ik", "--batch", str(path)], capture_output=True, text=True, env=env, check=True
        ).stdout
    times = [json.loads(line)["time_us"] * 1e-6 for line in out.splitlines() if line.strip()]
    return [min(times[k : k + repeats]) for k in range(0, len(times), repeats)]


def python_times(hand: dexhand.Hand, problems: List[dict], q0s=None, repeats: int = 3) -> List[float]:
    """Per-problem time (s) of ``hand.ik`` called from Python: the fastest of ``repeats``
    consecutive calls."""
    times = []
    clock = time.perf_counter
    for k, p in enumerate(problems):
        q0 = None if q0s is None else q0s[k]
        best = float("inf")
        for _ in range(repeats):
            start = clock()
            hand.ik(p, q0=q0)
            best = min(best, clock() - start)
        times.append(best)
    return times


def measure(hand: dexhand.Hand, cli: Path, count: int = 1000, rounds: int = 3) -> Dict[str, float]:
    """Every figure of the module doc, as medians over ``rounds`` alternating rounds."""
    problems = hand.problems(count, seed=1)
    rng = np.random.default_rng(7)
    qs = hand.lower + (hand.upper - hand.lower) * rng.random((count, hand.dof))
    trivial = [hand.fk(q) for q in qs]
    trivial_q0 = [dict(zip(hand.joint_names, map(float, q))) for q in qs]
    figures: Dict[str, List[float]] = {}

    def add(name: str, value: float) -> None:
        figures.setdefault(name, []).append(value)

    def interleaved(items, q0s_rust=None, q0s_python=None, chunk: int = 50):
        """Rust and Python times of ``items``, measured chunk by chunk in alternating
        order, so a change of the machine's load hits both sides alike."""
        rust, py = [], []
        for c, at in enumerate(range(0, len(items), chunk)):
            part = items[at : at + chunk]
            qr = None if q0s_rust is None else q0s_rust[at : at + chunk]
            qp = None if q0s_python is None else q0s_python[at : at + chunk]
            if c % 2 == 0:
                rust += rust_times(cli, part, qr)
                py += python_times(hand, part, qp)
            else:
                py += python_times(hand, part, qp)
                rust += rust_times(cli, part, qr)
        return rust, py

    for _ in range(rounds):
        rust, py = interleaved(problems)
        add("solve_rust_median_us", statistics.median(rust) * 1e6)
        add("solve_python_median_us", statistics.median(py) * 1e6)
        add("solve_median_of_ratios", statistics.median(p / r for p, r in zip(py, rust)))
        add("solve_ratio_of_medians", statistics.median(py) / statistics.median(rust))
        rust0, py0 = interleaved(trivial, trivial_q0, qs)
        add("trivial_rust_median_us", statistics.median(rust0) * 1e6)
        add("trivial_python_median_us", statistics.median(py0) * 1e6)
        add("overhead_per_call_us", (statistics.median(py0) - statistics.median(rust0)) * 1e6)
        for threads, name in ((1, "batch_1_thread"), (None, "batch_all_threads")):
            start, start_cpu = time.perf_counter(), time.process_time()
            hand.ik_batch(problems, threads=threads)
            wall = time.perf_counter() - start
            add(name + "_s", wall)
            # CPU time of the process / wall time: the cores the batch really had
            add(name + "_cores", (time.process_time() - start_cpu) / wall)
    out = {name: statistics.median(values) for name, values in figures.items()}
    out["batch_speedup"] = out["batch_1_thread_s"] / out["batch_all_threads_s"]
    out["threads"] = float(dexhand.default_threads())
    out["problems"] = float(count)
    out["rounds"] = float(rounds)
    out["load_average"] = os.getloadavg()[0]
    return out


def report(f: Dict[str, float]) -> str:
    """The figures as text."""
    n = int(f["problems"])
    return "\n".join(
        [
            f"{n} problems (dexhand problems --seed 1), SDLS, medians over {int(f['rounds'])} rounds:",
            f"  whole solve: Rust {f['solve_rust_median_us']:.1f} us, Python {f['solve_python_median_us']:.1f} us;"
            f" Python / Rust: median of per-problem ratios {f['solve_median_of_ratios']:.3f},"
            f" ratio of medians {f['solve_ratio_of_medians']:.3f}",
            f"  trivial solve (0 iterations): Rust {f['trivial_rust_median_us']:.2f} us,"
            f" Python {f['trivial_python_median_us']:.2f} us: binding overhead {f['overhead_per_call_us']:.2f} us per call",
            f"  ik_batch: 1 thread {f['batch_1_thread_s'] * 1e3:.0f} ms, {int(f['threads'])} threads"
            f" {f['batch_all_threads_s'] * 1e3:.0f} ms: speedup {f['batch_speedup']:.2f}x;"
            f" cores used (CPU time / wall time) {f['batch_1_thread_cores']:.2f} and"
            f" {f['batch_all_threads_cores']:.2f} (load average {f['load_average']:.1f} on"
            f" {os.cpu_count()} CPUs)",
        ]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--cli", type=Path, default=REPO / "target" / "release" / "dexhand")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = parser.parse_args()
    if not a.cli.is_file():
        raise SystemExit(f"{a.cli} not found: run `cargo build --release` (or pass --cli)")
    figures = measure(dexhand.Hand.shadow(), a.cli, a.count, a.rounds)
    print(json.dumps(figures, indent=2) if a.json else report(figures))


if __name__ == "__main__":
    main()
