#!/usr/bin/env bash
# Fuzzes the file readers with libFuzzer (docs/fuzzing.md).
#   bash scripts/fuzz.sh                          # every target, 600 s each, one after the other
#   bash scripts/fuzz.sh --time 60 --target sdpa  # one target (sdpa | instance | edge_list | gnep | problem | solution)
#   bash scripts/fuzz.sh --no-build ...           # reuse build-fuzz as it is
# Configures build-fuzz/ with clang and -DCOEVO_BUILD_FUZZERS=ON (ASan + UBSan + libFuzzer),
# builds fuzz_<target>, and runs it on a working copy of tests/fuzz/corpus/<target> and
# tests/fuzz/regressions/<target> under $FUZZ_WORK (default /tmp/coevo-fuzz: outside the source
# tree, so the tracked seed corpus never changes). Prints per target the executions, exec/s, the
# final corpus size and the findings (crash-/timeout-/oom-/leak- files in $FUZZ_WORK/<target>/artifacts).
# A finding: minimise it (fuzz_<target> -minimize_crash=1 FILE), fix the reader, and commit the
# input to tests/fuzz/regressions/<target>/ (replayed by ctest: fuzz.replay.<target>).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
time_s=600
targets="sdpa instance edge_list gnep problem solution"
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s=$2; shift 2 ;;
    --target) targets=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for t in $targets; do
  case "$t" in sdpa|instance|edge_list|gnep|problem|solution) ;; *) echo "fuzz.sh: unknown target '$t' (sdpa, instance, edge_list, gnep, problem, solution)" >&2; exit 2 ;; esac
done
bdir=${FUZZ_BUILD_DIR:-$src/build-fuzz}
work=${FUZZ_WORK:-/tmp/coevo-fuzz}
jobs=${JOBS:-2}

if [ "$build" = 1 ]; then
  cmake -S . -B "$bdir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only" \
    -DCMAKE_CXX_COMPILER="${CXX_FUZZ:-clang++}" -DCMAKE_C_COMPILER="${CC_FUZZ:-clang}" \
    -DCOEVO_BUILD_FUZZERS=ON -DCOEVO_BUILD_TESTS=ON -DCOEVO_BUILD_EXAMPLES=OFF -DCOEVO_INSTALL=OFF -DCOEVO_WERROR=OFF \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache >/dev/null
  for t in $targets; do nice -n 10 cmake --build "$bdir" -j "$jobs" --target "fuzz_$t"; done
fi

summary=()
for t in $targets; do
  exe="$bdir/tests/fuzz/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz.sh: $exe not built" >&2; exit 1; }
  dir="$work/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -n "$src/tests/fuzz/corpus/$t"/* "$dir/corpus/" 2>/dev/null || true
  find "$src/tests/fuzz/regressions/$t" -type f ! -name '.*' -exec cp -n {} "$dir/corpus/" \;
  before=$(find "$dir/artifacts" -type f | wc -l)
  echo "== fuzz_$t for ${time_s} s (corpus $dir/corpus, log $dir/fuzz-0.log)"
  start=$(date +%s)
  # -jobs=1: one worker process, its output in fuzz-0.log; it stops at the first finding.
  (cd "$dir" && nice -n 10 "$exe" -jobs=1 -max_total_time="$time_s" -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$dir/artifacts/" "$dir/corpus") || true
  secs=$(( $(date +%s) - start ))
  log="$dir/fuzz-0.log"
  runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1 || true)
  [ -n "$runs" ] || runs=$(grep -Eo '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  rate=$(grep -Eo 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1 || true)
  # libFuzzer's own corpus count (the directory also keeps inputs that were later reduced)
  size=$(grep -Eo 'DONE +cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1 || true)
  [ -n "$size" ] || size=$(find "$dir/corpus" -type f | wc -l)
  found=$(( $(find "$dir/artifacts" -type f | wc -l) - before ))
  summary+=("$(printf '%-10s %6ss %12s %8s %8s %9s' "$t" "$secs" "${runs:-?}" "${rate:-?}" "$size" "$found")")
  if [ "$found" -gt 0 ]; then
    echo "fuzz.sh: fuzz_$t found $found input(s) in $dir/artifacts:"; ls -1t "$dir/artifacts" | head -n "$found"
  fi
done
echo
printf '%-10s %7s %12s %8s %8s %9s\n' target time executions exec/s corpus findings
printf '%s\n' "${summary[@]}"
