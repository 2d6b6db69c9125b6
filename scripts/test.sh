#!/usr/bin/env bash
# Builds coevo with its tests and runs the whole ctest suite (the README's second command).
#   bash scripts/test.sh                 # build/ in Release, every test except the long `slow` variants
#   bash scripts/test.sh --all           # also the `slow` tests (minutes: full SDP designs at n_F = 50)
#   BUILD_DIR=b CTEST_ARGS="-L unit" bash scripts/test.sh
# ccache is used when installed (a rerun recompiles only what changed), unless the caller chose a
# launcher (CMAKE_ARGS=-DCMAKE_CXX_COMPILER_LAUNCHER=..., or the CMAKE_CXX_COMPILER_LAUNCHER
# environment variable) or set COEVO_CCACHE=0. It is never required.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
launcher=()
case "${CMAKE_ARGS:-}" in
  *CMAKE_CXX_COMPILER_LAUNCHER*) ;;
  *)
    if [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && [ "${COEVO_CCACHE:-1}" != 0 ] && command -v ccache > /dev/null 2>&1; then
      launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    fi
    ;;
esac
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" -DCOEVO_BUILD_TESTS=ON ${launcher[@]+"${launcher[@]}"} ${CMAKE_ARGS:-}
cmake --build "$build" -j "$jobs"
default_args="-LE slow"
if [ "${1:-}" = "--all" ]; then default_args=""; fi
# shellcheck disable=SC2086
ctest --test-dir "$build" --output-on-failure -j "$jobs" ${CTEST_ARGS:-$default_args}
