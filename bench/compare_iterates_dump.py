#!/usr/bin/env python3
"""Compare two dumps of binary128 re-solve iterates exactly (issue 16 goal "same iterates",
docs/sdp.md "Which iterate the re-solve returns").

A dump is written by a temporary hook (not in the library) at each re-solve iteration, after the
residuals: a line "it N MERIT", then lines "x ...", "X ...", "Y ..." with every entry v as the two
doubles hi = double(v), lo = double(v - hi) (dense blocks entry by entry, LP blocks as their
diagonal; %.17g). The hook used in session 11 appended, when the environment variable
COEVO_DUMP_ITERATES names a file, exactly that from quad_precision.cpp's quad_run (f0a9c6b) and from
Ipm::run under accept_rounded.

usage: bench/compare_iterates_dump.py OLD_DUMP NEW_DUMP [OFFSET]
  OFFSET: subtracted from NEW's iteration numbers (hinf1: 175, the runs the new solver adds first).
Per common iteration: the merits, and for x, X and Y the largest |old - new| over the entries
divided by the largest |old| entry (exact, hi + lo in Fractions), and how many entries round to a
different double.
"""
import sys
from fractions import Fraction


def load(path):
    out, cur = {}, None
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "it":
            cur = [int(t[1]), float(t[2])]
            continue
        v = list(map(float, t[1:]))
        cur.append((v[0::2], v[1::2]))
        if t[0] == "Y":
            out[(cur[0], len(cur[2][0]), len(cur[4][0]))] = cur
    return out


def main():
    old, new = load(sys.argv[1]), load(sys.argv[2])
    off = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    new = {(k[0] - off, k[1], k[2]): v for k, v in new.items()}
    for k in sorted(set(old) & set(new)):
        a, b = old[k], new[k]
        row = [f"it {k[0]:4d} merit {a[1]:.3e}/{b[1]:.3e}"]
        for name, i in (("x", 2), ("X", 3), ("Y", 4)):
            (ha, la), (hb, lb) = a[i], b[i]
            scale = max(abs(v) for v in ha) or 1.0
            diff = max(abs(Fraction(h1) + Fraction(l1) - Fraction(h2) - Fraction(l2))
                       for h1, l1, h2, l2 in zip(ha, la, hb, lb))
            rounded = sum(1 for h1, h2 in zip(ha, hb) if h1 != h2)
            row.append(f"{name}: {float(diff) / scale:.2e} ({rounded}/{len(ha)} round differently)")
        print("  ".join(row))


if __name__ == "__main__":
    main()
