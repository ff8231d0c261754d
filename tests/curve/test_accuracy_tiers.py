"""The accuracy tiers of ``opah.batch_metrics``: "fast" at its documented tolerance.

docs/accuracy.md documents the fast tier as every integral to 1e-6 relative (requested, with
the same Gauss–Kronrod error estimate as the default tier). These tests hold it to exactly
that against an independent reference (scipy's QUADPACK through ``opah.curve.reference``) and
against the default tier, whose own error (≤ 1e-8, 1e-11 for the length) is far below it.
"""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah import _core, errors
from opah.curve.reference import ReferenceCurve
from opah.errors import OpahError

P = np.array([[27.25, 9, 14], [22, 15, 12], [22, 14, 22], [37.25, 29, 29]], dtype=float)
INTEGRALS = (
    "length",
    "curvature_energy",
    "mean_curvature",
    "mean_abs_torsion",
    "distance_objective",
)


def _shapes(n, seed):
    """Uniform λ in the paper's box, and a fifth near λ3 → 3 (small end speed, κ spikes)."""
    rng = np.random.default_rng(seed)
    s = np.column_stack([rng.uniform(-2, 1, n), rng.uniform(-1, 2, n), rng.uniform(-1, 3, n)])
    s[: n // 5, 2] = rng.uniform(2.99, 3.0, n // 5)
    return s


@pytest.mark.parametrize(
    "polygon",
    [P, np.array([[0, 0, 0], [1, 2, 0.5], [3, -1, 2], [4, 1, 1]], dtype=float)],
    ids=["example1_r4", "twisted"],
)
def test_fast_tier_against_an_independent_reference(polygon):
    s = _shapes(10, seed=3)
    m = opah.batch_metrics(polygon, s, domain="any", accuracy="fast")
    for i in range(len(s)):
        ref = ReferenceCurve(polygon, s[i])
        want = {
            "length": ref.length(),
            "curvature_energy": ref.curvature_energy(),
            "mean_curvature": ref.mean_curvature(),
            "mean_abs_torsion": ref.mean_abs_torsion(),
            "distance_objective": ref.distance_objective(),
        }
        for k, v in want.items():
            # 1e-6 requested; the reference's own error (≤ 1e-10) cannot decide the outcome.
            assert abs(m[k][i] - v) <= 1e-6 * abs(v), (k, s[i], m[k][i], v)
        assert m["jerk_energy"][i] == pytest.approx(ref.jerk_energy(), rel=1e-12)


def test_fast_tier_against_the_default_tier():
    s = _shapes(3000, seed=4)
    fast = opah.batch_metrics(P, s, domain="any", accuracy="fast")
    default = opah.batch_metrics(P, s, domain="any")
    for k in INTEGRALS:
        # fast: ≤ 1e-6; default: ≤ 1e-8 of the same value.
        np.testing.assert_allclose(fast[k], default[k], rtol=1.01e-6, atol=0, err_msg=k)
    # The jerk energy is closed form: the same numbers in both tiers.
    np.testing.assert_array_equal(fast["jerk_energy"], default["jerk_energy"])
    # And "default" is the default.
    again = opah.batch_metrics(P, s, domain="any", accuracy="default")
    for k in opah.METRICS:
        np.testing.assert_array_equal(again[k], default[k])


def test_fast_tier_with_a_scene_keeps_the_clearance():
    scene = [{"type": "sphere", "center": [25.0, 14.0, 18.0], "radius": 1.0}]
    s = _shapes(200, seed=5)
    fast = opah.batch_metrics(P, s, domain="any", scene=scene, margin=0.5, accuracy="fast")
    default = opah.batch_metrics(P, s, domain="any", scene=scene, margin=0.5)
    np.testing.assert_array_equal(fast["clearance"], default["clearance"])
    np.testing.assert_array_equal(fast["valid"], default["valid"])
    np.testing.assert_allclose(fast["length"], default["length"], rtol=1.01e-6)


@pytest.mark.parametrize("bad", ["exact", "FAST", "", None, 1])
def test_unknown_accuracy_is_an_input_error(bad):
    with pytest.raises(OpahError, match="accuracy"):
        opah.batch_metrics(P, _shapes(5, seed=6), domain="any", accuracy=bad)


def test_work_counters_add_up_and_follow_the_tiers():
    # The benches' counters (opah._core.batch_metrics_work): rule evaluations of 32 lanes,
    # 2 square roots + 1 division per bending lane and 4 square roots per distance lane.
    s = _shapes(5000, seed=5)  # two of the binding's 4096-row chunks
    w = _core.batch_metrics_work(P, s, "nonnegative")
    n, b, d = w["samples"], w["bending_rules"], w["distance_rules"]
    assert n == w["converged"] == len(s)
    assert b >= 2 * n and d >= 2 * n  # the default tier starts both groups from the halves
    assert w["sqrt_per_sample"] == pytest.approx(32 * (2 * b + 4 * d) / n, rel=1e-15)
    assert w["div_per_sample"] == pytest.approx(32 * b / n, rel=1e-15)
    head = _core.batch_metrics_work(P, s[:1234], "nonnegative")
    tail = _core.batch_metrics_work(P, s[1234:], "nonnegative")
    for k in ("samples", "bending_rules", "distance_rules", "converged"):
        assert head[k] + tail[k] == w[k], k
    fast = _core.batch_metrics_work(P, s, "nonnegative", accuracy="fast")
    assert n <= fast["distance_rules"] < d and fast["bending_rules"] <= b


@pytest.mark.parametrize(
    ("shapes", "error", "match"),
    [
        ([[0.0, 0.0, 3.5]], "DomainError", r"shapes row 0, λ3"),
        ([[0.0, 0.0]], "ArrayShapeError", "shapes"),
        ([[0.0, np.nan, 0.0]], "NonFiniteError", "shapes"),
    ],
)
def test_work_counters_reject_bad_shapes(shapes, error, match):
    with pytest.raises(getattr(errors, error), match=match):
        _core.batch_metrics_work(P, np.array(shapes, dtype=float), "nonnegative")
