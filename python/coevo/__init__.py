"""coevo: steering linear dynamical systems driven by noncooperative agents.

Python bindings of the coevo C++ library (docs/python.md). The work stays in C++; NumPy arrays
and scipy.sparse matrices go in and come out.

    import coevo
    inst = coevo.dynamics.default_instance()              # the paper's Figures 3 and 4
    d = coevo.designs.design(inst, "exact")              # (omega, rho), verified
    game = coevo.coevolution.make_market_game(inst, d.omega)
    r = coevo.coevolution.run(game, gne_settings=coevo.gne.Settings(eps_abs=1e-11))

Submodules:
    gne          quadratic games, gnep-anchor/1 files, sets, the GNE solvers
    dynamics     networks (edge lists, scipy.sparse adjacency), the market generator
    problem      the general co-evolution problem (coevo-problem/1)
    coevolution  the co-evolution loop (Algorithm alg:two_layer), per-step callback
    designs      exact / reduced / full / Algorithm 2 designs, frontier, certificates
    sdp          the interior-point SDP solver
    plot         matplotlib figures (Figures 3 and 4, the (omega, rho) frontier)

Errors: coevo.InvalidInput (a ValueError) carries the library's message naming the argument;
coevo.ParseError (an InvalidInput) names the file and the field; a missing file is a
FileNotFoundError; a wrong dtype is a TypeError; anything else a RuntimeError.
"""
import math as _math
import sys as _sys

from . import _coevo
from ._coevo import (  # noqa: F401
    BackendUnavailable,
    InvalidInput,
    ParseError,
    Status,
    __version__,
    coevolution,
    designs,
    dynamics,
    gne,
    has_cholmod,
    has_ipopt,
    problem,
    sdp,
)

# `import coevo.gne` and `from coevo.designs import design` work like for ordinary submodules
for _name in ("gne", "dynamics", "problem", "coevolution", "designs", "sdp"):
    _sys.modules[__name__ + "." + _name] = getattr(_coevo, _name)

__all__ = [
    "BackendUnavailable", "InvalidInput", "ParseError", "Status", "coevolution", "designs",
    "dynamics", "gne", "problem", "sdp", "design_problem", "rho_grid", "plot",
]


def rho_grid(spectral_radius, step=0.01):
    """The rho grid of Algorithm alg:bisection above the spectral radius: k * step for
    k = floor(sr / step) + 1, ..., 1 / step (the grid coevo-design uses)."""
    k0 = max(1, int(_math.floor(spectral_radius / step)) + 1)
    return [k * step for k in range(k0, int(round(1 / step)) + 1)]


def design_problem(pb, methods=("exact", "full", "alg2"), rho=None, omega_min=0.01, frontier=False):
    """Light-touch designs of a general problem (coevo.problem.Problem), the same as
    `coevo-design FILE --methods ...` computes them: each method's (omega, rho) on the rho grid of
    Algorithm alg:bisection (or the largest certified omega at a given rho). Methods: "exact"
    (KYP, certificate/exact_design.hpp), "full" (eq:LMI_test by the SDP solver), "alg2"
    (Algorithm 2's grid answer by the improved search), "reduced" (not applicable to a general
    problem: reported as such).

    Returns a dict: "properties" (Problem.validate()), "light_touch" (the LightTouchProblem),
    "designs" (one dict per method: method, found, verified, omega, rho, message, details) and,
    with frontier=True, "frontier" (rows (method, rho, omega, verified)). Each design dict has the
    keys of coevo-design --json's "designs" entries (method, status, found, verified, omega, rho,
    message, details), details holding the method's own result object under "result".
    """
    props = pb.validate()
    if not props["design_ready"]:
        raise InvalidInput("no design: " + props["message"])
    lt = problem.to_light_touch(pb)
    grid = rho_grid(props["spectral_radius"])
    out = {"properties": props, "light_touch": lt, "designs": [], "frontier": []}
    front = out["frontier"] if frontier else None
    for name in methods:
        if name == "exact":
            d = _design_exact(lt, grid, rho, omega_min, front)
        elif name == "full":
            d = _design_full(lt, grid, rho, omega_min, front)
        elif name == "alg2":
            d = _design_alg2(lt, rho, omega_min)
        elif name == "reduced":  # as coevo-design reports it
            d = _design("reduced", message="not applicable: the reduced design (Theorem 3) needs A = alpha I - tau L "
                                           "and Kbar_i = I", status="not_applicable")
        else:
            raise InvalidInput("methods: unknown design method '%s' (available: exact, full, reduced, alg2)" % name)
        out["designs"].append(d)
    return out


def _design(method, rho=float("nan"), omega=0.0, found=False, verified=False, message="", status=None, **details):
    # status as coevo-design's: "ok", "no_design" or "not_applicable"
    return {"method": method, "status": status or ("ok" if found else "no_design"), "rho": rho, "omega": omega,
            "found": found, "verified": verified, "message": message, "details": details}


def _design_exact(lt, grid, rho, omega_min, front):
    ed = designs.ExactDesigner(lt)
    r = rho
    if rho is None or front is not None:
        for p in ed.frontier(grid).points:
            if front is not None:
                front.append(("exact", p.rho, p.omega, False))
            if rho is None and r is None and p.omega >= omega_min:
                r = p.rho
    if r is None:
        return _design("exact", message="no rho < 1 on the grid certifies omega >= %g" % omega_min)
    res = ed.solve(r)
    found = res.verified and res.omega_certified > 0
    return _design("exact", r, res.omega_certified, found, res.verified, res.message, omega_star=res.omega,
                   h=res.h, backing=res.backing, h_method=res.h_method, result=res)


def _design_full(lt, grid, rho, omega_min, front):
    r = rho
    if front is not None:
        for p in designs.lmi_frontier(lt, grid, 1e-6, "exact"):
            front.append(("full", p.rho, p.omega, p.certified))
            if rho is None and r is None and p.certified and p.omega >= omega_min:
                r = p.rho
    elif rho is None:
        lo, hi = -1, len(grid)  # grid[hi] feasible (sentinel), grid[lo] not
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if designs.certify(lt, omega_min, grid[mid]).verified:
                hi = mid
            else:
                lo = mid
        if hi < len(grid):
            r = grid[hi]
    if r is None:
        return _design("full", message="no rho < 1 on the grid certifies omega >= %g" % omega_min)
    w = designs.largest_omega(lt, r, 1e-7, "bisection")
    return _design("full", r, w.omega, w.certified, w.certified and w.certificate.verified,
                   w.certificate.message if w.certified else "eq:LMI_test not verified at any omega > 0",
                   result=w)


def _design_alg2(lt, rho, omega_min):
    if rho is not None:
        w = designs.largest_omega(lt, rho)
        return _design("alg2", rho, w.omega, w.certified, w.certified and w.certificate.verified, "", result=w)
    a = designs.improved_search(lt, omega_min, 0.01)
    return _design("alg2", a.grid_rho, a.grid_omega, a.certified, a.certified and a.certificate.verified,
                   "" if a.certified else "Algorithm 2 found no certified (omega, rho)",
                   omega_refined=a.omega, result=a)


def __getattr__(name):  # coevo.plot is imported on first use (matplotlib is slow to import)
    if name == "plot":
        import importlib
        return importlib.import_module(__name__ + ".plot")
    raise AttributeError("module 'coevo' has no attribute %r" % name)
