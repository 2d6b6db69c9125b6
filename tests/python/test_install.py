"""`cmake --install` puts the package into the prefix's Python path (COEVO_PYTHON_INSTALL_DIR):
imported from there alone, without the build tree, it works."""
import os
import subprocess
import sys

import pytest


def test_installed_package_imports_and_runs(tmp_path):
    build, cmake, dest = (os.environ.get(k) for k in ("COEVO_BUILD_DIR", "COEVO_CMAKE", "COEVO_PYTHON_INSTALL_DIR"))
    if not (build and cmake and dest):
        pytest.skip("not configured with COEVO_INSTALL=ON (or run outside ctest)")
    prefix = tmp_path / "prefix"
    r = subprocess.run([cmake, "--install", build, "--prefix", str(prefix), "--component", "python"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    site = prefix / dest
    assert (site / "coevo" / "__init__.py").exists() and (site / "coevo" / "plot.py").exists()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import coevo, coevo.plot; assert coevo.__file__.startswith(%r), coevo.__file__; "
            "d = coevo.designs.design(coevo.dynamics.default_instance(), 'exact'); "
            "assert d.verified; print(d.omega)" % str(site))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                       cwd=str(tmp_path))
    assert r.returncode == 0, r.stdout + r.stderr
    assert float(r.stdout) > 0
