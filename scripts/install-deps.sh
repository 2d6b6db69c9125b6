#!/usr/bin/env bash
# Installs every Debian package coevo needs to build, test, benchmark and plot.
# Idempotent and non-interactive; works as root or through sudo.
#   bash scripts/install-deps.sh            # build + test dependencies, plotting, peer solvers
#   COEVO_DEPS_MINIMAL=1 bash scripts/install-deps.sh   # only what the library and tests need
set -euo pipefail

core=(cmake g++ make pkg-config ca-certificates
      libeigen3-dev libsuitesparse-dev coinor-libipopt-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      nlohmann-json3-dev libcli11-dev libmuparser-dev libspectra-dev
      python3-dev pybind11-dev python3-numpy python3-scipy python3-matplotlib python3-pytest)
# jupyter-nbconvert + python3-ipykernel: the notebook test executes examples/python/coevo_demo.ipynb
# (without them it runs the script form only)
extra=(gnuplot-nox coinor-csdp sdpa dsdp clang libclang-rt-14-dev jupyter-nbconvert python3-ipykernel
       petsc-dev slepc-dev libopenmpi-dev openmpi-bin)  # COEVO_WITH_PETSC (coevo::petsc)

pkgs=("${core[@]}")
if [ "${COEVO_DEPS_MINIMAL:-0}" != "1" ]; then pkgs+=("${extra[@]}"); fi

if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
  echo "install-deps.sh: run as root or install sudo" >&2; exit 1; fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps.sh: all ${#pkgs[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps.sh: done"
