#!/usr/bin/env python3
"""H-infinity synthesis SDPs of SDPLIB's hinf family (hinf1..hinf15) from random plants, as SDPA files.

The LMIs are the bounded-real-lemma conditions of Gahinet and Apkarian (1994, Theorem 4.3) for
output feedback of  x' = A x + B1 w + B2 u,  z = C1 x + D11 w + D12 u,  y = C2 x + D21 w:
find gamma, R = R', S = S' with

  [N_R 0; 0 I]' [A R + R A', R C1', B1; C1 R, -gamma I, D11; B1', D11', -gamma I] [N_R 0; 0 I] <= 0
  [N_S 0; 0 I]' [A' S + S A, S B1, C1'; B1' S, -gamma I, D11'; C1, D11, -gamma I] [N_S 0; 0 I] <= 0
  [R I; I S] >= 0

N_R, N_S: orthonormal bases of ker [B2', D12'] and ker [C2, D21]; minimise gamma. Laid out as SDPLIB
does (hinf1: m = 13, blocks 4 4 6; hinf2: 5 5 6): x_1 = -gamma with c_1 = -1 (so c'x = gamma),
then the n(n+1)/2 entries of -R and of -S; block 1 is -(first LMI), block 2 -(second),
block 3 [R -I; -I S] (congruent to [R I; I S]).

Ill-posed knobs (SDPLIB's hinf are mostly ill-posed: VSDP 2012 found no strictly feasible dual Y):
  --singular12   D12 = 0 (rank-deficient D12: a singular problem; N_R keeps the whole z block)
  --singular21   D21 = 0
  --axis         a mode of A at +-j w (or 0) that B2 cannot control and C2 cannot observe, and
                 B1 / C1 do not see, so R, S are unbounded along it at the optimum
  --p1/--m1/--m2/--p2/--n  sizes (default n = 3, p1 = m1 = m2 = p2 = 1: hinf1's block sizes)

  python3 scripts/hinf_sdp.py write --seed 3 --singular12 -o /tmp/h3.dat-s
  python3 scripts/hinf_sdp.py table --seeds 1-4 --singular12 [--coevo build/examples/coevo-sdp]
      # markdown rows: the reference bracket, CSDP's and coevo's status, iterations, CPU seconds,
      # values, distance to it, and the run whose pair coevo returned
  python3 scripts/hinf_sdp.py table --n 6 --seeds 1-3 --axis --record /tmp/rows.jsonl
      # SDPLIB's hinf10..15 have n = 4..9; --record appends one JSON line per instance (both
      # solvers' numbers, numpy's check of each pair, coevo's message)

The C++ twin for the tests is tests/unit/sdp/hinf_generator.hpp (same construction, own RNG).
"""
import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sdplib_families import RANK, checked_class, effective_rank  # noqa: E402


def null_basis(M, tol=1e-10):
    """Orthonormal basis of ker M (columns)."""
    u, s, vt = np.linalg.svd(M)
    rank = int((s > tol * max(1.0, s.max() if s.size else 0.0)).sum())
    return vt[rank:].T


def plant(rng, n=3, m1=1, m2=1, p1=1, p2=1, singular12=False, singular21=False, axis=False):
    A = rng.standard_normal((n, n))
    B1 = rng.standard_normal((n, m1))
    B2 = rng.standard_normal((n, m2))
    C1 = rng.standard_normal((p1, n))
    C2 = rng.standard_normal((p2, n))
    D11 = np.zeros((p1, m1))
    D12 = np.zeros((p1, m2)) if singular12 else rng.standard_normal((p1, m2))
    D21 = np.zeros((p2, m1)) if singular21 else rng.standard_normal((p2, m1))
    if axis:
        # A = T diag(J, A2) T^-1 with J = [0 w; -w 0] (n >= 3) or 0; the axis mode's coordinates are
        # removed from B1, B2 (uncontrollable) and C1, C2 (unobservable).
        k = 2 if n >= 3 else 1
        w = float(rng.uniform(0.5, 2.0))
        J = np.array([[0.0, w], [-w, 0.0]]) if k == 2 else np.zeros((1, 1))
        A2 = rng.standard_normal((n - k, n - k))
        Ad = np.block([[J, np.zeros((k, n - k))], [np.zeros((n - k, k)), A2]])
        Bb1 = rng.standard_normal((n, m1))
        Bb2 = rng.standard_normal((n, m2))
        Cc1 = rng.standard_normal((p1, n))
        Cc2 = rng.standard_normal((p2, n))
        Bb1[:k] = 0.0
        Bb2[:k] = 0.0
        Cc1[:, :k] = 0.0
        Cc2[:, :k] = 0.0
        T = np.linalg.qr(rng.standard_normal((n, n)))[0]  # orthogonal: keeps the data O(1)
        A, B1, B2, C1, C2 = T @ Ad @ T.T, T @ Bb1, T @ Bb2, Cc1 @ T.T, Cc2 @ T.T
    return dict(A=A, B1=B1, B2=B2, C1=C1, C2=C2, D11=D11, D12=D12, D21=D21)


