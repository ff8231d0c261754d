"""The certify stage's clearances are each kept curve's own: every row of a plan's candidate
table, both curves, with a tool radius, on several polygons, against the distance to the
point obstacles measured densely with numpy (then refined with scipy)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import opah
from opah.paper.examples import paper

RHO = 0.05


def _distance(curve, points) -> float:
    t = np.linspace(0.0, 1.0, 4001)
    d = np.linalg.norm(curve.evaluate(t)[:, None, :] - points[None], axis=2)
    best = np.inf
    for j in range(len(points)):
        i = int(np.argmin(d[:, j]))
        res = minimize_scalar(
            lambda u, j=j: float(np.linalg.norm(curve.evaluate(u) - points[j])),
            bounds=(t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]),
            method="bounded",
            options={"xatol": 1e-13},
        )
        best = min(best, res.fun, d[i, j])
    return float(best)


@pytest.fixture(scope="module")
def planned():
    sc = paper(1, candidates=[[0, 1], [14, 15], [16, 17]], tool_radius=RHO)
    return opah.plan(sc, samples=400, seed=3, keep=40)


def test_every_kept_curve_has_its_own_certified_clearance_less_the_tool(planned):
    r = planned
    sc, c = r.scenario, r.candidates
    assert r.status == "ok" and len(np.unique(c["polygon"])) >= 2
    pts = sc.waypoints
    polys = sc.polygons()
    for i in range(len(c["polygon"])):
        p = polys[c["polygon"][i]]
        for col, shape in (("clearance", "shape"), ("partner_clearance", "partner_shape")):
            want = _distance(opah.Curve(p, c[shape][i], domain="any"), pts) - RHO
            # The certified value is an actual curve point's distance: never below the
            # truth, within the default tolerance (1e-9 × the polygon's size) above it.
            assert c[col][i] == pytest.approx(want, abs=1e-7), (i, col)
            assert c[col][i] >= sc.margin
    # The chosen pair reports the same numbers.
    k = int(np.flatnonzero(c["is_candidate"])[0])
    assert (r.pair.clearance, r.pair.partner_clearance) == (
        c["clearance"][k],
        c["partner_clearance"][k],
    )
