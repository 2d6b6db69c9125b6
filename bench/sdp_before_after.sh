#!/usr/bin/env bash
# Issue 16 goal "same iterates", before/after in ONE run: the coevo-sdp binary of the commit before
# the binary128 re-solve became Ipm<binary128> (f0a9c6b, the last one with
# src/sdp/quad_precision.cpp) against this tree's, on every SDPLIB file of ../shared/sdplib and on
# the SDPs of the SDP reliability tests (written by tests/unit/reliability with
# COEVO_RELIABILITY_DUMP), plus any further directories of .dat-s files given. Per problem: status,
# iteration count and both objectives of each binary, and the relative differences
# |a - b| / max(1, |a|); then a verdict line (same statuses, iterations within +-1, objectives
# within 1e-10 relative) and the geometric mean of the time ratios after/before.
#
# usage: bench/sdp_before_after.sh [BEFORE_BINARY [AFTER_BINARY [DIR ...]]]
#   BEFORE_BINARY: default $TMPDIR/coevo_sdp_before/build/examples/coevo-sdp, built from
#     `git archive f0a9c6b` there (Release, target coevo-sdp only) when it does not exist yet;
#   AFTER_BINARY: default build/examples/coevo-sdp (build it first);
#   DIR: extra directories of .dat-s files (e.g. SDPs written by coevo-design or bench/lmi_design).
# AFTER_FLAGS: extra coevo-sdp flags for the after binary only, e.g.
#   AFTER_FLAGS="--facial-reduction off --no-self-dual-embedding" isolates the refactor from the
#   fallbacks issue 17 added after f0a9c6b (facial reduction, the self-dual embedding).
# Single-threaded; each problem is run once per binary, alternating. Exit status 1 when the verdict
# fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
commit=f0a9c6b
scratch="${TMPDIR:-/tmp}/coevo_sdp_before"
before="${1:-$scratch/build/examples/coevo-sdp}"
after="${2:-$root/build/examples/coevo-sdp}"
shift $(( $# > 2 ? 2 : $# ))
if [ ! -x "$before" ] && [ $# -eq 0 ] && [ "$before" = "$scratch/build/examples/coevo-sdp" ]; then
  echo "building coevo-sdp at $commit in $scratch (once)" >&2
  mkdir -p "$scratch"
  git -C "$root" archive "$commit" | tar -x -C "$scratch"
  cmake -S "$scratch" -B "$scratch/build" -DCMAKE_BUILD_TYPE=Release -DCOEVO_BUILD_TESTS=OFF \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >/dev/null
  cmake --build "$scratch/build" -j2 --target coevo-sdp >/dev/null
fi
for b in "$before" "$after"; do [ -x "$b" ] || { echo "missing $b" >&2; exit 2; }; done
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

# The reliability tests' SDPs (planted pairs, bad scaling, near-infeasible, ...), written by the
# test binary of this tree (the same data for both binaries).
dump="$(mktemp -d)"
trap 'rm -rf "$dump"' EXIT
rel="$root/build/tests/unit/reliability/coevo_reliability_tests"
if [ -x "$rel" ]; then
  COEVO_RELIABILITY_DUMP="$dump" "$rel" >/dev/null 2>&1 || true
else
  echo "note: $rel not built, the reliability SDPs are skipped" >&2
fi

AFTER_FLAGS="${AFTER_FLAGS:-}" python3 - "$before" "$after" "sdplib=$root/../shared/sdplib" "reliability=$dump" "$@" <<'PY'
import glob, json, math, os, subprocess, sys, time
before, after, dirs = sys.argv[1], sys.argv[2], sys.argv[3:]

after_flags = os.environ.get("AFTER_FLAGS", "").split()

def run(binary, f, flags=()):
    t = time.perf_counter()
    p = subprocess.run([binary, "--json", *flags, f], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    t = time.perf_counter() - t
    try:
        return t, json.loads(p.stdout.strip().splitlines()[-1])
    except Exception:
        return t, {"status": "error", "iterations": -1, "primal_objective": float("nan"), "dual_objective": float("nan")}

def rel(a, b):
    if a == b: return 0.0
    if not (math.isfinite(a) and math.isfinite(b)): return float("inf")
    return abs(a - b) / max(1.0, abs(a))

files = []
for d in dirs:
    label, _, path = d.rpartition("=") if "=" in d else (None, None, d)
    label = label or os.path.basename(os.path.realpath(path))
    files += [(label, f) for f in sorted(glob.glob(os.path.join(path, "*.dat-s")))]
print("| set | problem | status before | status after | it before | it after | pobj before | pobj after | rel diff pobj | rel diff dobj | time before (s) | time after (s) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
ok, ratios, bad = True, [], []
for setname, f in files:
    name = os.path.basename(f)[:-len(".dat-s")]
    tb, jb = run(before, f)
    ta, ja = run(after, f, after_flags)
    dp = rel(jb["primal_objective"], ja["primal_objective"])
    dd = rel(jb["dual_objective"], ja["dual_objective"])
    same = jb["status"] == ja["status"] and abs(jb["iterations"] - ja["iterations"]) <= 1 and dp <= 1e-10 and dd <= 1e-10
    ok = ok and same
    if not same: bad.append(name)
    if tb > 0: ratios.append(ta / tb)
    print(f"| {setname} | {name} | {jb['status']} | {ja['status']} | {jb['iterations']} | {ja['iterations']} | "
          f"{jb['primal_objective']:.12g} | {ja['primal_objective']:.12g} | {dp:.1e} | {dd:.1e} | {tb:.3f} | {ta:.3f} |"
          + ("" if same else " **differs**"))
g = math.exp(sum(math.log(r) for r in ratios) / len(ratios)) if ratios else float("nan")
print()
print(f"verdict: {'same iterates' if ok else 'DIFFERENT on ' + ', '.join(bad)} ({len(files)} problems: "
      f"statuses equal, iterations within +-1, objectives within 1e-10 relative); "
      f"geometric mean time after/before = {g:.3f}")
sys.exit(0 if ok else 1)
PY
