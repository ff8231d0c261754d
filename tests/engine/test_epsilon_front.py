"""The ε-dominance archive (``pareto="epsilon"``, the default front) against brute force.

Why the two properties checked here hold, for the archive A of a set S (boxes
⌊(f − lo)/ε⌋, the non-dominated boxes of S, in each the least curve under an order whose
first key, Σ (f − lo)/ε, is monotone in every objective):

* ε-dominance: a curve p of S lies in box β. If β is kept, its curve a shares the box, so
  a_i − p_i < ε_i. Otherwise a kept box β' ≤ β dominates it, and its curve a has
  a_i < lo_i + (β'_i + 1) ε_i ≤ lo_i + (β_i + 1) ε_i ≤ p_i + ε_i.
* no archive curve is dominated: if q dominated a, q's box would be ≤ a's box; a different
  box would dominate a's (not kept), the same box would hold q before a in the order.

The float box index can differ from the exact one by a rounding at a box edge, so the
ε-dominance check allows a relative 1e-12 of ε (the order of the division's rounding).
"""

from __future__ import annotations

import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import opah
from opah.engine import EpsilonFront, Front
from opah.engine.block import BlockData
from opah.engine.reducers.front import OBJECTIVES
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream
from opah.errors import OpahError
from opah.paper.examples import paper

BLOCK = 512


@pytest.fixture(scope="module")
def scenario():
    return paper(1, candidates=[[0, 1], [14, 15], [16, 17]], samples=3000, seed=11)


@pytest.fixture(scope="module")
def spec(scenario):
    return SweepSpec(
        scenario,
        Stream(np.random.SeedSequence(11), 3000, scenario.shape_box, block_size=BLOCK),
    )


@pytest.fixture(scope="module")
def every_valid_curve(scenario):
    """(objectives (n, 4), ids [(polygon, sample, side)]) of every valid curve, without the
    engine: the whole stream at once, the obstacle check and the metrics of each curve."""
    stream = Stream(np.random.SeedSequence(11), 3000, scenario.shape_box, block_size=BLOCK)
    objs, ids = [], []
    for k, p in enumerate(scenario.polygons()):
        parts = [stream.shapes(k, b) for b in range(stream.blocks_per_polygon)]
        for side in (0, 1):
            sh = np.concatenate([x[side] for x in parts])
            ok = opah.check_obstacles(p, sh, scenario.obstacles, scenario.margin, domain="any")
            met = opah.batch_metrics(p, sh, domain="any")
            o = np.stack([met[n] for n in OBJECTIVES], axis=1)
            rows = np.flatnonzero(ok & np.isfinite(o).all(axis=1))
            objs.append(o[rows])
            ids += [(k, int(s), side) for s in rows]
    return np.concatenate(objs), ids


