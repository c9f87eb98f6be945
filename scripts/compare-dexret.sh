#!/usr/bin/env bash
# Compares `dexhand retarget` with dex-retargeting 0.5.0 on the same frames and machine: the
# shipped 621 MediaPipe frames played forward and back (1000 frames, 30 fps), Allegro and
# Shadow (dex-urdf), vector and position modes, one thread each; dexhand causal and offline.
# Prints each side's figures
# and the ratios of the median times per frame.
#
# Environment:
#   DEXHAND_SHARED  the shared folder (default: ../shared beside the checkout)
#   DEXRET_DIR      the harness folder with bench_dexret.py (default: $DEXHAND_SHARED/peers/dex_retargeting)
#   PEER_PYTHON     a Python with dex_retargeting, torch and numpy (default: python3)
#   DEXHAND         the dexhand binary (default: target/release/dexhand, built if absent)
#   RUNS            dex-retargeting runs per case, and dexhand offline runs (default 2; the
#                   best of each is compared)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
shared="${DEXHAND_SHARED:-$repo/../shared}"
dexret_dir="${DEXRET_DIR:-$shared/peers/dex_retargeting}"
python="${PEER_PYTHON:-python3}"
dexhand="${DEXHAND:-$repo/target/release/dexhand}"
runs="${RUNS:-2}"
if [[ ! -x "$dexhand" ]]; then
    (cd "$repo" && cargo build --release -p dexhand-cli)
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# the 1000 frames, as the harness's .npy and as dexhand's JSON lines
"$python" - "$shared/data/retarget/mediapipe_right_hand.jsonl" "$work" <<'PY'
import json, sys
import numpy as np
frames = [json.loads(l) for l in open(sys.argv[1])]
kp = np.array([f["keypoints"] for f in frames], dtype=np.float64)
back = kp[-2::-1]
traj = np.concatenate([kp, back])[:1000]
np.save(f"{sys.argv[2]}/traj.npy", traj)
with open(f"{sys.argv[2]}/traj.jsonl", "w") as out:
    for i, k in enumerate(traj):
        out.write(json.dumps({"t": i / 30.0, "keypoints": k.tolist()}) + "\n")
PY

OMP_NUM_THREADS=1 "$python" "$dexret_dir/bench_dexret.py" --traj "$work/traj.npy" --runs "$runs" \
    --urdf-dir "$shared/models/dex-urdf" \
    --cases allegro_vector allegro_position shadow_vector shadow_position > "$work/dexret.jsonl"
# the same optimiser measured on dexhand's vectors, as shipped and held to dexhand's bounds
OMP_NUM_THREADS=1 "$python" "$repo/scripts/peer_dexret_limits.py" --traj "$work/traj.npy" \
    --urdf-dir "$shared/models/dex-urdf" \
    --cases allegro_vector allegro_position shadow_vector shadow_position > "$work/limited.jsonl"

for case in allegro_vector allegro_position shadow_vector shadow_position; do
    hand="${case%_*}"
    mode="${case#*_}"
    model="$shared/models/dex-urdf/${hand}_hand/${hand}_hand_right.urdf"
    # causal (frame by frame, as a stream), offline (look-ahead; time = total / frames) and
    # causal without the velocity limits
    "$dexhand" retarget --model "$model" --input "$work/traj.jsonl" --out "$work/$case.jsonl" \
        --mode "$mode" --causal --json "$work/$case.json"
    "$dexhand" retarget --model "$model" --input "$work/traj.jsonl" --out "$work/$case.offline.jsonl" \
        --mode "$mode" --json "$work/$case.offline.json"
    # the offline run's time is one whole-run figure: repeated as the peer's runs are, the
    # best of them taken as the peer's best median is
    for k in $(seq 2 "$runs"); do
        "$dexhand" retarget --model "$model" --input "$work/traj.jsonl" --out "$work/$case.offline.jsonl" \
            --mode "$mode" --json "$work/$case.offline.$k.json"
    done
    "$dexhand" retarget --model "$model" --input "$work/traj.jsonl" --out "$work/$case.free.jsonl" \
        --mode "$mode" --causal --no-velocity-limits --json "$work/$case.free.json"
done

"$python" - "$work" <<'PY'
import glob, json, sys
work = sys.argv[1]
peer = {}
for line in open(f"{work}/dexret.jsonl"):
    d = json.loads(line)
    peer[d["case"]] = d["runs"]
