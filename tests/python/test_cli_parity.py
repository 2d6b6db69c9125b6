"""The Python calls give the C++ command-line tools' answers on the same inputs, to 1e-12
(relative; both run the same library code on the same data, so the numbers agree to the bit in
practice): coevo-market on the default instance, coevo-gne on the shared GNEP set, coevo-sdp on
SDPLIB files, coevo-design on examples/problems/*.json."""
import glob
import math
import os

import numpy as np
import pytest

import coevo

TOL = 1e-12


def close(a, b, what):
    if a is None or b is None:
        assert a is None and b is None, "%s: %r vs %r" % (what, a, b)
        return
    a, b = float(a), float(b)
    if math.isnan(a) and math.isnan(b):
        return
    assert abs(a - b) <= TOL * max(1.0, abs(a), abs(b)), "%s: python %r, CLI %r" % (what, a, b)


def num(v):  # the CLIs write non-finite numbers as null
    return v if v is not None and math.isfinite(v) else None


# ---- coevo-market on the default instance (Figures 3 and 4)

def test_market_default_instance_matches_coevo_market(cli):
    ref = cli("coevo-market", "--json", "--quiet")
    assert ref["status"] == "ok"
    inst = coevo.dynamics.generate_market(coevo.dynamics.MarketSettings())  # the CLI's defaults
    assert inst.N == ref["instance"]["N"] and inst.n_F == ref["instance"]["nF"]
    assert inst.num_edges == ref["instance"]["E"]
    close(inst.tau, ref["instance"]["tau"], "tau")
    designs = []
    for c in ref["certificates"]:
        d = coevo.designs.design(inst, c["method"])
        designs.append(d)
        assert d.found == c["found"] and d.verified == c["verified"], c["method"]
        assert d.status.text == c["status"]
        assert d.message == c["message"]
        close(d.omega, c["omega"], c["method"] + " omega")
        close(d.rho, c["rho"], c["method"] + " rho")
    close(designs[0].spectral_radius, ref["instance"]["spectral_radius_A"], "spectral radius of A_F")
    omega = next(d.omega for d in designs if d.found and d.verified)
    sim = ref["simulation"]
    close(omega, sim["omega"], "simulated omega")
    game = coevo.coevolution.make_market_game(inst, omega)
    r = coevo.coevolution.run(game, np.zeros(inst.n_F), solver="solodov-tseng",
                              gne_settings=coevo.gne.Settings(eps_abs=1e-11),
                              settings=coevo.coevolution.Settings(eps=1e-10, max_iter=1000))
    assert r.converged == sim["converged"] and r.steps == sim["steps"]
    assert r.status.text == sim["status"] and r.message == sim["message"]
    assert r.total_gne_iterations == sim["total_gne_iterations"]
    assert r.state_constraint_active == sim["state_constraint_active"]
    close(r.observed_rate, sim["observed_rate"], "observed rate")
    for key in ("residual", "steady_state_residual", "gne_residual", "best_response_decrease"):
        ck = "equilibrium_residual" if key == "residual" else key
        close(num(getattr(r.equilibrium, key)), sim[ck], key)


def test_default_instance_is_the_generated_one():
    a = coevo.dynamics.default_instance()
    b = coevo.dynamics.generate_market(coevo.dynamics.MarketSettings())
    assert (a.A_F != b.A_F).nnz == 0 and (a.B_F != b.B_F).nnz == 0
    np.testing.assert_array_equal(a.xbar, b.xbar)
    np.testing.assert_array_equal(a.budget, b.budget)


# ---- coevo-gne on the shared GNEP test set

def gnep_files():
    from conftest import SHARED_DIR
    if SHARED_DIR is None:
        return ["<absent>"]
    return sorted(glob.glob(os.path.join(SHARED_DIR, "gnep", "*.json")))