def sym_basis(n):
    """(i, j) pairs of the upper triangle, row-major, and E_ij = e_i e_j' + e_j e_i' (E_ii = e_i e_i')."""
    out = []
    for j in range(n):
        for i in range(j + 1):
            E = np.zeros((n, n))
            E[i, j] = E[j, i] = 1.0
            out.append(((i, j), E))
    return out


def build(P):
    """The SDP: c, blocks, and F[k][b] = dense block b of F_k (k = 0..m)."""
    A, B1, B2, C1, C2 = P["A"], P["B1"], P["B2"], P["C1"], P["C2"]
    D11, D12, D21 = P["D11"], P["D12"], P["D21"]
    n, m1, p1 = A.shape[0], B1.shape[1], C1.shape[0]
    NR = null_basis(np.hstack([B2.T, D12.T]))  # (n + p1) x k1
    NS = null_basis(np.hstack([C2, D21]))      # (n + m1) x k2
    TR = np.block([[NR, np.zeros((n + p1, m1))], [np.zeros((m1, NR.shape[1])), np.eye(m1)]])
    TS = np.block([[NS, np.zeros((n + m1, p1))], [np.zeros((p1, NS.shape[1])), np.eye(p1)]])

    def lmi_R(R, g, const):
        # the big matrix of the first LMI, linear part in (R, gamma) plus (const) the data part
        M = np.zeros((n + p1 + m1, n + p1 + m1))
        M[:n, :n] = A @ R + R @ A.T
        M[n:n + p1, :n] = C1 @ R
        M[:n, n:n + p1] = (C1 @ R).T
        M[n:n + p1, n:n + p1] = -g * np.eye(p1)
        M[n + p1:, n + p1:] = -g * np.eye(m1)
        if const:
            M[:n, n + p1:] = B1
            M[n + p1:, :n] = B1.T
            M[n:n + p1, n + p1:] = D11
            M[n + p1:, n:n + p1] = D11.T
        return TR.T @ M @ TR

    def lmi_S(S, g, const):
        M = np.zeros((n + m1 + p1, n + m1 + p1))
        M[:n, :n] = A.T @ S + S @ A
        M[n:n + m1, :n] = B1.T @ S
        M[:n, n:n + m1] = (B1.T @ S).T
        M[n:n + m1, n:n + m1] = -g * np.eye(m1)
        M[n + m1:, n + m1:] = -g * np.eye(p1)
        if const:
            M[:n, n + m1:] = C1.T
            M[n + m1:, :n] = C1
            M[n:n + m1, n + m1:] = D11.T
            M[n + m1:, n:n + m1] = D11
        return TS.T @ M @ TS

    Z = np.zeros((n, n))
    b1, b2, b3 = TR.shape[1], TS.shape[1], 2 * n
    basis = sym_basis(n)
    nv = len(basis)
    # X_b = sum_k x_k F_k - F_0. Block 1 = -lmi_R: with x_1 = -gamma, x_R = -R:
    # -lmi_R(R, g) = -lmi_R(0,0,const) - lmi_R(R,0) - g lmi_R(0,1) => F_0 = lmi_R(const),
    # F_1 = lmi_R(0, 1) (coefficient of -g), F_R(ij) = lmi_R(E_ij, 0) (coefficient of -R_ij).
    F = []
    F.append([lmi_R(Z, 0.0, True), lmi_S(Z, 0.0, True), np.block([[Z, np.eye(n)], [np.eye(n), Z]])])
    F.append([lmi_R(Z, 1.0, False), lmi_S(Z, 1.0, False), np.zeros((b3, b3))])
    for (_, E) in basis:
        F.append([lmi_R(E, 0.0, False), np.zeros((b2, b2)), -np.block([[E, Z], [Z, Z]])])
    for (_, E) in basis:
        F.append([np.zeros((b1, b1)), lmi_S(E, 0.0, False), -np.block([[Z, Z], [Z, E]])])
    c = np.zeros(1 + 2 * nv)
    c[0] = -1.0
    return c, [b1, b2, b3], F


