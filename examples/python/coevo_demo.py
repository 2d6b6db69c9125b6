# %% [markdown]
# # coevo from Python: the influencer market, then a system of your own
#
# The same as `coevo-market` (the paper's Figures 3 and 4 and the (omega, rho) frontier), then a
# small co-evolution problem defined from NumPy arrays: designed, simulated and plotted.
# `coevo_demo.ipynb` is this script as a notebook (cells split at the `# %%` lines).
#
#     PYTHONPATH=build/python python3 examples/python/coevo_demo.py [OUT_DIR]

# %%
import os
import sys

import matplotlib
matplotlib.use("Agg")  # figures go to PNG files
import numpy as np

import coevo
import coevo.plot

out_dir = os.environ.get("COEVO_DEMO_OUT") or (sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-")
                                               else os.path.join("out", "python-demo"))
os.makedirs(out_dir, exist_ok=True)
print("coevo", coevo.__version__, "- figures in", out_dir)


def save(fig, name):
    """Writes the figure as PNG (and shows it when run as a notebook)."""
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=100)
    if "ipykernel" in sys.modules:
        from IPython.display import Image, display
        display(Image(filename=path))

# %% [markdown]
# ## 1. The market of Figures 3 and 4
# N = 10 firms, m = 5 influencers, n_F = 100 followers, 582 edges (seed 2024). Each certificate
# method gives the light-touch gain omega and the certified contraction rate rho.

# %%
inst = coevo.dynamics.default_instance()
print(inst, "tau =", inst.tau)
designs = [coevo.designs.design(inst, m) for m in ("exact", "reduced")]
for d in designs:
    print("%-8s omega = %.6f at rho = %.2f, verified: %s (%.3f s)" % (d.method, d.omega, d.rho, d.verified, d.time_s))

# %% [markdown]
# Algorithm 1 at the first verified design's omega, with a progress callback every 20 steps.

# %%
omega = next(d.omega for d in designs if d.found and d.verified)
game = coevo.coevolution.make_market_game(inst, omega)


def progress(step):
    if step.k % 20 == 0:
        print("step %3d  ||x_{k+1} - x_k|| = %.3e  GNE: %d iterations" % (step.k, step.step_norm, step.gne_iterations))


sim = coevo.coevolution.run(game, np.zeros(inst.n_F), gne_settings=coevo.gne.Settings(eps_abs=1e-11),
                            settings=coevo.coevolution.Settings(eps=1e-10), callback=progress)
print(sim.message)
print("observed rate %.4f <= certified rho %.2f; def:e_GNEP residual %.2e" %
      (sim.observed_rate, designs[0].rho, sim.equilibrium.residual))
assert sim.converged and sim.observed_rate <= designs[0].rho

# %%
sr = designs[0].spectral_radius
rhos = [r / 100 for r in range(int(np.ceil(sr * 100)), 100)]
fronts = {d.method: coevo.designs.frontier(inst, d.method, rhos) for d in designs}
save(coevo.plot.co_evolution(sim), "co_evol.png")
save(coevo.plot.convergence(sim, designs), "convergence.png")
save(coevo.plot.frontier(fronts), "frontier.png")

# %% [markdown]
# ## 2. A system of your own, from NumPy arrays
# Three coupled storage levels x (n = 3) driven by one input u (m = 1); two agents choose
# y_i in [0, 2] and the regulator sets u = omega (y_1 + y_2) (eq:controller with Kbar_i = 1).
# Agent i tracks its own set point: J_i = 1/2 ||x+ - xbar_i||^2_{Q_i} + 1/2 r_i y_i^2
# (eq:costfun_new); they share a capacity y_1 + y_2 <= 3.

# %%
A = np.array([[0.6, 0.2, 0.0],
              [0.1, 0.5, 0.2],
              [0.0, 0.2, 0.7]])
B = np.array([[1.0], [0.3], [0.1]])
agents = [
    coevo.problem.Agent(Kbar=np.eye(1), xbar=np.array([2.0, 1.0, 0.5]), Q=np.array([1.0, 0.5, 0.2]),
                        R=0.5 * np.eye(1), local=coevo.gne.Box([0.0], [2.0]), name="north"),
    coevo.problem.Agent(Kbar=np.eye(1), xbar=np.array([1.0, 1.5, 1.0]), Q=1.0,
                        R=1.0 * np.eye(1), local=coevo.gne.Box([0.0], [2.0]), name="south"),
]
shared = [(np.array([[1.0, 1.0]]), np.array([3.0]))]  # C y <= d
pb = coevo.problem.Problem(A, B, agents, shared, x0=np.zeros(3), name="storage")
print(pb.validate())

# %%
own = coevo.design_problem(pb, ("exact", "full", "alg2"), frontier=True)
for d in own["designs"]:
    print("%-6s omega = %.6f at rho = %.2f, verified: %s" % (d["method"], d["omega"], d["rho"], d["verified"]))
best = next(d for d in own["designs"] if d["found"] and d["verified"])
own_sim = coevo.coevolution.run(coevo.problem.make_game(pb, best["omega"]), pb.x0,
                                gne_settings=coevo.gne.Settings(eps_abs=1e-12),
                                settings=coevo.coevolution.Settings(eps=1e-10))
print(own_sim.message, "- observed rate %.4f, certified rho %.2f" % (own_sim.observed_rate, best["rho"]))
assert own_sim.converged and own_sim.observed_rate <= best["rho"]

# %%
curves = {}
for method, rho, w, _ in own["frontier"]:
    curves.setdefault(method, ([], []))
    curves[method][0].append(rho)
    curves[method][1].append(w)
save(coevo.plot.co_evolution(own_sim), "own_co_evol.png")
save(coevo.plot.convergence(own_sim, [best]), "own_convergence.png")
save(coevo.plot.frontier({k: tuple(v) for k, v in curves.items()}), "own_frontier.png")
print("wrote", sorted(f for f in os.listdir(out_dir) if f.endswith(".png")))
