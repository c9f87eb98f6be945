#!/usr/bin/env bash
# Same-run speed comparison of dexhand's IK against Orocos KDL's tree IK on the official
# Shadow Hand and the same seeded problems (the harness in shared/peers/kdl_bench).
#
#   scripts/compare-kdl.sh [ROUNDS]        # default 3 rounds; writes out/kdl-compare.json
#   STEP_CONTROL=thesis scripts/compare-kdl.sh   # dexhand's solves with the fixed clamps
#   DEX=/path/to/dexhand scripts/compare-kdl.sh 5  # a prebuilt binary, no cargo build
#
# Needs the shared folder beside the checkout (or $DEXHAND_SHARED) and Debian's
# liborocos-kdl-dev (installed here with apt-get when run as root). Each round measures
# KDL's step and dexhand's steps back to back, so the ratios share the machine's state;
# the figures reported are medians over rounds, with the per-round ratios (median and range)
# and each side's fastest round over the other's (best/best) beside them. Whole solves run
# single-threaded on both, in 10 chunks of 100 problems with KDL and dexhand interleaved
# chunk by chunk (the host's speed changes within a run). Per method it reports the converged
# share, the median, 95th-percentile and mean iteration counts, the median and mean solve
# times, and both ratios to KDL's (median over median, mean over mean) from the same run.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
STEP_CONTROL=${STEP_CONTROL:-adaptive}
SHARED=${DEXHAND_SHARED:-../shared}
HARNESS="$SHARED/peers/kdl_bench"
MODEL="$SHARED/models/shadow_hand_dh.toml"
[ -d "$HARNESS" ] || { echo "no KDL harness at $HARNESS (set DEXHAND_SHARED)" >&2; exit 2; }
if ! dpkg -s liborocos-kdl-dev >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liborocos-kdl-dev pkg-config >/dev/null
  else
    echo "install liborocos-kdl-dev first" >&2; exit 2
  fi
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$HARNESS" "$work/kdl" && chmod -R u+w "$work/kdl"
make -s -C "$work/kdl" >/dev/null
# DEX=PATH runs a prebuilt dexhand binary instead (to alternate two builds in one session)
if [ -z "${DEX:-}" ]; then
  cargo build --release -q
  DEX=target/release/dexhand
fi
$DEX problems --count 1000 --seed 1 --out "$work/problems.jsonl"
for r in $(seq "$ROUNDS"); do
  echo "round $r/$ROUNDS" >&2
  "$work/kdl/kdl_bench" --step-bench 1000 --model "$MODEL" > "$work/kdl_step_$r.json" 2>/dev/null
  # 200 problems x their first 5 iterations from mid-range: 1000 steps, each timed alone, as
  # KDL's 1000 configurations after its warm-up (one problem's 5 steps timed a cold solver)
  $DEX bench ik --problems 200 --methods dls,sdls,reduced-sdls,pinv,transpose --json > "$work/dex_step_$r.json"
done
# whole solves in 10 interleaved chunks of the problems (KDL's chunk, then dexhand's on the
# same problems), so that both see the same machine state chunk by chunk; the means are over
# all problems, and the per-chunk ratios show the spread
split -l 100 -d -a 2 "$work/problems.jsonl" "$work/chunk_"
: > "$work/kdl_solve.jsonl"
for m in sdls reduced-sdls dls; do : > "$work/dex_solve_$m.jsonl"; done
for c in "$work"/chunk_*; do
  "$work/kdl/kdl_bench" --solve "$c" --model "$MODEL" 2>/dev/null | tee "$c.kdl" >> "$work/kdl_solve.jsonl"
  for m in sdls reduced-sdls dls; do
    RAYON_NUM_THREADS=1 $DEX ik --batch "$c" --method "$m" --step-control "$STEP_CONTROL" --out "$c.$m" 2>/dev/null
    cat "$c.$m" >> "$work/dex_solve_$m.jsonl"
  done
done
mkdir -p out
python3 - "$work" "$ROUNDS" "$STEP_CONTROL" <<'PY'
import glob, json, math, statistics, sys
work, rounds, step_control = sys.argv[1], int(sys.argv[2]), sys.argv[3]
kdl_step = statistics.median(json.load(open(f"{work}/kdl_step_{r}.json"))["step_us_median"] for r in range(1, rounds + 1))
methods = ["dls", "sdls", "reduced-sdls", "pinv", "transpose"]
step = {m: statistics.median(json.load(open(f"{work}/dex_step_{r}.json"))["step_us"][m] for r in range(1, rounds + 1)) for m in methods}
# the reduced method's step with no damped value (the issue's "reduced step with no damped value")
undamped = [json.load(open(f"{work}/dex_step_{r}.json"))["step_undamped_us"]["reduced-sdls"]["median"] for r in range(1, rounds + 1)]
undamped = statistics.median(u for u in undamped if u is not None) if any(u is not None for u in undamped) else None
def rank(v, q):
    # nearest rank, as dexhand's percentiles
    v = sorted(v)
    return v[min(max(math.ceil(q * len(v)), 1), len(v)) - 1]
