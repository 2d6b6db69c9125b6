#!/usr/bin/env bash
# Before/after comparison of two coevo-sdp binaries on every SDPLIB file of a directory (issue 16,
# "same iterates"): per problem the status, iteration count, primal and dual objective of each
# binary, the relative differences of the objectives (|a - b| / max(1, |a|)), and the wall time of
# each run (both binaries run in this one session, alternating, each problem REPEAT times; the
# smallest time is kept). Prints a markdown table, then a verdict line: same statuses, iterations
# within +-1, objectives within 1e-10 relative; and the geometric mean of the time ratios after/before.
#
# usage: bench/compare_iterates.sh BEFORE_BINARY AFTER_BINARY [SDPLIB_DIR] [REPEAT]
#   defaults: SDPLIB_DIR = ../shared/sdplib (relative to the repository root), REPEAT = 1
# Single-threaded (OMP/OPENBLAS_NUM_THREADS=1). Exit status 1 when the verdict fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 2 ] || { sed -n '2,12p' "$0" >&2; exit 2; }
before="$(realpath "$1")"
after="$(realpath "$2")"
dir="$(realpath "${3:-$root/../shared/sdplib}")"
repeat="${4:-1}"
for b in "$before" "$after"; do [ -x "$b" ] || { echo "missing $b" >&2; exit 2; }; done
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

python3 - "$before" "$after" "$dir" "$repeat" <<'PY'
import glob, json, math, os, subprocess, sys, time
before, after, d, repeat = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def run(binary, f):
    t = time.perf_counter()
    p = subprocess.run([binary, "--json", f], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    t = time.perf_counter() - t
    try:
        return t, json.loads(p.stdout.strip().splitlines()[-1])
    except Exception:
        return t, {"status": "error", "iterations": -1, "primal_objective": float("nan"), "dual_objective": float("nan")}

def rel(a, b):
    if a == b: return 0.0
    if not (math.isfinite(a) and math.isfinite(b)): return float("inf")
    return abs(a - b) / max(1.0, abs(a))

files = sorted(glob.glob(os.path.join(d, "*.dat-s")))
print("| problem | status before | status after | it before | it after | pobj before | pobj after | rel diff pobj | rel diff dobj | time before (s) | time after (s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
ok, ratios = True, []
for f in files:
    name = os.path.basename(f)[:-len(".dat-s")]
    tb = ta = float("inf")
    for _ in range(repeat):
        t, jb = run(before, f); tb = min(tb, t)
        t, ja = run(after, f); ta = min(ta, t)
    dp = rel(jb["primal_objective"], ja["primal_objective"])
    dd = rel(jb["dual_objective"], ja["dual_objective"])
    same = jb["status"] == ja["status"] and abs(jb["iterations"] - ja["iterations"]) <= 1 and dp <= 1e-10 and dd <= 1e-10
    ok = ok and same
    ratios.append(ta / tb)
    print(f"| {name} | {jb['status']} | {ja['status']} | {jb['iterations']} | {ja['iterations']} | "
          f"{jb['primal_objective']:.10g} | {ja['primal_objective']:.10g} | {dp:.1e} | {dd:.1e} | {tb:.3f} | {ta:.3f} |"
          + ("" if same else " **differs**"))
g = math.exp(sum(math.log(r) for r in ratios) / len(ratios)) if ratios else float("nan")
print()
print(f"verdict: {'same iterates' if ok else 'DIFFERENT'} on {len(files)} problems "
      f"(statuses equal, iterations within +-1, objectives within 1e-10 relative); "
      f"geometric mean time after/before = {g:.3f}")
sys.exit(0 if ok else 1)
PY