def write_sdpa(path, c, blocks, F, comment="", box=0.0):
    """SDPA sparse file; box > 0 adds the LP block -box <= x_i <= box (the bounded version: its
    value is an upper bound of the unbounded one that decreases to it as box grows)."""
    m = len(c)
    with open(path, "w") as f:
        if comment:
            f.write('"' + comment + '"\n')
        sizes = [str(b) for b in blocks] + ([f"-{2 * m}"] if box > 0 else [])
        f.write(f"{m}\n{len(sizes)}\n{' '.join(sizes)}\n")
        f.write(" ".join(repr(float(v)) for v in c) + "\n")
        for k, mats in enumerate(F):
            for b, M in enumerate(mats):
                for j in range(M.shape[0]):
                    for i in range(j + 1):
                        v = 0.5 * (M[i, j] + M[j, i])
                        if abs(v) > 1e-15:
                            f.write(f"{k} {b + 1} {i + 1} {j + 1} {v!r}\n")
        if box > 0:
            lb = len(blocks) + 1
            for i in range(m):  # x_i + box >= 0, box - x_i >= 0
                f.write(f"0 {lb} {2 * i + 1} {2 * i + 1} {-box!r}\n0 {lb} {2 * i + 2} {2 * i + 2} {-box!r}\n")
                f.write(f"{i + 1} {lb} {2 * i + 1} {2 * i + 1} 1.0\n{i + 1} {lb} {2 * i + 2} {2 * i + 2} -1.0\n")


def instance(seed, **kw):
    rng = np.random.default_rng(seed)
    return build(plant(rng, **kw))


# ---------------------------------------------------------------------------------------------
# classification (table): independent check of a pair, CSDP, coevo-sdp


def check_pair(c, blocks, F, x, Y):
    """Independent check: primal value c'x, lambda_min(sum x_i F_i - F_0), dual value <F_0,Y>,
    lambda_min(Y), ||<F_i,Y> - c_i||. Every number from the data and the pair only."""
    out = {}
    if x is not None:
        X = [sum(x[k - 1] * F[k][b] for k in range(1, len(F))) - F[0][b] for b in range(len(blocks))]
        out["pobj"] = float(c @ x)
        out["lmin_X"] = float(min(np.linalg.eigvalsh(Xb).min() for Xb in X))
    if Y is not None:
        out["dobj"] = float(sum(np.sum(F[0][b] * Y[b]) for b in range(len(blocks))))
        out["lmin_Y"] = float(min(np.linalg.eigvalsh(Yb).min() for Yb in Y))
        r = np.array([sum(np.sum(F[k][b] * Y[b]) for b in range(len(blocks))) for k in range(1, len(F))]) - c
        out["dres"] = float(np.linalg.norm(r) / (1 + np.linalg.norm(c)))
    return out


def read_solution(path, m, blocks):
    """CSDP's solution layout (also coevo-sdp --write-solution): line 1 x; '1 b i j v' = X
    (the SDPA primal slack), '2 b i j v' = Y."""
    with open(path) as f:
        x = np.array([float(v) for v in f.readline().split()])
        Y = [np.zeros((b, b)) for b in blocks]
        for line in f:
            t = line.split()
            if len(t) != 5 or t[0] != "2":
                continue
            b, i, j, v = int(t[1]) - 1, int(t[2]) - 1, int(t[3]) - 1, float(t[4])
            if b >= len(blocks):  # the LP block of a bounded version
                continue
            Y[b][i, j] = Y[b][j, i] = v
    return x, Y


def child_cpu():
    """CPU seconds (user + system) of the finished children so far: the machine is shared, so the
    table reports CPU time, not wall time."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_csdp(path, m, blocks, times=None, checker=None):
    """CSDP on path: its status, iterations and pair; with checker (a coevo-sdp binary) also the class
    its pair earns by coevo's check (checked_class), as a fifth value."""
    with tempfile.TemporaryDirectory() as d:
        sol = os.path.join(d, "sol")
        t0 = child_cpu()
        p = subprocess.run(["csdp", path, sol], capture_output=True, text=True, timeout=600)
        if times is not None:
            times.append(child_cpu() - t0)
        status = {0: "solved", 1: "primal_infeasible", 2: "dual_infeasible", 3: "partial",
                  4: "max_iter", 5: "stuck_edge", 6: "stuck_infeasible", 7: "lack_progress",
                  8: "singular", 9: "nan_inf"}.get(p.returncode, str(p.returncode))
        it = None
        for line in p.stdout.splitlines():
            if line.startswith("Iter:"):
                it = int(line.split()[1])
        x, Y = read_solution(sol, m, blocks) if os.path.exists(sol) else (None, None)
        if checker:
            return status, it, x, Y, checked_class(checker, path, sol if os.path.exists(sol) else None, d)
    return status, it, x, Y


