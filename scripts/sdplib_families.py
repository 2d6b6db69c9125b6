#!/usr/bin/python3
"""SDPLIB's families mcp, theta, gpp, control, qap, truss and arch at their held-out sizes, as SDPA files, and a
sweep of coevo-sdp against CSDP on them (issue 17, item 4: "no problem of the SDPLIB families ...
classed worse than CSDP classes it").

Each generator follows the published definition (SDPLIB 1.2, Borchers 1999, and the papers it
cites) in the layout of the family's shared SDPLIB member, checked against it by `check-shared`
(block sizes, m, costs, which matrices hold what; values differ because the graphs are random):

  mcp  N P     max-cut relaxation (Goemans-Williamson; Helmberg-Rendl-Vanderbei-Wolkowicz 1996):
               (D) max <L/4, Y>, diag(Y) = 1; F_0 = L/4 of a G(N, P) graph with unit weights,
               F_i = E_ii, c_i = 1; m = N.  (mcp100: 269 edges, density 0.054.)
  gpp  N P     graph bisection relaxation: (D) max <-L/4, Y>, <J, Y> = 0, diag(Y) = 1;
               F_1 = J (c_1 = 0), F_{i+1} = E_ii (c = 1); m = N + 1. <J, Y> = 0 with Y psd forces
               Y 1 = 0: (D) has no strictly feasible Y (SDPLIB's gpp are "ill-posed").
  theta N E    Lovasz theta of a uniform random graph with exactly E edges: (D) max <J, Y>,
               trace(Y) = 1 (F_1 = I, c_1 = 1), Y_ij = 0 per edge (F = 0.5 at (i, j), c = 0);
               m = E + 1. SDPLIB: theta1 50/103 (m 104), theta2 100/497, theta3 150/1105,
               theta4 200/1948, theta5 250/3027, theta6 300/4374.
  control K    the control-type LMI of tests/unit/sdp/solver_test.cpp (control_type_lmi) with
               n = 5K: blocks 2n and n, m = n(n+1)/2 + n + 1 (control4: 231 ... control11: 1596).
  qap N        scripts/qap_sdp.py's random nug-like instance (qap9: N = 9, m = 748;
               qap10: N = 10, m = 1021).

  truss DIM FREE FIXED LOADS BARS   multi-load truss topology design in truss1/truss2's form
               (see truss()): BARS x S(LOADS + 1) + L1, m = 1 + LOADS (DIM FREE + 1).
               truss1 = 2 2 2 1 6, truss2 = 3 6 3 3 33 (same layout), SDPLIB's truss5/6/7 sizes
               2 11 3 9 33 (m 208), 2 85 5 1 225 (m 172), 2 42 4 1 150 (m 86); truss3/4/8 nearest.
  arch  COLS ROWS [OMEGA]   minimum-volume frame with a frequency bound (see arch()); 11 5 with
               seed 0 is arch0 (same matrices up to element order and signs, same value).

SDPLIB's mcp124-k .. mcp500-k and gpp124-k .. gpp500-k (k = 1..4) differ in graph density; the
densities used here (0.02, 0.1 by default) bracket the sparse and the moderate ones. infd/infp are
not generated.

usage:
  python3 scripts/sdplib_families.py write FAMILY ARGS... --seed S -o OUT.dat-s
  python3 scripts/sdplib_families.py check-shared [--sdplib ../shared/sdplib]
  python3 scripts/sdplib_families.py check-truss [--sdplib ../shared/sdplib]   # single-load values by LP
  python3 scripts/sdplib_families.py table [--coevo build/examples/coevo-sdp] [--only FAMILY]
        [--seeds 1,2] [--sizes shared|small|held-out|all|control|control11|truss|arch] [--baseline OTHER_COEVO_SDP]
        [--instances gpp:124:0.02,qap:9]
      # markdown rows: per instance and solver the status, iterations, CPU time, objective and
      # this script's own check of the returned pair (from the data, numpy)

The check of a solution (`check_pair`) is independent of both solvers: it reads the solution
file (CSDP's layout, which coevo-sdp --write-solution also writes), rebuilds X = sum x_i F_i - F_0
from the data and reports lambda_min(X), lambda_min(Y), the dual residual max_i |<F_i, Y> - c_i|
/ (1 + max|c|) and the relative gap |c'x - <F_0, Y>| / (1 + |c'x| + |<F_0, Y>|).
"""
import argparse
import itertools
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qap_sdp  # noqa: E402


# --- the problem data: m, block sizes (negative = LP), c, F[0..m] as {(blk, r, s): v}, 0-based ---

class Sdp:
    def __init__(self, blocks, title):
        self.blocks, self.title, self.c, self.F = list(blocks), title, [], [dict()]

    def var(self, cost):
        self.c.append(float(cost))
        self.F.append(dict())
        return len(self.c)

    def add(self, i, blk, r, s, v):
        if r > s:
            r, s = s, r
        if v != 0.0:
            key = (blk, r, s)
            self.F[i][key] = self.F[i].get(key, 0.0) + float(v)

    def write(self, path):
        with open(path, "w") as f:
            f.write('"%s"\n%d\n%d\n%s\n' % (self.title, len(self.c), len(self.blocks),
                                           " ".join(str(b) for b in self.blocks)))
            f.write(" ".join("%.17g" % c for c in self.c) + "\n")
            for i, d in enumerate(self.F):
                for (b, r, s), v in sorted(d.items()):
                    f.write("%d %d %d %d %.17g\n" % (i, b + 1, r + 1, s + 1, v))