def solves(path):
    rows = [json.loads(l) for l in open(path)]
    ok = [r for r in rows if r["status"] == "converged" and r.get("limits_ok", False)]
    t = [r["time_us"] for r in rows]
    its = [r["iterations"] for r in rows]
    return {"n": len(rows), "success_rate": len(ok) / len(rows), "mean_us": sum(t) / len(t), "median_us": statistics.median(t),
            "median_iterations": rank(its, 0.5), "p95_iterations": rank(its, 0.95), "mean_iterations": sum(its) / len(its)}
kdl = solves(f"{work}/kdl_solve.jsonl")
dex = {m: solves(f"{work}/dex_solve_{m}.jsonl") for m in ["sdls", "reduced-sdls", "dls"]}
chunks = sorted(glob.glob(f"{work}/chunk_??"))
for m in dex:
    dex[m]["mean_ratio_per_chunk"] = sorted(solves(f"{c}.{m}")["mean_us"] / solves(f"{c}.kdl")["mean_us"] for c in chunks)
# paired ratios: each round's dexhand step over the same round's KDL step
paired = {m: sorted(json.load(open(f"{work}/dex_step_{r}.json"))["step_us"][m] / json.load(open(f"{work}/kdl_step_{r}.json"))["step_us_median"]
                    for r in range(1, rounds + 1)) for m in methods}
kdl_best = min(json.load(open(f"{work}/kdl_step_{r}.json"))["step_us_median"] for r in range(1, rounds + 1))
best = {m: min(json.load(open(f"{work}/dex_step_{r}.json"))["step_us"][m] for r in range(1, rounds + 1)) / kdl_best for m in methods}
out = {"kdl_step_us": kdl_step, "step_us": step, "step_ratio_to_kdl": {m: step[m] / kdl_step for m in methods},
       "reduced_sdls_undamped_step_us": undamped,
       "reduced_sdls_undamped_step_ratio_to_kdl": None if undamped is None else undamped / kdl_step,
       "step_ratio_per_round": paired,
       # each side's fastest round over the other's fastest: the least noise-affected reading of
       # what each code can do, and the harsher one when KDL alone has a fast round
       "step_ratio_best_to_best": best,
       "step_ratio_per_round_median": {m: statistics.median(v) for m, v in paired.items()},
       "kdl_solve": kdl, "solve": dex, "mean_solve_ratio_to_kdl": {m: dex[m]["mean_us"] / kdl["mean_us"] for m in dex},
       "median_solve_ratio_to_kdl": {m: dex[m]["median_us"] / kdl["median_us"] for m in dex},
       "step_control": step_control, "rounds": rounds}
json.dump(out, open("out/kdl-compare.json", "w"), indent=2)
print(f"KDL step (5 tip Jacobians + SVD + damped solve): {kdl_step:.1f} us (median of {rounds} rounds)")
for m in methods:
    pr = paired[m]
    print(f"  dexhand {m:<14} step (FK + Jacobian + solve) {step[m]:7.2f} us = {step[m] / kdl_step:.3f} x KDL"
          f"  (per round: median {statistics.median(pr):.3f}, {pr[0]:.3f}-{pr[-1]:.3f}; best/best {best[m]:.3f})")
if undamped is not None:
    print(f"  dexhand reduced-sdls   step with no damped value       {undamped:7.2f} us = {undamped / kdl_step:.3f} x KDL")
print(f"Whole solves ({len(chunks) * 100} problems, one thread; dexhand with the {step_control} step control):")
print(f"  {'':<22} {'converged':>9} {'iterations median / p95 / mean':>31} {'median us':>10} {'mean us':>9} {'median/KDL':>11} {'mean/KDL':>9}")
def row(name, d):
    print(f"  {name:<22} {100 * d['success_rate']:8.1f}% {d['median_iterations']:>13} / {d['p95_iterations']:>4} / {d['mean_iterations']:>6.1f}"
          f" {d['median_us']:10.0f} {d['mean_us']:9.0f} {d['median_us'] / kdl['median_us']:11.3f} {d['mean_us'] / kdl['mean_us']:9.3f}")
row("KDL wdls", kdl)
for m, d in dex.items():
    row(f"dexhand {m}", d)
for m, d in dex.items():
    pc = d["mean_ratio_per_chunk"]
    print(f"  dexhand {m:<14} mean / KDL per chunk of 100: median {statistics.median(pc):.3f}, {pc[0]:.3f}-{pc[-1]:.3f}")
print("written: out/kdl-compare.json")
PY
