#!/usr/bin/env python
"""dex-retargeting 0.5.0 held to the terms dexhand's output keeps, on the same frames.

dex-retargeting's optimiser bounds each frame by the joint limits (widened by 1e-3 rad) only;
its solutions then move faster than the URDF's velocity limits allow, which dexhand keeps.
This script runs the library's own configurations (as `bench_dexret.py` of the shared harness
builds them) twice per case:

  shipped  as configured, its low-pass filter off: the raw optimiser solution per frame;
  limited  the same optimiser with each frame's bounds narrowed to the box dexhand's causal
           tracker uses: the joint limits (no slack) intersected with the previous solution
           +- the URDF's velocity limit x dt (and +- 0.3 rad); the first frame is bounded by
           the limits only.

and measures both with the vectors dexhand measures (origin -> fingertip; the library's Shadow
configuration adds five origin -> middle-phalanx vectors, reported apart as `all_`), so the
mean angle errors of the two sides compare on the same vectors under the same bounds.
The free-floating base of the position configurations is left unbounded.

Usage: python peer_dexret_limits.py --traj traj.npy --urdf-dir DEX_URDF [--fps 30]
       [--cases allegro_vector shadow_vector ...]        (one JSON line per case on stdout)
"""

import os

for _v in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse
import contextlib
import io
import json
import time
from pathlib import Path

import numpy as np
import torch

torch.set_num_threads(1)

import dex_retargeting  # noqa: E402
from dex_retargeting.constants import HandType  # noqa: E402
from dex_retargeting.retargeting_config import RetargetingConfig  # noqa: E402

CONFIGS = Path(dex_retargeting.__file__).parent / "configs"
CASES = {
    "allegro_vector": "teleop/allegro_hand_right.yml",
    "allegro_position": "offline/allegro_hand_right.yml",
    "shadow_vector": "teleop/shadow_hand_right.yml",
    "shadow_position": "offline/shadow_hand_right.yml",
}
FINGERTIPS = {"allegro": 4, "shadow": 5}
MAX_JUMP = 0.3


def build(case, urdf_dir):
    RetargetingConfig.set_default_urdf_dir(urdf_dir)
    config = RetargetingConfig.load_from_file(CONFIGS / CASES[case])
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        retargeting = config.build()
    retargeting.filter = None
    return retargeting


def references(optimizer, keypoints):
    index = optimizer.target_link_human_indices
    if optimizer.retargeting_type == "POSITION":
        return keypoints[:, index, :]
    return keypoints[:, index[1], :] - keypoints[:, index[0], :]


def run(case, keypoints, urdf_dir, dt, limited):
    retargeting = build(case, urdf_dir)
    optimizer = retargeting.optimizer
    robot = optimizer.robot
    refs = references(optimizer, keypoints)
    if optimizer.retargeting_type == "POSITION":
        retargeting.warm_start(np.zeros(3), np.array([1.0, 0, 0, 0]), HandType.right, is_mano_convention=False)
    target = optimizer.idx_pin2target
    names = [robot.dof_joint_names[i] for i in target]
    hand = np.array([not n.startswith("dummy") for n in names])
    limits = robot.joint_limits[target]
    speed = np.asarray(robot.model.velocityLimit)[target]
    step = np.minimum(speed * dt, MAX_JUMP)
    q_all = np.zeros((len(keypoints), robot.dof))
    times = np.zeros(len(keypoints))
    with contextlib.redirect_stdout(io.StringIO()):
        for t in range(len(keypoints)):
            if limited and t > 0:
                previous = retargeting.last_qpos.astype(np.float64)
                lower, upper = limits[:, 0].copy(), limits[:, 1].copy()
                lower[hand] = np.maximum(lower[hand], previous[hand] - step[hand])
                upper[hand] = np.minimum(upper[hand], previous[hand] + step[hand])
                optimizer.set_joint_limit(np.stack([lower, upper], axis=1), epsilon=0.0)
            tic = time.perf_counter()
            q_all[t] = retargeting.retarget(refs[t])
            times[t] = time.perf_counter() - tic
    return retargeting, refs, q_all, times, hand, limits, speed


def link_positions(robot, q, links):
    robot.compute_forward_kinematics(q)
    return np.array([robot.get_link_pose(i)[:3, 3] for i in links])


def measure(case, keypoints, urdf_dir, dt, limited):
    retargeting, refs, q_all, times, hand, limits, speed = run(case, keypoints, urdf_dir, dt, limited)
    optimizer = retargeting.optimizer
    robot = optimizer.robot
    tips = FINGERTIPS[case.split("_")[0]]
    out = {"time_ms_median": float(np.median(times) * 1e3), "time_ms_mean": float(times.mean() * 1e3)}
    if optimizer.retargeting_type == "POSITION":
        links = optimizer.target_link_indices
        err = np.array([np.linalg.norm(link_positions(robot, q, links) - r, axis=-1) for q, r in zip(q_all, refs)])
        out["tip_err_mm_mean"] = float(err[:, :tips].mean() * 1e3)
    else:
        links = optimizer.computed_link_indices
        origin = optimizer.origin_link_indices.numpy()
        task = optimizer.task_link_indices.numpy()
        human = refs * optimizer.scaling
        robot_vectors = []
        for q in q_all:
            p = link_positions(robot, q, links)
            robot_vectors.append(p[task] - p[origin])
        robot_vectors = np.array(robot_vectors)
        rn, hn = np.linalg.norm(robot_vectors, axis=-1), np.linalg.norm(human, axis=-1)
        cos = (robot_vectors * human).sum(-1) / (rn * hn + 1e-12)
        angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        length = np.abs(rn - hn) * 1e3
        out["ang_err_deg_mean"] = float(angle[:, :tips].mean())
        out["len_err_mm_mean"] = float(length[:, :tips].mean())
        if angle.shape[1] > tips:
            out["all_ang_err_deg_mean"] = float(angle.mean())
    q_hand = q_all[:, optimizer.idx_pin2target][:, hand]
    lim = limits[hand]
    out["limit_violations"] = int(((q_hand < lim[:, 0] - 1e-6) | (q_hand > lim[:, 1] + 1e-6)).sum())
    dq = np.abs(np.diff(q_hand, axis=0))
    out["speed_over_limit"] = float((dq / dt / speed[hand]).max())
    out["jumps_gt_0.3"] = int((dq.max(axis=1) > MAX_JUMP + 1e-9).sum())
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--traj", required=True)
    parser.add_argument("--urdf-dir", required=True)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--cases", nargs="+", default=list(CASES))
    args = parser.parse_args()
    keypoints = np.load(args.traj)
    for case in args.cases:
        line = {"case": case, "frames": len(keypoints)}
        for name, limited in (("shipped", False), ("limited", True)):
            line[name] = measure(case, keypoints, args.urdf_dir, 1.0 / args.fps, limited)
        print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