def random_graph(n, rng, p=None, edges=None):
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    if edges is not None:
        pick = rng.choice(len(pairs), size=edges, replace=False)
        return sorted(pairs[k] for k in pick)
    return [e for e in pairs if rng.random() < p]


def laplacian_quarter(p, i, n, E, sign):
    """F_i += sign * L/4 of the unit-weight graph E."""
    deg = [0] * n
    for a, b in E:
        deg[a] += 1
        deg[b] += 1
        p.add(i, 0, a, b, -0.25 * sign)
    for a in range(n):
        p.add(i, 0, a, a, 0.25 * deg[a] * sign)


def mcp(n, density, seed):
    rng = np.random.default_rng(seed)
    E = random_graph(n, rng, p=density)
    p = Sdp([n], "max-cut relaxation n=%d density=%g seed=%d edges=%d" % (n, density, seed, len(E)))
    for a in range(n):
        p.add(p.var(1.0), 0, a, a, 1.0)
    laplacian_quarter(p, 0, n, E, +1.0)
    return p


def gpp(n, density, seed):
    rng = np.random.default_rng(seed)
    E = random_graph(n, rng, p=density)
    p = Sdp([n], "graph bisection relaxation n=%d density=%g seed=%d edges=%d" % (n, density, seed, len(E)))
    j = p.var(0.0)
    for a in range(n):
        for b in range(a, n):
            p.add(j, 0, a, b, 1.0)
    for a in range(n):
        p.add(p.var(1.0), 0, a, a, 1.0)
    laplacian_quarter(p, 0, n, E, -1.0)
    return p


def theta(n, edges, seed):
    rng = np.random.default_rng(seed)
    E = random_graph(n, rng, edges=edges)
    p = Sdp([n], "Lovasz theta n=%d edges=%d seed=%d" % (n, edges, seed))
    t = p.var(1.0)
    for a in range(n):
        p.add(t, 0, a, a, 1.0)
    for a, b in E:
        p.add(p.var(0.0), 0, a, b, 0.5)
    for a in range(n):
        for b in range(a, n):
            p.add(0, 0, a, b, 1.0)
    return p


def control(k, seed):
    """control_type_lmi(n = 5k) of tests/unit/sdp/solver_test.cpp (same LMI, numpy's RNG)."""
    n = 5 * k
    rng = np.random.default_rng(seed)
    A = 50.0 * rng.uniform(-1, 1, (n, n))
    B = 50.0 * rng.uniform(-1, 1, (n, n))
    C = 30.0 * rng.uniform(-1, 1, (n, n))
    p = Sdp([2 * n, n], "control-type LMI n=%d seed=%d" % (n, seed))
    for a in range(n):
        for b in range(a, n):
            v = p.var(0.0)
            E = np.zeros((n, n))
            E[a, b] = E[b, a] = 1.0
            M = np.zeros((2 * n, 2 * n))
            M[:n, :n] = A.T @ E + E @ A
            M[:n, n:] = E @ B
            M[n:, :n] = (E @ B).T
            r, s = np.nonzero(np.triu(M))
            for i, j in zip(r, s):
                p.add(v, 0, i, j, -M[i, j])
            p.add(v, 1, a, b, 1.0)
    for kk in range(n):
        v = p.var(0.0)
        for i in range(n):
            for j in range(i, n):
                p.add(v, 0, i, j, -C[kk, i] * C[kk, j])
        p.add(v, 0, n + kk, n + kk, 1.0)
    t = p.var(-1.0)
    for i in range(2 * n):
        p.add(t, 0, i, i, -1.0)
    for i in range(n):
        p.add(0, 1, i, i, 1.0)
    return p


def qap(n, seed):
    A, B = qap_sdp.random_instance(n, seed)
    N, F0, F = qap_sdp.build(A, B)
    p = Sdp([N], "QAP relaxation n=%d seed=%d" % (n, seed))
    for (r, s), v in F0.items():
        p.add(0, 0, r, s, v)
    for c, d in F:
        i = p.var(c)
        for (r, s), v in d.items():
            p.add(i, 0, r, s, v)
    return p


