"""Shared fixtures of the Python tests: where the CLIs, the sources and the shared data are
(set by ctest: tests/python/register.cmake), and a runner for the CLIs' --json output."""
import json
import os
import subprocess

import pytest


def _dir(var):
    d = os.environ.get(var, "")
    return d if d and os.path.isdir(d) else None


SOURCE_DIR = _dir("COEVO_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SHARED_DIR = _dir("COEVO_SHARED_DIR")
CLI_DIR = _dir("COEVO_CLI_DIR")


@pytest.fixture
def cli():
    """cli("coevo-market", "--json", ...) -> the parsed JSON object (any exit code)."""
    if CLI_DIR is None:
        pytest.skip("the command-line tools are not built (COEVO_BUILD_EXAMPLES=OFF or COEVO_CLI_DIR unset)")

    def run(tool, *args):
        out = subprocess.run([os.path.join(CLI_DIR, tool), *map(str, args)], capture_output=True, text=True,
                             timeout=600)
        return json.loads(out.stdout)
    return run


@pytest.fixture
def shared():
    """The shared data folder (COEVO_SHARED_DIR), or a skip saying why."""
    if SHARED_DIR is None:
        pytest.skip("the shared data folder is absent (COEVO_SHARED_DIR=%r): configure with "
                    "-DCOEVO_SHARED_DIR=/path/to/shared" % os.environ.get("COEVO_SHARED_DIR", ""))
    return SHARED_DIR


@pytest.fixture
def source_dir():
    return SOURCE_DIR