def run_coevo(exe, path, m, blocks, times=None):
    with tempfile.TemporaryDirectory() as d:
        sol = os.path.join(d, "sol")
        t0 = child_cpu()
        p = subprocess.run([exe, "--json", "--write-solution", sol, path], capture_output=True, text=True,
                           timeout=600)
        if times is not None:
            times.append(child_cpu() - t0)
        j = json.loads(p.stdout)
        x, Y = read_solution(sol, m, blocks) if os.path.exists(sol) else (None, None)
    return j, x, Y


def parse_seeds(s):
    out = []
    for part in s.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def kw_of(a):
    return dict(n=a.n, m1=a.m1, m2=a.m2, p1=a.p1, p2=a.p2, singular12=a.singular12,
                singular21=a.singular21, axis=a.axis)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("cmd", choices=["write", "table"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("-o", "--out", default="hinf.dat-s")
    ap.add_argument("--dir", default=None, help="table: keep the SDPA files here")
    ap.add_argument("--coevo", default="build/examples/coevo-sdp")
    ap.add_argument("--record", default=None, help="table: append one JSON line per instance to this file")
    ap.add_argument("--no-reference", action="store_true",
                    help="table: skip the bounded versions (no bracket; for timing runs)")
    ap.add_argument("--require-not-worse", choices=["claimed", "checked"], default=None,
                    help="table: exit 1 if coevo's class is below CSDP's on a row: below the class CSDP claims, or "
                         "below the lower of its claim and the class its pair earns by coevo-sdp --check-solution; "
                         "exit 77 (ctest's skip) without csdp")
    for k in ("n", "m1", "m2", "p1", "p2"):
        ap.add_argument("--" + k, type=int, default=3 if k == "n" else 1)
    for k in ("singular12", "singular21", "axis"):
        ap.add_argument("--" + k, action="store_true")
    a = ap.parse_args()
    if a.cmd == "write":
        c, blocks, F = instance(a.seed, **kw_of(a))
        write_sdpa(a.out, c, blocks, F, f"hinf_sdp.py seed {a.seed} {kw_of(a)}")
        print(f"{a.out}: m = {len(c)}, blocks {blocks}")
        return
    if a.require_not_worse and shutil.which("csdp") is None:
        print("table --require-not-worse: csdp is not installed (Debian: coinor-csdp); skipped")
        sys.exit(77)
    d = a.dir or tempfile.mkdtemp()
    os.makedirs(d, exist_ok=True)
    tag = "D12=0" if a.singular12 else "D21=0" if a.singular21 else "axis" if a.axis else "generic"
    if (a.n, a.m1, a.m2, a.p1, a.p2) != (3, 1, 1, 1, 1):
        tag += f" n{a.n} m{a.m1}{a.m2} p{a.p1}{a.p2}"
    c0, blocks0, _ = instance(1, **kw_of(a))
    print(f"(m = {len(c0)}, blocks {' '.join(str(b) for b in blocks0)}; times are CPU seconds of the process)")
    print("| plant | seed | reference bracket [U(1e6) - (U(1e5) - U(1e6)), U(1e6)] | CSDP status, it, s | CSDP c'x, <F0,Y> | "
          "CSDP off | CSDP's pair by coevo's check | coevo status, it, s | returned by | coevo c'x, <F0,Y> | coevo off |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    worse_claimed = worse_checked = 0
    record = open(a.record, "a") if a.record else None
    for s in parse_seeds(a.seeds):
        c, blocks, F = instance(s, **kw_of(a))
        path = os.path.join(d, f"hinf_{tag}_s{s}.dat-s")
        write_sdpa(path, c, blocks, F)
        # reference: bounded versions (|x_i| <= M) solved by coevo-sdp and CSDP. The x of an answer
        # (optimal or reduced accuracy, or CSDP's solved/partial), checked feasible on the original
        # blocks, is feasible for the original problem, so the smaller c'x is an upper bound U(M) of
        # its value; U(M) decreases to it as M grows (docs/sdp.md). The bracket uses the largest
        # two consecutive M (1e4, 1e5, 1e6) whose U are finite and decreasing.
        U = {}
        for M in (() if a.no_reference else (1e4, 1e5, 1e6)):
            bpath = os.path.join(d, f"hinf_{tag}_s{s}_box{M:g}.dat-s")
            write_sdpa(bpath, c, blocks, F, box=M)
            cands = []
            jb, bx, _ = run_coevo(a.coevo, bpath, len(c), blocks)
            cs2, _, bx2, _ = run_csdp(bpath, len(c), blocks)
            for ok, xx in ((jb.get("status") in ("optimal", "reduced_accuracy"), bx), (cs2 in ("solved", "partial"), bx2)):
                if ok and xx is not None and np.all(np.abs(xx) <= M * (1 + 1e-6)):
                    q = check_pair(c, blocks, F, xx, None)
                    if q["lmin_X"] >= -1e-9:  # (the data are O(1): an absolute bound)
                        cands.append(q["pobj"])
            U[M] = min(cands) if cands else float("nan")
        lo = hi = float("nan")
        for M1, M2 in ((1e5, 1e6), (1e4, 1e5)):
            if M1 in U and M2 in U and U[M2] <= U[M1]:
                lo, hi = U[M2] - (U[M1] - U[M2]), U[M2]
                break
        scale = 1 + abs(hi)

        def off(v):
            return max(lo - v, v - hi, 0.0) / scale

        ct, et = [], []
        cs, cit, cx, cY, cs_checked = run_csdp(path, len(c), blocks, ct, checker=a.coevo)
        cc = check_pair(c, blocks, F, cx, cY) if cx is not None else {}
        j, ex, eY = run_coevo(a.coevo, path, len(c), blocks, et)
        ec = check_pair(c, blocks, F, ex, eY) if ex is not None else {}
        nan = float("nan")
        coff = max(off(cc.get('pobj', nan)), off(cc.get('dobj', nan)))
        eoff = max(off(ec.get('pobj', nan)), off(ec.get('dobj', nan)))
        by = returned_by(j.get("message", ""))
        # coevo's class below CSDP's claim, and below the class CSDP's pair bears out
        worse = RANK.get(j.get("status"), 0) < RANK.get(cs, 0)
        worse_pair = RANK.get(j.get("status"), 0) < effective_rank(cs, cs_checked)
        worse_claimed += worse
        worse_checked += worse_pair
        print(f"| {tag} | {s} | [{lo:.8g}, {hi:.8g}] | {cs}, {cit}, {ct[0]:.2f} | {cc.get('pobj', nan):.8g}, "
              f"{cc.get('dobj', nan):.8g} | {coff:.1e} | {cs_checked}{' **coevo worse**' if worse_pair else ''} | "
              f"{j.get('status')}{' **worse than the claim**' if worse else ''}, {j.get('iterations')}, {et[0]:.2f} | {by} | "
              f"{ec.get('pobj', nan):.8g}, {ec.get('dobj', nan):.8g} | {eoff:.1e} |", flush=True)
        if record:
            record.write(json.dumps(dict(tag=tag, seed=s, n=a.n, m=len(c), blocks=blocks, lo=lo, hi=hi, U=list(U.values()),
                                         csdp=dict(status=cs, checked=cs_checked, it=cit, cpu=ct[0], off=coff, **cc),
                                         coevo=dict(status=j.get("status"), it=j.get("iterations"), cpu=et[0], off=eoff,
                                                    message=j.get("message", ""), **ec))) + "\n")
            record.flush()
    print(f"classed worse than CSDP: {worse_claimed} row(s) by CSDP's claimed class, {worse_checked} by the class "
          "its pair bears out (coevo-sdp --check-solution)")
    if a.require_not_worse:
        bad = worse_claimed if a.require_not_worse == "claimed" else worse_checked
        print(f"--require-not-worse {a.require_not_worse}: {'FAIL' if bad else 'ok'}")
        sys.exit(1 if bad else 0)


def returned_by(msg):
    """The name of the run whose pair coevo-sdp returned, from its message's list of runs
    ("[runs: (1) what: outcome, N iterations; ...; returned: run (k)]"); "first run" without a list."""
    i = msg.rfind("[runs:")
    if i < 0:
        return "first run"
    body = msg[i + 6:].rstrip("]")
    k = body.rfind("returned: run (")
    if k < 0:
        return "?"
    idx = body[k + len("returned: run ("):].split(")")[0]
    for part in body[:k].split(";"):
        part = part.strip()
        if part.startswith("(" + idx + ") "):
            return part[len(idx) + 3:].split(":")[0]
    return "run " + idx

if __name__ == "__main__":
    main()
