#!/usr/bin/python3
"""The weak-scaling model of docs/distributed.md, fitted to bench/mpi_scaling.sh runs.

    /usr/bin/python3 bench/mpi_model.py /tmp/mpi_scaling_counter_n*_P*.json

Reads each run's JSON (coevo-market-mpi --json) and its PETSc -log_view file (JSON path + .log),
fits by least squares
    time per MatMult      t_mv  = a * nnz_per_rank + b * ghosts_per_rank        (a, b >= 0)
    time per CG iteration t_cg  = t_mv + c * rows_per_rank + d * reductions      (per column)
    peak memory per rank  M     = M0 + m1 * rows_per_rank + m2 * ghosts_per_rank
and projects them to n_F = 10^8 and 10^9 (|E| = 4 n_F) at 10^6 and 10^7 rows per rank, with the
ghost counts of the counter generator's random labels (every neighbour of a row is on another
rank with probability 1 - 1/P) and of a partitioned graph (ghosts = 10 % of the rows, assumed).
Prints a table; the assumptions are the docstring's and docs/distributed.md's.
"""
import json
import math
import re
import sys

import numpy as np


def log_events(path):
    ev = {}
    try:
        for line in open(path):
            m = re.match(r"^(\w+)\s+(\d+)\s+[\d.]+\s+([\d.e+-]+)\s", line)
            if m:
                ev[m.group(1)] = (int(m.group(2)), float(m.group(3)))
    except OSError:
        pass
    return ev


def run_of(path):
    d = json.load(open(path))
    P = d["ranks"]
    n = d["instance"]["n_F"]
    ev = log_events(path + ".log")
    ghosts = max(d.get("ghost_entries_per_rank", [0]))
    mv_count, mv_time = ev.get("MatMult", (0, 0.0))
    ksp_count, ksp_time = ev.get("KSPSolve", (0, 0.0))
    cg_it = d["design"]["cg_iterations"]
    return {
        "P": P,
        "n": n,
        "rows": n / P,
        "nnz": d["instance"]["nnz_A"] / P,
        "ghosts": ghosts,
        "t_mv": mv_time / mv_count if mv_count else float("nan"),
        "t_cg": ksp_time / max(1, ksp_count * max(1, cg_it)) if ksp_count else float("nan"),
        "rss": max(d["peak_rss_bytes_per_rank"]),
        "gen": d["instance"]["seconds"],
        "total": d["seconds"],
        "step": d["simulation"]["seconds_per_step"],
        "cg_it": cg_it,
    }


def nnls2(X, y):
    """Least squares with non-negative coefficients for 2-3 columns (tries every active set)."""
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


def main(paths):
    runs = sorted((run_of(p) for p in paths), key=lambda r: (r["n"], r["P"]))
    print("measured runs:")
    print(" n_F       P  rows/rank   ghosts/rank  t_MatMult   t_CG-it    step      gen      total   peak RSS/rank")
    for r in runs:
        print(f" {r['n']:<9d} {r['P']}  {r['rows']:<10.3g} {r['ghosts']:<12.3g} {r['t_mv']*1e3:8.2f} ms "
              f"{r['t_cg']*1e3:8.2f} ms {r['step']*1e3:7.1f} ms {r['gen']:7.1f} s {r['total']:7.1f} s "
              f"{r['rss']/2**20:8.0f} MiB")
    ok = [r for r in runs if not math.isnan(r["t_mv"])]
    X = np.array([[r["nnz"], r["ghosts"]] for r in ok])
    a, b = nnls2(X, np.array([r["t_mv"] for r in ok]))
    Xm = np.array([[1.0, r["rows"], r["ghosts"]] for r in ok])
    M0, m1, m2 = nnls2(Xm, np.array([r["rss"] for r in ok]))
    print(f"\nfit: t_MatMult = {a*1e9:.3g} ns * nnz/rank + {b*1e9:.3g} ns * ghosts/rank")
    print(f"fit: peak RSS/rank = {M0/2**20:.0f} MiB + {m1:.0f} B * rows/rank + {m2:.0f} B * ghosts/rank")
    # CG iteration = t_mv + vector work (rows) + 2 reductions: fitted per-row cost from the runs
    per_row = np.median([(r["t_cg"] - r["t_mv"]) / r["rows"] for r in ok if r["t_cg"] > r["t_mv"]] or [0.0])
    print(f"fit: t_CG-iteration - t_MatMult = {per_row*1e9:.3g} ns * rows/rank (median over runs)")
    print("\nprojection (|E| = 4 n_F, nnz = 9 n_F, m = N = 10; latency 2 us per message and log2 P per reduction):")
    print(" n_F     rows/rank  P      labels       ghosts/rank  t_MatMult  t_CG-it   100 steps  design(30 it x 20 solves)  RSS/rank")
    for n in (1e8, 1e9):
        for rows in (1e6, 1e7):
            P = int(n / rows)
            for labels, ghosts in (("random", min(n - rows, 8 * rows * (1 - 1 / P))), ("partitioned", 0.1 * rows)):
                msgs = min(P - 1, 8 * rows) if labels == "random" else min(P - 1, 10)
                t_mv = a * 9 * rows + b * ghosts + 2e-6 * msgs
                t_cg = t_mv + per_row * rows + 2 * 2e-6 * math.log2(P)
                step = 2.3 * t_mv  # one co-evolution step = 2.3 products (docs/distributed.md)
                rss = M0 + m1 * rows + m2 * ghosts
                print(f" {n:<7.0e} {rows:<10.0e} {P:<6d} {labels:<12s} {ghosts:<12.3g} {t_mv*1e3:8.1f} ms "
                      f"{t_cg*1e3:7.1f} ms {100*step:8.1f} s {600*t_cg:12.1f} s           {rss/2**30:6.1f} GiB")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
