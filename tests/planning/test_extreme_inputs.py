"""Extreme inputs that had a core-level test only, checked through the Python
API and the command line as a user meets them; and a real process under a memory limit."""

from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
import time

import numpy as np
import pytest

import opah
from opah import DomainError
from opah.cli import main

POLYGON = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 1.0]])


def test_batch_metrics_at_lambda_1e200_is_a_domain_error_not_nan():
    # Was: NaN jerk and distance objectives, reported as values (domain "any").
    with pytest.raises(DomainError, match=r"λ1 = 1e\+?200 exceeds 1e\+?20"):
        opah.batch_metrics(POLYGON, np.array([[1e200, 0.0, 0.0]]), domain="any")
    m = opah.batch_metrics(POLYGON, np.array([[1e6, -1e6, 3.0]]), domain="any")
    assert all(np.isfinite(v).all() for v in m.values())


def test_a_lambda_box_of_1e6_plans_quickly_to_finite_numbers():
    # Was: more than 120 s (exact clearance of one curve at λ ≈ 1e6 took 1.8 s).
    sc = opah.examples.paper(1, samples=30, shape_box=[[-1e6] * 3, [1e6] * 3])
    t0 = time.perf_counter()
    res = opah.plan(sc, keep=20)
    assert time.perf_counter() - t0 < 60
    assert res.ok
    c = res.candidates
    for k in ("op", "partner_op", "length", "clearance"):
        assert np.isfinite(c[k]).all(), k


def test_a_huge_sphere_in_a_scenario_file_is_one_line_naming_it(tmp_path, capsys):
    # Was: radius 1e155 overflowed the norm to an infinite clearance, and the planner accepted
    # a path inside the sphere.
    d = opah.examples.paper(1).to_dict()
    d["obstacles"] = [{"type": "sphere", "center": [30.0, 20.0, 20.0], "radius": 1e155}]
    p = tmp_path / "big.json"
    p.write_text(json.dumps(d), encoding="utf-8")
    for command in ("check", "plan"):
        code = main([command, str(p), *(["--samples", "20", "--quiet"] * (command == "plan"))])
        err = capsys.readouterr().err
        assert code == 1, err
        assert err.count("\n") == 1, err
        assert f"{p}: obstacles[0].radius: radius = 1e155 exceeds" in err, err


def test_a_sphere_holding_the_curve_is_clearance_zero_not_inf():
    c = opah.Curve(POLYGON, [0.1, 0.2, 0.3])
    r = opah.clearance(c, [opah.scene.Sphere([0.0, 0.0, 0.0], 1e50)])
    assert r.distance == 0.0 or r.distance < 0  # inside: not an infinite clearance
    assert math.isfinite(r.distance)


def _limited(limit_bytes):
    def pre():
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    return pre


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS is what Linux enforces")
def test_under_a_memory_limit_huge_samples_end_in_one_line_and_exit_1(tmp_path):
    """A real process with its address space capped at 2 GiB: a plan asked for 10^12 samples
    per polygon (once a "43.7 TiB" allocation) is refused before any allocation, in one line,
    exit 1 — not a MemoryError traceback or an abort."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(os.path.dirname(opah.__file__)), env.get("PYTHONPATH", "")]
    )
    proc = subprocess.run(
        [sys.executable, "-m", "opah", "plan", "--samples", "1e12", "--quiet"],
        preexec_fn=_limited(2 * 2**30),
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.count("\n") == 1 and "TiB" in proc.stderr, proc.stderr
