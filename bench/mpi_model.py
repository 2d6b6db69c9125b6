#!/usr/bin/python3
"""The weak-scaling model of docs/distributed.md, fitted to bench/mpi_scaling.sh runs.

    /usr/bin/python3 bench/mpi_model.py /tmp/mpi_scaling_counter_n*_P*.json

Reads each run's JSON (coevo-market-mpi --json),
fits by non-negative least squares to the timed kernels (coevo-market-mpi --time-products)
    MatMult with A_F      a_c * nnz_per_rank (the rank's vector and ghosts fit in the cache) or
                          a_m * nnz_per_rank (they do not: every random read goes to memory)
                          + b * ghosts_per_rank + latency (P > 1)
    VecDot (a reduction)  d * rows_per_rank + latency (P > 1);   VecAXPY  e * rows_per_rank
    peak memory per rank  M0 + m1 * rows_per_rank + m2 * ghosts_per_rank
and projects them to n_F = 10^8 and 10^9 (|E| = 4 n_F) at 10^6 and 10^7 rows per rank, with the
ghost counts of the counter generator's random labels (every neighbour of a row is on another
rank with probability 1 - 1/P) and of a partitioned graph (ghosts = 10 % of the rows, assumed).
The cache regime of a run: 8 bytes x (rows + ghosts) per rank <= CACHE_BYTES (environment, default
16 MiB: on this machine 10^6 rows behave cached and 10^7 do not; session 12, docs/distributed.md).
Prints a table; the assumptions are the docstring's and docs/distributed.md's.
"""
import json
import math
import sys

import os

import numpy as np

CACHE_BYTES = float(os.environ.get("CACHE_BYTES", 16 * 2**20))


def cached(rows, ghosts):
    """True when a rank's part of x and its ghost values fit in the cache (CACHE_BYTES)."""
    return 8.0 * (rows + ghosts) <= CACHE_BYTES


def run_of(path):
    d = json.load(open(path))
    P = d["ranks"]
    n = d["instance"]["n_F"]
    k = d.get("kernels", {})
    return {
        "P": P,
        "n": n,
        "rows": n / P,
        "nnz": d["instance"]["nnz_A"] / P,
        "ghosts": max(d.get("ghost_entries_per_rank", [0])),
        "t_mv": k.get("matmult_seconds", float("nan")),
        "t_dot": k.get("dot_seconds", float("nan")),
        "t_axpy": k.get("axpy_seconds", float("nan")),
        "rss": max(d["peak_rss_bytes_per_rank"]),
        "gen": d["instance"]["seconds"],
        "setup": d["spectral"]["setup_seconds"],
        "design": d["design"]["seconds"],
        "total": d["seconds"],
        "step": d["simulation"]["seconds_per_step"],
    }


def nnls(X, y):
    """Least squares with non-negative coefficients (every active set; a handful of columns)."""
    best = None
    k = X.shape[1]
    for mask in range(1, 2**k):
        cols = [j for j in range(k) if mask >> j & 1]
        c, *_ = np.linalg.lstsq(X[:, cols], y, rcond=None)
        if np.all(c >= 0):
            full = np.zeros(k)
            full[cols] = c
            r = np.linalg.norm(X @ full - y)
            if best is None or r < best[1]:
                best = (full, r)
    return best[0] if best else np.zeros(k)


# Cluster assumptions of the projection (not measured here): per-message latency, per-reduction
# latency per tree level, and the ghost exchange at network bandwidth 10 GB/s (8 bytes per value)
# on top of the measured per-ghost packing cost.
LAT_MSG, LAT_RED, NET_PER_GHOST = 2e-6, 3e-6, 8 / 10e9