def truss(dim, free, fixed, loads, bars, seed):
    """Multi-load truss topology design in the form of SDPLIB's truss1 / truss2 (the SDPPACK files
    of A. Nemirovski): a ground structure of `free` + `fixed` nodes on a jittered grid in `dim`
    dimensions (fixed nodes: the x = 0 face), the `bars` shortest node pairs that touch a free node
    (then fixed-fixed pairs, which carry no displacement: truss1 has one), `loads` unit forces
    f_l, each on one free node. Bar j with unit direction e_j and length L_j gives the row b_j =
    (+e_j at one end, -e_j at the other) / L_j over the d = dim * free displacements.
    Variables (SDPA (P), x = (-tau, u_1..u_k, -lam_1..-lam_k)), one block of size k + 1 per bar:
        [[diag(lam_l), (b_j'u_l)_l], [., tau]] >= 0, and the LP row 1 - sum_l lam_l >= 0,
        min tau - 2 sum_l f_l'u_l    (c = (-1, -2 f_1, .., -2 f_k, 0, .., 0)),
    i.e. tau >= sum_l (b_j'u_l)^2 / lam_l on every bar: the dual of min_t max_l f_l'A(t)^{-1}f_l
    over bar volumes t >= 0, sum t = 1, A(t) = sum_j t_j b_j b_j' (Ben-Tal-Nemirovski).
    m = 1 + k d + k, blocks: `bars` x S(k+1) + L1."""
    rng = np.random.default_rng(seed)
    n = free + fixed
    side = int(np.ceil(n ** (1.0 / dim)))
    while True:  # a grid with at least `fixed` points on its x = 0 face and n points in all
        grid = sorted(itertools.product(range(side), repeat=dim), key=lambda q: (q[0],) + q[1:])
        face = [q for q in grid if q[0] == 0]
        if len(face) >= fixed and len(grid) >= n:
            break
        side += 1
    rest = [q for q in grid if q[0] != 0] + face[fixed:]
    pick = rng.choice(len(rest), size=free, replace=False)
    pts = np.array([list(rest[i]) for i in sorted(pick)] + [list(q) for q in face[:fixed]], float)
    pts += 0.1 * rng.uniform(-1, 1, pts.shape)  # no bar exactly along an axis: no zero entries
    d = dim * free
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    movable = sorted((p for p in pairs if p[0] < free), key=lambda p: np.linalg.norm(pts[p[0]] - pts[p[1]]))
    if bars > len(pairs):
        raise SystemExit("truss: %d bars asked, the ground structure has %d node pairs" % (bars, len(pairs)))

    def row(a, b):
        e = pts[b] - pts[a]
        L = np.linalg.norm(e)
        r = np.zeros(d)
        for end, sign in ((a, -1.0), (b, 1.0)):
            if end < free:
                r[dim * end:dim * end + dim] = sign * e / L / L
        return r
    # first the shortest bars that stiffen the structure (raise the rank of B), then the shortest
    # of the rest, then fixed-fixed pairs
    stiff, rest_bars, basis = [], [], np.zeros((0, d))
    for q in movable:
        r = row(*q)
        if len(stiff) < bars and basis.shape[0] < d and np.linalg.matrix_rank(np.vstack([basis, r])) > basis.shape[0]:
            stiff.append(q)
            basis = np.vstack([basis, r])
        else:
            rest_bars.append(q)
    chosen = sorted((stiff + rest_bars + [q for q in pairs if q[0] >= free])[:bars])
    Bm = np.array([row(*q) for q in chosen])
    if np.linalg.matrix_rank(Bm) < d:  # dependent F_i: the stiffness A(t) is singular for every t
        raise SystemExit("truss: the %d bars do not make the %d displacements stiff (rank %d)" % (
            bars, d, np.linalg.matrix_rank(Bm)))
    f = np.zeros((loads, d))
    for l in range(loads):
        node = rng.integers(free)
        v = rng.normal(size=dim)
        f[l, dim * node:dim * node + dim] = v / np.linalg.norm(v)
    k = loads
    p = Sdp([k + 1] * len(chosen) + [1], "truss topology design dim=%d free=%d fixed=%d loads=%d bars=%d seed=%d" % (
        dim, free, fixed, loads, len(chosen), seed))
    lp = len(chosen)
    t = p.var(-1.0)
    for j in range(len(chosen)):
        p.add(t, j, k, k, -1.0)
    for l in range(k):
        for i in range(d):
            v = p.var(-2.0 * f[l, i])
            for j in np.nonzero(Bm[:, i])[0]:
                p.add(v, j, l, k, Bm[j, i])
    for l in range(k):
        v = p.var(0.0)
        for j in range(len(chosen)):
            p.add(v, j, l, l, -1.0)
        p.add(v, lp, 0, 0, 1.0)
    p.add(0, lp, 0, 0, -1.0)
    return p


