"""The README's Python section runs as printed (the block after `<!-- snippet: python -->`)."""
import os
import re
import subprocess
import sys


def test_readme_python_snippet_runs(tmp_path, source_dir):
    text = open(os.path.join(source_dir, "README.md")).read()
    m = re.search(r"<!-- snippet: python -->\s*```python\n(.*?)```", text, re.S)
    assert m, "README.md has no python snippet"
    code = m.group(1)
    assert len(code.strip().splitlines()) == 5  # "the first five lines of use"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-c", code], cwd=str(tmp_path), capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert os.path.getsize(tmp_path / "convergence.png") > 10000
