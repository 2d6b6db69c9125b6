#!/usr/bin/env bash
# Installs the dependencies, builds coevo and runs the main job (the README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target coevo-market   # only what the demo needs (the tests: scripts/test.sh)
./build/examples/coevo-market --out out/demo "$@"