def arch(cols, rows, seed, omega=0.371):
    """Minimum-volume frame with a lower bound on its fundamental frequency, in the form of
    SDPLIB's arch0 (Nakamura-Ohsaki 1992; contributed by K. Fujisawa): a cols x rows grid of nodes,
    cells 2 wide and 1 high, frame (beam) elements on every horizontal and vertical edge and both
    diagonals of every cell; 3 displacements (u, v, rotation) per node, the two bottom corners
    pinned (rotation free); a non-structural mass on each interior bottom node. Element j with
    area a_j (EA = 9800 a_j, EI = 6.125 a_j, mass rho = a_j per length) gives F_j = K_j - omega
    M_j (stiffness minus omega times the consistent mass, global coordinates), c_j = L_j:
        min sum_j L_j a_j  s.t.  sum_j a_j (K_j - omega M_j) - omega M_0 >= 0,  a_j >= 1e-6
    (F_0 = omega M_0 on the dense block, 1e-6 on the LP block, F_j's LP entry 1). The masses
    omega M_0 are 1 (seed 0: arch0's) or uniform in [0.5, 2] per node (seed >= 1)."""
    rng = np.random.default_rng(seed)
    E_A, E_I = 9800.0, 6.125
    nodes = [(2.0 * i, 1.0 * r) for r in range(rows) for i in range(cols)]
    pins = {0, cols - 1}
    dof, nd = {}, 0
    for q in range(len(nodes)):  # pinned nodes keep their rotation only
        dof[q] = [None, None, nd] if q in pins else [nd, nd + 1, nd + 2]
        nd += 1 if q in pins else 3
    elems = []
    for r in range(rows):
        for i in range(cols):
            q = r * cols + i
            if i + 1 < cols:
                elems.append((q, q + 1))
            if r + 1 < rows:
                elems.append((q, q + cols))
            if i + 1 < cols and r + 1 < rows:
                elems.append((q, q + cols + 1))
                elems.append((q + 1, q + cols))
    mass = [1.0 if seed == 0 else rng.uniform(0.5, 2.0) for _ in range(cols - 2)]
    p = Sdp([nd, -len(elems)], "frame with a frequency bound (arch type) %dx%d seed=%d omega=%g" % (
        cols, rows, seed, omega))
    for j, (a, b) in enumerate(elems):
        d = np.subtract(nodes[b], nodes[a])
        L = float(np.linalg.norm(d))
        cs, sn = d / L
        K = np.zeros((6, 6))
        K[np.ix_([0, 3], [0, 3])] = E_A / L * np.array([[1, -1], [-1, 1]])
        K[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = E_I / L ** 3 * np.array(
            [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
             [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
        M = np.zeros((6, 6))
        M[np.ix_([0, 3], [0, 3])] = L / 6.0 * np.array([[2, 1], [1, 2]])
        M[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = L / 420.0 * np.array(
            [[156, 22 * L, 54, -13 * L], [22 * L, 4 * L * L, 13 * L, -3 * L * L],
             [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L * L, -22 * L, 4 * L * L]])
        T = np.zeros((6, 6))
        for o in (0, 3):
            T[o:o + 3, o:o + 3] = [[cs, sn, 0], [-sn, cs, 0], [0, 0, 1]]
        G = T.T @ (K - omega * M) @ T
        G[np.abs(G) < 1e-9 * np.abs(G).max()] = 0.0  # exact zeros of axis-parallel elements
        glob = dof[a] + dof[b]
        v = p.var(L)
        for x in range(6):
            for y in range(x, 6):
                if glob[x] is not None and glob[y] is not None:
                    p.add(v, 0, glob[x], glob[y], G[x, y])
        p.add(v, 1, j, j, 1.0)
        p.add(0, 1, j, j, 1e-6)
    for i in range(1, cols - 1):
        for t in dof[i][:2]:
            p.add(0, 0, t, t, omega / 0.371 * mass[i - 1])
    return p


def make(family, args, seed):
    if family == "mcp":
        return mcp(int(args[0]), float(args[1]), seed)
    if family == "gpp":
        return gpp(int(args[0]), float(args[1]), seed)
    if family == "theta":
        return theta(int(args[0]), int(args[1]), seed)
    if family == "control":
        return control(int(args[0]), seed)
    if family == "qap":
        return qap(int(args[0]), seed)
    if family == "arch":
        return arch(int(args[0]), int(args[1]), seed, *(float(x) for x in args[2:]))
    if family == "truss":
        return truss(*(int(a) for a in args), seed)
    raise SystemExit("unknown family " + family)


# --- reading SDPA files and solutions, the independent check ---

def read_sdpa(path):
    lines = [l for l in open(path) if l.strip() and not l.lstrip().startswith(('"', '*'))]
    tok = lambda l: l.replace(",", " ").replace("{", " ").replace("}", " ").replace("(", " ").replace(")", " ").split()
    m = int(tok(lines[0])[0])
    nb = int(tok(lines[1])[0])
    blocks = [int(float(x)) for x in tok(lines[2])[:nb]]
    c = np.array([float(x) for x in tok(lines[3])[:m]])
    F = [dict() for _ in range(m + 1)]
    for l in lines[4:]:
        t = tok(l)
        i, b, r, s, v = int(t[0]), int(t[1]) - 1, int(t[2]) - 1, int(t[3]) - 1, float(t[4])
        if r > s:
            r, s = s, r
        F[i][(b, r, s)] = F[i].get((b, r, s), 0.0) + v
    return blocks, c, F


def dense_blocks(blocks, d):
    out = [np.zeros((abs(n), abs(n))) for n in blocks]
    for (b, r, s), v in d.items():
        out[b][r, s] = v
        out[b][s, r] = v
    return out


def read_solution(path, blocks):
    """CSDP layout: line 1 x; then '1 blk i j v' (X) and '2 blk i j v' (Y)."""
    with open(path) as f:
        x = np.array([float(t) for t in f.readline().split()])
        X = [np.zeros((abs(n), abs(n))) for n in blocks]
        Y = [np.zeros((abs(n), abs(n))) for n in blocks]
        for l in f:
            t = l.split()
            if len(t) < 5:
                continue
            M = X if t[0] == "1" else Y
            b, r, s, v = int(t[1]) - 1, int(t[2]) - 1, int(t[3]) - 1, float(t[4])
            M[b][r, s] = v
            M[b][s, r] = v
    return x, Y


def check_pair(data, x, Y):
    blocks, c, F = data
    if len(x) != len(c):
        return None
    Xb = [-M for M in dense_blocks(blocks, F[0])]
    Fi = [None] * len(c)
    res = 0.0
    for i in range(1, len(c) + 1):
        d = F[i]
        acc = 0.0
        for (b, r, s), v in d.items():
            Xb[b][r, s] += x[i - 1] * v
            if r != s:
                Xb[b][s, r] += x[i - 1] * v
                acc += 2.0 * v * Y[b][r, s]
            else:
                acc += v * Y[b][r, s]
        res = max(res, abs(acc - c[i - 1]))
    del Fi
    lamX = min(np.linalg.eigvalsh(M).min() if M.shape[0] else 0.0 for M in Xb)
    lamY = min(np.linalg.eigvalsh(M).min() for M in Y)
    pobj = float(c @ x)
    dobj = sum(v * (Y[b][r, s] if r == s else 2.0 * Y[b][r, s]) for (b, r, s), v in F[0].items())
    scaleX = max(1.0, max(np.abs(M).max() for M in Xb))
    scaleY = max(1.0, max(np.abs(M).max() for M in Y))
    return dict(pobj=pobj, dobj=dobj, gap=abs(pobj - dobj) / (1.0 + abs(pobj) + abs(dobj)),
                dres=res / (1.0 + np.abs(c).max()), lamX=lamX / scaleX, lamY=lamY / scaleY)


# --- running the solvers (CPU time of the child) ---

def run(cmd, cwd):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=3600, cwd=cwd, env=dict(os.environ, OMP_NUM_THREADS="1",
                                                            OPENBLAS_NUM_THREADS="1"))
        out = p.stdout
    except subprocess.TimeoutExpired:
        out = "TIMEOUT"
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return cpu, time.perf_counter() - t0, out


def solve_coevo(coevo, f, tmp):
    sol = os.path.join(tmp, "coevo.sol")
    if os.path.exists(sol):
        os.remove(sol)
    cpu, wall, s = run([coevo, "--json", "--write-solution", sol, f], tmp)
    try:
        j = json.loads(s.strip().splitlines()[-1])
        return dict(cpu=cpu, it=j["iterations"], status=j["status"], obj=j["primal_objective"],
                    sol=sol if os.path.exists(sol) else None)
    except Exception:
        return dict(cpu=cpu, it=None, status="error", obj=None, sol=None)


def solve_csdp(f, tmp):
    sol = os.path.join(tmp, "csdp.sol")
    if os.path.exists(sol):
        os.remove(sol)
    cpu, wall, s = run(["csdp", f, sol], tmp)
    it = max([int(x) for x in re.findall(r"^Iter:\s*(\d+)", s, re.M)] or [0])
    if "Success: SDP solved" in s:
        st = "success"
    elif "Partial Success" in s:
        st = "partial"
    elif "infeasible" in s:
        st = "infeasible"
    else:
        st = "fail"
    m = re.search(r"Dual objective value:\s*(\S+)", s)  # CSDP's dual = SDPA's (P)
    return dict(cpu=cpu, it=it, status=st, obj=float(m.group(1)) if m else None,
                sol=sol if os.path.exists(sol) else None)


# coevo's classes against CSDP's: optimal ~ success, reduced_accuracy ~ partial
# (CSDP's return code 0 is "success" in this script's log parsing, "solved" in hinf_sdp.py's)
RANK = {"optimal": 2, "success": 2, "solved": 2, "reduced_accuracy": 1, "partial": 1}


def checked_class(coevo, f, sol, cwd):
    """The class a solution file's pair earns by coevo's own check on the data of f, the rule
    coevo classes its own answers by (`coevo-sdp f --check-solution sol`: optimal, reduced_accuracy
    or not_solved; "-" without a file; "error" if the check did not answer with one of those)."""
    if not sol:
        return "-"
    # (absolute paths: cwd is the solver's folder, and the binary or the files may be given relative)
    exe = os.path.abspath(coevo) if os.sep in coevo else coevo
    p = subprocess.run([exe, "--json", os.path.abspath(f), "--check-solution", os.path.abspath(sol)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=cwd, timeout=3600)
    try:
        status = json.loads(p.stdout.strip().splitlines()[-1])["status"]
    except Exception:
        return "error"
    return status if status in ("optimal", "reduced_accuracy", "not_solved") else "error"


def effective_rank(claimed, checked):
    """A solver's class as far as its returned pair supports it: the lower of its claim and of what
    coevo's check of the pair finds (a claim the pair does not bear out counts as the pair's class)."""
    return min(RANK.get(claimed, 0), RANK.get(checked, 0))


SIZES = {
    "shared": [("mcp", (100, 0.054)), ("gpp", (100, 0.053)), ("theta", (50, 103)), ("control", (3,))],
    "small": [("mcp", (124, 0.02)), ("mcp", (124, 0.1)), ("gpp", (124, 0.02)), ("gpp", (124, 0.1)),
              ("theta", (100, 497)), ("control", (4,)), ("control", (5,))],
    "held-out": [("mcp", (250, 0.02)), ("mcp", (250, 0.1)), ("mcp", (500, 0.02)), ("mcp", (500, 0.1)),
                 ("gpp", (250, 0.02)), ("gpp", (250, 0.1)), ("gpp", (500, 0.02)), ("gpp", (500, 0.1)),
                 ("theta", (200, 1948)), ("theta", (300, 4374)),
                 ("control", (7,)), ("control", (11,)), ("qap", (9,)), ("qap", (10,))],
}
SIZES["all"] = SIZES["small"] + SIZES["held-out"]
# SDPLIB's control4..8 sizes (m = 231 .. 861) and control11's (m = 1596), for the control rows of
# docs/sdp.md ("control at SDPLIB's larger sizes"; --seeds 1,2,3,4: seeds 3-4 held out)
SIZES["control"] = [("control", (k,)) for k in (4, 5, 6, 7, 8)]
SIZES["control11"] = [("control", (11,))]
# SDPLIB's truss3..8 (README table: m, n = total order): truss5/6/7 exactly (m 208 / 172 / 86,
# 33 x S10, 225 x S2, 150 x S2 + L1); truss3 (m 27, n 31), truss4 (m 12, n 19) and truss8 (m 496,
# n 628) have no exact fit in this form with stiff bars (see docs/sdp.md): same blocks, m 23 / 11 / 505
SIZES["truss"] = [("truss", (2, 5, 2, 2, 10)), ("truss", (3, 3, 3, 1, 9)), ("truss", (2, 11, 3, 9, 33)),
                  ("truss", (2, 85, 5, 1, 225)), ("truss", (2, 42, 4, 1, 150)), ("truss", (3, 9, 4, 18, 33))]
# arch0's size (SDPLIB's arch2/4/8 share it): masses random per seed, omega = arch0's, 2x, 8x
SIZES["arch"] = [("arch", (11, 5, 0.371)), ("arch", (11, 5, 0.742)), ("arch", (11, 5, 2.968))]


def table(a):
    seeds = [int(s) for s in a.seeds.split(",")]
    if a.require_not_worse and shutil.which("csdp") is None:
        print("table --require-not-worse: csdp is not installed (Debian: coinor-csdp); skipped")
        return 77  # (ctest's SKIP_RETURN_CODE)
    tmp = tempfile.mkdtemp()
    failures = []
    print("| instance | m | seed |" + (" baseline coevo status | it | CPU [s] |" if a.baseline else "") +
          " coevo status | it | CPU [s] | c'x | check gap / dres / lamX / lamY "
          "| CSDP status | CSDP's pair by coevo's check | it | CPU [s] | value | check gap / dres / lamX / lamY "
          "| |coevo - csdp| rel | CPU ratio |")
    print("|---" * (19 if a.baseline else 16) + "|")
    worse_claimed = worse_checked = 0
    sys.stdout.flush()
    todo = SIZES[a.sizes]
    if a.instances:
        todo = [(t.split(":")[0], tuple(float(x) if "." in x else int(x) for x in t.split(":")[1:]))
                for t in a.instances.split(",")]
    for fam, args in todo:
        if a.only and fam not in a.only.split(","):
            continue
        for seed in seeds:
            p = make(fam, args, seed)
            f = os.path.join(tmp, "%s.dat-s" % fam)
            p.write(f)
            data = read_sdpa(f)
            co = solve_coevo(a.coevo, f, tmp)
            cc = check_pair(data, *read_solution(co["sol"], data[0])) if co["sol"] else None
            base = ""
            if a.baseline:  # another coevo-sdp binary on the same file, in the same run
                bo = solve_coevo(a.baseline, f, tmp)
                bc = check_pair(data, *read_solution(bo["sol"], data[0])) if bo["sol"] else None
                base = " %s (gap %s) | %s | %.2f |" % (bo["status"], "-" if bc is None else "%.0e" % bc["gap"], bo["it"],
                                                       bo["cpu"])
            cs = solve_csdp(f, tmp)
            if cs["sol"]:
                # CSDP's solution file: y (= SDPA's x), Z (= X), X (= Y)
                cch = check_pair(data, *read_solution(cs["sol"], data[0]))
            else:
                cch = None
            fmt = lambda ch: "-" if ch is None else "%.0e / %.0e / %.0e / %.0e" % (ch["gap"], ch["dres"], ch["lamX"], ch["lamY"])
            d = (abs(co["obj"] - cs["obj"]) / max(1.0, abs(cs["obj"]))
                 if co["obj"] is not None and cs["obj"] is not None else float("nan"))
            worse = RANK.get(co["status"], 0) < RANK.get(cs["status"], 0)
            # CSDP's class as its pair bears it out (coevo-sdp --check-solution, the rule of coevo's own answers)
            cs_checked = checked_class(a.coevo, f, cs["sol"], tmp)
            worse_pair = RANK.get(co["status"], 0) < effective_rank(cs["status"], cs_checked)
            worse_claimed += worse
            worse_checked += worse_pair
            name = "%s %s" % (fam, " ".join(str(x) for x in args))
            if worse:
                failures.append("%s seed %d: coevo %s, CSDP %s" % (name, seed, co["status"], cs["status"]))
            if co["status"] == "optimal" and (cc is None or not cc["gap"] <= 1e-8):
                failures.append("%s seed %d: coevo says optimal, the numpy check's relative gap is %s" % (
                    name, seed, "-" if cc is None else "%.1e" % cc["gap"]))
            print("| %s | %d | %d |%s %s%s | %s | %.2f | %.10g | %s | %s | %s%s | %d | %.2f | %s | %s | %.1e | %.2f |" % (
                name, len(p.c), seed, base, co["status"], " **worse**" if worse else "", co["it"], co["cpu"],
                co["obj"] if co["obj"] is not None else float("nan"), fmt(cc), cs["status"], cs_checked,
                " **coevo worse**" if worse_pair else "", cs["it"], cs["cpu"],
                "%.10g" % cs["obj"] if cs["obj"] is not None else "-", fmt(cch), d,
                co["cpu"] / max(cs["cpu"], 1e-3)))
            sys.stdout.flush()
    print("classed worse than CSDP: %d row(s) by CSDP's claimed class, %d by the class its pair bears out "
          "(coevo-sdp --check-solution)" % (worse_claimed, worse_checked))
    if a.require_not_worse:
        for f in failures:
            print("FAIL: " + f)
        print("%d row(s) failed: classed worse than CSDP, or optimal with a numpy gap above 1e-8" % len(failures)
              if failures else "every row: not classed worse than CSDP; every optimal pair's numpy gap <= 1e-8")
        return 1 if failures else 0
    return 0


def check_shared(a):
    """The generators' structure against the shared SDPLIB members (mcp100, gpp100, theta1,
    control1..3): block sizes, m, costs, and per matrix the positions it holds."""
    def signature(blocks, c, F):
        kinds = []
        for d in F[1:]:
            diag = all(r == s for (_, r, s) in d)
            kinds.append((len(d) == 1 and diag, diag))
        return blocks, len(c), sorted(set(c.tolist())), sum(1 for k in kinds if k[0])

    ok = True
    cases = [("mcp100", "mcp", (100, 0.054)), ("gpp100", "gpp", (100, 0.053)),
             ("theta1", "theta", (50, 103)), ("control1", "control", (1,)),
             ("control2", "control", (2,)), ("control3", "control", (3,))]
    for name, fam, args in cases:
        ref = read_sdpa(os.path.join(a.sdplib, name + ".dat-s"))
        f = tempfile.mktemp(suffix=".dat-s")
        make(fam, args, 1).write(f)
        gen = read_sdpa(f)
        sr, sg = signature(*ref), signature(*gen)
        # F_0's pattern class: all entries (theta), Laplacian with off-diagonal -w/4 (mcp) / +w/4 (gpp)
        off = lambda F: sorted(set(round(v, 12) for (b, r, s), v in F[0].items() if r != s))[:3]
        # per constraint matrix: number of entries per block (control: the same counts up to the
        # data's random zeros)
        cnt = lambda F: [sorted(set(b for (b, r, s) in d)) for d in F[1:]]
        same = sr == sg and off(ref[2]) == off(gen[2]) and cnt(ref[2]) == cnt(gen[2])
        if fam == "control":
            same = same and all(len(x) == len(y) for x, y in zip(ref[2][1:], gen[2][1:]))
        print("%-9s blocks %s m %d costs %s unit-diagonal F_i %d | generated: %s %d %s %d | F_0 off-diagonal %s vs %s: %s" % (
            name, sr[0], sr[1], sr[2], sr[3], sg[0], sg[1], sg[2], sg[3], off(ref[2]), off(gen[2]),
            "same structure" if same else "DIFFERENT"))
        ok = ok and same
    # truss: per F_i the number of entries, their in-block positions and the number of blocks, as
    # a multiset (the bar order is not SDPLIB's), F_0, c_1 and the costs of lambda_1..k
    def truss_signature(blocks, c, F):
        k = blocks[0] - 1
        per = sorted((len(d), tuple(sorted(set((r, s) for (_, r, s) in d))), len(set(b for (b, _, _) in d)))
                     for d in F[1:])
        return (blocks, len(c), float(c[0]), [float(x) for x in c[-k:]], sorted(F[0].items()), per)
    for name, args in (("truss1", (2, 2, 2, 1, 6)), ("truss2", (3, 6, 3, 3, 33))):
        ref = read_sdpa(os.path.join(a.sdplib, name + ".dat-s"))
        f = tempfile.mktemp(suffix=".dat-s")
        make("truss", args, 1).write(f)
        gen = read_sdpa(f)
        sr, sg = truss_signature(*ref), truss_signature(*gen)
        same = sr == sg
        print("%-9s blocks %d x S%d + %s m %d, F_i entry counts %s | generated truss %s: %d x S%d + %s m %d, %s: %s" % (
            name, len(sr[0]) - 1, sr[0][0], sr[0][-1], sr[1], sorted(set(x[0] for x in sr[5])),
            " ".join(map(str, args)), len(sg[0]) - 1, sg[0][0], sg[0][-1], sg[1], sorted(set(x[0] for x in sg[5])),
            "same structure" if same else "DIFFERENT"))
        ok = ok and same
    # arch: arch0 itself at seed 0 (unit masses): blocks, m, the costs (bar lengths), F_0, and as
    # multisets the entry count of every F_i and its values to 1e-3 (element order and signs differ)
    ref = read_sdpa(os.path.join(a.sdplib, "arch0.dat-s"))
    f = tempfile.mktemp(suffix=".dat-s")
    make("arch", (11, 5), 0).write(f)
    gen = read_sdpa(f)
    sig = lambda blocks, c, F: (blocks, len(c), sorted(np.round(c, 6).tolist()), sorted(F[0].items()),
                                sorted(len(d) for d in F[1:]),
                                sorted(tuple(sorted(round(v, 3) for v in d.values())) for d in F[1:]))
    same = sig(*ref) == sig(*gen)
    print("arch0     blocks %s m %d | generated arch 11 5 (seed 0): %s m %d, costs, F_0, F_i entry counts and values: %s" % (
        ref[0], len(ref[1]), gen[0], len(gen[1]), "same structure" if same else "DIFFERENT"))
    ok = ok and same
    return 0 if ok else 1


def truss_single_load_value(path):
    """SDP value of a single-load truss file (truss(...) with loads = 1, or SDPLIB's truss1), by
    linear programming instead: min_u max_j (b_j'u)^2 - 2 f'u = -rho^2 with rho = max f'u over
    |b_j'u| <= 1 = min sum_j |q_j| s.t. B'q = f (the force form; scipy's HiGHS)."""
    from scipy.optimize import linprog
    blocks, c, F = read_sdpa(path)
    if blocks[0] != 2:
        raise SystemExit("%s: not a single-load truss file (first block S%d)" % (path, blocks[0]))
    nb, d = len(blocks) - 1, len(c) - 2
    B = np.zeros((nb, d))
    for i in range(2, 2 + d):
        for (b, r, s), v in F[i].items():
            B[b, i - 2] = v
    res = linprog(np.ones(2 * nb), A_eq=np.hstack([B.T, -B.T]), b_eq=-c[1:1 + d] / 2.0, bounds=(0, None),
                  method="highs")
    return -res.fun ** 2 if res.status == 0 else None


def check_truss(a):
    """The truss form's value, independently of both SDP solvers: the LP value of single-load
    files against SDPLIB's refined truss1 value and against CSDP on generated instances."""
    ok = True
    v = truss_single_load_value(os.path.join(a.sdplib, "truss1.dat-s"))
    ref = -8.999996315  # ../shared/sdplib/optimal-values.tsv (VSDP 2012 enclosure)
    print("truss1 (shared): LP value %.10g, SDPLIB refined %.10g, rel. diff %.1e" % (v, ref, abs(v - ref) / abs(ref)))
    ok = ok and abs(v - ref) <= 1e-8 * abs(ref)
    for args in ((2, 2, 2, 1, 6), (3, 3, 3, 1, 9), (2, 42, 4, 1, 150), (2, 85, 5, 1, 225)):
        for seed in (1, 2, 3):
            f = tempfile.mktemp(suffix=".dat-s")
            make("truss", args, seed).write(f)
            v = truss_single_load_value(f)
            cs = solve_csdp(f, tempfile.mkdtemp())
            rel = abs(v - cs["obj"]) / max(1.0, abs(v))
            print("truss %s seed %d: LP value %.10g, CSDP %s %.10g, rel. diff %.1e" % (
                " ".join(map(str, args)), seed, v, cs["status"], cs["obj"], rel))
            ok = ok and rel <= 1e-6
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("write")
    w.add_argument("family")
    w.add_argument("args", nargs="*")
    w.add_argument("--seed", type=int, default=1)
    w.add_argument("-o", required=True)
    c = sub.add_parser("check-shared")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    c.add_argument("--sdplib", default=os.path.join(root, "..", "shared", "sdplib"))
    ct = sub.add_parser("check-truss")
    ct.add_argument("--sdplib", default=os.path.join(root, "..", "shared", "sdplib"))
    t = sub.add_parser("table")
    t.add_argument("--coevo", default=os.path.join(root, "build", "examples", "coevo-sdp"))
    t.add_argument("--only", default="")
    t.add_argument("--baseline", default="", help="a second coevo-sdp binary (e.g. before a change), same run")
    t.add_argument("--instances", default="", help="comma-separated 'family:arg:arg' overriding --sizes, e.g. gpp:124:0.02")
    t.add_argument("--seeds", default="1,2")
    t.add_argument("--sizes", default="small", choices=sorted(SIZES))
    t.add_argument("--require-not-worse", action="store_true",
                   help="exit 1 if a row is classed worse than CSDP or an optimal pair's numpy gap exceeds 1e-8; "
                        "exit 77 (skipped) without csdp (the ctest SdpFamilies.GeneratedArchAndTrussNotWorseThanCsdp)")
    a = ap.parse_args()
    if a.cmd == "write":
        make(a.family, a.args, a.seed).write(a.o)
        return 0
    if a.cmd == "check-shared":
        return check_shared(a)
    if a.cmd == "check-truss":
        return check_truss(a)
    return table(a)


if __name__ == "__main__":
    sys.exit(main())
