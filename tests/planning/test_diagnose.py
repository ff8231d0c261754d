"""Why a plan is infeasible: the diagnosis, against one opah.clearance() per curve."""

from __future__ import annotations

from collections import Counter

import numpy as np

import opah
from opah import _core
from opah.engine import Stream
from opah.engine.stream import root_seed
from opah.planning.diagnose import diagnose


def _blocked_one_by_one(sc, stream, per_polygon=64) -> Counter:
    """The reference: the public, validating clearance() of each curve in turn."""
    blocked: Counter = Counter()
    for k, p in enumerate(sc.polygons()):
        a, b = stream.shapes(k, 0)
        for lam in np.concatenate([a, b])[:per_polygon]:
            c = opah.clearance(opah.Curve(p, lam, domain="any"), sc.obstacles, sc.tool_radius)
            if c.distance < sc.margin and c.obstacle_index is not None:
                blocked[(k, c.obstacle_index)] += 1
    return blocked


def test_batch_nearest_is_clearance_of_each_curve():
    sc = opah.examples.paper(1)
    p = sc.polygons()[3]
    shapes = np.random.default_rng(5).uniform(-1.0, 2.0, (40, 3))
    d, ob = _core.batch_nearest(p, shapes, sc.obstacles.core, "any")
    assert d.shape == ob.shape == (40,) and ob.dtype == np.int64
    for i, lam in enumerate(shapes):
        c = opah.clearance(opah.Curve(p, lam, domain="any"), sc.obstacles)
        assert d[i] == c.distance and ob[i] == c.obstacle_index  # the same bits
    empty = opah.scene.Scene()
    d0, ob0 = _core.batch_nearest(p, shapes[:3], empty.core, "any")
    assert np.all(np.isinf(d0)) and np.all(ob0 == -1)


def test_infeasible_plan_names_the_obstacle_that_blocked_most():
    sc = opah.examples.paper(1).replace(margin=6.0, samples=200)
    result = opah.plan(sc, keep=20)
    assert result.status == "infeasible" and result.pair is None
    assert result.reason == diagnose(sc, root_seed(sc.seed), "uniform")
    stream = Stream(root_seed(sc.seed), sc.samples, sc.shape_box, "uniform")
    blocked = _blocked_one_by_one(sc, stream)
    assert sum(blocked.values()) > 0
    by_ob: Counter = Counter()
    for (_, o), v in blocked.items():
        by_ob[o] += v
    ob_all, n_all = by_ob.most_common(1)[0]
    (k, ob), n = blocked.most_common(1)[0]
    assert result.reason == (
        f"no pair of curves cleared every obstacle by the margin 6: obstacle {ob_all} "
        f"({sc.obstacles[ob_all].TYPE}) blocked most often ({n_all} of the sampled curves), "
        f"polygon {k + 1} most often against obstacle {ob} ({n})"
    )


def test_the_diagnosis_takes_the_tool_radius_the_sampling_and_obstacle_0():
    # Example 2 at margin 1.5 with a 0.25 tool, Sobol draws: half the sampled curves are
    # blocked, and the polygon blocked most often by one obstacle is polygon 6 by obstacle 0.
    sc = opah.examples.paper(2).replace(margin=1.5, samples=200, tool_radius=0.25)
    stream = Stream(root_seed(sc.seed), sc.samples, sc.shape_box, "sobol")
    blocked = _blocked_one_by_one(sc, stream)
    assert 0 < sum(blocked.values()) < 64 * len(sc.polygons())
    (k, ob), n = blocked.most_common(1)[0]
    assert (k, ob) == (5, 0)
    by_ob: Counter = Counter()
    for (_, o), v in blocked.items():
        by_ob[o] += v
    ob_all, n_all = by_ob.most_common(1)[0]
    assert diagnose(sc, root_seed(sc.seed), "sobol") == (
        f"no pair of curves cleared every obstacle by the margin 1.5: obstacle {ob_all} "
        f"({sc.obstacles[ob_all].TYPE}) blocked most often ({n_all} of the sampled curves), "
        f"polygon 6 most often against obstacle 0 ({n})"
    )


def test_a_diagnosis_with_no_blocked_sample_says_so():
    # At a 1e-3 margin none of Example 1's 64 first curves per polygon comes that close.
    sc = opah.examples.paper(1).replace(margin=1e-3, samples=200)
    stream = Stream(root_seed(sc.seed), sc.samples, sc.shape_box, "uniform")
    assert sum(_blocked_one_by_one(sc, stream).values()) == 0
    assert diagnose(sc, root_seed(sc.seed), "uniform") == "no pair of curves cleared every obstacle"