print("| case | dex-retargeting median / mean ms | dexhand median / p95 / mean us | ratio of medians | "
      "dex-retargeting error (optimiser / filtered output) | dexhand error (causal / offline / causal without velocity limits) | "
      "dexhand offline us per frame (total / frames), ratio to the peer's median | limit violations > 1e-6 rad "
      "(dex-retargeting / dexhand causal + offline) | jumps > 0.3 rad (dex-retargeting raw / dexhand causal + offline) | "
      "largest speed / limit (dex-retargeting output / dexhand), rad/s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for case, runs in peer.items():
    ours = json.load(open(f"{work}/{case}.json"))["figures"]
    free = json.load(open(f"{work}/{case}.free.json"))["figures"]
    off = json.load(open(f"{work}/{case}.offline.json"))["figures"]
    off_us = min([off["time_us"]["mean"]] + [
        json.load(open(f))["figures"]["time_us"]["mean"]
        for f in sorted(glob.glob(f"{work}/{case}.offline.*.json"))])
    med = min(r["time_ms_median"] for r in runs)
    mean = min(r["time_ms_mean"] for r in runs)
    r = runs[0]
    if case.endswith("position"):
        theirs = f"tip {r['tip_err_mm_mean']:.1f} / {r['out_tip_err_mm_mean']:.1f} mm"
        mine = (f"tip {ours['tip_error_mm']['mean']:.1f} / {off['tip_error_mm']['mean']:.1f} / "
                f"{free['tip_error_mm']['mean']:.1f} mm")
    else:
        theirs = (f"{r['ang_err_deg_mean']:.2f} / {r['out_ang_err_deg_mean']:.2f} deg, "
                  f"length {r['len_err_mm_mean']:.1f} / {r['out_len_err_mm_mean']:.1f} mm")
        mine = (f"{ours['vector_angle_error_deg']['mean']:.2f} / {off['vector_angle_error_deg']['mean']:.2f} / "
                f"{free['vector_angle_error_deg']['mean']:.2f} deg, length {ours['vector_length_error_mm']['mean']:.1f} / "
                f"{off['vector_length_error_mm']['mean']:.1f} / {free['vector_length_error_mm']['mean']:.1f} mm")
    t = ours["time_us"]
    print(f"| {case} | {med:.2f} / {mean:.2f} | {t['median']:.1f} / {t['p95']:.1f} / {t['mean']:.1f} | "
          f"{t['median'] / 1e3 / med:.4f} | {theirs} | {mine} | "
          f"{off_us:.1f}, {off_us / 1e3 / med:.4f} | "
          f"{r['limit_viol_gt_1e-6']} / {ours['limit_violations']} + {off['limit_violations']} | "
          f"{r['raw_jumps_gt_0.3']} / {ours['jumps_over_0_3_rad']} + {off['jumps_over_0_3_rad']} | "
          f"{r['speed_max']:.1f} / {ours['largest_speed']['speed']:.2f} of {ours['largest_speed']['limit']:.2f} |")

print()
print("Same vectors, same bounds (dex-retargeting's optimiser on dexhand's origin -> fingertip vectors; "
      "'within the bounds': each frame bounded by the joint limits and the previous solution +- the "
      "velocity limit x dt, as dexhand's causal tracker):")
print()
print("| case | dex-retargeting as shipped (raw) | dex-retargeting within the bounds | its median ms within the bounds | "
      "its speed / limit, violations > 1e-6 rad within the bounds | dexhand causal / offline / causal without velocity limits |")
print("|---|---|---|---|---|---|")
for line in open(f"{work}/limited.jsonl"):
    d = json.loads(line)
    case, shipped, limited = d["case"], d["shipped"], d["limited"]
    ours = json.load(open(f"{work}/{case}.json"))["figures"]
    free = json.load(open(f"{work}/{case}.free.json"))["figures"]
    off = json.load(open(f"{work}/{case}.offline.json"))["figures"]
    if case.endswith("position"):
        key, ourkey, unit = "tip_err_mm_mean", "tip_error_mm", "mm"
    else:
        key, ourkey, unit = "ang_err_deg_mean", "vector_angle_error_deg", "deg"
    print(f"| {case} | {shipped[key]:.2f} {unit} | {limited[key]:.2f} {unit} | {limited['time_ms_median']:.2f} | "
          f"{limited['speed_over_limit']:.3f}, {limited['limit_violations']} | "
          f"{ours[ourkey]['mean']:.2f} / {off[ourkey]['mean']:.2f} / {free[ourkey]['mean']:.2f} {unit} |")
PY
