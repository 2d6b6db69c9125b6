#!/bin/sh
# Times CSDP, SDPA and DSDP on the SDPA files written by `lmi_design` (by hand, never in CI), one
# thread each, wall and user CPU seconds (the machine is shared: compare CPU seconds):
#   build/bench/lmi_design 20 /tmp/lmi_bench && sh bench/lmi_peers.sh /tmp/lmi_bench [timeout_s]
dir=${1:-/tmp/lmi_bench}
limit=${2:-600}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
cd "$dir" || exit 1  # dsdp5 writes results-dsdp-5.8 into the working directory
for f in *.dat-s; do
  for solver in csdp sdpa dsdp5; do
    command -v "$solver" > /dev/null 2>&1 || continue
    case "$solver" in
      csdp) cmd="csdp $f $f.csdp.sol" ;;
      sdpa) cmd="sdpa -ds $f -o $f.sdpa.out" ;;
      dsdp5) cmd="dsdp5 $f" ;;
    esac
    /usr/bin/time -f "%x %e %U" -o "$f.$solver.time" timeout "$limit" $cmd > "$f.$solver.log" 2>&1
    # GNU time writes "Command exited with non-zero status" first when the solver fails
    set -- $(tail -n 1 "$f.$solver.time")
    rc=$1 wall=$2 user=$3
    echo "{\"file\": \"$(basename "$f")\", \"solver\": \"$solver\", \"exit\": $rc, \"wall_s\": $wall, \"cpu_s\": $user, \"load\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"}"
  done
done
