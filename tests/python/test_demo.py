"""examples/python: the script and the notebook hold the same code and run end to end; the data
behind coevo.plot's Figures 3 and 4 and the frontier are coevo-market --out's CSV data."""
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import coevo

EXAMPLES = os.path.join(os.environ.get("COEVO_SOURCE_DIR", "."), "examples", "python")
SCRIPT = os.path.join(EXAMPLES, "coevo_demo.py")
NOTEBOOK = os.path.join(EXAMPLES, "coevo_demo.ipynb")
FIGURES = ["co_evol.png", "convergence.png", "frontier.png", "own_co_evol.png", "own_convergence.png",
           "own_frontier.png"]


def script_code_cells():
    cells = re.split(r"^# %%", open(SCRIPT).read(), flags=re.M)[1:]
    return [c.partition("\n")[2].strip("\n") for c in cells if not c.startswith(" [markdown]")]


def test_notebook_is_the_script():
    nb = json.load(open(NOTEBOOK))
    code = ["".join(c["source"]).strip("\n") for c in nb["cells"] if c["cell_type"] == "code"]
    assert code == script_code_cells(), ("coevo_demo.ipynb and coevo_demo.py differ: regenerate the notebook with "
                                         "examples/python/script_to_notebook.py")


def check_figures(out):
    for f in FIGURES:
        path = os.path.join(out, f)
        assert os.path.getsize(path) > 10000, path
        assert open(path, "rb").read(8) == b"\x89PNG\r\n\x1a\n", path


def test_script_runs_end_to_end(tmp_path):
    env = dict(os.environ, COEVO_DEMO_OUT=str(tmp_path), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, SCRIPT], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "converged" in r.stdout
    check_figures(tmp_path)


def test_notebook_runs_end_to_end(tmp_path):
    try:
        import nbconvert  # noqa: F401
        import ipykernel  # noqa: F401
    except ImportError as e:
        pytest.skip("nbconvert / ipykernel not importable by %s (%s): the script form is run instead "
                    "(Debian: jupyter-nbconvert python3-ipykernel)" % (sys.executable, e))
    env = dict(os.environ, COEVO_DEMO_OUT=str(tmp_path / "fig"), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
                        "--ExecutePreprocessor.timeout=600", "--output-dir", str(tmp_path), NOTEBOOK],
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    executed = json.load(open(tmp_path / "coevo_demo.ipynb"))
    errors = [o for c in executed["cells"] for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    images = [o for c in executed["cells"] for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert len(images) == len(FIGURES)  # the notebook shows every figure it writes
    check_figures(tmp_path / "fig")


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    return header, rows


def test_figure_data_are_coevo_market_s(cli, tmp_path):
    cli("coevo-market", "--json", "--quiet", "--no-plots", "--out", tmp_path)
    inst = coevo.dynamics.generate_market(coevo.dynamics.MarketSettings())
    designs = [coevo.designs.design(inst, m) for m in ("exact", "reduced")]
    omega = next(d.omega for d in designs if d.found and d.verified)
    sim = coevo.coevolution.run(coevo.coevolution.make_market_game(inst, omega),
                                gne_settings=coevo.gne.Settings(eps_abs=1e-11),
                                settings=coevo.coevolution.Settings(eps=1e-10))
    # Fig. fig:co_evol: states.csv and decisions.csv (17 significant digits)
    _, rows = read_csv(tmp_path / "states.csv")
    np.testing.assert_allclose(sim.states, np.array(rows, dtype=float)[:, 1:], rtol=1e-12, atol=1e-14)
    _, rows = read_csv(tmp_path / "decisions.csv")
    np.testing.assert_allclose(sim.decisions, np.array(rows, dtype=float)[:, 1:], rtol=1e-12, atol=1e-14)
    # Fig. fig:convergence: the distance column and the rho^k bounds
    header, rows = read_csv(tmp_path / "convergence.csv")
    conv = np.array(rows, dtype=float)
    np.testing.assert_allclose(coevo.plot.distances(sim), conv[:, 1], rtol=1e-10, atol=1e-14)
    e0 = coevo.plot.distances(sim)[0]
    for d in designs:
        col = header.index("bound_" + d.method)
        np.testing.assert_allclose(e0 * d.rho ** conv[:, 0], conv[:, col], rtol=1e-10)
    # the frontier: rho grid from ceil(100 sr) / 100, largest certified omega per method
    _, rows = read_csv(tmp_path / "frontier.csv")
    sr = designs[0].spectral_radius
    rhos = [r / 100 for r in range(int(np.ceil(sr * 100)), 100)]
    for d in designs:
        ref = [(float(r[1]), float(r[2]), r[3] == "1") for r in rows if r[0] == d.method]
        got = coevo.designs.frontier(inst, d.method, rhos)
        assert len(got) == len(ref)
        for g, (rho, w, verified) in zip(got, ref):
            assert abs(g.rho - rho) <= 1e-15 and g.verified == verified
            assert abs(g.omega - w) <= 1e-12 * max(1.0, w)