@pytest.mark.parametrize("solver", ["solodov-tseng", "extragradient", "pfb"])
@pytest.mark.parametrize("path", gnep_files(), ids=os.path.basename)
def test_gnep_file_matches_coevo_gne(cli, shared, path, solver):
    if solver != "solodov-tseng" and os.path.basename(path) == "vi_fukushima1986.json":
        pytest.skip("nonlinear local set (an Ipopt projection per step): 10-20 s a solver, the default one is compared")
    ref = cli("coevo-gne", path, "--json", "--solver", solver)
    prob = coevo.gne.read_gnep(path)
    assert prob.id == ref["id"] and prob.problem_class == ref["class"]
    if not prob.variational_reformulation:
        assert ref["status"] == "not_applicable"
        return
    r = prob.game.solve(solver, coevo.gne.Settings(eps_abs=1e-10, max_iter=100000))
    assert r.message == ref["message"]
    assert r.iterations == ref["iterations"]
    np.testing.assert_allclose(r.y, ref["x"], rtol=TOL, atol=TOL)
    np.testing.assert_allclose(r.multipliers, ref["multipliers"], rtol=TOL, atol=TOL)
    close(num(r.natural_residual), ref["natural_residual"], "natural residual")
    if "best_response_max_decrease" in ref:
        br = prob.game.best_response_check(r.y)
        close(br["max_decrease"], ref["best_response_max_decrease"], "best-response decrease")


# ---- coevo-sdp on SDPLIB files

@pytest.mark.parametrize("name", ["control1", "hinf1", "truss1", "theta1", "qap5", "infp1"])
def test_sdplib_matches_coevo_sdp(cli, shared, name):
    path = os.path.join(shared, "sdplib", name + ".dat-s")
    if not os.path.exists(path):
        pytest.skip(path + " is absent")
    ref = cli("coevo-sdp", path, "--json")
    p = coevo.sdp.read_sdpa(path)
    assert p.num_variables == ref["m"] and p.num_blocks == ref["blocks"]
    r = coevo.sdp.solve(p)
    assert r.status_code == ref["status"] and r.status.text == ref["detail"]
    assert r.iterations == ref["iterations"] and r.message == ref["message"]
    for key in ("primal_objective", "dual_objective", "rel_gap", "primal_infeasibility", "dual_infeasibility"):
        close(num(getattr(r, key)), ref[key], key)


# ---- coevo-design on the worked problems

@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(os.environ.get("COEVO_SOURCE_DIR", "."),
                                                               "examples", "problems", "*.json"))),
                         ids=os.path.basename)
def test_problem_file_matches_coevo_design(cli, path):
    ref = cli("coevo-design", path, "--json", "--quiet", "--methods", "exact,full,reduced,alg2")
    pb = coevo.problem.read_problem(path)
    out = coevo.design_problem(pb, ("exact", "full", "reduced", "alg2"))
    props = out["properties"]
    for key in ("n", "m", "N", "p", "symmetric_A", "kbar_identity", "kbar_uniform"):
        assert props[key] == ref["problem"][key], key
    close(props["spectral_radius"], ref["problem"]["spectral_radius_A"], "spectral radius")
    close(out["light_touch"].theta_hat, ref["problem"]["theta_hat"], "theta_hat")
    for d, c in zip(out["designs"], ref["designs"], strict=True):
        assert d["method"] == c["method"] and d["status"] == c["status"] and d["message"] == c["message"]
        assert d["found"] == c["found"] and d["verified"] == c["verified"], d["method"]
        close(d["omega"], c["omega"], d["method"] + " omega")
        close(num(d["rho"]), c["rho"], d["method"] + " rho")
        if d["method"] == "exact":
            close(d["details"]["omega_star"], c["details"]["omega_star"], "omega_star")
            assert d["details"]["backing"] == c["details"]["backing"]
        if d["method"] == "alg2":
            close(d["details"]["omega_refined"], c["details"]["omega_refined"], "omega_refined")
    # the simulation at the first verified design's omega (coevo-design's GNE tolerance 1e-12)
    sim = ref["simulation"]
    omega = next(d["omega"] for d in out["designs"] if d["found"] and d["verified"])
    close(omega, sim["omega"], "simulated omega")
    r = coevo.coevolution.run(coevo.problem.make_game(pb, omega), pb.x0,
                              gne_settings=coevo.gne.Settings(eps_abs=1e-12),
                              settings=coevo.coevolution.Settings(eps=1e-10, max_iter=1000))
    assert r.steps == sim["steps"] and r.converged == sim["converged"]
    assert r.total_gne_iterations == sim["total_gne_iterations"]
    close(num(r.observed_rate), sim["observed_rate_fit"], "observed rate (fit)")
    close(num(r.max_step_ratio), sim["max_step_ratio"], "max step ratio")
    close(num(r.equilibrium.residual), sim["equilibrium_residual"], "equilibrium residual")
