"""Facial reduction through the Python API (Settings.facial_reduction / facial_reduction_max,
Result.facial_reduction): a QAP relaxation of qap6 size (no strictly feasible Y) written by
scripts/qap_sdp.py ends optimal through facial reduction, its value checked against the facially
reduced file the script writes independently (--reduced), the record's numbers against the
instance's known structure (every feasible Y has trace n + 1), and every iteration counted."""
import os
import subprocess
import sys

import numpy as np
import pytest

import coevo

SOURCE_DIR = os.environ.get("COEVO_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def qap_files(tmp_path, n, seed):
    script = os.path.join(SOURCE_DIR, "scripts", "qap_sdp.py")
    full, reduced = tmp_path / "full.dat-s", tmp_path / "reduced.dat-s"
    subprocess.run([sys.executable, script, str(n), str(seed), str(full)], check=True, capture_output=True)
    subprocess.run([sys.executable, script, "--reduced", str(n), str(seed), str(reduced)], check=True,
                   capture_output=True)
    return coevo.sdp.read_sdpa(str(full)), coevo.sdp.read_sdpa(str(reduced))


def test_qap6_ends_optimal_through_facial_reduction(tmp_path):
    n = 6
    p, p_reduced = qap_files(tmp_path, n, 1)
    seen = []
    r = coevo.sdp.solve(p, callback=lambda info: seen.append(info["iteration"]) or True)
    assert r.status_code == "optimal", r.message
    fr = r.facial_reduction
    assert fr is not None and fr["reductions"] >= 1, r.message
    # the reference: the facially reduced file (script's own face, strictly feasible) solved alone
    ref = coevo.sdp.solve(p_reduced)
    assert ref.status_code == "optimal", ref.message
    scale = 1.0 + abs(ref.dual_objective)
    assert abs(r.dual_objective - ref.dual_objective) <= 1e-7 * scale
    assert abs(r.primal_objective - ref.primal_objective) <= 1e-7 * scale
    # every feasible Y of this relaxation has trace n + 1: the proved bound cannot be below it
    (Y,) = r.Y
    assert np.trace(Y) == pytest.approx(n + 1, rel=1e-8)
    assert n + 1 - 1e-8 <= fr["trace_bound"] <= (n + 1) * (1 + 1e-6)
    # the face: V orthonormal (n^2 + 1) x ((n - 1)^2 + 1), Y = V V' Y V V'
    (V,) = fr["V"]
    assert V.shape == (n * n + 1, (n - 1) ** 2 + 1)
    np.testing.assert_allclose(V.T @ V, np.eye(V.shape[1]), atol=1e-10)
    P = V @ V.T
    assert np.linalg.norm(Y - P @ Y @ P) <= 1e-9 * np.linalg.norm(Y)
    assert fr["value_miss_bound"] <= 1e-8 * (1 + abs(r.primal_objective) + abs(r.dual_objective))
    assert 0 <= fr["off_face_mass_bound"] <= 1e-8 and 0 <= fr["face_angle_bound"] <= 1e-8
    # every iteration counted, the auxiliary problem's too, and the runs named
    assert fr["auxiliary_iterations"] > 0 and fr["reduced_iterations"] > 0
    # (each run reports its start as its iteration 0, numbered on from the runs before)
    assert seen[-1] == r.iterations and sorted(set(seen)) == list(range(r.iterations + 1))
    assert "auxiliary problem" in r.message and "reduced problem" in r.message


def test_facial_reduction_settings(tmp_path):
    p, _ = qap_files(tmp_path, 5, 1)  # qap5 size: the full problem
    off = coevo.sdp.Settings(facial_reduction=coevo.sdp.FacialReduction.Off, facial_reduction_max=2)
    assert off.facial_reduction == coevo.sdp.FacialReduction.Off and off.facial_reduction_max == 2
    r = coevo.sdp.solve(p, off)
    assert r.facial_reduction is None
    assert "facial reduction" not in r.message
    with pytest.raises(ValueError, match="facial_reduction_max"):
        coevo.sdp.solve(p, coevo.sdp.Settings(facial_reduction_max=0))
