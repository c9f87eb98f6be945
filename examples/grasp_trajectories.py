"""Grasp a sphere with the whole Shadow Hand and plot the joint trajectories.

A notebook-style script (the ``# %%`` cells run one by one in Jupyter, VS Code or Spyder):

1. build the built-in Shadow Hand;
2. place a 35 mm sphere where a power grasp puts the fingertips (the contact points are the
   fingertips of a plausible grasp pushed radially onto the sphere);
3. approach it: the five fingertip targets move from a relaxed hand's fingertips onto the
   contact points in 40 waypoints, each solved by whole-hand SDLS from the previous solution
   (a joint trajectory, every waypoint inside the joint limits);
4. solve the final grasp in one jump from the relaxed hand, every iterate recorded;
5. solve 500 perturbed grasps in parallel with ``ik_batch``;
6. plot the joint trajectories, the fingertip errors and the solver's convergence with
   matplotlib (optional: without it the script says so and prints the figures only).

Run it after ``pip install .`` at the repository root::

    python examples/grasp_trajectories.py [--out DIR]

It writes ``DIR/grasp_trajectories.png`` (default ``out/python-example``).
"""

# %% imports
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import dexhand

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", type=Path, default=Path("out/python-example"), help="output folder")
args, _ = parser.parse_known_args()

# %% the hand
hand = dexhand.Hand.shadow()
names = hand.joint_names
print(f"{hand.name}: {hand.dof} joints, fingertips {', '.join(hand.tip_names)}")

# %% the sphere and its contact points
# a plausible power grasp (deg): fingers flexed, thumb opposed
grasp_deg = {f"{f}J{k}": v for f in ("FF", "MF", "RF", "LF") for k, v in ((3, 30.0), (2, 40.0), (1, 20.0))}
grasp_deg.update({"LFJ5": 10.0, "THJ5": 20.0, "THJ4": 60.0, "THJ2": 10.0, "THJ1": 20.0})
grasp_q = np.clip(
    np.array([np.radians(grasp_deg.get(n, 0.0)) for n in names]), hand.lower, hand.upper
)
grasp_tips = hand.fk(grasp_q)
points = np.array(list(grasp_tips.values()))
# least-squares sphere through the grasp's fingertips: |p|^2 = 2 c.p + (r^2 - |c|^2)
A = np.hstack([2 * points, np.ones((len(points), 1))])
solution, *_ = np.linalg.lstsq(A, (points**2).sum(axis=1), rcond=None)
centre = solution[:3]
radius = 0.035
contacts = {
    tip: centre + radius * (p - centre) / np.linalg.norm(p - centre) for tip, p in grasp_tips.items()
}
print(f"sphere: centre {np.round(centre * 1e3, 1)} mm, radius {radius * 1e3:.0f} mm")

# %% the approach: waypoints from a relaxed hand onto the sphere, each solved from the last
# relaxed: every flexion 10 deg (the fully open hand has its fingers on their lower limits)
relaxed_deg = {f"{f}J{k}": 10.0 for f in ("FF", "MF", "RF", "LF") for k in (1, 2, 3)}
relaxed_deg.update({"THJ4": 10.0, "THJ1": 10.0})
open_q = np.clip(np.radians([relaxed_deg.get(n, 0.0) for n in names]), hand.lower, hand.upper)
open_tips = hand.fk(open_q)
steps = 40
q = open_q
trajectory, errors, statuses = [open_q], [], []
start = time.perf_counter()
for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
    # ease in and out, so the fingers start and stop gently
    a = 0.5 - 0.5 * np.cos(np.pi * s)
    targets = {tip: (1 - a) * open_tips[tip] + a * contacts[tip] for tip in hand.tip_names}
    result = hand.ik(targets, q0=q)
    q = result.q
    trajectory.append(q)
    errors.append(result.max_error)
    statuses.append(result.status)
approach_ms = (time.perf_counter() - start) * 1e3
trajectory = np.array(trajectory)
print(
    f"approach: {steps} waypoints in {approach_ms:.1f} ms, "
    f"{statuses.count('converged')} converged, worst tip error {max(errors) * 1e3:.3f} mm, "
    f"limits kept: {bool(np.all((trajectory >= hand.lower - 1e-12) & (trajectory <= hand.upper + 1e-12)))}"
)

# %% the final grasp in one jump from the relaxed hand, every iterate recorded
direct = hand.ik(contacts, q0=open_q, trace=True)
print(f"one jump from the relaxed hand: {direct}")
for tip, e in direct.tip_errors.items():
    print(f"  {tip:6s} {e * 1e3:8.4f} mm")
# from the fully open hand (fingers on their lower limits) one jump stalls far from the sphere
print(f"one jump from the open hand:    {hand.ik(contacts, q0=np.zeros(hand.dof))}")

# %% 500 perturbed grasps (the sphere moved up to 5 mm) in parallel
rng = np.random.default_rng(1)
shifts = rng.uniform(-0.005, 0.005, size=(500, 3))
problems = [{tip: p + d for tip, p in contacts.items()} for d in shifts]
start = time.perf_counter()
batch = hand.ik_batch(problems, q0=trajectory[-1])
batch_ms = (time.perf_counter() - start) * 1e3
converged = sum(r.converged for r in batch)
print(
    f"ik_batch: {len(batch)} grasps in {batch_ms:.0f} ms on {dexhand.default_threads()} threads, "
    f"{converged} converged"
)

# %% plot
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot (pip install matplotlib, or pip install '.[plot]')")
else:
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), constrained_layout=True)
    groups = [("FF", "first finger"), ("MF", "middle finger"), ("TH", "thumb"), ("WR", "wrist")]
    for ax, (prefix, title) in zip(axes.flat, groups):
        for j, n in enumerate(names):
            if n.startswith(prefix):
                ax.plot(np.degrees(trajectory[:, j]), label=n)
        ax.set_title(f"approach: {title}")
        ax.set_xlabel("waypoint")
        ax.set_ylabel("joint angle (deg)")
        ax.legend(fontsize=8)
    # the trace holds the iterate before each step; the result is the last one
    jump_q = np.vstack([direct.trace, direct.q])
    jump_errors = np.append(direct.trace_errors, direct.max_error)
    ax = axes.flat[4]
    for j in range(hand.dof):
        ax.plot(np.degrees(jump_q[:, j]), lw=0.8)
    ax.set_title("one jump: all 24 joints per iteration")
    ax.set_xlabel("iteration")
    ax.set_ylabel("joint angle (deg)")
    ax = axes.flat[5]
    ax.semilogy(jump_errors * 1e3, label="one jump (per iteration)")
    ax.semilogy(np.arange(1, steps + 1), np.maximum(errors, 1e-9) * 1e3, "o-", ms=3,
                label="approach (per waypoint)")
    ax.axhline(0.1, color="gray", ls="--", lw=0.8, label="tolerance 0.1 mm")
    ax.set_title("largest fingertip error")
    ax.set_xlabel("iteration / waypoint")
    ax.set_ylabel("mm")
    ax.legend(fontsize=8)
    fig.suptitle(f"dexhand: whole-hand SDLS grasp of a {radius * 1e3:.0f} mm sphere")
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "grasp_trajectories.png"
    # written under a temporary name, then renamed: never a half-written file
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=100)
    tmp.replace(path)
    print(f"plot: {path}")