def _dominated(by: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(len(f),) bool, brute force: some row of ``by`` dominates each row of ``f``."""
    out = np.zeros(len(f), bool)
    for s in range(0, len(f), 512):
        c = f[s : s + 512]
        le = (by[None, :, :] <= c[:, None, :]).all(axis=2)
        lt = (by[None, :, :] < c[:, None, :]).any(axis=2)
        out[s : s + 512] = (le & lt).any(axis=1)
    return out


def _check_archive(arch: np.ndarray, widths: np.ndarray, points: np.ndarray) -> None:
    assert len(arch)
    # No archive point is dominated by any point (so none by the exact front either).
    assert not _dominated(points, arch).any()
    # Every point (every exact front point among them) is ε-dominated by an archive point.
    slack = widths * (1 + 1e-12)
    for s in range(0, len(points), 512):
        p = points[s : s + 512]
        covered = (arch[None, :, :] <= p[:, None, :] + slack).all(axis=2).any(axis=1)
        assert covered.all(), p[~covered]


def test_default_sweep_archive_against_the_brute_force_front(scenario, every_valid_curve):
    r = opah.sweep(scenario, block_size=BLOCK, reducers=("counts", "pareto"))
    f = r.pareto
    assert not f.exact and f.widths.shape == (4,)
    points, ids = every_valid_curve
    exact = points[~_dominated(points, points)]
    _check_archive(f.objectives, f.widths, exact)
    _check_archive(f.objectives, f.widths, points)
    # Archive curves are real valid curves of the sweep, with their own objectives.
    where = {i: n for n, i in enumerate(ids)}
    got = list(zip(f.polygon.tolist(), f.sample.tolist(), f.side.tolist(), strict=True))
    assert got == sorted(got)
    assert np.array_equal(points[[where[i] for i in got]], f.objectives)
    assert len(f) < len(exact)  # thinned: at most one curve per box


def test_epsilon_is_relative_to_the_pilot_range(scenario, spec):
    from opah.engine.reducers.epsilon import pilot_objectives

    pilot = pilot_objectives(spec)
    span = pilot.max(0) - pilot.min(0)
    assert np.array_equal(EpsilonFront().prepare(spec).widths, 1e-3 * span)
    assert np.array_equal(EpsilonFront(relative=0.05).prepare(spec).widths, 0.05 * span)
    rel = [1e-2, 2e-2, 3e-2, 4e-2]
    assert np.array_equal(EpsilonFront(relative=rel).prepare(spec).widths, np.array(rel) * span)
    w = EpsilonFront(widths=[1, 2, 3, 4]).prepare(spec)
    assert w.widths.tolist() == [1, 2, 3, 4] and np.array_equal(w.lo, pilot.min(0))
    coarse = opah.sweep(scenario, block_size=BLOCK, reducers=("pareto",), epsilon=0.05)
    fine = opah.sweep(scenario, block_size=BLOCK, reducers=("pareto",))
    assert len(coarse.pareto) < len(fine.pareto)


@pytest.mark.parametrize(
    "bad", [0, -1e-3, float("nan"), float("inf"), [1e-3, 1e-3], "x", 1j, [[1, 2, 3, 4]]]
)
def test_bad_epsilon_is_an_opah_error(bad):
    with pytest.raises(OpahError, match="epsilon"):
        EpsilonFront(relative=bad)
    with pytest.raises(OpahError, match="widths"):
        EpsilonFront(widths=bad)


def test_unknown_pareto_kind_is_an_opah_error(scenario):
    with pytest.raises(OpahError, match="pareto"):
        opah.sweep(scenario, 10, pareto="approximate")


def _block_parts(spec, red):
    return [red.block(BlockData(spec, k, b)) for k, b in spec.blocks()]


def test_merge_order_and_grouping_do_not_change_the_bits(spec):
    red = EpsilonFront().prepare(spec)
    parts = _block_parts(spec, red)
    ref = parts[0]
    for p in parts[1:]:
        ref = red.merge(ref, p)
    rnd = random.Random(5)
    for _ in range(6):
        order = parts[:]
        rnd.shuffle(order)
        # A random tree: merge random neighbours until one partial is left.
        while len(order) > 1:
            i = rnd.randrange(len(order) - 1)
            order[i : i + 2] = [red.merge(order[i], order[i + 1])]
        assert order[0] == ref
        assert order[0].objectives.tobytes() == ref.objectives.tobytes()
    # Hints change the work only.
    hinted = [red.block(BlockData(spec, k, b, {"pareto": red.hint(ref)})) for k, b in spec.blocks()]
    total = hinted[0]
    for p in hinted[1:]:
        total = red.merge(total, p)
    assert total == ref


def test_executors_give_the_same_archive(scenario):
    a = opah.sweep(scenario, block_size=BLOCK, reducers=("pareto",), threads=1)
    b = opah.sweep(scenario, block_size=BLOCK, reducers=("pareto",), threads=2)
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(3) as ex:
        c = opah.sweep(scenario, block_size=BLOCK, reducers=("pareto",), executor=ex)
    assert a == b == c


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 400), st.floats(0.01, 0.5))
def test_archive_of_random_points(seed, n, width):
    rng = np.random.default_rng(seed)
    # Rounded values: ties, equal points and points on box edges.
    obj = np.round(rng.random((n, 4)) * 20) / 20
    f = Front(
        np.zeros(n, np.int64),
        np.arange(n, dtype=np.int64),
        np.zeros(n, np.int64),
        obj,
        np.zeros((n, 3)),
    )
    red = EpsilonFront(widths=[width] * 4, lo=np.zeros(4))
    arch = red.archive(f)
    _check_archive(arch.objectives, red.widths, obj)
    assert len(np.unique(red.boxes(arch.objectives), axis=0)) == len(arch)  # one per box
    # Any split merges to the same archive.
    cut = rng.integers(0, n + 1)
    left, right = f.take(np.arange(cut)), f.take(np.arange(cut, n))
    assert red.merge(red.archive(left), red.archive(right)) == arch
    assert red.merge(red.archive(right), red.archive(left)) == arch


def _archive_by_definition(obj, sample, lo, widths, hint) -> np.ndarray:
    """The archive's rows by its definition, in numpy: the least row of each box under
    (scaled sum, objectives, sample), kept when no other box (of the rows or the hint)
    dominates its box; sorted by sample."""
    s = (obj - lo) / widths
    boxes = np.floor(s)
    scaled = ((s[:, 0] + s[:, 1]) + s[:, 2]) + s[:, 3]
    order = np.lexsort((sample, obj[:, 3], obj[:, 2], obj[:, 1], obj[:, 0], scaled))
    least: dict = {}
    for i in order:
        least.setdefault(tuple(boxes[i]), i)
    ub = np.array(list(least), dtype=np.float64).reshape(-1, 4)
    rows = np.array(list(least.values()), dtype=np.int64)
    keep = ~_dominated(np.concatenate([ub, hint]), ub)
    return rows[keep][np.argsort(sample[rows[keep]])]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 500),
    st.floats(0.01, 0.5),
    st.booleans(),
    st.integers(0, 12),
)
def test_the_cores_archive_is_the_definitions(seed, n, width, wide, hints):
    # Narrow boxes take the core's box sweep; one axis 10¹³ boxes wide its general path.
    rng = np.random.default_rng(seed)
    obj = np.round(rng.random((n, 4)) * 20) / 20
    obj[:, 1] = obj[:, 1] ** 3 * 7  # a heavier tail on one axis
    sample = rng.permutation(n).astype(np.int64)
    widths = np.array([width, width, 1e-13 if wide else width, width])
    lo = np.array([0.0, -0.1, 0.05, 0.0])
    red = EpsilonFront(widths=widths, lo=lo)
    # Hint boxes: the rows' own boxes, moved on one axis below, between integers or above.
    picks = rng.integers(0, n, hints)
    hint = red.boxes(obj[picks])
    axis = rng.integers(0, 4, hints)
    hint[np.arange(hints), axis] += rng.choice([-1.0, -0.5, 0.0, 0.5, 1.0], hints)
    zeros = np.zeros(n, np.int64)
    got = red._keep(obj, zeros, sample, zeros, hint)
    assert np.array_equal(got, _archive_by_definition(obj, sample, lo, widths, hint))
