"""Overhead of the Python bindings (issue 19): coevo.designs.design(inst, "exact") from Python
against the same C++ call (method.for_instance + coevolution::design, timed inside C++ with no
Python in between), on the default instance, interleaved in the same run so that machine load
affects both alike. Target: the Python call within 5 % of the C++ call.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_exact_design.py [--rounds 30] [--json]
"""
import argparse
import json
import statistics
import time

import coevo


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=30, help="interleaved Python / C++ pairs (default 30)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args()
    inst = coevo.dynamics.default_instance()
    design = coevo.designs.design
    bench_cpp = coevo._coevo.designs._bench_exact_design
    design(inst, "exact")  # warm-up (first-call set-up of the registry, page faults)
    bench_cpp(inst, 1)
    py_t, cpp_t = [], []
    omega_py = omega_cpp = None
    for k in range(a.rounds):
        order = (0, 1) if k % 2 == 0 else (1, 0)  # alternate which side goes first
        for side in order:
            if side == 0:
                t0 = time.perf_counter()
                d = design(inst, "exact")
                py_t.append(time.perf_counter() - t0)
                omega_py = d.omega
            else:
                times, omega_cpp = bench_cpp(inst, 1)
                cpp_t.append(times[0])
    assert omega_py == omega_cpp, (omega_py, omega_cpp)  # the same computation
    res = {"instance": "default (N = 10, m = 5, n_F = 100, |E| = 582)", "rounds": a.rounds,
           "python_median_s": statistics.median(py_t), "cpp_median_s": statistics.median(cpp_t),
           "python_min_s": min(py_t), "cpp_min_s": min(cpp_t), "omega": omega_py}
    res["ratio_median"] = res["python_median_s"] / res["cpp_median_s"]
    res["ratio_min"] = res["python_min_s"] / res["cpp_min_s"]
    res["within_5_percent"] = res["ratio_median"] <= 1.05
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        print("exact design on the default instance, %d interleaved rounds" % a.rounds)
        print("  Python call  median %.4f s  min %.4f s" % (res["python_median_s"], res["python_min_s"]))
        print("  C++ call     median %.4f s  min %.4f s" % (res["cpp_median_s"], res["cpp_min_s"]))
        print("  ratio        median %.4f     min %.4f   (target <= 1.05: %s)" %
              (res["ratio_median"], res["ratio_min"], "met" if res["within_5_percent"] else "NOT met"))


if __name__ == "__main__":
    main()