def main(paths):
    runs = sorted((run_of(p) for p in paths), key=lambda r: (r["n"], r["P"]))
    print("measured runs (bench/mpi_scaling.sh; kernels from --time-products):")
    print(" n_F       P  rows/rank  ghosts/rank  MatMult     VecDot     VecAXPY   gen      set-up   "
          "omega*   step      total    peak RSS/rank")
    for r in runs:
        print(f" {r['n']:<9d} {r['P']}  {r['rows']:<10.3g} {r['ghosts']:<12.3g}{r['t_mv']*1e3:8.2f} ms "
              f"{r['t_dot']*1e3:7.3f} ms {r['t_axpy']*1e3:7.3f} ms {r['gen']:6.1f} s {r['setup']:6.1f} s "
              f"{r['design']:6.2f} s {r['step']*1e3:7.1f} ms {r['total']:7.1f} s {r['rss']/2**20:7.0f} MiB")
    ok = [r for r in runs if not math.isnan(r["t_mv"])]
    one = [r for r in ok if r["P"] == 1]
    X = np.array([[r["nnz"] if cached(r["rows"], r["ghosts"]) else 0.0,
                   0.0 if cached(r["rows"], r["ghosts"]) else r["nnz"], r["ghosts"], 1.0 if r["P"] > 1 else 0.0]
                  for r in ok])
    a_c, a_m, b, lat = nnls(X, np.array([r["t_mv"] for r in ok]))
    n_mem = sum(not cached(r["rows"], r["ghosts"]) for r in ok)
    Xv = np.array([[r["rows"], 1.0 if r["P"] > 1 else 0.0] for r in ok])
    dot_row, dot_lat = nnls(Xv, np.array([r["t_dot"] for r in ok]))
    axpy_row = nnls(np.array([[r["rows"]] for r in ok]), np.array([r["t_axpy"] for r in ok]))[0]
    Xm = np.array([[1.0, r["rows"], r["ghosts"]] for r in ok])
    M0, m1, m2 = nnls(Xm, np.array([r["rss"] for r in ok]))
    print(f"\nfit ({len(ok)} runs, {len(one)} at P = 1, {n_mem} beyond the cache of {CACHE_BYTES / 2**20:g} MiB):")
    print(f"  MatMult = {a_c*1e9:.3g} ns (cached) or {a_m*1e9:.3g} ns (beyond the cache) * nnz/rank + {b*1e9:.3g} ns * "
          f"ghosts/rank + {lat*1e3:.3g} ms (P > 1)")
    if n_mem == 0:
        print("  (no run beyond the cache: the projections use the cached cost, an optimistic bound)")
        a_m = a_c
    print(f"  VecDot  = {dot_row*1e9:.3g} ns * rows/rank + {dot_lat*1e3:.3g} ms (P > 1);  VecAXPY = {axpy_row*1e9:.3g} ns * rows/rank")
    print(f"  peak RSS/rank = {M0/2**20:.0f} MiB + {m1:.0f} B * rows/rank + {m2:.0f} B * ghosts/rank")
    print(f"\nprojection (|E| = 4 n_F, nnz = 9 n_F, m = N = 10; cluster latencies {LAT_MSG*1e6:g} us/message, "
          f"{LAT_RED*1e6:g} us x log2 P per reduction, 10 GB/s for ghosts; a CG iteration = MatMult + 2 VecDot + "
          "4 VecAXPY; the design = 20 solves x 30 iterations; a co-evolution step = 2.3 MatMult):")
    print(" n_F     rows/rank  P      labels       ghosts/rank  MatMult    CG it.    design    100 steps  RSS/rank")
    for n in (1e8, 1e9):
        for rows in (1e6, 1e7):
            P = int(n / rows)
            for labels, ghosts, msgs in (("random", min(n - rows, 8 * rows * (1 - 1 / P)), P - 1),
                                         ("partitioned", 0.1 * rows, min(P - 1, 20))):
                a = a_c if cached(rows, ghosts) else a_m
                t_mv = a * 9 * rows + (b + NET_PER_GHOST) * ghosts + LAT_MSG * msgs
                t_cg = t_mv + 2 * (dot_row * rows + LAT_RED * math.log2(P)) + 4 * axpy_row * rows
                rss = M0 + m1 * rows + m2 * ghosts
                print(f" {n:<7.0e} {rows:<10.0e} {P:<6d} {labels:<12s} {ghosts:<12.3g}{t_mv*1e3:8.1f} ms "
                      f"{t_cg*1e3:7.1f} ms {600*t_cg:7.1f} s {100*2.3*t_mv:8.1f} s  {rss/2**30:6.1f} GiB")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
