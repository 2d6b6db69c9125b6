#!/usr/bin/env bash
# coevo-market --generator counter (one process) and coevo-market-mpi --generator counter on
# P ranks build the same instance: tau bit for bit, the spectral radius of A_F to 1e-9 (Lanczos
# vs SLEPc) and h(0.8) of the exact design (every entry of A_F and B_F counts) to the 6 digits
# coevo-market prints. The matrices themselves are compared entry by entry in
# counter_generator_test.cpp.
#   counter_tools_test.sh COEVO_MARKET COEVO_MARKET_MPI MPIEXEC P
set -euo pipefail
one=$1 mpi=$2 mpiexec=$3 P=$4
args=(--generator counter --followers 2000 --edges 8000 --influencers 6 --firms 5 --seed 9 --rho 0.8 --no-simulate
      --json --quiet)
a=$("$one" "${args[@]}" --methods exact)
b=$("$mpiexec" -n "$P" --oversubscribe --bind-to none "$mpi" "${args[@]}")
python3 - "$a" "$b" <<'PY'
import json, re, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
tau_a, tau_b = a["instance"]["tau"], b["instance"]["tau"]
h_a = float(re.search(r"h = ([0-9.eE+-]+)", a["certificates"][0]["message"]).group(1))
h_b = b["design"]["h"]
sr_a, sr_b = a["instance"]["spectral_radius_A"], b["spectral"]["spectral_radius"]
print(f"tau {tau_a!r} vs {tau_b!r}; spectral radius {sr_a!r} vs {sr_b!r}; h {h_a!r} (6 digits) vs {h_b!r}")
assert tau_a == tau_b, "tau differs"
assert abs(sr_a - sr_b) <= 1e-9 * abs(sr_b), "spectral radius differs"
assert abs(h_a - h_b) <= 5e-6 * abs(h_b), "h differs"
PY
