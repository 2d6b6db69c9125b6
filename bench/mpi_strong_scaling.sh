#!/usr/bin/env bash
# Strong scaling P = 1 -> P = 2 on one instance (issue 18 goal: >= 1.6x on the exact design;
# docs/distributed.md). Generates the instance once (counter generator, P = 2, written with
# coevo-market-mpi --save-instance: PETSc binary + exact text header), then, REPEATS times and
# interleaved (P=1 design, P=2 design, P=1 steps, P=2 steps), loads it and times
#   design: the exact design's set-up (symmetry, Gershgorin, Lanczos extreme eigenvalues, theta_hat) and one
#           omega*(rho) with its frequency-bound certificate (--no-simulate), and
#   steps:  STEPS co-evolution steps at omega = 1 (no design),
# each as reported by the tool (the loading is not counted). Prints each run, then the medians
# and the ratio P1 / P2, with the peak resident memory of each rank.
#   bash bench/mpi_strong_scaling.sh N [BUILD_DIR]       # |E| = 4 N, N = m = 10
#   REPEATS=3 STEPS=100 RHO=0.8 PARTITION=none WORK=/tmp/coevo_strong bash bench/mpi_strong_scaling.sh 1000000
# Run it on a quiet machine (two free cores): with other jobs on the cores the P = 2 ranks wait
# for each other at every reduction and the ratio measures the load, not the code.
set -euo pipefail
n=${1:?number of followers N}
build=${2:-build}
repeats=${REPEATS:-3}
steps=${STEPS:-100}
rho=${RHO:-0.8}
partition=${PARTITION:-none}
work=${WORK:-/tmp/coevo_strong_n$n}
tool="$build/examples/coevo-market-mpi"
[ -x "$tool" ] || { echo "mpi_strong_scaling.sh: $tool not found (build target coevo-market-mpi)" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
prefix="$work/instance"
run() {  # run P NAME ARGS...: one tool run, JSON in $work/NAME.json
  local P=$1 name=$2
  shift 2
  mpiexec -n "$P" --oversubscribe --bind-to none "$tool" --load-instance "$prefix" --partition "$partition" --json --quiet "$@" \
      > "$work/$name.json" 2> "$work/$name.err" || [ $? -eq 2 ]  # 2: not converged within the steps
}
if [ ! -f "$prefix.market" ]; then
  echo "== generating n_F = $n, |E| = $((4 * n)) (counter generator, P = 2) into $prefix"
  mpiexec -n 2 --oversubscribe --bind-to none "$tool" --followers "$n" --edges $((4 * n)) --firms 10 --influencers 10 \
      --generator counter --no-simulate --save-instance "$prefix" --json --quiet > "$work/generate.json"
fi
for ((k = 1; k <= repeats; ++k)); do
  for P in 1 2; do run "$P" "design_P${P}_$k" --rho "$rho" --no-simulate; done
  for P in 1 2; do run "$P" "steps_P${P}_$k" --omega 1 --max-steps "$steps" --tol 1e-300; done
  echo "== repeat $k of $repeats done"
done
python3 - "$work" "$repeats" "$n" "$steps" <<'PY'
import json, statistics, sys
work, repeats, n, steps = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
def load(name): return json.load(open(f"{work}/{name}.json"))
res = {}
for kind in ("design", "steps"):
    for P in (1, 2):
        t, rss = [], []
        for k in range(1, repeats + 1):
            d = load(f"{kind}_P{P}_{k}")
            if kind == "design":
                sec = d["spectral"]["setup_seconds"] + d["design"]["seconds"]
                extra = (f"set-up {d['spectral']['setup_seconds']:.2f} s + omega* {d['design']['seconds']:.2f} s, "
                         f"omega {d['design']['omega']:.12g}, h {d['design']['h']:.15g}")
            else:
                s = d["simulation"]
                sec = s["seconds"]
                extra = f"{s['steps']} steps, {1e3 * s['seconds_per_step']:.1f} ms/step"
            t.append(sec)
            rss.append([round(x / 2**20) for x in d["peak_rss_bytes_per_rank"]])
            print(f"{kind} P={P} run {k}: {sec:.3f} s ({extra}), peak RSS/rank {rss[-1]} MiB")
        res[(kind, P)] = (statistics.median(t), max(max(r) for r in rss))
print(f"n_F = {n}, {steps} steps, medians of {repeats}:")
for kind in ("design", "steps"):
    (t1, m1), (t2, m2) = res[(kind, 1)], res[(kind, 2)]
    print(f"  {kind:6s}  P=1 {t1:8.3f} s ({m1} MiB/rank)   P=2 {t2:8.3f} s ({m2} MiB/rank)   P1/P2 = {t1 / t2:.2f}x")
PY
