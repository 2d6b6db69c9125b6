#!/usr/bin/env bash
# P = 1 vs P = 2 (and more) on the same instance with coevo-market-mpi (docs/distributed.md):
# wall time, the design's set-up (SLEPc) and solve, the co-evolution per step, peak RSS per rank.
#   bash bench/mpi_scaling.sh BUILD_DIR [n_F] [|E|] [ranks...]
# e.g. bash bench/mpi_scaling.sh build 1000000 4000000 1 2
# Needs COEVO_WITH_PETSC=ON. Prints one line per P (and keeps the JSON in $OUT, default /tmp).
# GENERATOR=counter (default; each rank draws its own rows) or stream (every rank replays the
# one-process stream); STEPS (default 100) co-evolution steps, TOL (default 1e-9) their stop test.
set -euo pipefail
build=${1:?build directory}
n=${2:-1000000}
e=${3:-$((4 * n))}
shift $(( $# < 3 ? $# : 3 )) || true
ranks=("$@")
[ ${#ranks[@]} -eq 0 ] && ranks=(1 2)
out=${OUT:-/tmp}
gen=${GENERATOR:-counter}
steps=${STEPS:-100}
tol=${TOL:-1e-9}
tool="$build/examples/coevo-market-mpi"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for P in "${ranks[@]}"; do
  json="$out/mpi_scaling_${gen}_n${n}_P${P}.json"
  /usr/bin/time -v mpiexec -n "$P" --oversubscribe --bind-to none "$tool" --followers "$n" --edges "$e" \
      --firms 10 --influencers 10 --rho 0.8 --generator "$gen" --max-steps "$steps" --tol "$tol" --time-products 50 --json --quiet \
      -log_view :"$json.log" > "$json" 2> "$json.time" || [ $? -eq 2 ]  # 2: not converged in STEPS
  python3 - "$json" "$P" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); P = sys.argv[2]
s = d["simulation"]
print(f"P={P} n_F={d['instance']['n_F']} {d['instance']['generator']} generation {d['instance']['seconds']:.2f} s, design set-up "
      f"{d['spectral']['setup_seconds']:.2f} s (SLEPc {d['spectral']['eps_seconds']:.2f} s), omega*(0.8) "
      f"{d['design']['seconds']:.3f} s ({d['design']['cg_iterations']} CG it.), co-evolution {s['steps']} steps "
      f"{s['seconds_per_step']*1e3:.1f} ms/step, total {d['seconds']:.1f} s, peak RSS/rank "
      f"{[round(x / 2**20) for x in d['peak_rss_bytes_per_rank']]} MiB, omega_cert {d['design']['omega_certified']}")
PY
done
